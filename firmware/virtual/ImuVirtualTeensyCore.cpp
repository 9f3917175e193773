/**
 * @file ImuVirtualTeensyCore.cpp
 * @brief The virtual Teensy: implements the Teensy 3 core and Wire API that
 * arm-shim/ declares, on the host, with the behaviour documented there, so the
 * real sketch (imu_teensy.ino) and the real core (imu_teensy/src) run
 * unchanged against SimMpu9250. USB serial is stdin/stdout (socat puts a pty
 * in front); time is the host's monotonic clock, so the board runs in real time.
 *
 * What it models: micros()/millis() (wrapping; --micros-start to test the
 * wrap), interrupts stamped with the edge's time, noInterrupts() deferring
 * them; pinMode /
 * digitalWrite / digitalRead on the I2C pins with the lines' wired-AND levels
 * (for the bus clear); Wire's return codes and timeouts (a line held low: 5 ms
 * then 4; a stall: the transfer blocks, then completes as after wait_idle's
 * forced reset); usb_serial's 64-byte packets, at most 8 queued
 * (availableForWrite() is the room in the current packet, 0 when 8 wait),
 * send_now(), and a write without a free packet blocking up to 70 ms.
 * Not modelled: I2C transfer time (transfers are instant), the host's DTR
 * (Serial.begin() returns as if the port were already open).
 *
 * Time: the host's monotonic clock, always (an idle board's time passes in
 * real time). A Teensy's loop is never late, but this process can be scheduled
 * late on a loaded host: INT edges that come while the loop is between passes
 * queue (up to 50, 50 ms at 1 kHz; beyond, the oldest are missed edges) and one
 * is delivered before each pass, which then follow without sleeping until the
 * queue is empty, so host latency does not look like lost samples with INT
 * wired. (Polling INT_STATUS, as with int-silent, does lose samples when the
 * host is late, as a slow loop would on the board; the firmware counts them.)
 * Time spent inside the core (delay(), a Wire stall) is the board's own: every
 * edge meanwhile runs the ISR at once, so a stalled loop loses samples as the
 * board does. The ISR's micros() is the edge's time. Edges while interrupts are
 * off collapse into one pending interrupt (the port's flag is one bit).
 *
 * Usage: imu_virtual_teensy [--fault NAME[=VALUE]]... [--seed N] [--micros-start N] [--trace]
 *                           [--motion-file PATH]
 * --motion-file: a text file the board reads lines from as they are appended
 * (checked every 20 ms); each line is a move of SimMotionControl (`pose +x`,
 * `turn z 90`, see SimMotion.h), started when it is read. Until the first
 * one the board turns and nods (simMotionAt).
 * Faults (also from IMU_VIRTUAL_TEENSY_FAULTS, space or comma separated):
 *   bus-stuck[=PULSES]     SDA held low at boot until PULSES SCL pulses (default 5)
 *   bus-stuck-for=SECONDS  SDA held low at boot for SECONDS, whatever is clocked
 *   int-silent             INT never rises
 *   who-am-i=0xNN          WHO_AM_I (0x70: an MPU-6500 without AK8963)
 *   no-mag                 no AK8963 on the auxiliary bus
 *   mpu-reset-at=SECONDS   the MPU alone resets (repeatable)
 *   stall-at=SECONDS       one Wire transfer blocks stall-ms then (repeatable)
 *   stall-every=SECONDS    a stalled transfer every SECONDS
 *   stall-ms=MS            length of a stall, default 15 (Wire's wait_idle: 15-16 ms)
 *   clock-error=FRACTION   the MPU's clock runs this much slow, default 0.002
 *   nack-at=SECONDS        the first I2C transfer from then on gets no address
 *                          acknowledge (a glitch on the bus; repeatable)
 *   nack-every=SECONDS     a NACKed transfer every SECONDS
 */

#include <Arduino.h>
#include <Wire.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include "SimMpu9250.h"

void setup();
void loop();

namespace {

constexpr uint8_t sdaPin = 18;
constexpr uint8_t sclPin = 19;
constexpr uint8_t intPin = 2;
constexpr uint8_t ledPin = 13;
constexpr int pinCount = 34;  // Teensy 3.2: CORE_NUM_DIGITAL
constexpr uint8_t pinModeI2c = 0xFE;  // Wire's pin mux (not a pinMode value)
constexpr size_t usbPacketSize = 64;   // CDC_TX_SIZE
constexpr size_t usbPacketLimit = 8;   // TX_PACKET_LIMIT
constexpr uint64_t usbTxTimeoutUs = 70000;  // TX_TIMEOUT_MSEC

struct Options {
    SimFaults faults;
    std::vector<double> stallAtS;
    double stallEveryS = 0;
    uint32_t stallMs = 15;
    std::vector<double> nackAtS;
    double nackEveryS = 0;
    uint32_t seed = 1;
    uint32_t microsStart = 0;
    bool trace = false;
    std::string motionFile;
};

Options options;
SimMpu9250* sim = nullptr;
timespec startTime;

/** The board's time: µs since power-up, from the host's monotonic clock. */
uint64_t hostNowUs() {
    timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<uint64_t>(now.tv_sec - startTime.tv_sec) * 1000000u +
           static_cast<uint64_t>((now.tv_nsec - startTime.tv_nsec) / 1000);
}

// ---- interrupts ----
bool irqEnabled = true;
bool inIsr = false;
bool haveIsrTime = false;
uint64_t isrTimeUs = 0;
void (*intHandler)() = nullptr;
bool interruptPending = false;
std::deque<uint64_t> pendingEdges;  // edges while the loop is between passes
constexpr size_t maxPendingEdges = 50;
bool coreWaiting = false;           // inside delay() or a Wire wait: board time

void trace(const char* what, uint64_t tUs) {
    if (options.trace) {
        std::fprintf(stderr, "virtual-teensy %9.3f s: %s\n", static_cast<double>(tUs) * 1e-6, what);
    }
}

void runIsr(uint64_t tUs) {
    if (intHandler == nullptr) {
        return;
    }
    inIsr = true;
    haveIsrTime = true;
    isrTimeUs = tUs;
    intHandler();
    haveIsrTime = false;
    inIsr = false;
}

/** Brings the chips up to now; their INT edges interrupt at once while the core waits, else queue. */
void service() {
    if (sim == nullptr || inIsr) {
        return;
    }
    sim->advanceTo(hostNowUs());
    for (uint64_t edge : sim->takeIntEdges()) {
        if (!coreWaiting) {
            pendingEdges.push_back(edge);
            if (pendingEdges.size() > maxPendingEdges) {
                pendingEdges.pop_front();
            }
        } else if (irqEnabled) {
            runIsr(edge);  // at the edge: micros() in the ISR is the edge's time
        } else {
            interruptPending = true;
        }
    }
}

/** Before a loop pass: the oldest queued edge interrupts (stamped with its own time). */
void deliverQueuedEdge() {
    if (!pendingEdges.empty()) {
        const uint64_t edge = pendingEdges.front();
        pendingEdges.pop_front();
        runIsr(edge);
    }
}

/** A busy wait of the core: time passes, interrupts are served. */
void waitUs(uint64_t us) {
    const uint64_t end = hostNowUs() + us;
    const bool outer = !coreWaiting;
    coreWaiting = true;
    while (!pendingEdges.empty()) {  // queued before the wait: they interrupt now
        runIsr(pendingEdges.front());
        pendingEdges.pop_front();
    }
    for (;;) {
        service();
        const uint64_t now = hostNowUs();
        if (now >= end) {
            coreWaiting = !outer;
            return;
        }
        const uint64_t step = end - now < 200 ? end - now : 200;
        timespec ts = {0, static_cast<long>(step * 1000)};
        nanosleep(&ts, nullptr);
    }
}

// ---- pins ----
uint8_t modes[pinCount] = {};
uint8_t latches[pinCount] = {};
bool sclWasHigh = true;
bool ledOn = false;

bool drivesLow(uint8_t pin) {
    return (modes[pin] == OUTPUT || modes[pin] == OUTPUT_OPENDRAIN) && latches[pin] == 0;
}

bool sclHigh() { return !drivesLow(sclPin); }
bool sdaHigh() { return !drivesLow(sdaPin) && !(sim != nullptr && sim->holdsSdaLow()); }

void pinsChanged() {
    const bool high = sclHigh();
    if (high && !sclWasHigh && sim != nullptr) {
        sim->onSclRise();
    }
    sclWasHigh = high;
    const bool led = modes[ledPin] == OUTPUT && latches[ledPin] != 0;
    if (led != ledOn) {
        ledOn = led;
        trace(led ? "LED on" : "LED off", hostNowUs());
    }
}

// ---- USB serial ----
std::deque<uint8_t> rx;
std::deque<std::vector<uint8_t>> txQueue;  // packets waiting for the host
std::vector<uint8_t> txPacket;             // the current, partly filled packet
bool haveTxPacket = false;
bool txPreviousTimeout = false;

void pumpStdin() {
    uint8_t buffer[256];
    for (;;) {
        const ssize_t n = ::read(STDIN_FILENO, buffer, sizeof buffer);
        if (n > 0) {
            rx.insert(rx.end(), buffer, buffer + n);
            if (rx.size() > 4096) {
                return;  // like the 64-byte endpoint buffers: the host waits
            }
            continue;
        }
        if (n == 0) {
            std::exit(0);  // the host side (socat) went away: unplugged
        }
        if (errno != EAGAIN && errno != EINTR) {
            std::exit(0);
        }
        return;
    }
}

void pumpStdout() {
    while (!txQueue.empty()) {
        std::vector<uint8_t>& packet = txQueue.front();
        const ssize_t n = ::write(STDOUT_FILENO, packet.data(), packet.size());
        if (n < 0) {
            if (errno == EAGAIN || errno == EINTR) {
                return;
            }
            std::exit(0);
        }
        if (static_cast<size_t>(n) < packet.size()) {
            packet.erase(packet.begin(), packet.begin() + n);
            return;
        }
        txQueue.pop_front();
        txPreviousTimeout = false;
    }
}

void queueTxPacket() {
    if (haveTxPacket) {
        txQueue.push_back(txPacket);
        txPacket.clear();
        haveTxPacket = false;
    }
    pumpStdout();
}

bool allocateTxPacket() {
    if (haveTxPacket) {
        return true;
    }
    pumpStdout();
    if (txQueue.size() >= usbPacketLimit) {
        return false;
    }
    haveTxPacket = true;
    txPacket.clear();
    return true;
}

// ---- Wire faults ----
size_t nextStallAt = 0;
uint64_t nextStallEveryUs = 0;

/** Blocks a transfer as Wire does: a stall, or the timeout of a bus held low. Returns false if it fails. */
bool wireTransferMayProceed() {
    service();
    const uint64_t now = hostNowUs();
    bool stall = false;
    if (nextStallAt < options.stallAtS.size() && now >= options.stallAtS[nextStallAt] * 1e6) {
        nextStallAt++;
        stall = true;
    }
    if (options.stallEveryS > 0) {
        const uint64_t periodUs = static_cast<uint64_t>(options.stallEveryS * 1e6);
        if (nextStallEveryUs == 0) {
            nextStallEveryUs = periodUs;
        }
        if (now >= nextStallEveryUs) {
            nextStallEveryUs = now + periodUs;
            stall = true;
        }
    }
    if (stall) {
        trace("Wire stall", now);
        waitUs(options.stallMs * 1000ull);  // wait_idle: busy until its forced reset frees the bus
    }
    if (!sdaHigh() || !sclHigh()) {
        waitUs(5000);  // "wait until start condition establishes control of the bus": > 4 ms, then 4
        return false;
    }
    return true;
}

size_t nextNackAt = 0;
uint64_t nextNackEveryUs = 0;

/**
 * True when this transfer is the one a glitch hits: no slave acknowledges its
 * address, so Wire's endTransmission returns 2 and requestFrom 0 (WireKinetis).
 */
bool wireNackDue() {
    const uint64_t now = hostNowUs();
    bool nack = false;
    if (nextNackAt < options.nackAtS.size() && now >= options.nackAtS[nextNackAt] * 1e6) {
        nextNackAt++;
        nack = true;
    }
    if (options.nackEveryS > 0) {
        const uint64_t periodUs = static_cast<uint64_t>(options.nackEveryS * 1e6);
        if (nextNackEveryUs == 0) {
            nextNackEveryUs = periodUs;
        }
        if (now >= nextNackEveryUs) {
            nextNackEveryUs = now + periodUs;
            nack = true;
        }
    }
    if (nack) {
        trace("I2C address NACK", now);
    }
    return nack;
}

void usage(const char* message) {
    std::fprintf(stderr, "imu_virtual_teensy: %s\n", message);
    std::exit(2);
}

double number(const std::string& name, const std::string& value) {
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end == nullptr || *end != '\0' || v < 0) {
        usage(("fault '" + name + "' needs a non-negative number, got '" + value + "'").c_str());
    }
    return v;
}

void addFault(const std::string& spec) {
    const size_t eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : spec.substr(eq + 1);
    SimFaults& f = options.faults;
    if (name == "bus-stuck") {
        f.busStuckPulses = value.empty() ? 5 : static_cast<int>(number(name, value));
    } else if (name == "bus-stuck-for") {
        f.busStuckForS = number(name, value);
    } else if (name == "int-silent") {
        f.intSilent = true;
    } else if (name == "who-am-i") {
        char* end = nullptr;
        const long v = std::strtol(value.c_str(), &end, 0);
        if (value.empty() || *end != '\0' || v < 0 || v > 255) {
            usage("fault 'who-am-i' needs a byte, e.g. who-am-i=0x70");
        }
        f.whoAmI = static_cast<uint8_t>(v);
    } else if (name == "no-mag") {
        f.noMag = true;
    } else if (name == "mpu-reset-at") {
        f.mpuResetAtS.push_back(number(name, value));
    } else if (name == "stall-at") {
        options.stallAtS.push_back(number(name, value));
    } else if (name == "stall-every") {
        options.stallEveryS = number(name, value);
    } else if (name == "stall-ms") {
        options.stallMs = static_cast<uint32_t>(number(name, value));
    } else if (name == "nack-at") {
        options.nackAtS.push_back(number(name, value));
    } else if (name == "nack-every") {
        options.nackEveryS = number(name, value);
    } else if (name == "clock-error") {
        f.clockError = number(name, value);
    } else if (!name.empty()) {
        usage(("unknown fault '" + name + "'").c_str());
    }
}

void parseOptions(int argc, char** argv) {
    if (const char* env = std::getenv("IMU_VIRTUAL_TEENSY_FAULTS")) {
        std::string list(env);
        for (char& c : list) {
            c = (c == ',') ? ' ' : c;
        }
        size_t start = 0;
        while (start < list.size()) {
            const size_t end = list.find(' ', start);
            addFault(list.substr(start, end == std::string::npos ? std::string::npos : end - start));
            start = end == std::string::npos ? list.size() : end + 1;
        }
    }
    for (int i = 1; i < argc; i++) {
        const std::string arg = argv[i];
        auto value = [&](const std::string& flag) -> std::string {
            if (arg.size() > flag.size() && arg.compare(0, flag.size() + 1, flag + "=") == 0) {
                return arg.substr(flag.size() + 1);
            }
            if (i + 1 >= argc) {
                usage((flag + " needs a value").c_str());
            }
            return argv[++i];
        };
        if (arg == "--trace") {
            options.trace = true;
        } else if (arg.compare(0, 7, "--fault") == 0) {
            addFault(value("--fault"));
        } else if (arg.compare(0, 6, "--seed") == 0) {
            options.seed = static_cast<uint32_t>(std::strtoul(value("--seed").c_str(), nullptr, 0));
        } else if (arg.compare(0, 13, "--motion-file") == 0) {
            options.motionFile = value("--motion-file");
        } else if (arg.compare(0, 14, "--micros-start") == 0) {
            options.microsStart = static_cast<uint32_t>(std::strtoul(value("--micros-start").c_str(), nullptr, 0));
        } else {
            usage(("unknown option '" + arg + "'").c_str());
        }
    }
}

// ---- commanded motion (--motion-file) ----
off_t motionFileOffset = 0;
std::string motionLine;
uint64_t nextMotionCheckUs = 0;
constexpr uint64_t motionCheckUs = 20000;

/** Runs the lines appended to the motion file since the last look (a file written anew is read from its start). */
void readMotionFile() {
    if (options.motionFile.empty() || sim == nullptr) {
        return;
    }
    const uint64_t now = hostNowUs();
    if (now < nextMotionCheckUs) {
        return;
    }
    nextMotionCheckUs = now + motionCheckUs;
    const int fd = ::open(options.motionFile.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
        return;  // not written yet
    }
    const off_t size = ::lseek(fd, 0, SEEK_END);
    if (size < motionFileOffset) {
        motionFileOffset = 0;
        motionLine.clear();
    }
    char buffer[512];
    ssize_t n = 0;
    while (size > motionFileOffset && (n = ::pread(fd, buffer, sizeof buffer, motionFileOffset)) > 0) {
        motionFileOffset += n;
        for (ssize_t i = 0; i < n; i++) {
            if (buffer[i] != '\n') {
                if (motionLine.size() < 256) {
                    motionLine += buffer[i];
                }
                continue;
            }
            sim->advanceTo(now);
            if (!motionLine.empty() && !sim->motion().command(motionLine.c_str(), static_cast<double>(now) * 1e-6)) {
                std::fprintf(stderr, "imu_virtual_teensy: motion file: cannot run '%s'\n", motionLine.c_str());
            } else if (!motionLine.empty()) {
                trace(("motion: " + motionLine).c_str(), now);
            }
            motionLine.clear();
        }
    }
    ::close(fd);
}

}  // namespace

// ---- the Teensy 3 core API (arm-shim/Arduino.h) ----

extern "C" uint32_t micros(void) {
    if (haveIsrTime) {
        return static_cast<uint32_t>(isrTimeUs) + options.microsStart;
    }
    service();
    return static_cast<uint32_t>(hostNowUs()) + options.microsStart;
}

extern "C" uint32_t millis(void) {
    service();
    return static_cast<uint32_t>((hostNowUs() + options.microsStart) / 1000);
}

extern "C" void delay(uint32_t ms) {
    waitUs(ms * 1000ull);
    pumpStdout();
}

extern "C" void delayMicroseconds(uint32_t us) {
    // The bus clear's 5 µs half periods: too short to sleep; the lines' levels matter, not the time.
    if (us >= 1000) {
        waitUs(us);
    }
}

extern "C" void pinMode(uint8_t pin, uint8_t mode) {
    if (pin < pinCount) {
        modes[pin] = mode;
        pinsChanged();
    }
}

extern "C" void digitalWrite(uint8_t pin, uint8_t value) {
    if (pin < pinCount && (modes[pin] == OUTPUT || modes[pin] == OUTPUT_OPENDRAIN)) {
        latches[pin] = value ? 1 : 0;
        pinsChanged();
    }
}

extern "C" uint8_t digitalRead(uint8_t pin) {
    service();
    if (pin == sdaPin) {
        return sdaHigh() ? HIGH : LOW;
    }
    if (pin == sclPin) {
        return sclHigh() ? HIGH : LOW;
    }
    if (pin < pinCount && (modes[pin] == OUTPUT || modes[pin] == OUTPUT_OPENDRAIN)) {
        return latches[pin];
    }
    return (pin < pinCount && modes[pin] == INPUT_PULLUP) ? HIGH : LOW;
}

extern "C" void attachInterrupt(uint8_t pin, void (*function)(void), int mode) {
    if (pin == intPin && mode == RISING) {
        intHandler = function;
    }
}

extern "C" void imuVirtualDisableIrq(void) { irqEnabled = false; }

extern "C" void imuVirtualEnableIrq(void) {
    irqEnabled = true;
    if (interruptPending) {
        interruptPending = false;
        runIsr(hostNowUs());  // taken now, so the ISR reads micros() now
    }
}

usb_serial_class Serial;

void usb_serial_class::begin(long) {}

int usb_serial_class::available() {
    service();
    pumpStdin();
    return static_cast<int>(rx.size());
}

int usb_serial_class::read() {
    if (rx.empty()) {
        pumpStdin();
    }
    if (rx.empty()) {
        return -1;
    }
    const int c = rx.front();
    rx.pop_front();
    return c;
}

size_t usb_serial_class::write(uint8_t c) { return write(&c, 1); }

size_t usb_serial_class::write(const uint8_t* buffer, size_t size) {
    size_t written = 0;
    while (written < size) {
        if (!allocateTxPacket()) {
            // usb_serial_write: wait up to 70 ms for a free packet, then discard,
            // and after one timeout discard at once until the host reads again.
            if (txPreviousTimeout) {
                return written;
            }
            const uint64_t end = hostNowUs() + usbTxTimeoutUs;
            while (!allocateTxPacket() && hostNowUs() < end) {
                waitUs(200);
            }
            if (!haveTxPacket) {
                txPreviousTimeout = true;
                return written;
            }
        }
        const size_t n = std::min(size - written, usbPacketSize - txPacket.size());
        txPacket.insert(txPacket.end(), buffer + written, buffer + written + n);
        written += n;
        if (txPacket.size() == usbPacketSize) {
            queueTxPacket();
        }
    }
    return written;
}

int usb_serial_class::availableForWrite() {
    if (!allocateTxPacket()) {
        return 0;
    }
    return static_cast<int>(usbPacketSize - txPacket.size());
}

void usb_serial_class::send_now(void) { queueTxPacket(); }

usb_serial_class::operator bool() { return true; }

uint8_t usb_serial_class::dtr(void) { return 1; }

// ---- Wire (arm-shim/Wire.h) ----

namespace {
bool wireOn = false;
uint8_t txAddress = 0;
std::vector<uint8_t> wireTx;
std::vector<uint8_t> wireRx;
size_t wireRxIndex = 0;
}  // namespace

TwoWire Wire;

void TwoWire::begin() {
    wireOn = true;
    modes[sdaPin] = pinModeI2c;
    modes[sclPin] = pinModeI2c;
    pinsChanged();
}

void TwoWire::end() {
    wireOn = false;
    modes[sdaPin] = INPUT_DISABLE;
    modes[sclPin] = INPUT_DISABLE;
    pinsChanged();
}

void TwoWire::setClock(uint32_t) {}

void TwoWire::beginTransmission(uint8_t address) {
    txAddress = address;
    wireTx.clear();
}

void TwoWire::beginTransmission(int address) { beginTransmission(static_cast<uint8_t>(address)); }

uint8_t TwoWire::endTransmission(uint8_t) {
    if (!wireOn || !wireTransferMayProceed()) {
        return 4;
    }
    if (wireNackDue()) {
        return 2;
    }
    return sim->i2cWrite(txAddress, wireTx.data(), wireTx.size());
}

uint8_t TwoWire::endTransmission(void) { return endTransmission(static_cast<uint8_t>(1)); }

uint8_t TwoWire::requestFrom(uint8_t address, uint8_t quantity, uint8_t) {
    wireRx.assign(quantity > BUFFER_LENGTH ? BUFFER_LENGTH : quantity, 0);
    wireRxIndex = 0;
    if (!wireOn || !wireTransferMayProceed() || wireNackDue()) {
        wireRx.clear();
        return 0;
    }
    const size_t n = sim->i2cRead(address, wireRx.data(), wireRx.size());
    wireRx.resize(n);
    return static_cast<uint8_t>(n);
}

uint8_t TwoWire::requestFrom(uint8_t address, uint8_t quantity) {
    return requestFrom(address, quantity, static_cast<uint8_t>(1));
}

uint8_t TwoWire::requestFrom(int address, int quantity, int sendStop) {
    return requestFrom(static_cast<uint8_t>(address), static_cast<uint8_t>(quantity),
                       static_cast<uint8_t>(sendStop ? 1 : 0));
}

uint8_t TwoWire::requestFrom(int address, int quantity) {
    return requestFrom(static_cast<uint8_t>(address), static_cast<uint8_t>(quantity), static_cast<uint8_t>(1));
}

size_t TwoWire::write(uint8_t data) {
    if (wireTx.size() >= BUFFER_LENGTH) {
        return 0;
    }
    wireTx.push_back(data);
    return 1;
}

size_t TwoWire::write(const uint8_t* data, size_t quantity) {
    size_t n = 0;
    while (n < quantity && write(data[n]) == 1) {
        n++;
    }
    return n;
}

int TwoWire::available() { return static_cast<int>(wireRx.size() - wireRxIndex); }

int TwoWire::read() { return wireRxIndex < wireRx.size() ? wireRx[wireRxIndex++] : -1; }

// ---- the board ----

int main(int argc, char** argv) {
    parseOptions(argc, argv);
    std::signal(SIGPIPE, SIG_IGN);
    fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
    fcntl(STDOUT_FILENO, F_SETFL, fcntl(STDOUT_FILENO, F_GETFL) | O_NONBLOCK);
    clock_gettime(CLOCK_MONOTONIC, &startTime);
    static SimMpu9250 chips(options.faults, options.seed);
    sim = &chips;
    trace("power on", 0);
    setup();
    for (;;) {
        service();
        readMotionFile();
        deliverQueuedEdge();
        loop();
        // The real loop spins; here the host sleeps until a host byte arrives
        // or 200 µs pass, so a poll still sees data-ready within a fraction of
        // a 1 kHz period.
        pollfd fds[2] = {{STDIN_FILENO, POLLIN, 0}, {STDOUT_FILENO, POLLOUT, 0}};
        const nfds_t count = txQueue.empty() ? 1 : 2;
        timespec timeout = {0, 200000};
        service();
        if (pendingEdges.empty()) {
            ppoll(fds, count, &timeout, nullptr);
        }
        pumpStdout();
    }
}
