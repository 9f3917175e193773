/**
 * @file imu_teensy.ino
 * @brief Teensy 3.2 glue: Wire as the ImuI2cBus, USB serial as the ImuOutput,
 * the MPU-9250 INT pin as the data-ready event. All protocol and sensor logic
 * lives in src/ (portable C++, host-tested); see ../README.md.
 */

#include <Arduino.h>
#include <Wire.h>

#include "src/ImuBusClear.h"
#include "src/ImuLed.h"
#include "src/ImuMpu9250.h"
#include "src/ImuStreamer.h"

// Everything is at file scope with static linkage (no anonymous namespace):
// the Arduino IDE inserts prototypes for the sketch's functions at file scope,
// and those must match the definitions.

// MPU-9250 INT -> Teensy pin 2. Set to -1 to poll INT_STATUS over I2C instead
// (costs a register read per loop, and the timestamp is taken when the poll
// sees the flag rather than at the edge). With INT wired but silent the
// firmware finds out by itself and polls (data-ready watchdog).
constexpr int mpuIntPin = 2;
constexpr uint32_t i2cClockHz = 400000;  // MPU-9250 and AK8963 fast mode
constexpr uint8_t sdaPin = 18;  // Wire's default pins on Teensy 3.2 (SDA0, SCL0)
constexpr uint8_t sclPin = 19;

class WireBus : public ImuI2cBus {
public:
    void begin() override {
        // Wire.begin() puts both pins back into I2C mode (after the bus clear used them as GPIO).
        Wire.begin();
        Wire.setClock(i2cClockHz);
    }

    // Wire.end() returns the pins to their disabled state; the bus clear then takes them as GPIO.
    void end() override { Wire.end(); }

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

/**
 * SDA/SCL as GPIO for the bus clear, never driven high: released is an input
 * (the pull-ups take the line high), low is an output at LOW. The port's output
 * latch resets to 0 and is only ever written LOW, so switching to OUTPUT
 * always drives low (pins_teensy.c: pinMode(OUTPUT) keeps the latch).
 */
class WirePins : public ImuBusPins {
public:
    void setScl(bool release) override { drive(sclPin, release); }
    void setSda(bool release) override { drive(sdaPin, release); }
    bool readScl() override { return digitalRead(sclPin) == HIGH; }
    bool readSda() override { return digitalRead(sdaPin) == HIGH; }
    void delayUs(uint32_t us) override { delayMicroseconds(us); }

private:
    static void drive(uint8_t pin, bool release) {
        if (release) {
            pinMode(pin, INPUT_PULLUP);
        } else {
            pinMode(pin, OUTPUT);
            digitalWrite(pin, LOW);
        }
    }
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
static WirePins pins;
static UsbOutput output;
static ImuMpu9250 imu(bus, &pins);

static ImuStreamerSettings streamerSettings() {
    ImuStreamerSettings settings = imuStreamerDefaultSettings;
    settings.dataReadyInterrupt = mpuIntPin >= 0;
    return settings;
}

static ImuStreamer streamer(imu, output, streamerSettings());

static volatile bool dataReady = false;
static volatile uint32_t dataReadyUs = 0;

static void onMpuInt() {
    dataReadyUs = micros();
    dataReady = true;
}

/** The state's LED pattern (ImuLed.h, README "LED"). */
static void updateLed(uint32_t nowMs) {
    digitalWrite(LED_BUILTIN, imuLedOn(streamer.ledState(), nowMs) ? HIGH : LOW);
}

void setup() {
    pinMode(LED_BUILTIN, OUTPUT);
    digitalWrite(LED_BUILTIN, HIGH);  // steady on until the first set-up try is over
    // Waits up to 2 s for the host to open the port (DTR), 0.75 s without USB
    // enumeration (Teensyduino >= 1.54); a board on a charger still starts.
    Serial.begin(115200);  // the baud rate is ignored by USB CDC
    if (mpuIntPin >= 0) {
        pinMode(mpuIntPin, INPUT);
        attachInterrupt(digitalPinToInterrupt(mpuIntPin), onMpuInt, RISING);
    }
    // Bus clear, Wire.begin() and the sensor set-up; retried from poll() if it fails.
    streamer.begin(micros());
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
    }

    // Polls INT_STATUS itself when no INT edge comes (or no INT pin is configured).
    streamer.poll(micros());
    updateLed(millis());
}
