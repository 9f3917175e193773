/**
 * @file ImuStreamer.cpp
 * @brief Sample/info/ack scheduling, set-up retries, the data-ready watchdog
 * and the configuration read-back. Control frames (info, ack, log) wait in a
 * FIFO and go out before any later sample, so the host always sees the info
 * frame describing a configuration change before samples taken with it; while
 * that FIFO is not empty, samples are dropped and counted as overruns.
 */

#include "ImuStreamer.h"

#include <string.h>

#include "ImuText.h"

constexpr size_t ImuStreamer::queueCapacity;

namespace {

/** Ack detail bit: the command was valid but its register write failed (see i2c_errors in the info frame). */
constexpr uint8_t ackDetailBusError = 0x01;

constexpr uint8_t intStatusRawDataRdy = 0x01;  // INT_STATUS bit 0 (RM Register 58)

// A seq gap of 32768 or more would look like a step backwards (a device reset)
// to the host; longer losses still count in full in `overruns`.
constexpr uint32_t maxSeqGap = 32767;

ImuSetupCode setupCodeOf(ImuSetupResult result) {
    switch (result) {
        case ImuSetupResult::busStuck: return ImuSetupCode::busStuck;
        case ImuSetupResult::mpuNotResponding: return ImuSetupCode::noMpu;
        case ImuSetupResult::mpuWrongWhoAmI: return ImuSetupCode::wrongChip;
        case ImuSetupResult::badSettings:
        case ImuSetupResult::mpuSetupFailed: return ImuSetupCode::setupError;
        case ImuSetupResult::ok:
        case ImuSetupResult::mpu6500:
        case ImuSetupResult::magNotResponding:
        case ImuSetupResult::magWrongWia:
        case ImuSetupResult::magSetupFailed: return ImuSetupCode::done;
    }
    return ImuSetupCode::setupError;
}

}  // namespace

ImuStreamer::ImuStreamer(ImuMpu9250& imu, ImuOutput& output, const ImuStreamerSettings& settings)
    : imu_(imu), output_(output), settings_(settings), decoder_(rxBuffer_, sizeof rxBuffer_) {}

void ImuStreamer::begin(uint32_t nowUs) {
    polling_ = !settings_.dataReadyInterrupt;
    uint8_t* slot = reserveSlot();
    if (slot != nullptr) {
        slot[0] = 0x00;
        commitSlot(1);
    }
    imu_.setup(settings_.imu);
    setupTries_ = 0;
    attemptSetup();
    lastInfoUs_ = nowUs;
}

ImuLedState ImuStreamer::ledState() const {
    return {imu_.imuOk(), streaming_, polling_, static_cast<uint8_t>(setupCode_)};
}

void ImuStreamer::attemptSetup() {
    // begin() has run the first set-up already; every later call is a retry.
    if (setupTries_ > 0) {
        const ImuSettings settings = imu_.settings();
        imu_.setup(settings);
    }
    const uint32_t nowUs = imu_.micros();
    char text[imuStreamerLogTextMax + 1];
    if (imu_.describeBusClear(text, sizeof text)) {
        queueLog(ImuLogLevel::warning, text);
    }
    if (imu_.imuOk()) {
        if (setupTries_ > 0) {
            ImuTextWriter out(text, sizeof text);
            out << "setup OK after ";
            out.decimal(setupTries_ + 1);
            out << " tries";
            queueLog(ImuLogLevel::info, text);
        }
        queueSetupLog();  // warnings: MPU-6500, no magnetometer
        setupCode_ = ImuSetupCode::done;
        setupTries_ = 0;
        silentLooks_ = 0;
        busErrors_ = 0;
        loss_.restartAt(imu_.settings().rateHz, nowUs);
        lastEventUs_ = nowUs;
        lastDataUs_ = nowUs;
        lastCheckUs_ = nowUs;
    } else {
        setupCode_ = setupCodeOf(imu_.setupResult());
        setupTries_++;
        const uint32_t shift = setupTries_ - 1 < 8 ? setupTries_ - 1 : 8;
        uint32_t pauseMs = settings_.setupRetryFirstMs << shift;
        if (pauseMs > settings_.setupRetryMaxMs) {
            pauseMs = settings_.setupRetryMaxMs;
        }
        nextSetupUs_ = nowUs + pauseMs * 1000;
        ImuLogLevel level;
        imu_.describeSetup(text, sizeof text, &level);
        const size_t reasonLength = strlen(text);
        ImuTextWriter out(text + reasonLength, sizeof text - reasonLength);
        out << " (try ";
        out.decimal(setupTries_);
        out << ")";
        queueLog(ImuLogLevel::error, text);
    }
    queueInfo();
}

void ImuStreamer::onDataReady(uint32_t tUs) {
    if (!polling_) {
        handleDataReady(tUs, false);
    }
}

void ImuStreamer::handleDataReady(uint32_t tUs, bool polled) {
    if (!imu_.imuOk()) {
        return;
    }
    lastEventUs_ = tUs;
    lastDataUs_ = tUs;
    silentLooks_ = 0;
    dataWithoutEdge_ = 0;
    const uint32_t lost = polled ? loss_.onPolledEvent(tUs) : loss_.onEvent(tUs);
    if (!streaming_) {
        return;
    }
    if (lost > 0) {
        seq_ = static_cast<uint16_t>(seq_ + (lost > maxSeqGap ? maxSeqGap : lost));
        overruns_ += lost;
        overrunPending_ = true;
    }
    ImuSample sample;
    sample.flags = 0;
    const bool accelGyroOk = imu_.readAccelGyro(acc_, gyr_);
    if (!accelGyroOk) {
        sample.flags |= imuSampleFlagI2cError;
    }
    switch (imu_.readMag(mag_)) {
        case ImuMagStatus::newData:
            sample.flags |= imuSampleFlagMagNew;
            magOverflow_ = false;
            break;
        case ImuMagStatus::overflow:
            sample.flags |= imuSampleFlagMagNew;
            magOverflow_ = true;
            break;
        case ImuMagStatus::busError:
            sample.flags |= imuSampleFlagI2cError;
            break;
        case ImuMagStatus::absent:
        case ImuMagStatus::notReady:
            break;
    }
    if (magOverflow_) {
        sample.flags |= imuSampleFlagMagOverflow;
    }
    if (overrunPending_) {
        sample.flags |= imuSampleFlagOverrun;
    }
    sample.seq = seq_++;  // counts every sample produced, sent or not
    sample.tUs = tUs;
    for (int i = 0; i < 3; i++) {
        sample.acc[i] = acc_[i];
        sample.gyr[i] = gyr_[i];
        sample.mag[i] = mag_[i];
    }

    uint8_t wire[imuSampleWireLength];
    const size_t length = imuFrameEncodeSample(sample, wire, sizeof wire);
    flushQueue();
    if (queueCount_ == 0 && output_.availableForWrite() >= length) {
        output_.write(wire, length);
        overrunPending_ = false;
    } else {
        overruns_++;
        overrunPending_ = true;
    }
    noteTransfer(accelGyroOk);  // last: it may start set-up over
}

void ImuStreamer::receive(uint8_t byte) {
    if (decoder_.feed(byte) == ImuCobsFeedResult::frame) {
        handleCommand(decoder_.data(), decoder_.length());
    }
}

void ImuStreamer::poll(uint32_t nowUs) {
    flushQueue();
    if (!imu_.imuOk()) {
        if (static_cast<int32_t>(nowUs - nextSetupUs_) >= 0) {
            attemptSetup();
        }
    } else {
        uint32_t tUs;
        if (polling_ && imu_.pollDataReady(&tUs)) {
            handleDataReady(tUs, true);
        }
        const uint32_t periodUs = 1000000u / imu_.settings().rateHz;
        const uint32_t watchdogUs = settings_.watchdogPeriods * periodUs + settings_.watchdogSlackUs;
        // Signed: an event stamped after nowUs was read (a poll, an interrupt) is not silence.
        if (static_cast<int32_t>(nowUs - lastEventUs_) > static_cast<int32_t>(watchdogUs)) {
            onSilence(nowUs);
        } else if (static_cast<uint32_t>(nowUs - lastCheckUs_) >= settings_.configCheckPeriodUs) {
            lastCheckUs_ = nowUs;
            verifyConfig();
        }
    }
    if (static_cast<uint32_t>(nowUs - lastInfoUs_) >= settings_.infoPeriodUs && queueInfo()) {
        lastInfoUs_ = nowUs;
    }
}

void ImuStreamer::onSilence(uint32_t nowUs) {
    const uint32_t silentMs = static_cast<uint32_t>(nowUs - lastDataUs_) / 1000;
    lastEventUs_ = nowUs;  // the next look comes one watchdog period later
    uint8_t status = 0;
    const bool ok = imu_.readIntStatus(&status);
    noteTransfer(ok);
    if (!ok || !imu_.imuOk()) {
        return;
    }
    if (status & intStatusRawDataRdy) {
        // The chip has data but no edge came. Once is not proof: a loop that
        // stalled inside a transfer has the edge waiting in the ISR's flag and
        // hands it over next pass. A second look without an edge in between is.
        silentLooks_ = 0;
        if (polling_ || ++dataWithoutEdge_ < 2) {
            return;
        }
        polling_ = true;
        char text[imuStreamerLogTextMax + 1];
        ImuTextWriter out(text, sizeof text);
        out << "no INT edge for ";
        out.decimal(silentMs);
        out << " ms: polling INT_STATUS";
        queueLog(ImuLogLevel::warning, text);
        queueInfo();
        handleDataReady(imu_.micros(), true);
        return;
    }
    dataWithoutEdge_ = 0;
    // No data at all: has the MPU lost its configuration (a reset), or stopped?
    lastCheckUs_ = nowUs;
    verifyConfig();
    if (imu_.imuOk() && ++silentLooks_ >= 3) {
        queueLog(ImuLogLevel::error, "no data-ready with a good config: set-up again");
        restartSetup();
    }
}

void ImuStreamer::verifyConfig() {
    const ImuConfigCheck check = imu_.checkConfig();
    noteTransfer(check.status != ImuConfigCheck::busError);
    if (check.status != ImuConfigCheck::mismatch) {
        return;
    }
    silentLooks_ = 0;
    char text[imuStreamerLogTextMax + 1];
    ImuTextWriter out(text, sizeof text);
    out << (check.address == ImuMpu9250::magAddress ? "AK8963" : "MPU");
    out << " config lost (reg ";
    out.hex(check.reg);
    out << " = ";
    out.hex(check.value);
    if (imu_.reapplyConfig()) {
        configRestores_++;
        out << "): re-applied";
        queueLog(ImuLogLevel::warning, text);
        queueInfo();
        return;
    }
    out << "): set-up again";
    queueLog(ImuLogLevel::error, text);
    restartSetup();
}

void ImuStreamer::noteTransfer(bool ok) {
    if (ok) {
        busErrors_ = 0;
        return;
    }
    // A bus that fails on every transfer (a slave stuck mid-byte) needs the bus clear of a new set-up.
    if (++busErrors_ >= settings_.busErrorLimit) {
        busErrors_ = 0;
        queueLog(ImuLogLevel::error, "I2C failing: set-up again");
        restartSetup();
    }
}

void ImuStreamer::restartSetup() {
    const ImuSettings settings = imu_.settings();  // setup() overwrites it
    imu_.setup(settings);
    setupTries_ = 0;
    attemptSetup();
}

void ImuStreamer::handleCommand(const uint8_t* packet, size_t length) {
    ImuCommand command;
    switch (imuFrameDecodeCommand(packet, length, &command)) {
        case ImuCommandDecodeResult::ignored:
            return;
        case ImuCommandDecodeResult::unknownCommand:
            queueAck(packet[0], ImuAckStatus::unknownCommand, 0);
            return;
        case ImuCommandDecodeResult::badLength:
            queueAck(packet[0], ImuAckStatus::badLength, 0);
            return;
        case ImuCommandDecodeResult::ok:
            break;
    }

    // imuFrameDecodeCommand returns ok only for these five types.
    ImuConfigResult result = ImuConfigResult::ok;
    switch (command.type) {
        case imuFrameTypeRequestInfo:
            // A host that connected after start-up missed the log frames: repeat what still holds.
            queueStateLogs();
            break;
        case imuFrameTypeStart:
            if (!streaming_) {
                loss_.restartAt(imu_.settings().rateHz, imu_.micros());  // the stopped time is not a loss
            }
            streaming_ = true;
            break;
        case imuFrameTypeStop:
            streaming_ = false;
            break;
        case imuFrameTypeSetRate:
            result = imu_.setRate(command.rateHz);
            if (result == ImuConfigResult::ok) {
                // Unprimed: the first sample at the new rate may come up to an old period later.
                loss_.restart(imu_.settings().rateHz);
            }
            break;
        case imuFrameTypeSetRanges:
            result = imu_.setRanges(command.gyroFsDps, command.accelFsG);
            break;
    }
    if (result == ImuConfigResult::badArgument) {
        queueAck(command.type, ImuAckStatus::badArgument, 0);
        return;
    }
    queueAck(command.type, ImuAckStatus::ok, result == ImuConfigResult::busError ? ackDetailBusError : 0);
    queueInfo();
}

uint8_t* ImuStreamer::reserveSlot() {
    if (queueCount_ == queueCapacity) {
        return nullptr;
    }
    return queue_[(queueHead_ + queueCount_) % queueCapacity].data;
}

void ImuStreamer::commitSlot(size_t length) {
    if (length == 0) {
        return;
    }
    queue_[(queueHead_ + queueCount_) % queueCapacity].length = length;
    queueCount_++;
    flushQueue();
}

bool ImuStreamer::queueInfo() {
    uint8_t* slot = reserveSlot();
    if (slot == nullptr) {
        return false;
    }
    const ImuSettings& s = imu_.settings();
    ImuInfo info;
    info.protocol = imuProtocolVersion;
    for (int i = 0; i < 3; i++) {
        info.fw[i] = imuFirmwareVersion[i];
        info.asa[i] = imu_.asa()[i];
    }
    info.whoAmI = imu_.whoAmI();
    info.magWia = imu_.magWia();
    info.status = static_cast<uint8_t>((streaming_ ? imuInfoStatusStreaming : 0) |
                                       (imu_.imuOk() ? imuInfoStatusImuOk : 0) |
                                       (imu_.magPresent() ? imuInfoStatusMagPresent | imuInfoStatusMag16Bit : 0) |
                                       (polling_ ? imuInfoStatusIntPolling : 0) |
                                       static_cast<uint8_t>(setupCode_) << imuInfoStatusSetupShift);
    info.gyroFsDps = s.gyroFsDps;
    info.accelFsG = s.accelFsG;
    info.dlpfCfg = s.dlpfCfg;
    info.rateHz = s.rateHz;
    info.magRateHz = imu_.magPresent() ? 100 : 0;
    info.overruns = overruns_;
    info.i2cErrors = imu_.i2cErrors();
    commitSlot(imuFrameEncodeInfo(info, slot, imuFrameMaxWire));
    return true;
}

void ImuStreamer::queueAck(uint8_t command, ImuAckStatus status, uint8_t detail) {
    uint8_t* slot = reserveSlot();
    if (slot != nullptr) {
        commitSlot(imuFrameEncodeAck(command, status, detail, slot, imuFrameMaxWire));
    }
}

void ImuStreamer::queueLog(ImuLogLevel level, const char* text) {
    uint8_t* slot = reserveSlot();
    if (slot != nullptr) {
        commitSlot(imuFrameEncodeLog(level, text, imuStreamerLogTextMax, slot, imuFrameMaxWire));
    }
}

void ImuStreamer::queueStateLogs() {
    char text[imuStreamerLogTextMax + 1];
    if (imu_.describeBusClear(text, sizeof text)) {
        queueLog(ImuLogLevel::warning, text);
    }
    queueSetupLog();
    if (polling_ && settings_.dataReadyInterrupt) {
        queueLog(ImuLogLevel::warning, "no INT edge: polling INT_STATUS");
    }
    if (configRestores_ > 0) {
        ImuTextWriter out(text, sizeof text);
        out << "MPU config re-applied ";
        out.decimal(configRestores_);
        out << (configRestores_ == 1 ? " time" : " times");
        queueLog(ImuLogLevel::warning, text);
    }
}

void ImuStreamer::queueSetupLog() {
    char text[imuStreamerLogTextMax + 1];
    ImuLogLevel level;
    if (imu_.describeSetup(text, sizeof text, &level)) {
        queueLog(level, text);
    }
}

void ImuStreamer::flushQueue() {
    while (queueCount_ > 0) {
        const Slot& slot = queue_[queueHead_];
        if (output_.availableForWrite() < slot.length) {
            return;
        }
        output_.write(slot.data, slot.length);
        queueHead_ = (queueHead_ + 1) % queueCapacity;
        queueCount_--;
    }
}
