/**
 * @file ImuCrc16.h
 * @brief CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final
 * xor), the checksum of every frame (docs/protocol.md, "Framing").
 */

#ifndef IMU_CRC16_H
#define IMU_CRC16_H

#include <stddef.h>
#include <stdint.h>

/** Initial value; pass to imuCrc16Update() to start a new checksum. */
constexpr uint16_t imuCrc16Initial = 0xFFFF;

uint16_t imuCrc16Update(uint16_t crc, const uint8_t* data, size_t length);

/** CRC of a whole buffer; imuCrc16("123456789") == 0x29B1. */
inline uint16_t imuCrc16(const uint8_t* data, size_t length) {
    return imuCrc16Update(imuCrc16Initial, data, length);
}

#endif
