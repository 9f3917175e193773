/**
 * @file Wire.h
 * @brief Teensy 3.x TwoWire (PaulStoffregen/Wire, WireKinetis.h/.cpp):
 * declarations with the same overloads, so calls resolve as they do on the
 * board, and the behaviour the firmware relies on. Every wait in it is bounded
 * by millis() timeouts:
 *  - wait_idle(): a bus busy for 15 ms gets 9 SCL pulses on the pins (a bus
 *    clear of its own, but SDA is not watched and no STOP follows); busy after
 *    16 ms: the controller is reset, the transfer fails.
 *  - the START must take hold within 4 ms (a line held low prevents it);
 *  - each byte, address included, within 5 ms (clock stretching).
 * So one failed transfer can block the loop for 4–16 ms, more for a longer one.
 */

#ifndef IMU_ARM_SHIM_WIRE_H
#define IMU_ARM_SHIM_WIRE_H

#include "Arduino.h"

/** Teensy 3.0/3.1/3.2: 40-byte transmit and receive buffers. */
#define BUFFER_LENGTH 40

class TwoWire : public Stream {
public:
    /** Master mode on the current pins (18/19): I2C pin mux, 100 kHz; a second call re-muxes the pins. */
    void begin();
    /** Controller off, its clock gated, both pins disabled (mux 0) so they can be used as GPIO. */
    void end();
    /** Only takes effect after begin(): 100 kHz, 400 kHz (about, per F_BUS) or 1 MHz. */
    void setClock(uint32_t frequency);
    void beginTransmission(uint8_t address);
    void beginTransmission(int address);
    /** 0 ok, 2 NACK on the address, 3 NACK on data, 4 timeout or lost bus (see above). */
    uint8_t endTransmission(uint8_t sendStop);
    uint8_t endTransmission(void);
    /** Bytes received: fewer than asked (often 0) on NACK or timeout. */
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
