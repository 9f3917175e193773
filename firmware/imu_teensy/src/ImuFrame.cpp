/**
 * @file ImuFrame.cpp
 * @brief Frame encoding and command decoding. Fields are serialised byte by
 * byte, little-endian, so the result does not depend on the host's byte order
 * or struct padding.
 */

#include "ImuFrame.h"

#include "ImuCrc16.h"

namespace {

void putU16(uint8_t* out, uint16_t value) {
    out[0] = static_cast<uint8_t>(value);
    out[1] = static_cast<uint8_t>(value >> 8);
}

void putU32(uint8_t* out, uint32_t value) {
    putU16(out, static_cast<uint16_t>(value));
    putU16(out + 2, static_cast<uint16_t>(value >> 16));
}

void putI16x3(uint8_t* out, const int16_t values[3]) {
    for (int i = 0; i < 3; i++) {
        putU16(out + 2 * i, static_cast<uint16_t>(values[i]));
    }
}

uint16_t getU16(const uint8_t* in) {
    return static_cast<uint16_t>(in[0] | (in[1] << 8));
}

/** Appends the CRC to a payload held in packet[] (which has 2 spare bytes), stuffs it, adds the delimiter. */
size_t finishFrame(uint8_t* packet, size_t payloadLength, uint8_t* wire, size_t capacity) {
    putU16(packet + payloadLength, imuCrc16(packet, payloadLength));
    if (capacity < 1) {
        return 0;
    }
    const size_t encoded = imuCobsEncode(packet, payloadLength + 2, wire, capacity - 1);
    if (encoded == 0) {
        return 0;
    }
    wire[encoded] = 0x00;
    return encoded + 1;
}

}  // namespace

size_t imuFrameEncodeSample(const ImuSample& sample, uint8_t* wire, size_t capacity) {
    uint8_t packet[imuSamplePayloadLength + 2];
    packet[0] = imuFrameTypeSample;
    packet[1] = sample.flags;
    putU16(&packet[2], sample.seq);
    putU32(&packet[4], sample.tUs);
    putI16x3(&packet[8], sample.acc);
    putI16x3(&packet[14], sample.gyr);
    putI16x3(&packet[20], sample.mag);
    return finishFrame(packet, imuSamplePayloadLength, wire, capacity);
}

size_t imuFrameEncodeInfo(const ImuInfo& info, uint8_t* wire, size_t capacity) {
    uint8_t packet[imuInfoPayloadLength + 2];
    packet[0] = imuFrameTypeInfo;
    packet[1] = info.protocol;
    packet[2] = info.fw[0];
    packet[3] = info.fw[1];
    packet[4] = info.fw[2];
    packet[5] = info.whoAmI;
    packet[6] = info.magWia;
    packet[7] = info.status;
    putU16(&packet[8], info.gyroFsDps);
    packet[10] = info.accelFsG;
    packet[11] = info.dlpfCfg;
    putU16(&packet[12], info.rateHz);
    packet[14] = info.magRateHz;
    packet[15] = info.asa[0];
    packet[16] = info.asa[1];
    packet[17] = info.asa[2];
    putU32(&packet[18], info.overruns);
    putU16(&packet[22], info.i2cErrors);
    return finishFrame(packet, imuInfoPayloadLength, wire, capacity);
}

size_t imuFrameEncodeAck(uint8_t command, ImuAckStatus status, uint8_t detail, uint8_t* wire,
                         size_t capacity) {
    uint8_t packet[imuAckPayloadLength + 2];
    packet[0] = imuFrameTypeAck;
    packet[1] = command;
    packet[2] = static_cast<uint8_t>(status);
    packet[3] = detail;
    return finishFrame(packet, imuAckPayloadLength, wire, capacity);
}

size_t imuFrameEncodeLog(ImuLogLevel level, const char* text, size_t maxText, uint8_t* wire,
                         size_t capacity) {
    uint8_t packet[imuFrameMaxPacket];
    packet[0] = imuFrameTypeLog;
    packet[1] = static_cast<uint8_t>(level);
    if (maxText > imuLogMaxText) {
        maxText = imuLogMaxText;
    }
    size_t length = 0;
    while (length < maxText && text[length] != '\0') {
        packet[2 + length] = static_cast<uint8_t>(text[length]);
        length++;
    }
    return finishFrame(packet, 2 + length, wire, capacity);
}

ImuCommandDecodeResult imuFrameDecodeCommand(const uint8_t* packet, size_t length, ImuCommand* command) {
    if (length < 3 || length > imuFrameMaxPacket) {
        return ImuCommandDecodeResult::ignored;
    }
    const size_t payloadLength = length - 2;
    if (imuCrc16(packet, payloadLength) != getU16(packet + payloadLength)) {
        return ImuCommandDecodeResult::ignored;
    }
    const uint8_t* body = packet + 1;
    const size_t bodyLength = payloadLength - 1;
    command->type = packet[0];
    command->rateHz = 0;
    command->gyroFsDps = 0;
    command->accelFsG = 0;
    size_t expected;
    switch (packet[0]) {
        case imuFrameTypeRequestInfo:
        case imuFrameTypeStart:
        case imuFrameTypeStop:
            expected = 0;
            break;
        case imuFrameTypeSetRate:
            expected = 2;
            break;
        case imuFrameTypeSetRanges:
            expected = 3;
            break;
        default:
            return ImuCommandDecodeResult::unknownCommand;
    }
    if (bodyLength != expected) {
        return ImuCommandDecodeResult::badLength;
    }
    if (command->type == imuFrameTypeSetRate) {
        command->rateHz = getU16(body);
    } else if (command->type == imuFrameTypeSetRanges) {
        command->gyroFsDps = getU16(body);
        command->accelFsG = body[2];
    }
    return ImuCommandDecodeResult::ok;
}
