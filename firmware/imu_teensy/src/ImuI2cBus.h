/**
 * @file ImuI2cBus.h
 * @brief The only thing the sensor driver needs from the platform: register
 * access on an I2C bus and a clock. The Teensy sketch implements it with Wire;
 * the host tests implement it with a fake register map.
 */

#ifndef IMU_I2C_BUS_H
#define IMU_I2C_BUS_H

#include <stddef.h>
#include <stdint.h>

class ImuI2cBus {
public:
    /** Starts (or restarts) the I2C controller: Wire.begin() and the clock on the Teensy. */
    virtual void begin() = 0;

    /** Stops the controller and hands the two lines back as GPIO, for the bus clear. */
    virtual void end() = 0;

    /**
     * Writes one register. Returns false if the device did not acknowledge or
     * the transfer timed out. Implementations must bound every wait (Teensy's
     * Wire does: at most ~16 ms for a busy bus, 4 ms for the START, 5 ms per byte).
     */
    virtual bool writeRegister(uint8_t address, uint8_t reg, uint8_t value) = 0;

    /** Reads length consecutive registers starting at reg (auto-increment burst). */
    virtual bool readRegisters(uint8_t address, uint8_t reg, uint8_t* buffer, size_t length) = 0;

    virtual void delayMs(uint32_t ms) = 0;

    /** Free-running microsecond clock, wraps at 2^32. */
    virtual uint32_t micros() = 0;

protected:
    // Never deleted through the interface (there is no heap), so no virtual destructor.
    ~ImuI2cBus() = default;
};

#endif
