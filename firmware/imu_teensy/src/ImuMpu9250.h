/**
 * @file ImuMpu9250.h
 * @brief Driver for the InvenSense MPU-9250 (accelerometer + gyroscope) and the
 * AK8963 magnetometer inside it, reached directly through the MPU's I2C bypass.
 * References: MPU-9250 Register Map RM-MPU-9250A-00 ("RM"), AK8963 datasheet
 * MS1356-E ("AK").
 */

#ifndef IMU_MPU9250_H
#define IMU_MPU9250_H

#include <stddef.h>
#include <stdint.h>

#include "ImuBusClear.h"
#include "ImuFrame.h"
#include "ImuI2cBus.h"

struct ImuSettings {
    uint16_t rateHz;     ///< 4..1000; applied as SMPLRT_DIV = 1000 / rateHz - 1
    uint16_t gyroFsDps;  ///< 250, 500, 1000 or 2000
    uint8_t accelFsG;    ///< 2, 4, 8 or 16
    uint8_t dlpfCfg;     ///< CONFIG.DLPF_CFG, 1..6 (0 and 7 run at 8 kHz, which SMPLRT_DIV cannot divide to these rates)
};

/** docs/protocol.md "Default configuration". constexpr so it is usable during static initialisation. */
constexpr ImuSettings imuDefaultSettings = {
    1000,  // Hz
    2000,  // °/s
    16,    // g: a head's fast moves reach ~10 g; see docs/protocol.md "Why ±16 g and ±2000 °/s"
    1,     // 184 Hz gyro bandwidth
};

enum class ImuSetupResult : uint8_t {
    ok,
    badSettings,
    busStuck,          ///< SDA or SCL still low after the bus clear
    mpuNotResponding,  ///< no acknowledge at 0x68
    mpuWrongWhoAmI,    ///< WHO_AM_I not 0x70/0x71/0x73
    mpuSetupFailed,    ///< a register transfer failed, or a register read back wrong, after WHO_AM_I was accepted
    mpu6500,           ///< accel/gyro usable, WHO_AM_I 0x70: an MPU-6500 die, which has no AK8963
    magNotResponding,  ///< accel/gyro usable, no AK8963 at 0x0C
    magWrongWia,       ///< accel/gyro usable, the device at 0x0C is not an AK8963
    magSetupFailed,    ///< accel/gyro usable, an AK8963 transfer failed during set-up
};

enum class ImuConfigResult : uint8_t {
    ok,
    badArgument,
    busError,  ///< the register write failed; the previous value stays in settings()
};

/** Outcome of reading the configuration back (ImuMpu9250::checkConfig). */
struct ImuConfigCheck {
    enum Status : uint8_t { ok, mismatch, busError } status;
    uint8_t address;  ///< mismatch: the device (0x68 MPU, 0x0C AK8963)
    uint8_t reg;      ///< mismatch: the first register that differs
    uint8_t value;    ///< mismatch: what it reads
};

enum class ImuMagStatus : uint8_t {
    absent,
    notReady,  ///< ST1.DRDY clear: no new sample since the last read
    newData,
    overflow,  ///< new sample, but ST2.HOFL set: the values are invalid
    busError,
};

class ImuMpu9250 {
public:
    static constexpr uint8_t mpuAddress = 0x68;  // AD0 low
    static constexpr uint8_t magAddress = 0x0C;

    /** pins: the bus lines as GPIO for the bus clear; nullptr where they cannot be reached. */
    explicit ImuMpu9250(ImuI2cBus& bus, ImuBusPins* pins = nullptr);

    /**
     * Clears the bus (if pins were given), (re)starts the controller, resets
     * and configures both chips and reads the configuration back. Takes
     * ~110 ms (reset and mode-change delays). The settings are kept even if
     * set-up fails, for the next try.
     */
    ImuSetupResult setup(const ImuSettings& settings);

    /** Reads back the registers set-up wrote (MPU, and AK8963 CNTL1 if present). */
    ImuConfigCheck checkConfig();

    /**
     * Writes the configuration again without H_RESET (after the MPU reset
     * itself, e.g. a brown-out) and checks it; the AK8963's mode is restored if
     * it differs. Returns true if the read-back then matches.
     */
    bool reapplyConfig();

    ImuConfigResult setRate(uint16_t rateHz);
    ImuConfigResult setRanges(uint16_t gyroFsDps, uint8_t accelFsG);

    /** Burst-reads accel and gyro; on failure the outputs are left untouched. */
    bool readAccelGyro(int16_t acc[3], int16_t gyr[3]);

    /** Reads a new AK8963 sample if one is ready; mag[] is written only for newData and overflow. */
    ImuMagStatus readMag(int16_t mag[3]);

    /** Polling alternative to the INT pin: reads (and so clears) INT_STATUS; stamps *tUs when data is ready. */
    bool pollDataReady(uint32_t* tUs);

    /** Reads (and so clears) INT_STATUS. */
    bool readIntStatus(uint8_t* status);

    /** The platform clock, micros(). */
    uint32_t micros() { return bus_.micros(); }

    /**
     * Describes the last bus clear if it had to free the bus (a warning even
     * when set-up then succeeded). Returns false, writing nothing, otherwise.
     */
    bool describeBusClear(char* text, size_t capacity) const;

    /**
     * Writes a NUL-terminated, human-readable description of a failed setup()
     * (e.g. "WHO_AM_I 0x70: MPU-6500, no magnetometer") into text.
     * Returns false, writing nothing, if set-up succeeded.
     */
    bool describeSetup(char* text, size_t capacity, ImuLogLevel* level) const;

    ImuSetupResult setupResult() const { return setupResult_; }
    bool imuOk() const { return imuOk_; }
    bool magPresent() const { return magPresent_; }
    uint8_t whoAmI() const { return whoAmI_; }
    uint8_t magWia() const { return magWia_; }
    const uint8_t* asa() const { return asa_; }
    /** The configuration in effect; rateHz is the real rate, 1000 / (SMPLRT_DIV + 1). */
    const ImuSettings& settings() const { return settings_; }
    uint16_t i2cErrors() const { return i2cErrors_; }
    ImuBusClearResult busClear() const { return busClear_; }

private:
    bool write(uint8_t address, uint8_t reg, uint8_t value);
    bool read(uint8_t address, uint8_t reg, uint8_t* buffer, size_t length);
    bool writeMagMode(uint8_t mode);
    ImuSetupResult setupMag();
    bool writeMpuConfig();
    bool startMagContinuous();

    ImuI2cBus& bus_;
    ImuBusPins* const pins_;
    ImuBusClearResult busClear_ = {ImuBusClearStatus::idle, 0};
    ImuSettings settings_ = imuDefaultSettings;
    ImuSetupResult setupResult_ = ImuSetupResult::mpuNotResponding;
    bool imuOk_ = false;
    bool magPresent_ = false;
    uint8_t whoAmI_ = 0;
    uint8_t magWia_ = 0;
    uint8_t asa_[3] = {0, 0, 0};
    uint16_t i2cErrors_ = 0;
};

#endif
