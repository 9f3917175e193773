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
    /** Writes one register. Returns false if the device did not acknowledge. */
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
