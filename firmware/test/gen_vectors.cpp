/**
 * @file gen_vectors.cpp
 * @brief Writes the golden vectors the server's protocol tests check against:
 * OUTDIR/vectors.json and one OUTDIR/<name>.hex per device frame. Built from
 * the firmware core, so the vectors are exactly what the device sends.
 * Usage: gen_vectors OUTDIR
 */

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ImuCobs.h"
#include "ImuCrc16.h"
#include "ImuFrame.h"
#include "ImuStreamer.h"

namespace {

std::string hex(const uint8_t* data, size_t length) {
    static const char digits[] = "0123456789abcdef";
    std::string s;
    for (size_t i = 0; i < length; i++) {
        s += digits[data[i] >> 4];
        s += digits[data[i] & 0x0F];
    }
    return s;
}

template <typename T>
std::string array3(const T values[3]) {
    return "[" + std::to_string(values[0]) + ", " + std::to_string(values[1]) + ", " + std::to_string(values[2]) +
           "]";
}

/** The payload (type · body) of a wire frame, recovered to document it next to the wire bytes. */
std::string payloadHex(const uint8_t* wire, size_t length) {
    uint8_t packet[imuFrameMaxPacket];
    size_t packetLength = 0;
    if (!imuCobsDecode(wire, length - 1, packet, sizeof packet, &packetLength) || packetLength < 3) {
        std::fprintf(stderr, "gen_vectors: frame does not decode\n");
        return "";
    }
    return hex(packet, packetLength - 2);
}

struct Vector {
    std::string name;
    std::string kind;
    std::string fields;  // JSON object
    std::vector<uint8_t> wire;
};

Vector vector(const std::string& name, const std::string& kind, const std::string& fields, const uint8_t* wire,
              size_t length) {
    return {name, kind, fields, std::vector<uint8_t>(wire, wire + length)};
}

Vector sampleVector(const std::string& name, const ImuSample& s) {
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeSample(s, wire, sizeof wire);
    const std::string fields = "{\"flags\": " + std::to_string(s.flags) + ", \"seq\": " + std::to_string(s.seq) +
                               ", \"t_us\": " + std::to_string(s.tUs) + ", \"acc\": " + array3(s.acc) +
                               ", \"gyr\": " + array3(s.gyr) + ", \"mag\": " + array3(s.mag) + "}";
    return vector(name, "sample", fields, wire, length);
}

Vector infoVector(const std::string& name, const ImuInfo& i) {
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeInfo(i, wire, sizeof wire);
    const std::string fields =
        "{\"protocol\": " + std::to_string(i.protocol) + ", \"fw\": " + array3(i.fw) +
        ", \"who_am_i\": " + std::to_string(i.whoAmI) + ", \"mag_wia\": " + std::to_string(i.magWia) +
        ", \"status\": " + std::to_string(i.status) + ", \"gyro_fs_dps\": " + std::to_string(i.gyroFsDps) +
        ", \"accel_fs_g\": " + std::to_string(i.accelFsG) + ", \"dlpf_cfg\": " + std::to_string(i.dlpfCfg) +
        ", \"rate_hz\": " + std::to_string(i.rateHz) + ", \"mag_rate_hz\": " + std::to_string(i.magRateHz) +
        ", \"asa\": " + array3(i.asa) + ", \"overruns\": " + std::to_string(i.overruns) +
        ", \"i2c_errors\": " + std::to_string(i.i2cErrors) + "}";
    return vector(name, "info", fields, wire, length);
}

Vector ackVector(const std::string& name, uint8_t command, ImuAckStatus status, uint8_t detail) {
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeAck(command, status, detail, wire, sizeof wire);
    const std::string fields = "{\"cmd\": " + std::to_string(command) +
                               ", \"status\": " + std::to_string(static_cast<int>(status)) +
                               ", \"detail\": " + std::to_string(detail) + "}";
    return vector(name, "ack", fields, wire, length);
}

Vector logVector(const std::string& name, ImuLogLevel level, const char* text) {
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuFrameEncodeLog(level, text, imuLogMaxText, wire, sizeof wire);
    const std::string fields = "{\"level\": " + std::to_string(static_cast<int>(level)) + ", \"text\": \"" +
                               text + "\"}";
    return vector(name, "log", fields, wire, length);
}

/** A host command as the server must send it. */
Vector commandVector(const std::string& name, const std::string& fields, const std::vector<uint8_t>& payload) {
    uint8_t packet[imuFrameMaxPacket];
    std::memcpy(packet, payload.data(), payload.size());
    const uint16_t crc = imuCrc16(packet, payload.size());
    packet[payload.size()] = static_cast<uint8_t>(crc);
    packet[payload.size() + 1] = static_cast<uint8_t>(crc >> 8);
    uint8_t wire[imuFrameMaxWire];
    const size_t length = imuCobsEncode(packet, payload.size() + 2, wire, sizeof wire - 1);
    wire[length] = 0x00;
    return vector(name, "command", fields, wire, length + 1);
}

std::string json(const Vector& v, bool withKind) {
    std::string s = "    {\"name\": \"" + v.name + "\", ";
    if (withKind) {
        s += "\"kind\": \"" + v.kind + "\", ";
    }
    s += "\"fields\": " + v.fields + ",\n     \"payload_hex\": \"" + payloadHex(v.wire.data(), v.wire.size()) +
         "\",\n     \"wire_hex\": \"" + hex(v.wire.data(), v.wire.size()) + "\"}";
    return s;
}

bool writeFile(const std::string& path, const std::string& text) {
    FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
        std::perror(path.c_str());
        return false;
    }
    const bool ok = std::fputs(text.c_str(), f) >= 0;
    return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];

    const ImuSample basic = {imuSampleFlagMagNew, 258, 1000000, {100, -200, 8192}, {-1, 0, 32767}, {-32768, 300, -5}};
    const ImuSample edge = {imuSampleFlagMagOverflow | imuSampleFlagI2cError | imuSampleFlagOverrun,
                            65535,
                            4294967295u,
                            {-32768, 32767, 0},
                            {1, -1, 256},
                            {4912, -4912, 0}};
    const ImuInfo defaults = {imuProtocolVersion, {imuFirmwareVersion[0], imuFirmwareVersion[1], imuFirmwareVersion[2]},
                              0x71, 0x48,
                              imuInfoStatusStreaming | imuInfoStatusMagPresent | imuInfoStatusImuOk | imuInfoStatusMag16Bit,
                              2000, 16, 1, 1000, 100, {176, 178, 165}, 12345, 2};
    const ImuInfo mpu6500 = {imuProtocolVersion, {imuFirmwareVersion[0], imuFirmwareVersion[1], imuFirmwareVersion[2]},
                             0x70, 0, imuInfoStatusStreaming | imuInfoStatusImuOk, 2000, 16, 1, 1000, 0, {0, 0, 0}, 0, 0};
    // INT not wired: polling INT_STATUS, 8 samples lost before the watchdog looked.
    const ImuInfo polling = {imuProtocolVersion, {imuFirmwareVersion[0], imuFirmwareVersion[1], imuFirmwareVersion[2]},
                             0x71, 0x48,
                             imuInfoStatusStreaming | imuInfoStatusMagPresent | imuInfoStatusImuOk | imuInfoStatusMag16Bit |
                                 imuInfoStatusIntPolling,
                             2000, 16, 1, 1000, 100, {176, 178, 165}, 8, 0};
    // No MPU answering: SETUP = NO_MPU (2), IMU_OK clear, set-up retried.
    const ImuInfo noMpu = {imuProtocolVersion, {imuFirmwareVersion[0], imuFirmwareVersion[1], imuFirmwareVersion[2]},
                           0, 0,
                           static_cast<uint8_t>(imuInfoStatusStreaming |
                                                static_cast<uint8_t>(ImuSetupCode::noMpu) << imuInfoStatusSetupShift),
                           2000, 16, 1, 1000, 0, {0, 0, 0}, 0, 3};

    const std::vector<Vector> frames = {
        sampleVector("sample_frame", basic),
        sampleVector("sample_frame_flags_wrap", edge),
        infoVector("info_frame", defaults),
        infoVector("info_frame_mpu6500", mpu6500),
        infoVector("info_frame_int_polling", polling),
        infoVector("info_frame_setup_no_mpu", noMpu),
        ackVector("ack_frame", imuFrameTypeSetRate, ImuAckStatus::ok, 0),
        ackVector("ack_frame_unknown_command", 0x7E, ImuAckStatus::unknownCommand, 0),
        logVector("log_frame", ImuLogLevel::warning, "WHO_AM_I 0x70: MPU-6500, no magnetometer"),
        logVector("log_frame_setup_retry", ImuLogLevel::error, "MPU-9250 not responding at I2C 0x68 (try 3)"),
    };
    const std::vector<Vector> commands = {
        commandVector("request_info", "{\"type\": 16}", {imuFrameTypeRequestInfo}),
        commandVector("start", "{\"type\": 17}", {imuFrameTypeStart}),
        commandVector("stop", "{\"type\": 18}", {imuFrameTypeStop}),
        commandVector("set_rate_200", "{\"type\": 19, \"rate_hz\": 200}", {imuFrameTypeSetRate, 200, 0}),
        commandVector("set_ranges_500_8", "{\"type\": 20, \"gyro_fs_dps\": 500, \"accel_fs_g\": 8}",
                      {imuFrameTypeSetRanges, 0xF4, 0x01, 8}),
    };

    const uint8_t* check = reinterpret_cast<const uint8_t*>("123456789");
    char crc[5];
    std::snprintf(crc, sizeof crc, "%04x", imuCrc16(check, 9));

    std::string out = "{\n  \"protocol\": 1,\n  \"generator\": \"firmware/test/gen_vectors.cpp (make -C firmware vectors)\",\n";
    out += "  \"frames\": [\n";
    bool ok = true;
    for (size_t i = 0; i < frames.size(); i++) {
        out += json(frames[i], true) + (i + 1 < frames.size() ? ",\n" : "\n");
        ok = writeFile(dir + "/" + frames[i].name + ".hex",
                       hex(frames[i].wire.data(), frames[i].wire.size()) + "\n") && ok;
    }
    out += "  ],\n  \"commands\": [\n";
    for (size_t i = 0; i < commands.size(); i++) {
        out += json(commands[i], false) + (i + 1 < commands.size() ? ",\n" : "\n");
    }
    out += "  ],\n  \"crc_check\": {\"input\": \"123456789\", \"crc\": \"" + std::string(crc) + "\"}\n}\n";
    ok = writeFile(dir + "/vectors.json", out) && ok;
    return ok ? 0 : 1;
}
