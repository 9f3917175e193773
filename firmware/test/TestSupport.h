/**
 * @file TestSupport.h
 * @brief Test helpers: an ImuOutput that records what was written and lets a
 * test choose availableForWrite(), and a parser that splits the recorded bytes
 * into frames and checks their COBS and CRC independently of the streamer.
 */

#ifndef TEST_SUPPORT_H
#define TEST_SUPPORT_H

#include <cstdint>
#include <string>
#include <vector>

#include "ImuCobs.h"
#include "ImuCrc16.h"
#include "ImuFrame.h"
#include "ImuStreamer.h"

class CaptureOutput : public ImuOutput {
public:
    size_t available = 64;  // like a Teensy with an empty USB packet
    std::vector<uint8_t> bytes;
    int writes = 0;
    bool overfilled = false;  // write() was called with more than availableForWrite()

    size_t availableForWrite() override { return available; }

    void write(const uint8_t* data, size_t length) override {
        if (length > available) {
            overfilled = true;
        }
        bytes.insert(bytes.end(), data, data + length);
        writes++;
    }
};

/** One decoded frame: payload without CRC. crcOk/cobsOk tell whether it was well-formed. */
struct Frame {
    std::vector<uint8_t> payload;
    bool cobsOk;
    bool crcOk;
    uint8_t type() const { return payload.empty() ? 0 : payload[0]; }
};

/** Splits a byte stream at 0x00 delimiters; empty frames are skipped as the protocol says. */
inline std::vector<Frame> parseFrames(const std::vector<uint8_t>& bytes) {
    std::vector<Frame> frames;
    std::vector<uint8_t> encoded;
    for (uint8_t b : bytes) {
        if (b != 0) {
            encoded.push_back(b);
            continue;
        }
        if (encoded.empty()) {
            continue;
        }
        Frame f;
        std::vector<uint8_t> packet(encoded.size());
        size_t length = 0;
        f.cobsOk = imuCobsDecode(encoded.data(), encoded.size(), packet.data(), packet.size(), &length);
        f.crcOk = f.cobsOk && length >= 3 &&
                  imuCrc16(packet.data(), length - 2) == (packet[length - 2] | packet[length - 1] << 8);
        if (f.crcOk) {
            f.payload.assign(packet.begin(), packet.begin() + static_cast<long>(length - 2));
        }
        frames.push_back(f);
        encoded.clear();
    }
    return frames;
}

inline std::vector<Frame> framesOfType(const std::vector<Frame>& frames, uint8_t type) {
    std::vector<Frame> result;
    for (const Frame& f : frames) {
        if (f.type() == type) {
            result.push_back(f);
        }
    }
    return result;
}

inline uint16_t u16At(const std::vector<uint8_t>& p, size_t offset) {
    return static_cast<uint16_t>(p[offset] | p[offset + 1] << 8);
}

inline uint32_t u32At(const std::vector<uint8_t>& p, size_t offset) {
    return static_cast<uint32_t>(u16At(p, offset)) | static_cast<uint32_t>(u16At(p, offset + 2)) << 16;
}

inline int16_t i16At(const std::vector<uint8_t>& p, size_t offset) {
    return static_cast<int16_t>(u16At(p, offset));
}

/** Encodes a host command frame (type · body · crc, COBS, 0x00) as the server would. */
inline std::vector<uint8_t> commandWire(const std::vector<uint8_t>& payload) {
    std::vector<uint8_t> packet = payload;
    const uint16_t crc = imuCrc16(packet.data(), packet.size());
    packet.push_back(static_cast<uint8_t>(crc));
    packet.push_back(static_cast<uint8_t>(crc >> 8));
    std::vector<uint8_t> wire(imuCobsMaxEncodedLength(packet.size()) + 1);
    const size_t length = imuCobsEncode(packet.data(), packet.size(), wire.data(), wire.size());
    wire.resize(length);
    wire.push_back(0);
    return wire;
}

inline std::vector<uint8_t> fromHex(const std::string& hex) {
    std::vector<uint8_t> bytes;
    for (size_t i = 0; i + 1 < hex.size(); i += 2) {
        bytes.push_back(static_cast<uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
    }
    return bytes;
}

#endif
