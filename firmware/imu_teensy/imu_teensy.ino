/**
 * @file imu_teensy.ino
 * @brief Teensy 3.2 glue: Wire as the ImuI2cBus, USB serial as the ImuOutput,
 * the MPU-9250 INT pin as the data-ready event. All protocol and sensor logic
 * lives in src/ (portable C++, host-tested); see ../README.md.
 */

#include <Arduino.h>
#include <Wire.h>

#include "src/ImuMpu9250.h"
#include "src/ImuStreamer.h"

// Everything is at file scope with static linkage (no anonymous namespace):
// the Arduino IDE inserts prototypes for the sketch's functions at file scope,
// and those must match the definitions.

// MPU-9250 INT -> Teensy pin 2. Set to -1 to poll INT_STATUS over I2C instead
// (costs a register read per loop, and the timestamp is taken when the poll
// sees the flag rather than at the edge).
constexpr int mpuIntPin = 2;
constexpr uint32_t i2cClockHz = 400000;  // MPU-9250 and AK8963 fast mode

class WireBus : public ImuI2cBus {
public:
    bool writeRegister(uint8_t address, uint8_t reg, uint8_t value) override {
        Wire.beginTransmission(address);
        Wire.write(reg);
        Wire.write(value);
        return Wire.endTransmission() == 0;
    }

    bool readRegisters(uint8_t address, uint8_t reg, uint8_t* buffer, size_t length) override {
        Wire.beginTransmission(address);
        Wire.write(reg);
        // Repeated start: the register pointer must not be disturbed between write and read.
        if (Wire.endTransmission(false) != 0) {
            return false;
        }
        if (Wire.requestFrom(address, static_cast<uint8_t>(length)) != length) {
            return false;
        }
        for (size_t i = 0; i < length; i++) {
            buffer[i] = static_cast<uint8_t>(Wire.read());
        }
        return true;
    }

    void delayMs(uint32_t ms) override { delay(ms); }

    uint32_t micros() override { return ::micros(); }
};

class UsbOutput : public ImuOutput {
public:
    size_t availableForWrite() override {
        const int available = Serial.availableForWrite();
        return available > 0 ? static_cast<size_t>(available) : 0;
    }

    void write(const uint8_t* data, size_t length) override {
        Serial.write(data, length);
        // One frame per USB packet: availableForWrite() then reports a whole
        // free 64-byte packet again, and the host gets each sample at once
        // instead of after the 3 ms flush timer.
        Serial.send_now();
    }
};

static WireBus bus;
static UsbOutput output;
static ImuMpu9250 imu(bus);
static ImuStreamer streamer(imu, output);

static volatile bool dataReady = false;
static volatile uint32_t dataReadyUs = 0;

static void onMpuInt() {
    dataReadyUs = micros();
    dataReady = true;
}

/** Heartbeat: slow blink while streaming, fast blink if set-up failed, off when stopped. */
static void updateLed(uint32_t nowMs) {
    bool on = false;
    if (!imu.imuOk()) {
        on = (nowMs / 100) % 2 == 0;
    } else if (streamer.streaming()) {
        on = (nowMs / 500) % 2 == 0;
    }
    digitalWrite(LED_BUILTIN, on ? HIGH : LOW);
}

void setup() {
    pinMode(LED_BUILTIN, OUTPUT);
    Serial.begin(115200);  // the baud rate is ignored by USB CDC
    Wire.begin();
    Wire.setClock(i2cClockHz);
    streamer.begin(micros());
    if (mpuIntPin >= 0) {
        pinMode(mpuIntPin, INPUT);
        attachInterrupt(digitalPinToInterrupt(mpuIntPin), onMpuInt, RISING);
    }
}

void loop() {
    while (Serial.available() > 0) {
        streamer.receive(static_cast<uint8_t>(Serial.read()));
    }

    if (mpuIntPin >= 0) {
        noInterrupts();
        const bool ready = dataReady;
        const uint32_t tUs = dataReadyUs;
        dataReady = false;
        interrupts();
        if (ready) {
            streamer.onDataReady(tUs);
        }
    } else {
        uint32_t tUs;
        if (imu.pollDataReady(&tUs)) {
            streamer.onDataReady(tUs);
        }
    }

    streamer.poll(micros());
    updateLed(millis());
}
