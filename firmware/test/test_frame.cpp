/**
 * @file test_frame.cpp
 * @brief Frame encoders against vectors computed by hand (independently of
 * this code: Python's binascii.crc_hqx and a separate COBS routine), and the
 * host command decoder.
 */

#include <cstring>
#include <string>
#include <vector>

#include "ImuFrame.h"
#include "ImuTest.h"
#include "TestSupport.h"

namespace {

ImuSample knownSample() {
    ImuSample s;
    s.flags = imuSampleFlagMagNew;
    s.seq = 258;
    s.tUs = 1000000;
    const int16_t acc[3] = {100, -200, 8192};
    const int16_t gyr[3] = {-1, 0, 32767};
    const int16_t mag[3] = {-32768, 300, -5};
    std::memcpy(s.acc, acc, sizeof acc);
    std::memcpy(s.gyr, gyr, sizeof gyr);
    std::memcpy(s.mag, mag, sizeof mag);
    return s;
}

std::vector<uint8_t> wireOf(size_t length, const uint8_t* wire) {
    return std::vector<uint8_t>(wire, wire + length);
}

std::vector<uint8_t> packetOf(const std::vector<uint8_t>& payload) {
    std::vector<uint8_t> packet = payload;
    const uint16_t crc = imuCrc16(packet.data(), packet.size());
    packet.push_back(static_cast<uint8_t>(crc));
    packet.push_back(static_cast<uint8_t>(crc >> 8));
    return packet;
}

ImuCommandDecodeResult decode(const std::vector<uint8_t>& packet, ImuCommand* command) {
    return imuFrameDecodeCommand(packet.data(), packet.size(), command);
}

}  // namespace

TEST(sample_frame_is_30_bytes_and_matches_hand_vector) {
    // payload 01 01 0201 40420f00 6400 38ff 0020 ffff 0000 ff7f 0080 2c01 fbff, CRC 0x65FD
    const std::vector<uint8_t> expected = fromHex(
        "080101020140420f02640338ff0420ffff0103ff7f08802c01fbfffd6500");
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeSample(knownSample(), wire, sizeof wire);
    CHECK_EQ(length, 30u);
    CHECK_EQ(imuSampleWireLength, 30u);
    CHECK(wireOf(length, wire) == expected);
}

TEST(sample_frame_is_30_bytes_for_any_content) {
    // COBS adds exactly one byte to a 28-byte packet, zeros or not.
    ImuSample s = knownSample();
    uint8_t wire[imuFrameMaxWire];
    std::memset(&s, 0, sizeof s);
    CHECK_EQ(imuFrameEncodeSample(s, wire, sizeof wire), 30u);
    s.flags = 0xFF;
    s.seq = 0xFFFF;
    s.tUs = 0xFFFFFFFF;
    for (int i = 0; i < 3; i++) {
        s.acc[i] = s.gyr[i] = s.mag[i] = -1;
    }
    CHECK_EQ(imuFrameEncodeSample(s, wire, sizeof wire), 30u);
    CHECK(std::memchr(wire, 0, 29) == nullptr);
    CHECK_EQ(wire[29], 0x00);
}

TEST(frame_encoders_respect_capacity) {
    uint8_t wire[imuFrameMaxWire];
    std::memset(wire, 0xAA, sizeof wire);
    CHECK_EQ(imuFrameEncodeSample(knownSample(), wire, 29), 0u);
    CHECK_EQ(wire[29], 0xAA);
    CHECK_EQ(imuFrameEncodeAck(0x10, ImuAckStatus::ok, 0, wire, 7), 0u);
    CHECK_EQ(imuFrameEncodeAck(0x10, ImuAckStatus::ok, 0, wire, 0), 0u);
}

TEST(info_frame_layout) {
    ImuInfo info = {1, {0, 1, 0}, 0x71, 0x48, 0x0F, 2000, 4, 1, 1000, 100, {0xB0, 0xB2, 0xA5}, 0x01020304, 7};
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeInfo(info, wire, sizeof wire);
    CHECK_EQ(length, imuInfoWireLength);
    CHECK_EQ(length, 28u);
    const std::vector<Frame> frames = parseFrames(wireOf(length, wire));
    CHECK_EQ(frames.size(), 1u);
    if (frames.size() != 1 || !frames[0].crcOk) {
        return;
    }
    const std::vector<uint8_t> expected = {0x02, 1,    0, 1,    0,    0x71, 0x48, 0x0F,
                                           0xD0, 0x07, 4, 1,    0xE8, 0x03, 100,  0xB0,
                                           0xB2, 0xA5, 4, 3,    2,    1,    7,    0};
    CHECK(frames[0].payload == expected);
}

TEST(ack_frame_matches_hand_vector) {
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeAck(0x13, ImuAckStatus::ok, 0, wire, sizeof wire);
    CHECK_EQ(length, 8u);
    CHECK(wireOf(length, wire) == fromHex("03031301032f0500"));  // CRC 0x052F
}

TEST(log_frame_text_and_truncation) {
    uint8_t wire[imuFrameMaxWire];
    const char* text = "WHO_AM_I 0x70: MPU-6500, no magnetometer";
    size_t length = imuFrameEncodeLog(ImuLogLevel::error, text, imuLogMaxText, wire, sizeof wire);
    CHECK_EQ(length, std::strlen(text) + 6);
    std::vector<Frame> frames = parseFrames(wireOf(length, wire));
    CHECK(frames.size() == 1 && frames[0].crcOk &&
          std::string(frames[0].payload.begin() + 2, frames[0].payload.end()) == text &&
          frames[0].payload[1] == 2);

    const std::string longText(100, 'x');
    length = imuFrameEncodeLog(ImuLogLevel::info, longText.c_str(), 1000, wire, sizeof wire);
    CHECK_EQ(length, imuFrameMaxWire);  // 62 characters: the protocol's maximum
    frames = parseFrames(wireOf(length, wire));
    CHECK(frames.size() == 1 && frames[0].payload.size() == 64);
    length = imuFrameEncodeLog(ImuLogLevel::info, longText.c_str(), imuStreamerLogTextMax, wire, sizeof wire);
    CHECK_EQ(length, 64u);  // the streamer's limit: one Teensy USB packet
}

TEST(decode_commands) {
    ImuCommand c;
    CHECK(decode(packetOf({0x10}), &c) == ImuCommandDecodeResult::ok && c.type == 0x10);
    CHECK(decode(packetOf({0x11}), &c) == ImuCommandDecodeResult::ok && c.type == 0x11);
    CHECK(decode(packetOf({0x12}), &c) == ImuCommandDecodeResult::ok && c.type == 0x12);
    CHECK(decode(packetOf({0x13, 0xC8, 0x00}), &c) == ImuCommandDecodeResult::ok && c.rateHz == 200);
    CHECK(decode(packetOf({0x14, 0xF4, 0x01, 8}), &c) == ImuCommandDecodeResult::ok && c.gyroFsDps == 500 &&
          c.accelFsG == 8);
}

TEST(decode_command_errors) {
    ImuCommand c;
    CHECK(decode(packetOf({0x13, 0xC8}), &c) == ImuCommandDecodeResult::badLength);
    CHECK(decode(packetOf({0x10, 0x00}), &c) == ImuCommandDecodeResult::badLength);
    CHECK(decode(packetOf({0x14, 0xF4, 0x01}), &c) == ImuCommandDecodeResult::badLength);
    CHECK(decode(packetOf({0x7E}), &c) == ImuCommandDecodeResult::unknownCommand);
    CHECK(decode(packetOf({0x01}), &c) == ImuCommandDecodeResult::unknownCommand);  // device-to-host type
    std::vector<uint8_t> corrupt = packetOf({0x13, 0xC8, 0x00});
    corrupt[1] ^= 0x01;
    CHECK(decode(corrupt, &c) == ImuCommandDecodeResult::ignored);
    CHECK(decode({0x10, 0x00}, &c) == ImuCommandDecodeResult::ignored);  // shorter than 3
    CHECK(decode(packetOf(std::vector<uint8_t>(65, 0x10)), &c) == ImuCommandDecodeResult::ignored);  // > 66
}
