/**
 * @file test_mpu9250.cpp
 * @brief Register-level behaviour of ImuMpu9250 against FakeI2cBus. Register
 * numbers are spelled out as literals here (not the driver's constants) so a
 * wrong constant in the driver fails a test.
 */

#include <cstring>
#include <string>
#include <vector>

#include "FakeI2cBus.h"
#include "ImuMpu9250.h"
#include "ImuTest.h"

namespace {

using T = FakeI2cBus::Transfer;

std::string describe(const ImuMpu9250& imu, ImuLogLevel* level) {
    char text[80];
    return imu.describeSetup(text, sizeof text, level) ? std::string(text) : std::string();
}

}  // namespace

TEST(setup_transfer_sequence) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::ok);
    const std::vector<T> expected = {
        {'E', 0, 0, 0},           // controller off (the bus clear would run here, given pins)
        {'B', 0, 0, 0},           // Wire.begin() (no SCL pulses: no pins)
        {'W', 0x68, 0x6B, 0x80},  // PWR_MGMT_1: H_RESET
        {'D', 0, 0, 100},
        {'W', 0x68, 0x6B, 0x01},  // PWR_MGMT_1: CLKSEL = auto (PLL)
        {'R', 0x68, 0x75, 1},     // WHO_AM_I
        {'W', 0x68, 0x1A, 0x01},  // CONFIG: DLPF_CFG 1, 184 Hz
        {'W', 0x68, 0x19, 0x00},  // SMPLRT_DIV: 1 kHz
        {'W', 0x68, 0x1B, 0x18},  // GYRO_CONFIG: ±2000 °/s, FCHOICE_B 00
        {'W', 0x68, 0x1C, 0x18},  // ACCEL_CONFIG: ±16 g
        {'W', 0x68, 0x37, 0x02},  // INT_PIN_CFG: BYPASS_EN
        {'R', 0x0C, 0x00, 1},     // AK8963 WIA
        {'W', 0x0C, 0x0A, 0x00},  // CNTL1: power-down
        {'D', 0, 0, 1},
        {'W', 0x0C, 0x0A, 0x0F},  // CNTL1: fuse ROM access
        {'D', 0, 0, 1},
        {'R', 0x0C, 0x10, 3},     // ASAX..ASAZ
        {'W', 0x0C, 0x0A, 0x00},  // CNTL1: power-down
        {'D', 0, 0, 1},
        {'W', 0x0C, 0x0A, 0x16},  // CNTL1: 16-bit, continuous mode 2 (100 Hz)
        {'D', 0, 0, 1},
        {'W', 0x68, 0x38, 0x01},  // INT_ENABLE: RAW_RDY_EN
        {'R', 0x68, 0x6B, 1},     // read-back: PWR_MGMT_1
        {'R', 0x68, 0x19, 4},     // SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG
        {'R', 0x68, 0x37, 2},     // INT_PIN_CFG, INT_ENABLE
        {'R', 0x0C, 0x0A, 1},     // AK8963 CNTL1
    };
    CHECK(bus.log == expected);
    CHECK_EQ(bus.log.size(), expected.size());
    CHECK(imu.imuOk());
    CHECK(imu.magPresent());
    CHECK_EQ(imu.whoAmI(), 0x71);
    CHECK_EQ(imu.magWia(), 0x48);
    CHECK_EQ(imu.i2cErrors(), 0);
    CHECK_EQ(bus.magRegister(0x0A), 0x16);
    ImuLogLevel level;
    CHECK(describe(imu, &level).empty());
}

TEST(setup_reads_asa_in_fuse_rom_mode) {
    FakeI2cBus bus;
    bus.fuseAsa[0] = 0x80;
    bus.fuseAsa[1] = 0xC3;
    bus.fuseAsa[2] = 0x7F;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    CHECK_EQ(imu.asa()[0], 0x80);
    CHECK_EQ(imu.asa()[1], 0xC3);
    CHECK_EQ(imu.asa()[2], 0x7F);
}

TEST(setup_applies_other_settings) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    const ImuSettings settings = {200, 250, 16, 3};
    CHECK(imu.setup(settings) == ImuSetupResult::ok);
    CHECK_EQ(bus.mpuRegister(0x19), 4);     // 1000 / 200 - 1
    CHECK_EQ(bus.mpuRegister(0x1A), 3);
    CHECK_EQ(bus.mpuRegister(0x1B), 0x00);  // ±250 °/s
    CHECK_EQ(bus.mpuRegister(0x1C), 0x18);  // ±16 g
    CHECK_EQ(imu.settings().rateHz, 200);
}

TEST(setup_rejects_bad_settings_without_bus_traffic) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup({1000, 300, 4, 1}) == ImuSetupResult::badSettings);
    CHECK(imu.setup({1000, 2000, 3, 1}) == ImuSetupResult::badSettings);
    CHECK(imu.setup({3, 2000, 4, 1}) == ImuSetupResult::badSettings);
    CHECK(imu.setup({1000, 2000, 4, 0}) == ImuSetupResult::badSettings);
    CHECK(imu.setup({1000, 2000, 4, 7}) == ImuSetupResult::badSettings);
    CHECK(bus.log.empty());
    CHECK(!imu.imuOk());
}

TEST(who_am_i_0x70_sets_up_accel_gyro_without_magnetometer) {
    FakeI2cBus bus;
    bus.whoAmI = 0x70;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::mpu6500);
    CHECK(imu.imuOk());
    CHECK(!imu.magPresent());
    CHECK_EQ(imu.whoAmI(), 0x70);
    CHECK_EQ(imu.magWia(), 0);
    for (const T& t : bus.log) {
        CHECK(t.address != 0x0C);  // the MPU-6500 die has no AK8963: not looked for
    }
    CHECK_EQ(bus.mpuRegister(0x1B), 0x18);
    CHECK_EQ(bus.mpuRegister(0x38), 0x01);
    ImuLogLevel level;
    CHECK(describe(imu, &level) == "WHO_AM_I 0x70: MPU-6500, no magnetometer");
    CHECK(level == ImuLogLevel::warning);
    const int16_t acc[3] = {1, 2, 2048};
    const int16_t gyr[3] = {-3, 4, 5};
    bus.setAccelGyro(acc, 0, gyr);
    int16_t a[3] = {0, 0, 0};
    int16_t g[3] = {0, 0, 0};
    int16_t m[3] = {0, 0, 0};
    CHECK(imu.readAccelGyro(a, g));
    CHECK(a[2] == 2048 && g[0] == -3);
    CHECK(imu.readMag(m) == ImuMagStatus::absent);
}

TEST(who_am_i_0x73_is_accepted_and_others_rejected) {
    FakeI2cBus bus;
    bus.whoAmI = 0x73;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::ok);
    CHECK(imu.imuOk());

    FakeI2cBus other;
    other.whoAmI = 0x68;
    ImuMpu9250 imu2(other);
    CHECK(imu2.setup(imuDefaultSettings) == ImuSetupResult::mpuWrongWhoAmI);
    ImuLogLevel level;
    CHECK(describe(imu2, &level) == "WHO_AM_I 0x68: not an MPU-9250/9255/6500");
    CHECK(!imu2.imuOk());
    CHECK_EQ(other.writes().size(), 2u);  // reset and clock only: nothing is configured on an unknown part
}

TEST(absent_mpu_is_reported) {
    FakeI2cBus bus;
    bus.mpuPresent = false;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::mpuNotResponding);
    CHECK_EQ(bus.log.size(), 3u);  // end, begin, then gives up after the first unacknowledged write
    CHECK_EQ(imu.i2cErrors(), 1);
    ImuLogLevel level;
    CHECK(describe(imu, &level) == "MPU-9250 not responding at I2C 0x68");
}

TEST(mpu_write_failure_during_setup) {
    FakeI2cBus bus;
    bus.failRegister(0x68, 0x1B);
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::mpuSetupFailed);
    CHECK(!imu.imuOk());
}

TEST(absent_ak8963_leaves_accel_gyro_usable) {
    FakeI2cBus bus;
    bus.magPresent = false;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::magNotResponding);
    CHECK(imu.imuOk());
    CHECK(!imu.magPresent());
    CHECK_EQ(imu.magWia(), 0);
    CHECK_EQ(bus.mpuRegister(0x38), 0x01);  // data-ready still enabled
    ImuLogLevel level;
    CHECK(describe(imu, &level) == "AK8963 not responding at I2C 0x0C: no magnetometer");
    CHECK(level == ImuLogLevel::warning);
    int16_t mag[3] = {1, 2, 3};
    const size_t before = bus.log.size();
    CHECK(imu.readMag(mag) == ImuMagStatus::absent);
    CHECK_EQ(bus.log.size(), before);  // no bus traffic for a missing magnetometer
}

TEST(wrong_ak8963_wia_is_reported) {
    FakeI2cBus bus;
    bus.magWia = 0x09;
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::magWrongWia);
    CHECK(imu.imuOk());
    CHECK(!imu.magPresent());
    CHECK_EQ(imu.magWia(), 0x09);
    ImuLogLevel level;
    CHECK(describe(imu, &level) == "AK8963 WIA 0x09, expected 0x48: no magnetometer");
}

TEST(ak8963_failure_during_setup) {
    FakeI2cBus bus;
    bus.failRegister(0x0C, 0x10);  // ASA read
    ImuMpu9250 imu(bus);
    CHECK(imu.setup(imuDefaultSettings) == ImuSetupResult::magSetupFailed);
    CHECK(imu.imuOk());
    CHECK(!imu.magPresent());
    CHECK_EQ(imu.i2cErrors(), 1);
}

TEST(accel_gyro_burst_is_big_endian_and_skips_temperature) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    const int16_t acc[3] = {-2, 0x1234, -32768};
    const int16_t gyr[3] = {32767, -300, 5};
    bus.setAccelGyro(acc, 0x7777, gyr);
    int16_t outAcc[3] = {};
    int16_t outGyr[3] = {};
    bus.log.clear();
    CHECK(imu.readAccelGyro(outAcc, outGyr));
    CHECK(bus.log == (std::vector<T>{{'R', 0x68, 0x3B, 14}}));
    CHECK(std::memcmp(outAcc, acc, sizeof acc) == 0);
    CHECK(std::memcmp(outGyr, gyr, sizeof gyr) == 0);
}

TEST(mag_read_checks_drdy_then_reads_data_and_st2) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    int16_t mag[3] = {7, 7, 7};
    bus.log.clear();
    CHECK(imu.readMag(mag) == ImuMagStatus::notReady);
    CHECK(bus.log == (std::vector<T>{{'R', 0x0C, 0x02, 1}}));
    CHECK_EQ(mag[0], 7);

    bus.setMagSample(-100, 0x0201, 32767);
    bus.log.clear();
    CHECK(imu.readMag(mag) == ImuMagStatus::newData);
    CHECK(bus.log == (std::vector<T>{{'R', 0x0C, 0x02, 1}, {'R', 0x0C, 0x03, 7}}));  // HXL..ST2
    CHECK_EQ(mag[0], -100);
    CHECK_EQ(mag[1], 0x0201);
    CHECK_EQ(mag[2], 32767);
    CHECK_EQ(bus.magRegister(0x02) & 0x01, 0);  // ST2 read released the latch
    CHECK(imu.readMag(mag) == ImuMagStatus::notReady);
}

TEST(mag_overflow_is_flagged) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    int16_t mag[3];
    bus.setMagSample(4912, -4912, 0, 0x18);  // BITM | HOFL
    CHECK(imu.readMag(mag) == ImuMagStatus::overflow);
    CHECK_EQ(mag[0], 4912);
    bus.setMagSample(1, 2, 3, 0x10);
    CHECK(imu.readMag(mag) == ImuMagStatus::newData);
}

TEST(read_failures_leave_outputs_and_count_errors) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    bus.failAllReads = true;
    int16_t acc[3] = {1, 2, 3};
    int16_t gyr[3] = {4, 5, 6};
    int16_t mag[3] = {7, 8, 9};
    CHECK(!imu.readAccelGyro(acc, gyr));
    CHECK(imu.readMag(mag) == ImuMagStatus::busError);
    CHECK(acc[0] == 1 && gyr[2] == 6 && mag[1] == 8);
    CHECK_EQ(imu.i2cErrors(), 2);
}

TEST(i2c_error_count_saturates) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    bus.failAllReads = true;
    int16_t acc[3];
    int16_t gyr[3];
    for (int i = 0; i < 70000; i++) {
        imu.readAccelGyro(acc, gyr);
    }
    CHECK_EQ(imu.i2cErrors(), 65535);
}

TEST(set_rate_and_ranges) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    bus.log.clear();
    CHECK(imu.setRate(250) == ImuConfigResult::ok);
    CHECK(bus.log == (std::vector<T>{{'W', 0x68, 0x19, 3}}));
    CHECK(imu.setRate(300) == ImuConfigResult::ok);  // 1000/300 - 1 = 2: really 333 Hz
    CHECK_EQ(imu.settings().rateHz, 333);
    CHECK(imu.setRate(4) == ImuConfigResult::ok);
    CHECK_EQ(bus.mpuRegister(0x19), 249);
    CHECK(imu.setRate(3) == ImuConfigResult::badArgument);
    CHECK(imu.setRate(1001) == ImuConfigResult::badArgument);
    CHECK_EQ(bus.mpuRegister(0x19), 249);

    CHECK(imu.setRanges(1000, 2) == ImuConfigResult::ok);
    CHECK_EQ(bus.mpuRegister(0x1B), 0x10);
    CHECK_EQ(bus.mpuRegister(0x1C), 0x00);
    CHECK(imu.setRanges(500, 5) == ImuConfigResult::badArgument);
    CHECK_EQ(bus.mpuRegister(0x1B), 0x10);
    CHECK(imu.settings().gyroFsDps == 1000 && imu.settings().accelFsG == 2);
}

TEST(failed_config_write_keeps_settings) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    bus.failRegister(0x68, 0x19);
    CHECK(imu.setRate(100) == ImuConfigResult::busError);
    CHECK_EQ(imu.settings().rateHz, 1000);
    bus.failRegister(0x68, 0x1C);
    CHECK(imu.setRanges(250, 8) == ImuConfigResult::busError);
    CHECK_EQ(imu.settings().gyroFsDps, 250);  // this write went through
    CHECK_EQ(imu.settings().accelFsG, 16);    // this one did not
}

TEST(poll_data_ready_reads_int_status) {
    FakeI2cBus bus;
    ImuMpu9250 imu(bus);
    imu.setup(imuDefaultSettings);
    uint32_t t = 0;
    CHECK(!imu.pollDataReady(&t));
    bus.setDataReady();
    bus.nowUs = 123456;
    CHECK(imu.pollDataReady(&t));
    CHECK_EQ(t, 123456u);
    CHECK(!imu.pollDataReady(&t));  // cleared by the read
    CHECK(bus.log.back() == (T{'R', 0x68, 0x3A, 1}));
}
