/**
 * @file ImuStreamer.h
 * @brief The firmware's main loop logic, independent of the board: turns
 * data-ready events into sample frames, sends info frames, answers host
 * commands. It never blocks: anything that does not fit in the output right
 * now is either dropped (samples) or kept in a small queue (everything else).
 */

#ifndef IMU_STREAMER_H
#define IMU_STREAMER_H

#include <stddef.h>
#include <stdint.h>

#include "ImuCobs.h"
#include "ImuFrame.h"
#include "ImuLed.h"
#include "ImuLossCounter.h"
#include "ImuMpu9250.h"

/** Firmware version reported in the info frame. */
constexpr uint8_t imuFirmwareVersion[3] = {0, 2, 0};

/**
 * Log texts are cut so a log frame is at most 64 bytes on the wire
 * (58 + type + level + CRC + COBS + delimiter): Teensy 3.x USB serial reports
 * at most one 64-byte packet in availableForWrite(), so a longer frame could
 * never be written without blocking.
 */
constexpr size_t imuStreamerLogTextMax = 58;

/** Where frames go: USB serial on the Teensy, a capture buffer in the tests. */
class ImuOutput {
public:
    /** Bytes that write() accepts right now without blocking. */
    virtual size_t availableForWrite() = 0;

    /** Writes one whole frame; only called with length <= availableForWrite(). */
    virtual void write(const uint8_t* data, size_t length) = 0;

protected:
    ~ImuOutput() = default;
};

struct ImuStreamerSettings {
    ImuSettings imu;
    uint32_t infoPeriodUs;
    bool dataReadyInterrupt;      ///< false: no INT wire, poll INT_STATUS from the start
    uint32_t watchdogPeriods;     ///< data-ready silence, in sample periods (plus watchdogSlackUs) before the watchdog looks
    uint32_t watchdogSlackUs;
    uint32_t configCheckPeriodUs; ///< how often the configuration is read back
    uint32_t setupRetryFirstMs;   ///< pause after the first failed set-up; doubles per try
    uint32_t setupRetryMaxMs;
    uint8_t busErrorLimit;        ///< consecutive failed transfers while streaming before set-up starts over
};

constexpr ImuStreamerSettings imuStreamerDefaultSettings = {
    imuDefaultSettings,
    1000000,  // one info frame a second
    true,     // INT wired to the Teensy
    3,        // 3 periods + 5 ms: 8 ms at 1 kHz
    5000,
    1000000,  // read-back once a second: 3 short reads, ~0.3 ms of bus time
    250,      // 0.25, 0.5, 1, 2, 4, 4, ... s
    4000,
    10,
};

/** Info SETUP field (docs/protocol.md). */
enum class ImuSetupCode : uint8_t {
    done = 0,
    busStuck = 1,
    noMpu = 2,
    wrongChip = 3,
    setupError = 4,
};

class ImuStreamer {
public:
    ImuStreamer(ImuMpu9250& imu, ImuOutput& output,
                const ImuStreamerSettings& settings = imuStreamerDefaultSettings);

    /**
     * Queues a 0x00 (flushes a half frame at the host), makes the first set-up
     * try and queues its log frames and an info frame. A failed set-up is
     * retried from poll().
     */
    void begin(uint32_t nowUs);

    /**
     * An INT edge stamped at tUs: reads the sensors and sends (or drops) one
     * sample; samples missed since the previous event count as lost. Ignored
     * while polling INT_STATUS (the edge and the poll would report one sample twice).
     */
    void onDataReady(uint32_t tUs);

    /** Feeds one received byte; a complete command is executed and answered at once. */
    void receive(uint8_t byte);

    /**
     * Call every loop: sends queued frames as space allows, retries set-up when
     * due, polls INT_STATUS when no INT edge arrives, runs the data-ready
     * watchdog and the configuration read-back, and sends the periodic info frame.
     */
    void poll(uint32_t nowUs);

    bool streaming() const { return streaming_; }
    bool intPolling() const { return polling_; }
    ImuSetupCode setupCode() const { return setupCode_; }
    /** What the status LED shows (imuLedOn). */
    ImuLedState ledState() const;
    uint16_t seq() const { return seq_; }
    uint32_t overruns() const { return overruns_; }
    size_t queuedFrames() const { return queueCount_; }

private:
    /** One encoded frame waiting for output space. */
    struct Slot {
        uint8_t data[imuFrameMaxWire];
        size_t length;
    };
    static constexpr size_t queueCapacity = 8;

    /** Reports the set-up just made (setupTries_ == 0: begin() or restartSetup()) or makes a retry. */
    void attemptSetup();
    void restartSetup();
    void handleDataReady(uint32_t tUs, bool polled);
    void onSilence(uint32_t nowUs);
    void verifyConfig();
    void noteTransfer(bool ok);
    void queueLog(ImuLogLevel level, const char* text);
    void handleCommand(const uint8_t* packet, size_t length);
    uint8_t* reserveSlot();
    void commitSlot(size_t length);
    bool queueInfo();
    void queueAck(uint8_t command, ImuAckStatus status, uint8_t detail);
    void queueSetupLog();
    /** REQUEST_INFO: the log frames that still describe the state (bus clear, set-up, polling, re-applies). */
    void queueStateLogs();
    void flushQueue();

    ImuMpu9250& imu_;
    ImuOutput& output_;
    const ImuStreamerSettings settings_;

    bool streaming_ = true;
    bool polling_ = false;
    ImuSetupCode setupCode_ = ImuSetupCode::done;
    uint32_t setupTries_ = 0;  // failed tries since the last good set-up
    uint32_t nextSetupUs_ = 0;
    uint32_t lastEventUs_ = 0;  // last data-ready (or watchdog look)
    uint32_t lastDataUs_ = 0;   // last data-ready
    uint32_t lastCheckUs_ = 0;
    uint8_t silentLooks_ = 0;   // watchdog looks in a row that found neither data nor a lost configuration
    uint8_t dataWithoutEdge_ = 0;  // watchdog looks in a row that found data but had seen no edge
    uint8_t busErrors_ = 0;     // failed transfers in a row while streaming
    uint32_t configRestores_ = 0;  // configurations re-applied since start-up
    ImuLossCounter loss_;
    uint16_t seq_ = 0;
    uint32_t overruns_ = 0;
    bool overrunPending_ = false;  // set OVERRUN on the next sample that is sent
    uint32_t lastInfoUs_ = 0;

    // Last good readings: a sample after a failed read repeats them (I2C_ERROR).
    int16_t acc_[3] = {0, 0, 0};
    int16_t gyr_[3] = {0, 0, 0};
    int16_t mag_[3] = {0, 0, 0};
    bool magOverflow_ = false;  // the held mag values came from an overflowed reading

    uint8_t rxBuffer_[imuFrameMaxPacket];
    ImuCobsDecoder decoder_;

    Slot queue_[queueCapacity];
    size_t queueHead_ = 0;
    size_t queueCount_ = 0;
};

#endif
