/**
 * @file ImuMpu9250.cpp
 * @brief MPU-9250/AK8963 register set-up and data reads. Register numbers are
 * given in hex with the RM's decimal "Register N" heading, so each can be
 * checked against RM-MPU-9250A-00 and the AK8963 datasheet.
 */

#include "ImuMpu9250.h"

#include "ImuText.h"

namespace {

// MPU-9250 registers (RM-MPU-9250A-00).
constexpr uint8_t mpuSmplrtDiv = 0x19;    // Register 25: SAMPLE_RATE = 1 kHz / (1 + SMPLRT_DIV) with the DLPF on
constexpr uint8_t mpuConfig = 0x1A;       // Register 26: [2:0] DLPF_CFG
constexpr uint8_t mpuGyroConfig = 0x1B;   // Register 27: [4:3] GYRO_FS_SEL, [1:0] FCHOICE_B (00 = DLPF used)
constexpr uint8_t mpuAccelConfig = 0x1C;  // Register 28: [4:3] ACCEL_FS_SEL
constexpr uint8_t mpuIntPinCfg = 0x37;    // Register 55: [1] BYPASS_EN
constexpr uint8_t mpuIntEnable = 0x38;    // Register 56: [0] RAW_RDY_EN
constexpr uint8_t mpuIntStatus = 0x3A;    // Register 58: [0] RAW_DATA_RDY_INT, cleared by reading
constexpr uint8_t mpuAccelXoutH = 0x3B;   // Registers 59..72: ACCEL_XOUT_H .. GYRO_ZOUT_L, big-endian
constexpr uint8_t mpuPwrMgmt1 = 0x6B;     // Register 107: [7] H_RESET, [2:0] CLKSEL
constexpr uint8_t mpuWhoAmI = 0x75;       // Register 117: 0x71 (0x73 on the MPU-9255)

constexpr uint8_t pwrMgmt1HReset = 0x80;
constexpr uint8_t pwrMgmt1ClkselAuto = 0x01;  // PLL when ready, else the 20 MHz oscillator
// Push-pull, active high, 50 µs pulse (LATCH_INT_EN = 0) on INT; the aux bus
// bridged to the host bus so the AK8963 answers at 0x0C. I2C_MST_EN
// (USER_CTRL) must be 0 for the bypass, which it is after reset.
constexpr uint8_t intPinCfgBypassEn = 0x02;
constexpr uint8_t intEnableRawRdy = 0x01;
constexpr uint8_t intStatusRawDataRdy = 0x01;

// ACCEL_CONFIG2 (Register 29) is left at its reset value 0x00: accel
// DLPF 218.1 Hz at 1 kHz, matching the gyro's 184 Hz / 1 kHz.

// AK8963 registers (datasheet §8 "Register Description").
constexpr uint8_t akWia = 0x00;   // device ID, 0x48
constexpr uint8_t akSt1 = 0x02;   // [0] DRDY
constexpr uint8_t akHxl = 0x03;   // HXL..HZH little-endian, then ST2 at 0x09
constexpr uint8_t akCntl1 = 0x0A; // [4] BIT (1 = 16-bit), [3:0] MODE (reads back as written)
constexpr uint8_t akAsax = 0x10;  // ASAX..ASAZ, readable in fuse ROM access mode only

constexpr uint8_t akWiaValue = 0x48;
constexpr uint8_t akSt1Drdy = 0x01;
constexpr uint8_t akSt2Hofl = 0x08;  // magnetic sensor overflow
constexpr uint8_t akModePowerDown = 0x00;
constexpr uint8_t akModeFuseRom = 0x0F;
constexpr uint8_t akModeContinuous2At16Bit = 0x16;  // BIT = 1, MODE = 0110: continuous 100 Hz
// "After power-down mode is set, at least 100 µs is needed before setting
// another mode" (AK8963 §6.3 "Operation Mode"); 1 ms is the delay granularity.
constexpr uint32_t akModeChangeDelayMs = 1;
// H_RESET takes effect within 100 ms (RM Register 107; the MPU start-up time).
constexpr uint32_t mpuResetDelayMs = 100;

constexpr uint32_t internalRateHz = 1000;

/** FS_SEL code (bits [4:3]) for a full scale, or -1 if it is not one of the four. */
int gyroFsSel(uint16_t dps) {
    switch (dps) {
        case 250: return 0;
        case 500: return 1;
        case 1000: return 2;
        case 2000: return 3;
        default: return -1;
    }
}

int accelFsSel(uint8_t g) {
    switch (g) {
        case 2: return 0;
        case 4: return 1;
        case 8: return 2;
        case 16: return 3;
        default: return -1;
    }
}

bool rateValid(uint16_t rateHz) {
    return rateHz >= 4 && rateHz <= internalRateHz;  // 4 Hz -> SMPLRT_DIV 249 still fits in 8 bits
}

uint8_t smplrtDiv(uint16_t rateHz) {
    return static_cast<uint8_t>(internalRateHz / rateHz - 1);
}

int16_t bigEndian(const uint8_t* bytes) {
    return static_cast<int16_t>(static_cast<uint16_t>(bytes[0] << 8 | bytes[1]));
}

int16_t littleEndian(const uint8_t* bytes) {
    return static_cast<int16_t>(static_cast<uint16_t>(bytes[1] << 8 | bytes[0]));
}

}  // namespace

constexpr uint8_t ImuMpu9250::mpuAddress;
constexpr uint8_t ImuMpu9250::magAddress;

ImuMpu9250::ImuMpu9250(ImuI2cBus& bus, ImuBusPins* pins) : bus_(bus), pins_(pins) {}

bool ImuMpu9250::write(uint8_t address, uint8_t reg, uint8_t value) {
    if (bus_.writeRegister(address, reg, value)) {
        return true;
    }
    if (i2cErrors_ < UINT16_MAX) {
        i2cErrors_++;
    }
    return false;
}

bool ImuMpu9250::read(uint8_t address, uint8_t reg, uint8_t* buffer, size_t length) {
    if (bus_.readRegisters(address, reg, buffer, length)) {
        return true;
    }
    if (i2cErrors_ < UINT16_MAX) {
        i2cErrors_++;
    }
    return false;
}

ImuSetupResult ImuMpu9250::setup(const ImuSettings& settings) {
    imuOk_ = false;
    magPresent_ = false;
    whoAmI_ = 0;
    magWia_ = 0;
    for (uint8_t& a : asa_) {
        a = 0;
    }
    const int gyroSel = gyroFsSel(settings.gyroFsDps);
    const int accelSel = accelFsSel(settings.accelFsG);
    if (gyroSel < 0 || accelSel < 0 || !rateValid(settings.rateHz) || settings.dlpfCfg < 1 ||
        settings.dlpfCfg > 6) {
        return setupResult_ = ImuSetupResult::badSettings;
    }
    settings_ = settings;
    settings_.rateHz = static_cast<uint16_t>(internalRateHz / (smplrtDiv(settings.rateHz) + 1u));

    // A slave left mid-byte by a reset holds SDA low; the controller would
    // then time out on every transfer. Free the bus before Wire.begin().
    bus_.end();
    busClear_ = {ImuBusClearStatus::idle, 0};
    if (pins_ != nullptr) {
        busClear_ = imuBusClear(*pins_);
    }
    bus_.begin();
    if (busClear_.status == ImuBusClearStatus::sdaStuck || busClear_.status == ImuBusClearStatus::sclStuck) {
        return setupResult_ = ImuSetupResult::busStuck;
    }

    // Reset first so set-up does not depend on what a previous run left behind.
    if (!write(mpuAddress, mpuPwrMgmt1, pwrMgmt1HReset)) {
        return setupResult_ = ImuSetupResult::mpuNotResponding;
    }
    bus_.delayMs(mpuResetDelayMs);
    if (!write(mpuAddress, mpuPwrMgmt1, pwrMgmt1ClkselAuto) || !read(mpuAddress, mpuWhoAmI, &whoAmI_, 1)) {
        return setupResult_ = ImuSetupResult::mpuNotResponding;
    }
    if (whoAmI_ != 0x70 && whoAmI_ != 0x71 && whoAmI_ != 0x73) {
        return setupResult_ = ImuSetupResult::mpuWrongWhoAmI;
    }
    if (!writeMpuConfig()) {
        return setupResult_ = ImuSetupResult::mpuSetupFailed;
    }

    // A missing magnetometer still leaves a usable accel/gyro stream. The
    // MPU-6500 die has none, so it is not looked for.
    const ImuSetupResult magResult = whoAmI_ == 0x70 ? ImuSetupResult::mpu6500 : setupMag();

    // Data-ready last, so the first interrupt comes from a fully configured chip.
    if (!write(mpuAddress, mpuIntEnable, intEnableRawRdy)) {
        return setupResult_ = ImuSetupResult::mpuSetupFailed;
    }
    // What was written must read back: a chip that acknowledges but does not
    // keep its registers is as unusable as one that does not answer.
    if (checkConfig().status != ImuConfigCheck::ok) {
        magPresent_ = false;
        return setupResult_ = ImuSetupResult::mpuSetupFailed;
    }
    imuOk_ = true;
    return setupResult_ = magResult;
}

bool ImuMpu9250::writeMpuConfig() {
    const uint8_t div = smplrtDiv(settings_.rateHz);
    return write(mpuAddress, mpuConfig, settings_.dlpfCfg) &&
           write(mpuAddress, mpuSmplrtDiv, div) &&
           write(mpuAddress, mpuGyroConfig, static_cast<uint8_t>(gyroFsSel(settings_.gyroFsDps) << 3)) &&
           write(mpuAddress, mpuAccelConfig, static_cast<uint8_t>(accelFsSel(settings_.accelFsG) << 3)) &&
           write(mpuAddress, mpuIntPinCfg, intPinCfgBypassEn);
}

ImuConfigCheck ImuMpu9250::checkConfig() {
    ImuConfigCheck check = {ImuConfigCheck::ok, 0, 0, 0};
    uint8_t pwr = 0;
    uint8_t rates[4];  // SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG
    uint8_t intCfg[2];  // INT_PIN_CFG, INT_ENABLE
    if (!read(mpuAddress, mpuPwrMgmt1, &pwr, 1) || !read(mpuAddress, mpuSmplrtDiv, rates, sizeof rates) ||
        !read(mpuAddress, mpuIntPinCfg, intCfg, sizeof intCfg)) {
        check.status = ImuConfigCheck::busError;
        return check;
    }
    const uint8_t expected[7][2] = {
        {mpuPwrMgmt1, pwrMgmt1ClkselAuto},
        {mpuSmplrtDiv, smplrtDiv(settings_.rateHz)},
        {mpuConfig, settings_.dlpfCfg},
        {mpuGyroConfig, static_cast<uint8_t>(gyroFsSel(settings_.gyroFsDps) << 3)},
        {mpuAccelConfig, static_cast<uint8_t>(accelFsSel(settings_.accelFsG) << 3)},
        {mpuIntPinCfg, intPinCfgBypassEn},
        {mpuIntEnable, intEnableRawRdy},
    };
    const uint8_t actual[7] = {pwr, rates[0], rates[1], rates[2], rates[3], intCfg[0], intCfg[1]};
    for (int i = 0; i < 7; i++) {
        if (actual[i] != expected[i][1]) {
            check = {ImuConfigCheck::mismatch, mpuAddress, expected[i][0], actual[i]};
            return check;
        }
    }
    if (magPresent_) {
        uint8_t mode = 0;
        if (!read(magAddress, akCntl1, &mode, 1)) {
            check.status = ImuConfigCheck::busError;
            return check;
        }
        if (mode != akModeContinuous2At16Bit) {
            check = {ImuConfigCheck::mismatch, magAddress, akCntl1, mode};
        }
    }
    return check;
}

bool ImuMpu9250::reapplyConfig() {
    // CLKSEL first: after a reset the MPU runs on its less accurate internal oscillator.
    if (!imuOk_ || !write(mpuAddress, mpuPwrMgmt1, pwrMgmt1ClkselAuto) || !writeMpuConfig()) {
        return false;
    }
    if (magPresent_) {
        uint8_t mode = 0;
        if (!read(magAddress, akCntl1, &mode, 1)) {
            return false;
        }
        if (mode != akModeContinuous2At16Bit && !startMagContinuous()) {
            return false;
        }
    }
    return write(mpuAddress, mpuIntEnable, intEnableRawRdy) && checkConfig().status == ImuConfigCheck::ok;
}

bool ImuMpu9250::startMagContinuous() {
    return writeMagMode(akModePowerDown) && writeMagMode(akModeContinuous2At16Bit);
}

bool ImuMpu9250::writeMagMode(uint8_t mode) {
    if (!write(magAddress, akCntl1, mode)) {
        return false;
    }
    bus_.delayMs(akModeChangeDelayMs);
    return true;
}

ImuSetupResult ImuMpu9250::setupMag() {
    uint8_t wia = 0;
    if (!read(magAddress, akWia, &wia, 1)) {
        return ImuSetupResult::magNotResponding;
    }
    magWia_ = wia;
    if (wia != akWiaValue) {
        return ImuSetupResult::magWrongWia;
    }
    // Every mode change goes through power-down (AK8963 §6.3). The fuse ROM
    // holds the per-chip sensitivity adjustment the host needs (§8.3.11).
    if (!writeMagMode(akModePowerDown) || !writeMagMode(akModeFuseRom) ||
        !read(magAddress, akAsax, asa_, 3) || !startMagContinuous()) {
        return ImuSetupResult::magSetupFailed;
    }
    magPresent_ = true;
    return ImuSetupResult::ok;
}

ImuConfigResult ImuMpu9250::setRate(uint16_t rateHz) {
    if (!rateValid(rateHz)) {
        return ImuConfigResult::badArgument;
    }
    const uint8_t div = smplrtDiv(rateHz);
    // Without a working chip the setting waits for the next set-up try.
    if (imuOk_ && !write(mpuAddress, mpuSmplrtDiv, div)) {
        return ImuConfigResult::busError;
    }
    settings_.rateHz = static_cast<uint16_t>(internalRateHz / (div + 1u));
    return ImuConfigResult::ok;
}

ImuConfigResult ImuMpu9250::setRanges(uint16_t gyroFsDps, uint8_t accelFsG) {
    const int gyroSel = gyroFsSel(gyroFsDps);
    const int accelSel = accelFsSel(accelFsG);
    if (gyroSel < 0 || accelSel < 0) {
        return ImuConfigResult::badArgument;
    }
    // settings_ follows each register as it is written, so the info frame
    // stays true to the chip even if the second write fails. Without a
    // working chip the settings wait for the next set-up try.
    if (imuOk_ && !write(mpuAddress, mpuGyroConfig, static_cast<uint8_t>(gyroSel << 3))) {
        return ImuConfigResult::busError;
    }
    settings_.gyroFsDps = gyroFsDps;
    if (imuOk_ && !write(mpuAddress, mpuAccelConfig, static_cast<uint8_t>(accelSel << 3))) {
        return ImuConfigResult::busError;
    }
    settings_.accelFsG = accelFsG;
    return ImuConfigResult::ok;
}

bool ImuMpu9250::readAccelGyro(int16_t acc[3], int16_t gyr[3]) {
    uint8_t raw[14];  // accel (6), temperature (2, unused), gyro (6)
    if (!read(mpuAddress, mpuAccelXoutH, raw, sizeof raw)) {
        return false;
    }
    for (int i = 0; i < 3; i++) {
        acc[i] = bigEndian(&raw[2 * i]);
        gyr[i] = bigEndian(&raw[8 + 2 * i]);
    }
    return true;
}

ImuMagStatus ImuMpu9250::readMag(int16_t mag[3]) {
    if (!magPresent_) {
        return ImuMagStatus::absent;
    }
    uint8_t st1 = 0;
    if (!read(magAddress, akSt1, &st1, 1)) {
        return ImuMagStatus::busError;
    }
    if ((st1 & akSt1Drdy) == 0) {
        return ImuMagStatus::notReady;
    }
    // HXL..HZH and ST2 in one burst: reading ST2 tells the AK8963 the read is
    // finished and releases the data registers for the next sample (AK §6.4.3.2).
    uint8_t raw[7];
    if (!read(magAddress, akHxl, raw, sizeof raw)) {
        return ImuMagStatus::busError;
    }
    for (int i = 0; i < 3; i++) {
        mag[i] = littleEndian(&raw[2 * i]);
    }
    return (raw[6] & akSt2Hofl) ? ImuMagStatus::overflow : ImuMagStatus::newData;
}

bool ImuMpu9250::pollDataReady(uint32_t* tUs) {
    uint8_t status = 0;
    if (!readIntStatus(&status) || (status & intStatusRawDataRdy) == 0) {
        return false;
    }
    *tUs = bus_.micros();
    return true;
}

bool ImuMpu9250::readIntStatus(uint8_t* status) {
    return read(mpuAddress, mpuIntStatus, status, 1);
}

bool ImuMpu9250::describeBusClear(char* text, size_t capacity) const {
    if (busClear_.status != ImuBusClearStatus::freed) {
        return false;
    }
    ImuTextWriter out(text, capacity);
    out << "I2C bus clear: SDA held low, freed after ";
    out.decimal(busClear_.pulses);
    out << " SCL pulses";
    return true;
}

bool ImuMpu9250::describeSetup(char* text, size_t capacity, ImuLogLevel* level) const {
    ImuTextWriter out(text, capacity);
    *level = imuOk_ ? ImuLogLevel::warning : ImuLogLevel::error;
    switch (setupResult_) {
        case ImuSetupResult::ok:
            return false;
        case ImuSetupResult::badSettings:
            out << "invalid IMU settings";
            break;
        case ImuSetupResult::busStuck:
            out << (busClear_.status == ImuBusClearStatus::sclStuck ? "I2C bus stuck: SCL held low"
                                                                      : "I2C bus stuck: SDA low after 9 SCL pulses");
            break;
        case ImuSetupResult::mpuNotResponding:
            out << "MPU-9250 not responding at I2C 0x68";
            break;
        case ImuSetupResult::mpuWrongWhoAmI:
            out << "WHO_AM_I ";
            out.hex(whoAmI_);
            out << ": not an MPU-9250/9255/6500";
            break;
        case ImuSetupResult::mpu6500:
            out << "WHO_AM_I 0x70: MPU-6500, no magnetometer";
            break;
        case ImuSetupResult::mpuSetupFailed:
            out << "MPU-9250 set-up failed: I2C error or bad read-back";
            break;
        case ImuSetupResult::magNotResponding:
            out << "AK8963 not responding at I2C 0x0C: no magnetometer";
            break;
        case ImuSetupResult::magWrongWia:
            out << "AK8963 WIA ";
            out.hex(magWia_);
            out << ", expected 0x48: no magnetometer";
            break;
        case ImuSetupResult::magSetupFailed:
            out << "AK8963 set-up failed: I2C error";
            break;
    }
    return true;
}
