/**
 * @file test_crc_cobs.cpp
 * @brief CRC-16/CCITT-FALSE check value and COBS encode/decode, batch and streaming.
 */

#include <cstring>
#include <vector>

#include "ImuCobs.h"
#include "ImuCrc16.h"
#include "ImuTest.h"

namespace {

std::vector<uint8_t> encode(const std::vector<uint8_t>& data) {
    std::vector<uint8_t> out(imuCobsMaxEncodedLength(data.size()));
    const size_t length = imuCobsEncode(data.data(), data.size(), out.data(), out.size());
    out.resize(length);
    return out;
}

bool roundTrips(const std::vector<uint8_t>& data) {
    const std::vector<uint8_t> encoded = encode(data);
    if (encoded.empty() || std::memchr(encoded.data(), 0, encoded.size()) != nullptr) {
        return false;
    }
    std::vector<uint8_t> decoded(data.size() + 1);
    size_t length = 0;
    return imuCobsDecode(encoded.data(), encoded.size(), decoded.data(), decoded.size(), &length) &&
           length == data.size() && std::equal(data.begin(), data.end(), decoded.begin());
}

std::vector<uint8_t> run(size_t length, uint8_t first = 1) {
    std::vector<uint8_t> data(length);
    for (size_t i = 0; i < length; i++) {
        data[i] = static_cast<uint8_t>((first + i - 1) % 255 + 1);  // 1..255, never 0
    }
    return data;
}

}  // namespace

TEST(crc16_check_value) {
    const char* check = "123456789";
    CHECK_EQ(imuCrc16(reinterpret_cast<const uint8_t*>(check), 9), 0x29B1);
}

TEST(crc16_empty_and_incremental) {
    CHECK_EQ(imuCrc16(nullptr, 0), 0xFFFF);
    const uint8_t* data = reinterpret_cast<const uint8_t*>("123456789");
    CHECK_EQ(imuCrc16Update(imuCrc16Update(imuCrc16Initial, data, 4), data + 4, 5), 0x29B1);
}

TEST(cobs_known_vectors) {
    // Cheshire & Baker's examples.
    CHECK(encode({}) == (std::vector<uint8_t>{0x01}));
    CHECK(encode({0x00}) == (std::vector<uint8_t>{0x01, 0x01}));
    CHECK(encode({0x00, 0x00}) == (std::vector<uint8_t>{0x01, 0x01, 0x01}));
    CHECK(encode({0x11, 0x22, 0x00, 0x33}) == (std::vector<uint8_t>{0x03, 0x11, 0x22, 0x02, 0x33}));
    CHECK(encode({0x11, 0x22, 0x33, 0x44}) == (std::vector<uint8_t>{0x05, 0x11, 0x22, 0x33, 0x44}));
    CHECK(encode({0x11, 0x00, 0x00, 0x00}) == (std::vector<uint8_t>{0x02, 0x11, 0x01, 0x01, 0x01}));
}

TEST(cobs_254_byte_run_has_no_trailing_block) {
    const std::vector<uint8_t> data = run(254);
    const std::vector<uint8_t> encoded = encode(data);
    CHECK_EQ(encoded.size(), 255u);
    CHECK_EQ(encoded[0], 0xFF);
    CHECK(std::equal(data.begin(), data.end(), encoded.begin() + 1));
    CHECK(roundTrips(data));
}

TEST(cobs_255_byte_run_splits_after_254) {
    const std::vector<uint8_t> data = run(255);
    const std::vector<uint8_t> encoded = encode(data);
    CHECK_EQ(encoded.size(), 257u);
    CHECK_EQ(encoded[0], 0xFF);
    CHECK_EQ(encoded[255], 0x02);
    CHECK_EQ(encoded[256], data[254]);
    CHECK(roundTrips(data));
}

TEST(cobs_zero_before_and_after_long_runs) {
    std::vector<uint8_t> data = run(254);
    data.insert(data.begin(), 0x00);  // 00 01..FE
    const std::vector<uint8_t> encoded = encode(data);
    CHECK_EQ(encoded.size(), 256u);
    CHECK_EQ(encoded[0], 0x01);
    CHECK_EQ(encoded[1], 0xFF);
    CHECK(roundTrips(data));

    std::vector<uint8_t> tail = run(254);
    tail.push_back(0x00);  // full block, then a zero: FF .. 01 01
    const std::vector<uint8_t> encodedTail = encode(tail);
    CHECK_EQ(encodedTail.size(), 257u);
    CHECK_EQ(encodedTail[255], 0x01);
    CHECK_EQ(encodedTail[256], 0x01);
    CHECK(roundTrips(tail));
}

TEST(cobs_round_trips_many_lengths_and_patterns) {
    uint32_t state = 12345;
    bool all = true;
    for (size_t length : {1u, 2u, 253u, 254u, 255u, 256u, 507u, 508u, 509u, 600u}) {
        all = all && roundTrips(run(length)) && roundTrips(std::vector<uint8_t>(length, 0));
        for (int trial = 0; trial < 20; trial++) {
            std::vector<uint8_t> data(length);
            for (uint8_t& b : data) {
                state = state * 1103515245u + 12345u;
                b = (state >> 16) % 5 == 0 ? 0 : static_cast<uint8_t>(state >> 8);
            }
            all = all && roundTrips(data);
        }
    }
    CHECK(all);
}

TEST(cobs_encode_respects_capacity) {
    const std::vector<uint8_t> data = {0x11, 0x00, 0x22, 0x33};
    uint8_t out[8];
    std::memset(out, 0xAA, sizeof out);
    CHECK_EQ(imuCobsEncode(data.data(), data.size(), out, 4), 0u);  // needs 5
    CHECK_EQ(out[4], 0xAA);
    CHECK_EQ(imuCobsEncode(data.data(), data.size(), out, 5), 5u);
    CHECK_EQ(imuCobsEncode(data.data(), data.size(), out, 0), 0u);
    const std::vector<uint8_t> longRun = run(254);
    std::vector<uint8_t> buffer(256, 0xAA);
    CHECK_EQ(imuCobsEncode(longRun.data(), longRun.size(), buffer.data(), 254), 0u);
    CHECK_EQ(buffer[254], 0xAA);
}

TEST(cobs_decode_rejects_malformed_input) {
    uint8_t out[16];
    size_t length = 99;
    const uint8_t embeddedZero[] = {0x03, 0x11, 0x00};
    CHECK(!imuCobsDecode(embeddedZero, sizeof embeddedZero, out, sizeof out, &length));
    const uint8_t truncated[] = {0x05, 0x11, 0x22};
    CHECK(!imuCobsDecode(truncated, sizeof truncated, out, sizeof out, &length));
    const uint8_t tooLong[] = {0x05, 0x11, 0x22, 0x33, 0x44};
    CHECK(!imuCobsDecode(tooLong, sizeof tooLong, out, 3, &length));
    CHECK_EQ(length, 99u);
}

TEST(cobs_stream_decoder_frames_resync_and_bounds) {
    uint8_t buffer[4];
    ImuCobsDecoder decoder(buffer, sizeof buffer);
    std::vector<std::vector<uint8_t>> frames;
    int dropped = 0;
    // Junk from a half-received frame, an empty frame, a good frame,
    // a too-long frame, a truncated block, then another good frame.
    const std::vector<uint8_t> stream = {0x22, 0x33, 0x00, 0x00, 0x03, 0x11, 0x22, 0x02, 0x33, 0x00,
                                         0x06, 1, 2, 3, 4, 5, 0x00, 0x04, 0x11, 0x00,
                                         0x01, 0x01, 0x00};
    for (uint8_t b : stream) {
        const ImuCobsFeedResult r = decoder.feed(b);
        if (r == ImuCobsFeedResult::frame) {
            frames.emplace_back(decoder.data(), decoder.data() + decoder.length());
        } else if (r == ImuCobsFeedResult::dropped) {
            dropped++;
        }
    }
    // "22 33" is the tail of a block that announced 33 bytes: dropped at its delimiter.
    CHECK_EQ(frames.size(), 2u);
    CHECK(frames.size() == 2 && frames[0] == (std::vector<uint8_t>{0x11, 0x22, 0x00, 0x33}));
    CHECK(frames.size() == 2 && frames[1] == (std::vector<uint8_t>{0x00}));
    CHECK_EQ(dropped, 3);
}

TEST(cobs_stream_decoder_handles_full_blocks) {
    std::vector<uint8_t> data = run(300);
    data[260] = 0;
    std::vector<uint8_t> encoded = encode(data);
    encoded.push_back(0);
    std::vector<uint8_t> buffer(300);
    ImuCobsDecoder decoder(buffer.data(), buffer.size());
    int complete = 0;
    for (uint8_t b : encoded) {
        if (decoder.feed(b) == ImuCobsFeedResult::frame) {
            complete++;
            CHECK_EQ(decoder.length(), data.size());
            CHECK(std::equal(data.begin(), data.end(), decoder.data()));
        }
    }
    CHECK_EQ(complete, 1);
}
