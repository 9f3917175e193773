/**
 * @file ImuBusClear.h
 * @brief Frees an I2C bus that a slave holds low. A reset of the Teensy in the
 * middle of a read leaves the MPU-9250 waiting to clock out the rest of a byte:
 * it keeps SDA low, and the I2C controller then sees a bus that never goes
 * idle. Up to nine SCL pulses let it finish the byte (it sees no ACK for the
 * last one and lets go), then a STOP resets every slave's state machine
 * (NXP UM10204 §3.1.16 "Bus clear").
 */

#ifndef IMU_BUS_CLEAR_H
#define IMU_BUS_CLEAR_H

#include <stdint.h>

/** The two bus lines as open-drain GPIO, used only while the I2C controller is off. */
class ImuBusPins {
public:
    /** true: release the line (the pull-up takes it high); false: drive it low. Never drives high. */
    virtual void setScl(bool release) = 0;
    virtual void setSda(bool release) = 0;
    virtual bool readScl() = 0;
    virtual bool readSda() = 0;
    virtual void delayUs(uint32_t us) = 0;

protected:
    ~ImuBusPins() = default;
};

enum class ImuBusClearStatus : uint8_t {
    idle,       ///< both lines were high: nothing to do
    freed,      ///< SDA was low and came free after `pulses` SCL pulses; a STOP followed
    sdaStuck,   ///< SDA still low after 9 pulses (a short, or a chip that is not just mid-byte)
    sclStuck,   ///< SCL stays low: a slave stretches the clock for ever, or the line is shorted
};

struct ImuBusClearResult {
    ImuBusClearStatus status;
    uint8_t pulses;  ///< SCL pulses sent
};

/** Timing of the bus clear; 5 µs half periods are 100 kHz, slow enough for any slave. */
struct ImuBusClearSettings {
    uint8_t maxPulses;     ///< 9: a byte (8 bits) plus the ACK slot
    uint32_t halfPeriodUs;
    uint32_t sclWaitUs;    ///< how long a released SCL may take to go high (clock stretching)
};

constexpr ImuBusClearSettings imuBusClearDefaultSettings = {9, 5, 1000};

/** Runs the bus clear on the pins; every wait is bounded by the settings. */
ImuBusClearResult imuBusClear(ImuBusPins& pins, const ImuBusClearSettings& settings = imuBusClearDefaultSettings);

#endif
