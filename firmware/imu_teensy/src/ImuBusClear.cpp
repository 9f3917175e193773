/**
 * @file ImuBusClear.cpp
 * @brief Bus clear: up to nine SCL pulses while SDA is low, then a STOP.
 */

#include "ImuBusClear.h"

namespace {

/** Releases SCL and waits (bounded) for it to go high; false if a slave keeps it low. */
bool releaseScl(ImuBusPins& pins, const ImuBusClearSettings& s) {
    pins.setScl(true);
    for (uint32_t waited = 0; !pins.readScl(); waited += s.halfPeriodUs) {
        if (waited >= s.sclWaitUs) {
            return false;
        }
        pins.delayUs(s.halfPeriodUs);
    }
    pins.delayUs(s.halfPeriodUs);
    return true;
}

}  // namespace

ImuBusClearResult imuBusClear(ImuBusPins& pins, const ImuBusClearSettings& settings) {
    ImuBusClearResult result = {ImuBusClearStatus::idle, 0};
    pins.setSda(true);
    if (!releaseScl(pins, settings)) {
        result.status = ImuBusClearStatus::sclStuck;
        return result;
    }
    if (pins.readSda()) {
        return result;
    }
    while (!pins.readSda()) {
        if (result.pulses == settings.maxPulses) {
            result.status = ImuBusClearStatus::sdaStuck;
            return result;
        }
        pins.setScl(false);
        pins.delayUs(settings.halfPeriodUs);
        result.pulses++;
        if (!releaseScl(pins, settings)) {
            result.status = ImuBusClearStatus::sclStuck;
            return result;
        }
    }
    // STOP: SDA rises while SCL is high. SCL goes low first so that pulling SDA
    // low is not itself taken as a START.
    pins.setScl(false);
    pins.delayUs(settings.halfPeriodUs);
    pins.setSda(false);
    pins.delayUs(settings.halfPeriodUs);
    if (!releaseScl(pins, settings)) {
        result.status = ImuBusClearStatus::sclStuck;
        return result;
    }
    pins.setSda(true);
    pins.delayUs(settings.halfPeriodUs);
    result.status = ImuBusClearStatus::freed;
    return result;
}
