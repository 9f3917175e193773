/**
 * @file ImuCobs.h
 * @brief Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999). The
 * encoded packet holds no 0x00, so a single 0x00 can end every frame and a
 * receiver can resynchronise at the next 0x00 (docs/protocol.md, "Framing").
 * All functions work in caller buffers and never write past the given capacity.
 */

#ifndef IMU_COBS_H
#define IMU_COBS_H

#include <stddef.h>
#include <stdint.h>

/** Worst-case encoded size (without the 0x00 delimiter): one code byte per 254 data bytes. */
constexpr size_t imuCobsMaxEncodedLength(size_t length) {
    return length + length / 254 + 1;
}

/**
 * Encodes source into destination without the trailing 0x00 delimiter.
 * Returns the encoded length, or 0 if it would not fit in capacity.
 */
size_t imuCobsEncode(const uint8_t* source, size_t length, uint8_t* destination, size_t capacity);

/**
 * Decodes one encoded packet (delimiter already removed). Returns false if the
 * input is malformed (a 0x00 inside, a block cut short) or the result would
 * not fit in capacity; *decodedLength is only written on success.
 */
bool imuCobsDecode(const uint8_t* source, size_t length, uint8_t* destination, size_t capacity,
                   size_t* decodedLength);

enum class ImuCobsFeedResult : uint8_t {
    none,     ///< nothing complete yet (or an empty frame, which the protocol ignores)
    frame,    ///< a packet is complete: data()/length()
    dropped,  ///< a frame ended that was malformed or longer than the buffer
};

/**
 * Byte-at-a-time decoder for a received stream. Decodes in place into a
 * caller-provided buffer, so a frame longer than the buffer is discarded up to
 * its delimiter instead of overrunning anything.
 */
class ImuCobsDecoder {
public:
    ImuCobsDecoder(uint8_t* buffer, size_t capacity);

    ImuCobsFeedResult feed(uint8_t byte);

    /** The decoded packet after feed() returned frame; valid until the next feed(). */
    const uint8_t* data() const { return buffer_; }
    size_t length() const { return frameLength_; }

private:
    void append(uint8_t byte);

    uint8_t* const buffer_;
    const size_t capacity_;
    size_t length_ = 0;
    size_t frameLength_ = 0;
    uint8_t code_ = 0;       // code byte of the current block
    uint8_t remaining_ = 0;  // data bytes still expected in the current block
    bool started_ = false;   // a code byte has been seen since the last delimiter
    bool discarding_ = false;
};

#endif
