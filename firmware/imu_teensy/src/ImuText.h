/**
 * @file ImuText.h
 * @brief Bounded text building for log frames: no printf on the target, never
 * writes past the buffer, always NUL-terminated.
 */

#ifndef IMU_TEXT_H
#define IMU_TEXT_H

#include <stddef.h>
#include <stdint.h>

class ImuTextWriter {
public:
    ImuTextWriter(char* text, size_t capacity);

    ImuTextWriter& operator<<(const char* s);
    ImuTextWriter& decimal(uint32_t value);
    /** 0xNN, upper-case digits. */
    ImuTextWriter& hex(uint8_t value);
    /** ms as seconds with one decimal: 250 -> "0.2" (truncated), 4000 -> "4.0". */
    ImuTextWriter& seconds(uint32_t ms);

    size_t length() const { return length_; }

private:
    void put(char c);

    char* const text_;
    const size_t capacity_;
    size_t length_ = 0;
};

#endif
