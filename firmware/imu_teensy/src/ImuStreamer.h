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
#include "ImuMpu9250.h"

/** Firmware version reported in the info frame. */
constexpr uint8_t imuFirmwareVersion[3] = {0, 1, 0};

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
};

constexpr ImuStreamerSettings imuStreamerDefaultSettings = {
    imuDefaultSettings,
    1000000,  // one info frame a second
};

class ImuStreamer {
public:
    ImuStreamer(ImuMpu9250& imu, ImuOutput& output,
                const ImuStreamerSettings& settings = imuStreamerDefaultSettings);

    /** Sets the sensors up and queues a 0x00 (flushes a half frame at the host), any set-up log and an info frame. */
    void begin(uint32_t nowUs);

    /** A data-ready event stamped at tUs: reads the sensors and sends (or drops) one sample. */
    void onDataReady(uint32_t tUs);

    /** Feeds one received byte; a complete command is executed and answered at once. */
    void receive(uint8_t byte);

    /** Call every loop: sends queued frames as space allows and the periodic info frame. */
    void poll(uint32_t nowUs);

    bool streaming() const { return streaming_; }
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

    void handleCommand(const uint8_t* packet, size_t length);
    uint8_t* reserveSlot();
    void commitSlot(size_t length);
    bool queueInfo();
    void queueAck(uint8_t command, ImuAckStatus status, uint8_t detail);
    void queueSetupLog();
    void flushQueue();

    ImuMpu9250& imu_;
    ImuOutput& output_;
    const ImuStreamerSettings settings_;

    bool streaming_ = true;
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
