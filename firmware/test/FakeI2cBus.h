/**
 * @file FakeI2cBus.h
 * @brief An ImuI2cBus backed by register maps of an MPU-9250 (0x68) and an
 * AK8963 (0x0C). It models the behaviour the driver relies on: H_RESET
 * restoring defaults, the AK8963 answering only through the bypass, ASA
 * readable only in fuse ROM mode, INT_STATUS and ST1.DRDY cleared by reading.
 * Every transfer is logged; failures can be injected per device or per register.
 * It is also the two bus lines as GPIO (ImuBusPins): a slave can hold SDA low
 * until it has seen some SCL pulses (a reset in the middle of a read), or for
 * ever, and SCL can be held low; while a line is held no transfer succeeds.
 */

#ifndef FAKE_I2C_BUS_H
#define FAKE_I2C_BUS_H

#include <cstdint>
#include <cstring>
#include <vector>

#include "ImuBusClear.h"
#include "ImuI2cBus.h"

class FakeI2cBus : public ImuI2cBus, public ImuBusPins {
public:
    struct Transfer {
        char kind;  // 'W' write, 'R' read, 'D' delay (value = ms), 'B' controller begin (value = SCL pulses so far), 'E' controller end
        uint8_t address;
        uint8_t reg;
        uint32_t value;  // written value, read length or delay
        bool operator==(const Transfer& o) const {
            return kind == o.kind && address == o.address && reg == o.reg && value == o.value;
        }
    };

    static constexpr uint8_t mpu = 0x68;
    static constexpr uint8_t mag = 0x0C;

    // Configuration of the simulated hardware.
    uint8_t whoAmI = 0x71;
    bool mpuPresent = true;
    bool magPresent = true;
    uint8_t magWia = 0x48;
    uint8_t fuseAsa[3] = {0xB0, 0xB2, 0xA5};
    bool failAllReads = false;
    /** SCL pulses the slave still needs before it lets go of SDA; -1: holds it for ever. */
    int sdaHeldPulses = 0;
    bool sclHeldLow = false;
    int sclPulses = 0;       // SCL pulses seen on the pins
    int stopConditions = 0;  // SDA rising while SCL high, seen on the pins
    bool controllerOn = false;

    std::vector<Transfer> log;
    uint32_t nowUs = 0;

    FakeI2cBus() { resetMpu(); std::memset(akRegs, 0, sizeof akRegs); }

    /** The transfer to (address, reg) fails while count > 0 (count -1: always). */
    void failRegister(uint8_t address, uint8_t reg, int count = -1) {
        failAddress = address;
        failReg = reg;
        failCount = count;
    }

    void setAccelGyro(const int16_t acc[3], int16_t temperature, const int16_t gyr[3]) {
        const int16_t values[7] = {acc[0], acc[1], acc[2], temperature, gyr[0], gyr[1], gyr[2]};
        for (int i = 0; i < 7; i++) {
            mpuRegs[0x3B + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(values[i]) >> 8);
            mpuRegs[0x3C + 2 * i] = static_cast<uint8_t>(values[i]);
        }
    }

    /** A new AK8963 measurement: HXL..HZH little-endian, ST2, and ST1.DRDY set. */
    void setMagSample(int16_t x, int16_t y, int16_t z, uint8_t st2 = 0x10) {
        const int16_t values[3] = {x, y, z};
        for (int i = 0; i < 3; i++) {
            akRegs[0x03 + 2 * i] = static_cast<uint8_t>(values[i]);
            akRegs[0x04 + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(values[i]) >> 8);
        }
        akRegs[0x09] = st2;
        akRegs[0x02] |= 0x01;
    }

    void setDataReady() { mpuRegs[0x3A] |= 0x01; }

    /** The MPU resets itself (brown-out, ESD): every register back to its reset value. */
    void resetMpu() {
        std::memset(mpuRegs, 0, sizeof mpuRegs);
        mpuRegs[0x6B] = 0x01;  // PWR_MGMT_1 reset value
        mpuRegs[0x75] = whoAmI;
    }

    bool busHeld() const { return sdaHeldPulses != 0 || sclHeldLow; }

    // ImuI2cBus controller
    void begin() override {
        log.push_back({'B', 0, 0, static_cast<uint32_t>(sclPulses)});
        controllerOn = true;
    }
    void end() override {
        log.push_back({'E', 0, 0, 0});
        controllerOn = false;
    }

    // ImuBusPins
    void setScl(bool release) override {
        const bool wasHigh = readScl();
        sclReleased_ = release;
        if (!wasHigh && readScl()) {
            sclPulses++;
            if (sdaHeldPulses > 0) {
                sdaHeldPulses--;
            }
        }
    }
    void setSda(bool release) override {
        const bool wasHigh = readSda();
        sdaReleased_ = release;
        if (!wasHigh && readSda() && readScl()) {
            stopConditions++;
        }
    }
    bool readScl() override { return sclReleased_ && !sclHeldLow; }
    bool readSda() override { return sdaReleased_ && sdaHeldPulses == 0; }
    void delayUs(uint32_t us) override { nowUs += us; }

    uint8_t mpuRegister(uint8_t reg) const { return mpuRegs[reg]; }
    uint8_t magRegister(uint8_t reg) const { return akRegs[reg]; }

    std::vector<Transfer> writes() const {
        std::vector<Transfer> result;
        for (const Transfer& t : log) {
            if (t.kind == 'W') {
                result.push_back(t);
            }
        }
        return result;
    }

    bool writeRegister(uint8_t address, uint8_t reg, uint8_t value) override {
        log.push_back({'W', address, reg, value});
        if (!answers(address, reg)) {
            return false;
        }
        if (address == mpu) {
            if (reg == 0x6B && (value & 0x80)) {
                resetMpu();
            } else {
                mpuRegs[reg] = value;
            }
        } else {
            akRegs[reg] = value;
        }
        return true;
    }

    bool readRegisters(uint8_t address, uint8_t reg, uint8_t* buffer, size_t length) override {
        log.push_back({'R', address, reg, static_cast<uint32_t>(length)});
        if (failAllReads || !answers(address, reg)) {
            return false;
        }
        for (size_t i = 0; i < length; i++) {
            const uint8_t r = static_cast<uint8_t>(reg + i);
            if (address == mpu) {
                buffer[i] = mpuRegs[r];
            } else if (r >= 0x10 && r <= 0x12) {
                buffer[i] = (akRegs[0x0A] & 0x0F) == 0x0F ? fuseAsa[r - 0x10] : 0x00;
            } else {
                buffer[i] = (r == 0x00) ? magWia : akRegs[r];
            }
        }
        if (address == mpu && reg <= 0x3A && reg + length > 0x3A) {
            mpuRegs[0x3A] = 0;  // INT_STATUS clears on read
        }
        if (address == mag && reg <= 0x09 && reg + length > 0x09) {
            akRegs[0x02] &= static_cast<uint8_t>(~0x01);  // reading ST2 ends the read: DRDY clears
        }
        return true;
    }

    void delayMs(uint32_t ms) override {
        log.push_back({'D', 0, 0, ms});
        nowUs += ms * 1000;
    }

    uint32_t micros() override { return nowUs; }

private:
    bool answers(uint8_t address, uint8_t reg) {
        if (!controllerOn || busHeld()) {
            return false;
        }
        if (address == failAddress && reg == failReg && failCount != 0) {
            if (failCount > 0) {
                failCount--;
            }
            return false;
        }
        if (address == mpu) {
            return mpuPresent;
        }
        // The AK8963 sits on the MPU's auxiliary bus: reachable only with BYPASS_EN.
        return address == mag && magPresent && mpuPresent && (mpuRegs[0x37] & 0x02);
    }

    uint8_t mpuRegs[256];
    bool sclReleased_ = true;
    bool sdaReleased_ = true;
    uint8_t akRegs[256];
    uint8_t failAddress = 0xFF;
    uint8_t failReg = 0;
    int failCount = 0;
};

#endif
