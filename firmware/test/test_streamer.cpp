/**
 * @file test_streamer.cpp
 * @brief ImuStreamer end to end: fake registers in, parsed frames out.
 */

#include <string>
#include <vector>

#include "FakeI2cBus.h"
#include "ImuStreamer.h"
#include "ImuTest.h"
#include "TestSupport.h"

namespace {

/** A streamer on a fake bus, begun, with its start-up frames consumed. */
struct Rig {
    FakeI2cBus bus;
    CaptureOutput out;
    ImuMpu9250 imu{bus};
    ImuStreamer streamer;

    uint32_t start = 0;  // bus clock when set-up ended: the first sample is due one period later

    explicit Rig(bool begin = true, const ImuStreamerSettings& settings = imuStreamerDefaultSettings)
        : streamer(imu, out, settings) {
        if (begin) {
            streamer.begin(0);
            start = bus.nowUs;
            out.bytes.clear();
            out.writes = 0;
        }
    }

    /** Bus time us after set-up ended. */
    uint32_t at(uint32_t us) const { return start + us; }

    std::vector<Frame> frames() const { return parseFrames(out.bytes); }

    void send(const std::vector<uint8_t>& payload) {
        for (uint8_t b : commandWire(payload)) {
            streamer.receive(b);
        }
    }

    /** The single ack in the output, as {cmd, status, detail}; empty if there is not exactly one. */
    std::vector<uint8_t> ack() const {
        const std::vector<Frame> acks = framesOfType(frames(), imuFrameTypeAck);
        if (acks.size() != 1) {
            return {};
        }
        return {acks[0].payload[1], acks[0].payload[2], acks[0].payload[3]};
    }

    std::vector<Frame> infos() const { return framesOfType(frames(), imuFrameTypeInfo); }
};

}  // namespace

TEST(begin_sends_flush_byte_then_info) {
    Rig rig(false);
    rig.streamer.begin(0);
    CHECK(!rig.out.bytes.empty() && rig.out.bytes[0] == 0x00);
    const std::vector<Frame> frames = rig.frames();
    CHECK_EQ(frames.size(), 1u);
    if (frames.size() != 1 || !frames[0].crcOk) {
        return;
    }
    const std::vector<uint8_t>& p = frames[0].payload;
    CHECK_EQ(p.size(), imuInfoPayloadLength);
    CHECK_EQ(p[0], imuFrameTypeInfo);
    CHECK_EQ(p[1], 1);                          // protocol
    CHECK(p[2] == imuFirmwareVersion[0] && p[3] == imuFirmwareVersion[1] && p[4] == imuFirmwareVersion[2]);
    CHECK_EQ(p[5], 0x71);                       // who_am_i
    CHECK_EQ(p[6], 0x48);                       // mag_wia
    CHECK_EQ(p[7], 0x0F);                       // STREAMING | MAG_PRESENT | IMU_OK | MAG_16BIT
    CHECK_EQ(u16At(p, 8), 2000);
    CHECK_EQ(p[10], 16);
    CHECK_EQ(p[11], 1);
    CHECK_EQ(u16At(p, 12), 1000);
    CHECK_EQ(p[14], 100);
    CHECK(p[15] == 0xB0 && p[16] == 0xB2 && p[17] == 0xA5);
    CHECK_EQ(u32At(p, 18), 0u);
    CHECK_EQ(u16At(p, 22), 0);
}

TEST(mpu6500_streams_accel_gyro_and_warns) {
    Rig rig(false);
    rig.bus.whoAmI = 0x70;
    rig.streamer.begin(0);
    const std::vector<Frame> frames = rig.frames();
    CHECK_EQ(frames.size(), 2u);
    if (frames.size() != 2) {
        return;
    }
    CHECK_EQ(frames[0].type(), imuFrameTypeLog);
    CHECK_EQ(frames[0].payload[1], 1);  // warning
    CHECK(std::string(frames[0].payload.begin() + 2, frames[0].payload.end()) ==
          "WHO_AM_I 0x70: MPU-6500, no magnetometer");
    CHECK_EQ(frames[1].type(), imuFrameTypeInfo);
    CHECK_EQ(frames[1].payload[5], 0x70);
    CHECK_EQ(frames[1].payload[6], 0);
    CHECK_EQ(frames[1].payload[7], imuInfoStatusStreaming | imuInfoStatusImuOk);  // no MAG_PRESENT, SETUP 0
    CHECK_EQ(frames[1].payload[14], 0);  // mag rate: off
    rig.out.bytes.clear();
    const int16_t acc[3] = {10, 20, 2048};
    const int16_t gyr[3] = {1, 2, 3};
    rig.bus.setAccelGyro(acc, 0, gyr);
    rig.streamer.onDataReady(rig.bus.nowUs + 1000);
    rig.streamer.onDataReady(rig.bus.nowUs + 2000);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK_EQ(samples.size(), 2u);
    if (samples.size() == 2) {
        CHECK_EQ(samples[0].payload[1], 0);  // no MAG_NEW, no I2C_ERROR
        CHECK(i16At(samples[1].payload, 12) == 2048 && i16At(samples[1].payload, 18) == 3);
        CHECK(i16At(samples[1].payload, 20) == 0 && i16At(samples[1].payload, 24) == 0);
    }
}

TEST(missing_magnetometer_streams_without_mag) {
    Rig rig(false);
    rig.bus.magPresent = false;
    rig.streamer.begin(0);
    const std::vector<Frame> frames = rig.frames();
    CHECK(frames.size() == 2 && frames[0].type() == imuFrameTypeLog && frames[0].payload[1] == 1);
    const std::vector<Frame> infos = rig.infos();
    CHECK(infos.size() == 1 && infos[0].payload[7] == (imuInfoStatusStreaming | imuInfoStatusImuOk) &&
          infos[0].payload[6] == 0 && infos[0].payload[14] == 0);
    rig.out.bytes.clear();
    rig.streamer.onDataReady(5);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK(samples.size() == 1 && samples[0].payload[1] == 0);
}

TEST(sample_frame_carries_readings_seq_and_time) {
    Rig rig;
    const int16_t acc[3] = {100, -200, 8192};
    const int16_t gyr[3] = {-1, 0, 32767};
    rig.bus.setAccelGyro(acc, 1234, gyr);
    rig.bus.setMagSample(-32768, 300, -5);
    rig.streamer.onDataReady(rig.at(1000));
    CHECK_EQ(rig.out.bytes.size(), 30u);
    const std::vector<Frame> frames = rig.frames();
    CHECK_EQ(frames.size(), 1u);
    if (frames.size() != 1) {
        return;
    }
    const std::vector<uint8_t>& p = frames[0].payload;
    CHECK_EQ(p[0], imuFrameTypeSample);
    CHECK_EQ(p[1], imuSampleFlagMagNew);
    CHECK_EQ(u16At(p, 2), 0);
    CHECK_EQ(u32At(p, 4), rig.at(1000));
    CHECK(i16At(p, 8) == 100 && i16At(p, 10) == -200 && i16At(p, 12) == 8192);
    CHECK(i16At(p, 14) == -1 && i16At(p, 16) == 0 && i16At(p, 18) == 32767);
    CHECK(i16At(p, 20) == -32768 && i16At(p, 22) == 300 && i16At(p, 24) == -5);

    // Next sample: no new mag data, so MAG_NEW is clear and the last mag value is repeated.
    rig.out.bytes.clear();
    rig.streamer.onDataReady(rig.at(2000));
    const std::vector<Frame> next = rig.frames();
    CHECK(next.size() == 1 && next[0].payload[1] == 0 && u16At(next[0].payload, 2) == 1 &&
          i16At(next[0].payload, 22) == 300);
}

TEST(mag_overflow_flag_follows_the_held_value) {
    Rig rig;
    rig.bus.setMagSample(4912, 4912, 4912, 0x18);
    rig.streamer.onDataReady(1);
    rig.streamer.onDataReady(2);
    rig.bus.setMagSample(10, 20, 30);
    rig.streamer.onDataReady(3);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK_EQ(samples.size(), 3u);
    if (samples.size() != 3) {
        return;
    }
    CHECK_EQ(samples[0].payload[1], imuSampleFlagMagNew | imuSampleFlagMagOverflow);
    CHECK_EQ(samples[1].payload[1], imuSampleFlagMagOverflow);
    CHECK_EQ(samples[2].payload[1], imuSampleFlagMagNew);
}

TEST(i2c_error_flag_repeats_last_good_values) {
    Rig rig;
    const int16_t acc[3] = {11, 12, 13};
    const int16_t gyr[3] = {21, 22, 23};
    rig.bus.setAccelGyro(acc, 0, gyr);
    rig.streamer.onDataReady(1);
    rig.bus.failAllReads = true;
    rig.streamer.onDataReady(2);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK_EQ(samples.size(), 2u);
    if (samples.size() != 2) {
        return;
    }
    CHECK_EQ(samples[1].payload[1], imuSampleFlagI2cError);
    CHECK(i16At(samples[1].payload, 8) == 11 && i16At(samples[1].payload, 18) == 23);
    rig.out.bytes.clear();
    rig.bus.failAllReads = false;
    rig.send({0x10});  // REQUEST_INFO
    const std::vector<Frame> infos = rig.infos();
    CHECK(infos.size() == 1 && u16At(infos[0].payload, 22) == 2);  // accel/gyro burst + ST1
}

TEST(never_blocks_drops_and_flags_overrun) {
    Rig rig;
    rig.out.available = 29;  // one byte short of a sample
    rig.streamer.onDataReady(1);
    rig.streamer.onDataReady(2);
    CHECK(rig.out.bytes.empty());
    CHECK(!rig.out.overfilled);
    CHECK_EQ(rig.streamer.overruns(), 2u);
    rig.out.available = 0;
    rig.streamer.onDataReady(3);
    CHECK_EQ(rig.streamer.overruns(), 3u);

    rig.out.available = 64;
    rig.streamer.onDataReady(4);
    rig.streamer.onDataReady(5);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK_EQ(samples.size(), 2u);
    if (samples.size() != 2) {
        return;
    }
    CHECK_EQ(u16At(samples[0].payload, 2), 3);  // seq 0..2 were dropped: the gap shows it
    CHECK_EQ(samples[0].payload[1] & imuSampleFlagOverrun, imuSampleFlagOverrun);
    CHECK_EQ(samples[1].payload[1] & imuSampleFlagOverrun, 0);
    CHECK_EQ(u32At(samples[0].payload, 4), 4u);
    CHECK(!rig.out.overfilled);
}

TEST(control_frames_wait_in_queue_and_go_first) {
    Rig rig;
    rig.out.available = 0;
    rig.send({0x13, 0xC8, 0x00});  // SET_RATE 200: ack + info queued
    CHECK(rig.out.bytes.empty());
    CHECK_EQ(rig.streamer.queuedFrames(), 2u);
    rig.streamer.onDataReady(1);
    CHECK_EQ(rig.streamer.overruns(), 1u);

    // Room for the ack only: still no sample may overtake the info frame.
    rig.out.available = 8;
    rig.streamer.onDataReady(2);
    CHECK_EQ(rig.streamer.overruns(), 2u);
    CHECK_EQ(rig.streamer.queuedFrames(), 1u);

    rig.out.available = 64;
    rig.streamer.onDataReady(3);
    const std::vector<Frame> frames = rig.frames();
    CHECK_EQ(frames.size(), 3u);
    CHECK(frames.size() == 3 && frames[0].type() == imuFrameTypeAck && frames[1].type() == imuFrameTypeInfo &&
          frames[2].type() == imuFrameTypeSample);
    CHECK(!rig.out.overfilled);
    CHECK(rig.out.writes == 3);
}

TEST(queue_overflow_drops_control_frames_without_blocking) {
    Rig rig;
    rig.out.available = 0;
    for (int i = 0; i < 10; i++) {
        rig.send({0x10});
    }
    CHECK_EQ(rig.streamer.queuedFrames(), 8u);
    rig.out.available = 64;
    rig.streamer.poll(1);
    CHECK_EQ(rig.streamer.queuedFrames(), 0u);
    CHECK_EQ(rig.frames().size(), 8u);
}

TEST(seq_wraps_at_65536) {
    Rig rig;
    for (uint32_t i = 0; i < 65535; i++) {
        rig.streamer.onDataReady(i * 1000);
    }
    CHECK_EQ(rig.streamer.seq(), 65535);
    CHECK_EQ(rig.streamer.overruns(), 0u);
    rig.out.bytes.clear();
    rig.streamer.onDataReady(65535000);
    rig.streamer.onDataReady(65536000);
    const std::vector<Frame> samples = framesOfType(rig.frames(), imuFrameTypeSample);
    CHECK(samples.size() == 2 && u16At(samples[0].payload, 2) == 65535 && u16At(samples[1].payload, 2) == 0);
}

TEST(info_once_a_second_across_time_wrap) {
    ImuStreamerSettings settings = imuStreamerDefaultSettings;
    settings.watchdogSlackUs = 10000000;  // no data-ready in this test: keep the watchdog out of it
    Rig rig(false, settings);
    rig.streamer.begin(0xFFF00000u);
    rig.out.bytes.clear();
    rig.streamer.poll(0xFFF00000u + 999999u);
    CHECK(rig.infos().empty());
    rig.streamer.poll(0xFFF00000u + 1000000u);  // wraps past 2^32
    CHECK_EQ(rig.infos().size(), 1u);
    rig.streamer.poll(0xFFF00000u + 1500000u);
    CHECK_EQ(rig.infos().size(), 1u);
    rig.streamer.poll(0xFFF00000u + 2000000u);
    CHECK_EQ(rig.infos().size(), 2u);
}

TEST(command_set_rate_writes_smplrt_div) {
    Rig rig;
    rig.send({0x13, 0xC8, 0x00});  // 200 Hz
    CHECK_EQ(rig.bus.mpuRegister(0x19), 4);
    CHECK(rig.ack() == (std::vector<uint8_t>{0x13, 0, 0}));
    const std::vector<Frame> infos = rig.infos();
    CHECK(infos.size() == 1 && u16At(infos[0].payload, 12) == 200);
    CHECK(rig.frames().size() == 2 && rig.frames()[0].type() == imuFrameTypeAck);  // ack, then info
}

TEST(command_set_rate_bad_argument) {
    Rig rig;
    rig.bus.log.clear();
    rig.send({0x13, 0x03, 0x00});  // 3 Hz: below 4
    CHECK(rig.ack() == (std::vector<uint8_t>{0x13, 1, 0}));
    CHECK(rig.infos().empty());
    CHECK(rig.bus.writes().empty());
}

TEST(command_bad_length_and_unknown) {
    Rig rig;
    rig.send({0x13, 0xC8});  // SET_RATE with a 1-byte body
    CHECK(rig.ack() == (std::vector<uint8_t>{0x13, 3, 0}));
    rig.out.bytes.clear();
    rig.send({0x7E, 0x01});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x7E, 2, 0}));
    CHECK(rig.infos().empty());
    CHECK_EQ(rig.bus.mpuRegister(0x19), 0);
}

TEST(command_with_bad_crc_is_ignored) {
    Rig rig;
    std::vector<uint8_t> wire = commandWire({0x12});
    wire[1] ^= 0x40;
    for (uint8_t b : wire) {
        rig.streamer.receive(b);
    }
    CHECK(rig.out.bytes.empty());
    CHECK(rig.streamer.streaming());
}

TEST(command_stop_and_start) {
    Rig rig;
    rig.send({0x12});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x12, 0, 0}));
    CHECK(rig.infos().size() == 1 && (rig.infos()[0].payload[7] & imuInfoStatusStreaming) == 0);
    rig.out.bytes.clear();
    rig.bus.log.clear();
    rig.streamer.onDataReady(1);
    CHECK(rig.out.bytes.empty());
    CHECK(rig.bus.log.empty());  // stopped: the sensors are not even read
    rig.streamer.poll(1500000);
    CHECK_EQ(rig.infos().size(), 1u);  // info frames continue
    rig.out.bytes.clear();
    rig.send({0x11});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x11, 0, 0}));
    rig.streamer.onDataReady(2);
    CHECK_EQ(framesOfType(rig.frames(), imuFrameTypeSample).size(), 1u);
}

TEST(command_set_ranges) {
    Rig rig;
    rig.send({0x14, 0xF4, 0x01, 8});  // 500 °/s, 8 g
    CHECK(rig.ack() == (std::vector<uint8_t>{0x14, 0, 0}));
    CHECK_EQ(rig.bus.mpuRegister(0x1B), 0x08);
    CHECK_EQ(rig.bus.mpuRegister(0x1C), 0x10);
    const std::vector<Frame> infos = rig.infos();
    CHECK(infos.size() == 1 && u16At(infos[0].payload, 8) == 500 && infos[0].payload[10] == 8);
    rig.out.bytes.clear();
    rig.send({0x14, 0xF4, 0x01, 3});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x14, 1, 0}));
    CHECK_EQ(rig.bus.mpuRegister(0x1C), 0x10);
}

TEST(command_bus_error_sets_ack_detail) {
    Rig rig;
    rig.bus.failRegister(0x68, 0x19);
    rig.send({0x13, 0x64, 0x00});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x13, 0, 1}));
    const std::vector<Frame> infos = rig.infos();
    CHECK(infos.size() == 1 && u16At(infos[0].payload, 12) == 1000 && u16At(infos[0].payload, 22) == 1);
}

TEST(request_info_repeats_setup_log) {
    Rig rig;
    rig.send({0x10});
    std::vector<Frame> frames = rig.frames();
    CHECK(frames.size() == 2 && frames[0].type() == imuFrameTypeAck && frames[1].type() == imuFrameTypeInfo);

    Rig failed(false);
    failed.bus.magPresent = false;
    failed.streamer.begin(0);
    failed.out.bytes.clear();
    failed.send({0x10});
    frames = failed.frames();
    CHECK(frames.size() == 3 && frames[0].type() == imuFrameTypeLog && frames[1].type() == imuFrameTypeAck &&
          frames[2].type() == imuFrameTypeInfo);
}

TEST(receive_resyncs_after_garbage) {
    Rig rig;
    std::vector<uint8_t> stream = {0x37, 0x99, 0x05};  // tail of a lost frame
    for (uint8_t b : commandWire({0x13, 0xF4, 0x01})) {  // 500 Hz
        stream.push_back(b);
    }
    stream.push_back(0x00);  // an empty frame is ignored
    for (uint8_t b : commandWire({0x12})) {
        stream.push_back(b);
    }
    for (uint8_t b : stream) {
        rig.streamer.receive(b);
    }
    // The garbage merges with the first command into one frame with a bad CRC; the STOP after it works.
    const std::vector<Frame> acks = framesOfType(rig.frames(), imuFrameTypeAck);
    CHECK(acks.size() == 1 && acks[0].payload[1] == 0x12);
    CHECK(!rig.streamer.streaming());

    // A leading 0x00, as a host may send to flush, makes the next command clean.
    rig.out.bytes.clear();
    rig.streamer.receive(0x37);
    rig.streamer.receive(0x00);
    rig.send({0x13, 0xF4, 0x01});
    CHECK(rig.ack() == (std::vector<uint8_t>{0x13, 0, 0}));
    CHECK_EQ(rig.bus.mpuRegister(0x19), 1);
}
