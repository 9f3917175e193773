/**
 * @file frame_script.cpp
 * @brief A scripted device for the host's end-to-end tests: reads one frame
 * per line on stdin and writes it to stdout exactly as the device sends it,
 * encoded by the firmware core's own encoders (ImuFrame), so a test can play
 * frames the virtual Teensy never produces in a test's time (a seq crossing
 * 65535, a protocol version this firmware does not speak) without using the
 * host's encoder or decoder. Values are decimal or 0x hex; fields in the order
 * of the protocol.md tables:
 *
 *   sample FLAGS SEQ T_US AX AY AZ GX GY GZ MX MY MZ
 *   info PROTOCOL MAJOR MINOR PATCH WHO_AM_I MAG_WIA STATUS GYRO_FS ACCEL_FS DLPF RATE MAG_RATE ASAX ASAY ASAZ OVERRUNS I2C_ERRORS
 *   ack CMD STATUS DETAIL
 *   log LEVEL TEXT...
 *
 * Usage: imu_frame_script < script > bytes   (exit 2 on a malformed line)
 */

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "ImuFrame.h"

namespace {

[[noreturn]] void fail(int line, const std::string& why) {
    std::fprintf(stderr, "imu_frame_script: line %d: %s\n", line, why.c_str());
    std::exit(2);
}

/** The next field as an integer within [lo, hi]. */
long field(std::istringstream& in, int line, const char* name, long lo, long hi) {
    std::string text;
    if (!(in >> text)) {
        fail(line, std::string("missing ") + name);
    }
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 0);
    if (*end != '\0' || v < lo || v > hi) {
        fail(line, std::string("bad ") + name + " '" + text + "'");
    }
    return v;
}

}  // namespace

int main() {
    char lineBuffer[512];
    int lineNumber = 0;
    uint8_t wire[imuFrameMaxWire];
    while (std::fgets(lineBuffer, sizeof lineBuffer, stdin) != nullptr) {
        lineNumber++;
        std::istringstream in(lineBuffer);
        std::string kind;
        if (!(in >> kind)) {
            continue;  // blank line
        }
        size_t length = 0;
        if (kind == "sample") {
            ImuSample s;
            s.flags = static_cast<uint8_t>(field(in, lineNumber, "flags", 0, 255));
            s.seq = static_cast<uint16_t>(field(in, lineNumber, "seq", 0, 65535));
            s.tUs = static_cast<uint32_t>(field(in, lineNumber, "t_us", 0, 4294967295L));
            for (int16_t* v : {s.acc, s.gyr, s.mag}) {
                for (int i = 0; i < 3; i++) {
                    v[i] = static_cast<int16_t>(field(in, lineNumber, "count", -32768, 32767));
                }
            }
            length = imuFrameEncodeSample(s, wire, sizeof wire);
        } else if (kind == "info") {
            ImuInfo f;
            f.protocol = static_cast<uint8_t>(field(in, lineNumber, "protocol", 0, 255));
            for (uint8_t& v : f.fw) {
                v = static_cast<uint8_t>(field(in, lineNumber, "fw", 0, 255));
            }
            f.whoAmI = static_cast<uint8_t>(field(in, lineNumber, "who_am_i", 0, 255));
            f.magWia = static_cast<uint8_t>(field(in, lineNumber, "mag_wia", 0, 255));
            f.status = static_cast<uint8_t>(field(in, lineNumber, "status", 0, 255));
            f.gyroFsDps = static_cast<uint16_t>(field(in, lineNumber, "gyro_fs_dps", 0, 65535));
            f.accelFsG = static_cast<uint8_t>(field(in, lineNumber, "accel_fs_g", 0, 255));
            f.dlpfCfg = static_cast<uint8_t>(field(in, lineNumber, "dlpf_cfg", 0, 255));
            f.rateHz = static_cast<uint16_t>(field(in, lineNumber, "rate_hz", 0, 65535));
            f.magRateHz = static_cast<uint8_t>(field(in, lineNumber, "mag_rate_hz", 0, 255));
            for (uint8_t& v : f.asa) {
                v = static_cast<uint8_t>(field(in, lineNumber, "asa", 0, 255));
            }
            f.overruns = static_cast<uint32_t>(field(in, lineNumber, "overruns", 0, 4294967295L));
            f.i2cErrors = static_cast<uint16_t>(field(in, lineNumber, "i2c_errors", 0, 65535));
            length = imuFrameEncodeInfo(f, wire, sizeof wire);
        } else if (kind == "ack") {
            const uint8_t cmd = static_cast<uint8_t>(field(in, lineNumber, "cmd", 0, 255));
            const auto status = static_cast<ImuAckStatus>(field(in, lineNumber, "status", 0, 255));
            const uint8_t detail = static_cast<uint8_t>(field(in, lineNumber, "detail", 0, 255));
            length = imuFrameEncodeAck(cmd, status, detail, wire, sizeof wire);
        } else if (kind == "log") {
            const auto level = static_cast<ImuLogLevel>(field(in, lineNumber, "level", 0, 2));
            std::string text;
            std::getline(in >> std::ws, text);
            while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
                text.pop_back();
            }
            length = imuFrameEncodeLog(level, text.c_str(), imuLogMaxText, wire, sizeof wire);
        } else {
            fail(lineNumber, "unknown frame '" + kind + "'");
        }
        if (length == 0 || std::fwrite(wire, 1, length, stdout) != length) {
            fail(lineNumber, "cannot encode or write the frame");
        }
    }
    return std::fflush(stdout) == 0 ? 0 : 1;
}
