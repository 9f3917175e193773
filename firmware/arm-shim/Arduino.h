/**
 * @file Arduino.h
 * @brief Compile-check shim: declares just the part of the Teensyduino API the
 * sketch uses, with Teensy 3.x signatures, so `make arm` can compile the glue
 * with a bare arm-none-eabi-g++. Never linked, never flashed.
 */

#ifndef IMU_ARM_SHIM_ARDUINO_H
#define IMU_ARM_SHIM_ARDUINO_H

#include <stddef.h>
#include <stdint.h>

#define HIGH 1
#define LOW 0
#define INPUT 0
#define OUTPUT 1
#define FALLING 2
#define RISING 3
#define CHANGE 4
#define LED_BUILTIN 13

extern "C" {
uint32_t micros(void);
uint32_t millis(void);
void delay(uint32_t ms);
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t value);
void attachInterrupt(uint8_t pin, void (*function)(void), int mode);
}

// Teensy 3.x: every digital pin can interrupt and the interrupt number is the pin number.
#define digitalPinToInterrupt(pin) (pin)
#define noInterrupts() __asm__ volatile("cpsid i" ::: "memory")
#define interrupts() __asm__ volatile("cpsie i" ::: "memory")

class Stream {
public:
    virtual int available() = 0;
    virtual int read() = 0;
    virtual size_t write(uint8_t c) = 0;
    virtual size_t write(const uint8_t* buffer, size_t size) = 0;

protected:
    ~Stream() = default;
};

/** Teensy 3.x USB CDC serial (cores/teensy3/usb_serial.h). */
class usb_serial_class : public Stream {
public:
    void begin(long baud);
    int available() override;
    int read() override;
    size_t write(uint8_t c) override;
    size_t write(const uint8_t* buffer, size_t size) override;
    /** Free space in the current 64-byte USB packet, 0 if no packet buffer is free. */
    virtual int availableForWrite();
    void send_now(void);
};

extern usb_serial_class Serial;

#endif
