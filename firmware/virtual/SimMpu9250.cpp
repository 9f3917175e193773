/**
 * @file SimMpu9250.cpp
 * @brief MPU-9250 / AK8963 register model. Register numbers are the RM's
 * (MPU) and the AK8963 datasheet's §8 (magnetometer); see SimMpu9250.h for the
 * behaviour modelled.
 */

#include "SimMpu9250.h"

#include <cmath>

namespace {

// MPU-9250
constexpr uint8_t rSmplrtDiv = 0x19;
constexpr uint8_t rConfig = 0x1A;
constexpr uint8_t rGyroConfig = 0x1B;
constexpr uint8_t rAccelConfig = 0x1C;
constexpr uint8_t rAccelConfig2 = 0x1D;
constexpr uint8_t rIntPinCfg = 0x37;
constexpr uint8_t rIntEnable = 0x38;
constexpr uint8_t rIntStatus = 0x3A;
constexpr uint8_t rAccelXoutH = 0x3B;
constexpr uint8_t rTempOutH = 0x41;
constexpr uint8_t rGyroXoutH = 0x43;
constexpr uint8_t rExtSensData23 = 0x60;
constexpr uint8_t rUserCtrl = 0x6A;
constexpr uint8_t rPwrMgmt1 = 0x6B;
constexpr uint8_t rFifoCountH = 0x72;
constexpr uint8_t rFifoRw = 0x74;
constexpr uint8_t rWhoAmI = 0x75;

constexpr uint8_t intPinCfgActl = 0x80;
constexpr uint8_t intPinCfgLatch = 0x20;
constexpr uint8_t intPinCfgAnyRdClear = 0x10;
constexpr uint8_t intPinCfgBypass = 0x02;
constexpr uint8_t userCtrlI2cMstEn = 0x20;
constexpr uint8_t pwrMgmt1Reset = 0x80;
constexpr uint8_t pwrMgmt1Sleep = 0x40;
constexpr uint64_t intPulseUs = 50;  // PS §3.4.2: INT pulse width with LATCH_INT_EN = 0

// Gyro 3-dB bandwidth by DLPF_CFG (RM Register 26 table), accel by A_DLPF_CFG (Register 29).
constexpr double gyroBandwidthHz[8] = {250, 184, 92, 41, 20, 10, 5, 3600};
constexpr double accelBandwidthHz[8] = {218.1, 218.1, 99, 44.8, 21.2, 10.2, 5.05, 420};
// PS §3.1/§3.2 noise densities.
constexpr double gyroNoiseDpsPerRootHz = 0.01;
constexpr double accelNoiseGPerRootHz = 300e-6;

// AK8963
constexpr uint8_t aWia = 0x00;
constexpr uint8_t aInfo = 0x01;
constexpr uint8_t aSt1 = 0x02;
constexpr uint8_t aHxl = 0x03;
constexpr uint8_t aSt2 = 0x09;
constexpr uint8_t aCntl1 = 0x0A;
constexpr uint8_t aCntl2 = 0x0B;
constexpr uint8_t aAstc = 0x0C;
constexpr uint8_t aI2cdis = 0x0F;
constexpr uint8_t aAsax = 0x10;
constexpr uint8_t aAsaz = 0x12;
constexpr uint8_t st1Drdy = 0x01;
constexpr uint8_t st1Dor = 0x02;
constexpr uint8_t st2Hofl = 0x08;
constexpr uint8_t st2Bitm = 0x10;
constexpr uint8_t modePowerDown = 0x0;
constexpr uint8_t modeSingle = 0x1;
constexpr uint8_t modeContinuous1 = 0x2;  // 8 Hz
constexpr uint8_t modeContinuous2 = 0x6;  // 100 Hz
constexpr uint8_t modeSelfTest = 0x8;
constexpr uint8_t modeFuseRom = 0xF;
constexpr uint64_t modeChangeUs = 100;       // AK §6.3: ≥ 100 µs in power-down before another mode
constexpr uint64_t singleMeasurementUs = 7200;  // AK §6.4.4: measurement time, max
constexpr double magRangeUt = 4912.0;

int16_t clip16(double counts, double limit) {
    if (counts > limit) return static_cast<int16_t>(limit);
    if (counts < -limit - 1) return static_cast<int16_t>(-limit - 1);
    return static_cast<int16_t>(std::lround(counts));
}

void putBigEndian(uint8_t* regs, uint8_t reg, int16_t value) {
    regs[reg] = static_cast<uint8_t>(static_cast<uint16_t>(value) >> 8);
    regs[reg + 1] = static_cast<uint8_t>(value);
}

}  // namespace

constexpr uint8_t SimMpu9250::mpuAddress;
constexpr uint8_t SimMpu9250::magAddress;

SimMpu9250::SimMpu9250(const SimFaults& faults, uint32_t seed)
    : faults_(faults),
      busStuckPulses_(faults.busStuckPulses),
      busStuckUntilUs_(static_cast<uint64_t>(faults.busStuckForS * 1e6)),
      rng_(0x9E3779B97F4A7C15ull ^ seed) {
    resetMpu();
    resetMag();
    for (int i = 0; i < 3; i++) {
        gyroBiasDps_[i] = 0.5 * gaussian();  // a few tenths of °/s, as an untrimmed part shows
        accelBiasG_[i] = 0.02 * gaussian();
    }
}

double SimMpu9250::gaussian() {
    // xorshift64*, Box-Muller: deterministic for a seed.
    auto next = [this]() {
        rng_ ^= rng_ >> 12;
        rng_ ^= rng_ << 25;
        rng_ ^= rng_ >> 27;
        return static_cast<double>((rng_ * 2685821657736338717ull) >> 11) / 9007199254740992.0;
    };
    const double u1 = next() + 1e-300;
    const double u2 = next();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void SimMpu9250::resetMpu() {
    for (uint8_t& r : mpu_) {
        r = 0;
    }
    mpu_[rPwrMgmt1] = 0x01;  // RM: reset value of Register 107
    mpu_[rWhoAmI] = faults_.whoAmI;
    mpuPointer_ = 0;
    intHigh_ = false;
}

void SimMpu9250::resetMag() {
    for (uint8_t& r : ak_) {
        r = 0;
    }
    ak_[aWia] = 0x48;
    ak_[aInfo] = 0x9A;
    akPointer_ = 0;
    magReading_ = false;
    magPending_ = false;
    powerDownAtUs_ = nowUs_;
}

bool SimMpu9250::magReachable() const {
    return !faults_.noMag && faults_.whoAmI != 0x70 && (mpu_[rIntPinCfg] & intPinCfgBypass) &&
           !(mpu_[rUserCtrl] & userCtrlI2cMstEn);
}

uint64_t SimMpu9250::samplePeriodNs() const {
    const uint8_t dlpf = mpu_[rConfig] & 0x07;
    const bool dlpfInUse = (mpu_[rGyroConfig] & 0x03) == 0 && dlpf >= 1 && dlpf <= 6;
    const double nominalNs = dlpfInUse ? 1e6 * (1.0 + mpu_[rSmplrtDiv]) : 125000.0;  // 1 kHz / (1 + div), or 8 kHz
    return static_cast<uint64_t>(nominalNs * (1.0 + faults_.clockError));
}

void SimMpu9250::advanceTo(uint64_t tUs) {
    while (nextResetIndex_ < faults_.mpuResetAtS.size()) {
        const uint64_t resetUs = static_cast<uint64_t>(faults_.mpuResetAtS[nextResetIndex_] * 1e6);
        if (resetUs > tUs) {
            break;
        }
        runTo(resetUs);
        resetMpu();  // the MPU alone: the AK8963 keeps its mode
        nextResetIndex_++;
    }
    runTo(tUs);
}

void SimMpu9250::runTo(uint64_t tUs) {
    if (tUs <= nowUs_) {
        return;
    }
    const uint64_t period = samplePeriodNs();
    if (nextSampleNs_ + 1000 * period < tUs * 1000) {
        nextSampleNs_ = tUs * 1000 - 2 * period;  // far behind (the host slept): only the last samples matter
    }
    while (nextSampleNs_ <= tUs * 1000) {
        if (!(mpu_[rPwrMgmt1] & pwrMgmt1Sleep)) {
            takeMpuSample(nextSampleNs_ / 1000);
        }
        nextSampleNs_ += samplePeriodNs();
    }
    for (;;) {
        const uint8_t mode = ak_[aCntl1] & 0x0F;
        const bool measuring =
            mode == modeContinuous1 || mode == modeContinuous2 || mode == modeSingle || mode == modeSelfTest;
        if (!measuring || nextMagUs_ == 0 || nextMagUs_ > tUs) {
            break;
        }
        nowUs_ = nextMagUs_;
        magMeasure(nextMagUs_);
        if (mode == modeContinuous1) {
            nextMagUs_ += 125000;
        } else if (mode == modeContinuous2) {
            nextMagUs_ += 10000;
        } else {
            nextMagUs_ = 0;
            ak_[aCntl1] &= 0xF0;  // single / self-test: back to power-down by itself
            powerDownAtUs_ = nowUs_;
        }
    }
    nowUs_ = tUs;
}

void SimMpu9250::takeMpuSample(uint64_t tUs) {
    const SimMotionSample m = motion_.at(static_cast<double>(tUs) * 1e-6);
    const double accelFsG = 2 << ((mpu_[rAccelConfig] >> 3) & 3);
    const double gyroFsDps = 250 << ((mpu_[rGyroConfig] >> 3) & 3);
    const double accelNoise = accelNoiseGPerRootHz * std::sqrt(accelBandwidthHz[mpu_[rAccelConfig2] & 7] * 1.5708);
    const double gyroNoise = gyroNoiseDpsPerRootHz * std::sqrt(gyroBandwidthHz[mpu_[rConfig] & 7] * 1.5708);
    for (int i = 0; i < 3; i++) {
        const double a = m.accG[i] + accelBiasG_[i] + accelNoise * gaussian();
        const double g = m.gyrDps[i] + gyroBiasDps_[i] + gyroNoise * gaussian();
        putBigEndian(mpu_, static_cast<uint8_t>(rAccelXoutH + 2 * i), clip16(a * 32768.0 / accelFsG, 32767));
        putBigEndian(mpu_, static_cast<uint8_t>(rGyroXoutH + 2 * i), clip16(g * 32768.0 / gyroFsDps, 32767));
    }
    putBigEndian(mpu_, rTempOutH, clip16((25.0 - 21.0) * 333.87, 32767));  // RM: (TEMP_OUT - 0) / 333.87 + 21 °C
    if (!(mpu_[rIntEnable] & 0x01)) {
        return;  // no RAW_DATA_RDY_INT and no INT pulse without RAW_RDY_EN
    }
    mpu_[rIntStatus] |= 0x01;
    const bool latch = mpu_[rIntPinCfg] & intPinCfgLatch;
    if (latch && intHigh_) {
        return;  // the latched INT is still asserted: no new edge
    }
    intHigh_ = latch;
    if (faults_.intSilent) {
        return;
    }
    // Active low: the ISR's rising edge is the pulse's end.
    const uint64_t edgeUs = (mpu_[rIntPinCfg] & intPinCfgActl) ? tUs + intPulseUs : tUs;
    if (edges_.size() < 64) {
        edges_.push_back(edgeUs);
    } else {
        edges_.back() = edgeUs;
    }
}

std::vector<uint64_t> SimMpu9250::takeIntEdges() {
    std::vector<uint64_t> taken;
    taken.swap(edges_);
    return taken;
}

uint8_t SimMpu9250::i2cWrite(uint8_t address, const uint8_t* data, size_t length) {
    const bool mpu = address == mpuAddress;
    if (!mpu && !(address == magAddress && magReachable())) {
        return 2;
    }
    if (length == 0) {
        return 0;
    }
    uint8_t& pointer = mpu ? mpuPointer_ : akPointer_;
    pointer = data[0];
    for (size_t i = 1; i < length; i++) {
        if (mpu) {
            mpuWrite(pointer, data[i]);
            pointer = static_cast<uint8_t>((pointer + 1) & 0x7F);
        } else {
            magWrite(pointer, data[i]);
            pointer = static_cast<uint8_t>((pointer + 1) % sizeof ak_);
        }
    }
    return 0;
}

size_t SimMpu9250::i2cRead(uint8_t address, uint8_t* data, size_t length) {
    const bool mpu = address == mpuAddress;
    if (!mpu && !(address == magAddress && magReachable())) {
        return 0;
    }
    for (size_t i = 0; i < length; i++) {
        if (mpu) {
            data[i] = mpuRead(mpuPointer_);
            mpuPointer_ = static_cast<uint8_t>((mpuPointer_ + 1) & 0x7F);
        } else {
            data[i] = magRead(akPointer_);
            akPointer_ = static_cast<uint8_t>((akPointer_ + 1) % sizeof ak_);
        }
    }
    return length;
}

void SimMpu9250::mpuWrite(uint8_t reg, uint8_t value) {
    reg &= 0x7F;
    if (reg == rPwrMgmt1 && (value & pwrMgmt1Reset)) {
        resetMpu();  // H_RESET clears itself
        return;
    }
    const bool readOnly = (reg >= rIntStatus && reg <= rExtSensData23) || reg == rFifoCountH ||
                          reg == rFifoCountH + 1 || reg == rWhoAmI;
    if (!readOnly && reg != rFifoRw) {
        mpu_[reg] = value;
    }
}

uint8_t SimMpu9250::mpuRead(uint8_t reg) {
    reg &= 0x7F;
    const uint8_t value = mpu_[reg];
    if (reg == rIntStatus || (mpu_[rIntPinCfg] & intPinCfgAnyRdClear)) {
        mpu_[rIntStatus] = 0;
        intHigh_ = false;
    }
    return value;
}

void SimMpu9250::magWrite(uint8_t reg, uint8_t value) {
    switch (reg) {
        case aCntl1: {
            const uint8_t mode = value & 0x0F;
            const uint8_t current = ak_[aCntl1] & 0x0F;
            if (mode == modePowerDown) {
                ak_[aCntl1] = value;
                powerDownAtUs_ = nowUs_;
                nextMagUs_ = 0;
                return;
            }
            // AK §6.3: another mode only from power-down, and not within 100 µs of it.
            if (current != modePowerDown || nowUs_ < powerDownAtUs_ + modeChangeUs) {
                return;
            }
            ak_[aCntl1] = value;
            if (mode == modeContinuous1) {
                nextMagUs_ = nowUs_ + 125000;
            } else if (mode == modeContinuous2) {
                nextMagUs_ = nowUs_ + 10000;
            } else if (mode == modeSingle || mode == modeSelfTest) {
                nextMagUs_ = nowUs_ + singleMeasurementUs;
            } else {
                nextMagUs_ = 0;  // fuse ROM access, external trigger (no trigger pin here)
            }
            return;
        }
        case aCntl2:
            if (value & 0x01) {
                resetMag();  // SRST: every register to its reset value
            }
            return;
        case aAstc:
        case aI2cdis:
            ak_[reg] = value;
            return;
        default:
            return;  // read-only
    }
}

uint8_t SimMpu9250::magRead(uint8_t reg) {
    if (reg >= aAsax && reg <= aAsaz) {
        return (ak_[aCntl1] & 0x0F) == modeFuseRom ? asa_[reg - aAsax] : 0x00;
    }
    if (reg >= aHxl && reg <= aSt2 && !magReading_) {
        // AK §6.4.3.2: reading the data or ST2 starts a data read: DRDY and
        // DOR clear, the data registers are protected until ST2 is read.
        magReading_ = true;
        ak_[aSt1] &= static_cast<uint8_t>(~(st1Drdy | st1Dor));
    }
    const uint8_t value = ak_[reg];
    if (reg == aSt2) {
        magReading_ = false;
        if (magPending_) {
            magPending_ = false;
            magTransfer();
        }
    }
    return value;
}

void SimMpu9250::magMeasure(uint64_t tUs) {
    const SimMotionSample m = motion_.at(static_cast<double>(tUs) * 1e-6);
    // AK8963 axes from the MPU's (RM §9.1 / PS Figure 4): x_ak = y_mpu, y_ak = x_mpu, z_ak = -z_mpu.
    const double field[3] = {m.magUt[1], m.magUt[0], -m.magUt[2]};
    const bool bits16 = ak_[aCntl1] & 0x10;
    const double resolutionUt = bits16 ? 0.15 : 0.6;
    const double limit = bits16 ? 32760 : 8190;
    double sum = 0;
    for (int i = 0; i < 3; i++) {
        const double adjustment = (asa_[i] - 128) * 0.5 / 128.0 + 1.0;  // AK §8.3.11
        const double counts = field[i] / (resolutionUt * adjustment) + 0.7 * gaussian();
        const int16_t c = clip16(counts, limit);
        pendingData_[2 * i] = static_cast<uint8_t>(c);  // little-endian
        pendingData_[2 * i + 1] = static_cast<uint8_t>(static_cast<uint16_t>(c) >> 8);
        sum += std::fabs(field[i]);
    }
    pendingData_[6] = static_cast<uint8_t>((bits16 ? st2Bitm : 0) | (sum > magRangeUt ? st2Hofl : 0));
    if (magReading_) {
        magPending_ = true;  // protected: transferred when ST2 is read
        return;
    }
    magTransfer();
}

void SimMpu9250::magTransfer() {
    if (ak_[aSt1] & st1Drdy) {
        ak_[aSt1] |= st1Dor;  // the previous measurement was never read: skipped
    }
    for (int i = 0; i < 7; i++) {
        ak_[aHxl + i] = pendingData_[i];
    }
    ak_[aSt1] |= st1Drdy;
}

bool SimMpu9250::holdsSdaLow() const {
    return busStuckPulses_ > 0 || nowUs_ < busStuckUntilUs_;
}

void SimMpu9250::onSclRise() {
    if (busStuckPulses_ > 0) {
        busStuckPulses_--;
    }
}
