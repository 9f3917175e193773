/**
 * @file ImuStreamer.cpp
 * @brief Sample/info/ack scheduling. Control frames (info, ack, log) wait in a
 * FIFO and go out before any later sample, so the host always sees the info
 * frame describing a configuration change before samples taken with it; while
 * that FIFO is not empty, samples are dropped and counted as overruns.
 */

#include "ImuStreamer.h"

constexpr size_t ImuStreamer::queueCapacity;

namespace {

/** Ack detail bit: the command was valid but its register write failed (see i2c_errors in the info frame). */
constexpr uint8_t ackDetailBusError = 0x01;

}  // namespace

ImuStreamer::ImuStreamer(ImuMpu9250& imu, ImuOutput& output, const ImuStreamerSettings& settings)
    : imu_(imu), output_(output), settings_(settings), decoder_(rxBuffer_, sizeof rxBuffer_) {}

void ImuStreamer::begin(uint32_t nowUs) {
    imu_.setup(settings_.imu);
    uint8_t* slot = reserveSlot();
    if (slot != nullptr) {
        slot[0] = 0x00;
        commitSlot(1);
    }
    queueSetupLog();
    queueInfo();
    lastInfoUs_ = nowUs;
}

void ImuStreamer::onDataReady(uint32_t tUs) {
    if (!streaming_ || !imu_.imuOk()) {
        return;
    }
    ImuSample sample;
    sample.flags = 0;
    if (!imu_.readAccelGyro(acc_, gyr_)) {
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
}

void ImuStreamer::receive(uint8_t byte) {
    if (decoder_.feed(byte) == ImuCobsFeedResult::frame) {
        handleCommand(decoder_.data(), decoder_.length());
    }
}

void ImuStreamer::poll(uint32_t nowUs) {
    flushQueue();
    if (static_cast<uint32_t>(nowUs - lastInfoUs_) >= settings_.infoPeriodUs && queueInfo()) {
        lastInfoUs_ = nowUs;
    }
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
            // Repeat a set-up failure for a host that connected after start-up.
            queueSetupLog();
            break;
        case imuFrameTypeStart:
            streaming_ = true;
            break;
        case imuFrameTypeStop:
            streaming_ = false;
            break;
        case imuFrameTypeSetRate:
            result = imu_.setRate(command.rateHz);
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
                                       (imu_.magPresent() ? imuInfoStatusMagPresent | imuInfoStatusMag16Bit : 0));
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

void ImuStreamer::queueSetupLog() {
    char text[imuStreamerLogTextMax + 1];
    ImuLogLevel level;
    uint8_t* slot = reserveSlot();
    if (slot != nullptr && imu_.describeSetup(text, sizeof text, &level)) {
        commitSlot(imuFrameEncodeLog(level, text, imuStreamerLogTextMax, slot, imuFrameMaxWire));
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
