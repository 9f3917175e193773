/**
 * @file Wire.h
 * @brief Compile-check shim of Teensy 3.x's TwoWire (libraries/Wire/WireKinetis.h):
 * declarations only, same overloads, so calls resolve as they do on the board.
 */

#ifndef IMU_ARM_SHIM_WIRE_H
#define IMU_ARM_SHIM_WIRE_H

#include "Arduino.h"

class TwoWire : public Stream {
public:
    void begin();
    void setClock(uint32_t frequency);
    void beginTransmission(uint8_t address);
    void beginTransmission(int address);
    uint8_t endTransmission(uint8_t sendStop);
    uint8_t endTransmission(void);
    uint8_t requestFrom(uint8_t address, uint8_t quantity, uint8_t sendStop);
    uint8_t requestFrom(uint8_t address, uint8_t quantity);
    uint8_t requestFrom(int address, int quantity, int sendStop);
    uint8_t requestFrom(int address, int quantity);
    size_t write(uint8_t data) override;
    size_t write(const uint8_t* data, size_t quantity) override;
    int available() override;
    int read() override;
};

extern TwoWire Wire;

#endif
