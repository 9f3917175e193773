/**
 * @file ImuCrc16.cpp
 * @brief Bitwise CRC-16/CCITT-FALSE. A 512-byte table would be faster, but a
 * 30-byte frame costs ~2 µs on a 96 MHz Cortex-M4 this way, which is noise
 * next to the ~450 µs I2C burst read.
 */

#include "ImuCrc16.h"

uint16_t imuCrc16Update(uint16_t crc, const uint8_t* data, size_t length) {
    for (size_t i = 0; i < length; i++) {
        crc ^= static_cast<uint16_t>(data[i] << 8);
        for (int bit = 0; bit < 8; bit++) {
            crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021)
                                 : static_cast<uint16_t>(crc << 1);
        }
    }
    return crc;
}
