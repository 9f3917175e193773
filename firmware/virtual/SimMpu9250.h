/**
 * @file SimMpu9250.h
 * @brief A register model of the MPU-9250 and its AK8963, written from the
 * MPU-9250 Register Map (RM-MPU-9250A-00) and the AK8963 datasheet (MS1356-E),
 * for the virtual Teensy. It samples in simulated time, as the chips do:
 *
 * MPU-9250 (I2C 0x68)
 *  - reset values 0x00 except PWR_MGMT_1 = 0x01 and WHO_AM_I; PWR_MGMT_1.H_RESET
 *    (bit 7) resets every register and clears itself; SLEEP (bit 6) stops sampling;
 *  - sample rate 1 kHz / (1 + SMPLRT_DIV) when CONFIG.DLPF_CFG is 1..6 and
 *    GYRO_CONFIG.FCHOICE_B is 0, else 8 kHz (SMPLRT_DIV does not apply);
 *  - GYRO_CONFIG / ACCEL_CONFIG [4:3] full scale; counts big-endian in
 *    ACCEL_XOUT_H (0x3B) .. GYRO_ZOUT_L (0x48), clipped at ±32767/−32768;
 *  - INT_STATUS.RAW_DATA_RDY_INT set per sample only while INT_ENABLE.RAW_RDY_EN
 *    is set, cleared by reading INT_STATUS (or by any read with
 *    INT_PIN_CFG.INT_ANYRD_2CLEAR); the INT pin pulses 50 µs per sample
 *    (or, with LATCH_INT_EN, stays high until cleared);
 *  - WHO_AM_I, INT_STATUS and the data registers are read-only; burst reads
 *    auto-increment the register pointer.
 * AK8963 (I2C 0x0C, reachable only with INT_PIN_CFG.BYPASS_EN and USER_CTRL.I2C_MST_EN clear)
 *  - WIA 0x48; CNTL1 [3:0] MODE, [4] BIT (16-bit); a mode other than power-down
 *    is accepted only from power-down and ≥ 100 µs after it; single measurement
 *    returns to power-down; continuous mode 1/2 at 8/100 Hz; fuse ROM mode makes
 *    ASAX..ASAZ (0x10..0x12) readable (0 otherwise); CNTL2.SRST resets it;
 *  - ST1.DRDY set per measurement, ST1.DOR when one is skipped (DRDY still set);
 *    reading HXL..HZH or ST2 starts a data read: DRDY and DOR clear, and the
 *    data registers are protected until ST2 is read (a measurement that ends
 *    meanwhile is transferred then); ST2.HOFL when |X|+|Y|+|Z| > 4912 µT,
 *    ST2.BITM mirrors CNTL1.BIT; data little-endian in the AK8963's own axes.
 */

#ifndef SIM_MPU9250_H
#define SIM_MPU9250_H

#include <cstddef>
#include <cstdint>
#include <vector>

#include "SimMotion.h"

/** Faults of a board on the bench (--fault options of the virtual Teensy). */
struct SimFaults {
    uint8_t whoAmI = 0x71;        ///< 0x70: an MPU-6500 die, no AK8963
    bool noMag = false;
    bool intSilent = false;       ///< INT never rises (not wired, or to another pin)
    int busStuckPulses = 0;       ///< at boot the MPU holds SDA low until this many SCL pulses
    double busStuckForS = 0;      ///< at boot SDA is held low this long, whatever the pulses
    std::vector<double> mpuResetAtS;  ///< the MPU alone resets (brown-out) at these times
    double clockError = 0.002;    ///< the MPU's clock runs this much slow (within the ±1 % of PS §4.15)
};

class SimMpu9250 {
public:
    static constexpr uint8_t mpuAddress = 0x68;
    static constexpr uint8_t magAddress = 0x0C;

    SimMpu9250(const SimFaults& faults, uint32_t seed);

    /** Runs both chips up to tUs (simulated µs since power-up). */
    void advanceTo(uint64_t tUs);

    /** Rising INT edges since the last call (their times), oldest first. */
    std::vector<uint64_t> takeIntEdges();

    /** I2C write transaction: 0 ok, 2 address NACK, 3 data NACK (Wire's codes). */
    uint8_t i2cWrite(uint8_t address, const uint8_t* data, size_t length);

    /** I2C read transaction from the register pointer: bytes read (0 on address NACK). */
    size_t i2cRead(uint8_t address, uint8_t* data, size_t length);

    // The bus lines as a slave sees them (the bus clear and stuck-bus faults).
    bool holdsSdaLow() const;
    /** A rising SCL edge clocked by the master on the pins. */
    void onSclRise();

    /** The motion the sensors feel (commanded moves: the board's --motion-file). */
    SimMotionControl& motion() { return motion_; }

    /** Register values, for tracing. */
    uint8_t mpuRegister(uint8_t reg) const { return mpu_[reg & 0x7F]; }

private:
    void resetMpu();
    void resetMag();
    void runTo(uint64_t tUs);
    bool magReachable() const;
    uint64_t samplePeriodNs() const;
    void takeMpuSample(uint64_t tUs);
    void mpuWrite(uint8_t reg, uint8_t value);
    uint8_t mpuRead(uint8_t reg);
    void magWrite(uint8_t reg, uint8_t value);
    uint8_t magRead(uint8_t reg);
    void magMeasure(uint64_t tUs);
    void magTransfer();
    double gaussian();

    SimFaults faults_;
    SimMotionControl motion_{simMotionDefaultSettings};
    uint64_t nowUs_ = 0;
    uint64_t nextSampleNs_ = 0;
    size_t nextResetIndex_ = 0;

    uint8_t mpu_[128] = {};
    uint8_t mpuPointer_ = 0;
    bool intHigh_ = false;
    std::vector<uint64_t> edges_;

    uint8_t ak_[0x13] = {};
    uint8_t akPointer_ = 0;
    uint8_t asa_[3] = {0xB0, 0xB2, 0xA5};
    uint64_t powerDownAtUs_ = 0;
    uint64_t nextMagUs_ = 0;
    bool magReading_ = false;       // a data read started, ST2 not read yet
    bool magPending_ = false;       // a measurement ended during the read
    uint8_t pendingData_[7] = {};   // HXL..HZH, ST2
    double gyroBiasDps_[3];
    double accelBiasG_[3];

    int busStuckPulses_;
    uint64_t busStuckUntilUs_;
    uint64_t rng_;
};

#endif
