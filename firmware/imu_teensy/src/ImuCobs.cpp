/**
 * @file ImuCobs.cpp
 * @brief COBS encoder and decoders. The encoder is canonical: a full 254-byte
 * run at the very end of the input is not followed by an extra 0x01 block.
 */

#include "ImuCobs.h"

size_t imuCobsEncode(const uint8_t* source, size_t length, uint8_t* destination, size_t capacity) {
    if (capacity == 0) {
        return 0;
    }
    size_t codeIndex = 0;  // where the current block's code byte goes
    size_t out = 1;
    uint8_t code = 1;      // 1 + number of data bytes in the current block
    for (size_t in = 0; in < length; in++) {
        const uint8_t byte = source[in];
        if (byte != 0) {
            if (out >= capacity) {
                return 0;
            }
            destination[out++] = byte;
            code++;
            if (code != 0xFF) {
                continue;
            }
            // A full block has no implied zero; open the next block only if data follows.
            destination[codeIndex] = code;
            if (in + 1 == length) {
                return out;
            }
        } else {
            destination[codeIndex] = code;
        }
        if (out >= capacity) {
            return 0;
        }
        codeIndex = out++;
        code = 1;
    }
    destination[codeIndex] = code;
    return out;
}

bool imuCobsDecode(const uint8_t* source, size_t length, uint8_t* destination, size_t capacity,
                   size_t* decodedLength) {
    size_t in = 0;
    size_t out = 0;
    while (in < length) {
        const uint8_t code = source[in++];
        if (code == 0) {
            return false;
        }
        for (uint8_t i = 1; i < code; i++) {
            if (in >= length || source[in] == 0 || out >= capacity) {
                return false;
            }
            destination[out++] = source[in++];
        }
        // Every block except a full one and the last one stands for a trailing zero.
        if (code != 0xFF && in < length) {
            if (out >= capacity) {
                return false;
            }
            destination[out++] = 0;
        }
    }
    *decodedLength = out;
    return true;
}

ImuCobsDecoder::ImuCobsDecoder(uint8_t* buffer, size_t capacity) : buffer_(buffer), capacity_(capacity) {}

void ImuCobsDecoder::append(uint8_t byte) {
    if (length_ >= capacity_) {
        discarding_ = true;
        return;
    }
    buffer_[length_++] = byte;
}

ImuCobsFeedResult ImuCobsDecoder::feed(uint8_t byte) {
    if (byte == 0) {
        ImuCobsFeedResult result = ImuCobsFeedResult::frame;
        if (discarding_ || (started_ && remaining_ != 0)) {
            result = ImuCobsFeedResult::dropped;
        } else if (!started_) {
            result = ImuCobsFeedResult::none;
        }
        frameLength_ = (result == ImuCobsFeedResult::frame) ? length_ : 0;
        length_ = 0;
        remaining_ = 0;
        started_ = false;
        discarding_ = false;
        return result;
    }
    if (discarding_) {
        return ImuCobsFeedResult::none;
    }
    if (remaining_ == 0) {
        // A code byte. The block before it stood for a zero unless it was full.
        if (started_ && code_ != 0xFF) {
            append(0);
        }
        code_ = byte;
        remaining_ = static_cast<uint8_t>(byte - 1);
        started_ = true;
    } else {
        append(byte);
        remaining_--;
    }
    return ImuCobsFeedResult::none;
}
