/**
 * @file Arduino.h
 * @brief The part of the Teensyduino 3.x API the sketch uses, declared with the
 * signatures and documented with the behaviour of PaulStoffregen/cores
 * (teensy3/core_pins.h, pins_teensy.c, usb_serial.h/.c). Two users:
 * `make arm` compiles the sketch against it with a bare arm-none-eabi-g++
 * (never linked, never flashed), and `make virtual` links the same sketch with
 * virtual/ImuVirtualTeensyCore.cpp, which implements these declarations on the
 * host with the behaviour described here.
 */

#ifndef IMU_ARM_SHIM_ARDUINO_H
#define IMU_ARM_SHIM_ARDUINO_H

#include <stddef.h>
#include <stdint.h>

#define HIGH 1
#define LOW 0
// pinMode modes (core_pins.h).
#define INPUT 0
#define OUTPUT 1
#define INPUT_PULLUP 2
#define OUTPUT_OPENDRAIN 4
#define INPUT_DISABLE 5
// attachInterrupt modes.
#define FALLING 2
#define RISING 3
#define CHANGE 4
#define LED_BUILTIN 13

extern "C" {
/** Microseconds since start-up, wraps at 2^32 (~71.6 min). */
uint32_t micros(void);
/** Milliseconds since start-up (the SysTick count). */
uint32_t millis(void);
/** Busy-waits ms milliseconds, calling yield() (so USB keeps working). */
void delay(uint32_t ms);
/** Busy-waits us microseconds (a static inline cycle loop in the real core). */
void delayMicroseconds(uint32_t us);
/**
 * OUTPUT / OUTPUT_OPENDRAIN: GPIO output; the output latch keeps its level
 * (reset: 0). INPUT / INPUT_PULLUP: GPIO input (pull-up ~30 kΩ).
 * INPUT_DISABLE: pin disabled.
 */
void pinMode(uint8_t pin, uint8_t mode);
/** Output pin: sets the latch. Input pin: HIGH enables, LOW disables the pull-up. */
void digitalWrite(uint8_t pin, uint8_t value);
uint8_t digitalRead(uint8_t pin);
/** Every digital pin can interrupt on Teensy 3.x; the function runs in interrupt context. */
void attachInterrupt(uint8_t pin, void (*function)(void), int mode);
}

// Teensy 3.x: every digital pin can interrupt and the interrupt number is the pin number.
#define digitalPinToInterrupt(pin) (pin)
#if defined(__arm__)
// core_pins.h: __disable_irq() / __enable_irq().
#define noInterrupts() __asm__ volatile("cpsid i" ::: "memory")
#define interrupts() __asm__ volatile("cpsie i" ::: "memory")
#else
// The virtual Teensy: interrupts are delivered between the sketch's calls into the core.
extern "C" void imuVirtualDisableIrq(void);
extern "C" void imuVirtualEnableIrq(void);
#define noInterrupts() imuVirtualDisableIrq()
#define interrupts() imuVirtualEnableIrq()
#endif

class Stream {
public:
    virtual int available() = 0;
    virtual int read() = 0;
    virtual size_t write(uint8_t c) = 0;
    virtual size_t write(const uint8_t* buffer, size_t size) = 0;

protected:
    ~Stream() = default;
};

/** Teensy 3.x USB CDC serial (cores/teensy3/usb_serial.h, usb_serial.c). */
class usb_serial_class : public Stream {
public:
    /**
     * The baud rate is ignored. Since Teensyduino 1.54 (cores 285ecd2, 2021)
     * begin() waits until the host has the port open (DTR set for 15 ms):
     * at most 2 s once USB is enumerated, 0.75 s when no enumeration started.
     * It returns after that whether or not a host listens.
     */
    void begin(long baud);
    int available() override;
    int read() override;
    /**
     * Copies into 64-byte USB packets (at most 8 queued). With no free packet
     * it waits up to 70 ms for the host, then discards (and after one such
     * timeout discards at once until the host reads again): a write that does
     * not fit availableForWrite() can block the loop for 70 ms.
     */
    size_t write(uint8_t c) override;
    size_t write(const uint8_t* buffer, size_t size) override;
    /**
     * Free bytes in the current 64-byte packet (it allocates one if needed);
     * 0 when 8 packets wait for the host or USB is not configured. Never more
     * than 64, whatever the host's buffer.
     */
    virtual int availableForWrite();
    /** Queues the current packet, even if partly filled, for the next USB IN transfer. */
    void send_now(void);
    /** True when USB is configured and the host has held DTR for 15 ms (the port is open). */
    operator bool();
    uint8_t dtr(void);
};

extern usb_serial_class Serial;

#endif
