/**
 * @file ImuText.cpp
 * @brief ImuTextWriter.
 */

#include "ImuText.h"

ImuTextWriter::ImuTextWriter(char* text, size_t capacity) : text_(text), capacity_(capacity) {
    if (capacity_ > 0) {
        text_[0] = '\0';
    }
}

ImuTextWriter& ImuTextWriter::operator<<(const char* s) {
    while (*s != '\0') {
        put(*s++);
    }
    return *this;
}

ImuTextWriter& ImuTextWriter::decimal(uint32_t value) {
    char digits[10];
    int n = 0;
    do {
        digits[n++] = static_cast<char>('0' + value % 10);
        value /= 10;
    } while (value != 0);
    while (n > 0) {
        put(digits[--n]);
    }
    return *this;
}

ImuTextWriter& ImuTextWriter::hex(uint8_t value) {
    static const char digits[] = "0123456789ABCDEF";
    put('0');
    put('x');
    put(digits[value >> 4]);
    put(digits[value & 0x0F]);
    return *this;
}

ImuTextWriter& ImuTextWriter::seconds(uint32_t ms) {
    decimal(ms / 1000);
    put('.');
    put(static_cast<char>('0' + (ms / 100) % 10));
    return *this;
}

void ImuTextWriter::put(char c) {
    if (length_ + 1 < capacity_) {
        text_[length_++] = c;
        text_[length_] = '\0';
    }
}
