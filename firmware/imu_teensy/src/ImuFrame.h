/**
 * @file ImuFrame.h
 * @brief Frames of wire protocol version 1 (docs/protocol.md):
 * payload = type · body, packet = payload · crc16le, wire = COBS(packet) · 0x00.
 * Device-to-host frames are encoded into a caller buffer; host commands are
 * decoded from a packet that ImuCobsDecoder has already un-stuffed.
 */

#ifndef IMU_FRAME_H
#define IMU_FRAME_H

#include <stddef.h>
#include <stdint.h>

#include "ImuCobs.h"

constexpr uint8_t imuProtocolVersion = 1;

constexpr size_t imuFrameMaxPayload = 64;
constexpr size_t imuFrameMaxPacket = imuFrameMaxPayload + 2;
constexpr size_t imuFrameMaxWire = imuCobsMaxEncodedLength(imuFrameMaxPacket) + 1;

constexpr size_t imuSamplePayloadLength = 26;
constexpr size_t imuInfoPayloadLength = 24;
constexpr size_t imuAckPayloadLength = 4;
constexpr size_t imuLogMaxText = imuFrameMaxPayload - 2;

/** Wire length of a frame whose payload (and CRC) contains no run of 254 non-zero bytes. */
constexpr size_t imuFrameWireLength(size_t payloadLength) {
    return imuCobsMaxEncodedLength(payloadLength + 2) + 1;
}
constexpr size_t imuSampleWireLength = imuFrameWireLength(imuSamplePayloadLength);  // 30
constexpr size_t imuInfoWireLength = imuFrameWireLength(imuInfoPayloadLength);      // 28
constexpr size_t imuAckWireLength = imuFrameWireLength(imuAckPayloadLength);        // 8

enum ImuFrameType : uint8_t {
    imuFrameTypeSample = 0x01,
    imuFrameTypeInfo = 0x02,
    imuFrameTypeAck = 0x03,
    imuFrameTypeLog = 0x04,
    imuFrameTypeRequestInfo = 0x10,
    imuFrameTypeStart = 0x11,
    imuFrameTypeStop = 0x12,
    imuFrameTypeSetRate = 0x13,
    imuFrameTypeSetRanges = 0x14,
};

/** Sample flags (byte 1 of the sample payload). */
enum ImuSampleFlag : uint8_t {
    imuSampleFlagMagNew = 0x01,
    imuSampleFlagMagOverflow = 0x02,
    imuSampleFlagI2cError = 0x04,
    imuSampleFlagOverrun = 0x08,
};

/** Info status bits (byte 7 of the info payload). */
enum ImuInfoStatus : uint8_t {
    imuInfoStatusStreaming = 0x01,
    imuInfoStatusMagPresent = 0x02,
    imuInfoStatusImuOk = 0x04,
    imuInfoStatusMag16Bit = 0x08,
    imuInfoStatusIntPolling = 0x10,
};

/** Info status bits 5..7: the set-up state (ImuSetupCode, docs/protocol.md "SETUP"). */
constexpr uint8_t imuInfoStatusSetupShift = 5;

enum class ImuAckStatus : uint8_t {
    ok = 0,
    badArgument = 1,
    unknownCommand = 2,
    badLength = 3,
};

enum class ImuLogLevel : uint8_t {
    info = 0,
    warning = 1,
    error = 2,
};

struct ImuSample {
    uint8_t flags;
    uint16_t seq;
    uint32_t tUs;
    int16_t acc[3];
    int16_t gyr[3];
    int16_t mag[3];  ///< AK8963 axes, raw counts
};

struct ImuInfo {
    uint8_t protocol;
    uint8_t fw[3];
    uint8_t whoAmI;
    uint8_t magWia;
    uint8_t status;
    uint16_t gyroFsDps;
    uint8_t accelFsG;
    uint8_t dlpfCfg;
    uint16_t rateHz;
    uint8_t magRateHz;
    uint8_t asa[3];
    uint32_t overruns;
    uint16_t i2cErrors;
};

/** A decoded host command; only the fields of its type are meaningful. */
struct ImuCommand {
    uint8_t type;
    uint16_t rateHz;     ///< SET_RATE
    uint16_t gyroFsDps;  ///< SET_RANGES
    uint8_t accelFsG;    ///< SET_RANGES
};

enum class ImuCommandDecodeResult : uint8_t {
    ok,
    ignored,         ///< too short or bad CRC: the command byte cannot be trusted, do not answer
    unknownCommand,  ///< answer with ack status 2
    badLength,       ///< answer with ack status 3
};

/* Each encoder returns the number of wire bytes written (delimiter included),
 * or 0 if capacity is too small. imuFrameMaxWire is always enough. */
size_t imuFrameEncodeSample(const ImuSample& sample, uint8_t* wire, size_t capacity);
size_t imuFrameEncodeInfo(const ImuInfo& info, uint8_t* wire, size_t capacity);
size_t imuFrameEncodeAck(uint8_t command, ImuAckStatus status, uint8_t detail, uint8_t* wire,
                         size_t capacity);
/** text is NUL-terminated ASCII; it is cut at maxText (at most imuLogMaxText) characters. */
size_t imuFrameEncodeLog(ImuLogLevel level, const char* text, size_t maxText, uint8_t* wire,
                         size_t capacity);

/** Decodes a host command from a decoded packet (payload · crc16le). */
ImuCommandDecodeResult imuFrameDecodeCommand(const uint8_t* packet, size_t length, ImuCommand* command);

#endif
