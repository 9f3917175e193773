/**
 * @file ImuLossCounter.cpp
 * @brief missed = round(Δt / T) − 1, with T learned from single-period gaps.
 */

#include "ImuLossCounter.h"

namespace {

// The MPU's gyro-driven clock is within ±1 % over temperature (MPU-9250 PS
// §4.15); the learned period may not leave ±3 % of nominal, so a run of odd
// gaps (polling jitter) cannot talk it into a wrong rate.
constexpr uint32_t periodToleranceDivisor = 33;
// Exponential average over ~64 single-period gaps: slow enough to ignore
// jitter, fast enough to follow the clock's temperature drift.
constexpr int32_t periodAverageShift = 6;
// Polls per phase correction of the grid: the earliest lateness among them is taken as zero.
constexpr uint8_t latenessWindow = 16;

}  // namespace

void ImuLossCounter::restart(uint16_t rateHz) {
    nominalQ16_ = (1000000ull << 16) / (rateHz > 0 ? rateHz : 1000);
    periodQ16_ = nominalQ16_;
    haveLast_ = false;
    gridFracQ16_ = 0;
    minLatenessUs_ = UINT32_MAX;
    latenessCount_ = 0;
}

void ImuLossCounter::restartAt(uint16_t rateHz, uint32_t tUs) {
    restart(rateHz);
    haveLast_ = true;
    lastUs_ = tUs;
}

uint32_t ImuLossCounter::onEvent(uint32_t tUs) {
    // An event stamped before the reference (an interrupt taken just before
    // set-up ended) is no loss; it becomes the reference.
    if (!haveLast_ || static_cast<int32_t>(tUs - lastUs_) < 0) {
        haveLast_ = true;
        lastUs_ = tUs;
        return 0;
    }
    const uint64_t dtQ16 = static_cast<uint64_t>(static_cast<uint32_t>(tUs - lastUs_)) << 16;
    lastUs_ = tUs;
    gridFracQ16_ = 0;
    learnPeriod(dtQ16);
    const uint64_t periods = (dtQ16 + periodQ16_ / 2) / periodQ16_;
    if (periods <= 1) {
        return 0;
    }
    return periods - 1 > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(periods - 1);
}

uint32_t ImuLossCounter::onPolledEvent(uint32_t tUs) {
    // The period is not learned from polls: their lateness (up to a loop pass)
    // would make it noisy, and a period a few percent short moves the grid
    // early and counts phantom losses. It stays what the edges taught, or nominal.
    if (!haveLast_ || static_cast<int32_t>(tUs - lastUs_) < 0) {
        haveLast_ = true;
        lastUs_ = tUs;
        gridFracQ16_ = 0;
        return 0;
    }
    const int64_t sinceGridQ16 =
        (static_cast<int64_t>(static_cast<uint32_t>(tUs - lastUs_)) << 16) - static_cast<int64_t>(gridFracQ16_);
    uint64_t periods = sinceGridQ16 > 0 ? static_cast<uint64_t>(sinceGridQ16) / periodQ16_ : 0;
    if (periods == 0) {
        // A new sample less than a period after the grid point of the previous
        // one: that grid point was late (set by a late poll). This sample,
        // less late, is the new reference.
        lastUs_ = tUs;
        gridFracQ16_ = 0;
        return 0;
    }
    // Advance the grid by whole periods, keep the sub-µs part.
    const uint64_t advanceQ16 = periods * periodQ16_ + gridFracQ16_;
    lastUs_ += static_cast<uint32_t>(advanceQ16 >> 16);
    gridFracQ16_ = static_cast<uint32_t>(advanceQ16 & 0xFFFF);
    const uint32_t latenessUs = tUs - lastUs_;
    if (latenessUs < minLatenessUs_) {
        minLatenessUs_ = latenessUs;
    }
    if (++latenessCount_ == latenessWindow) {
        lastUs_ += minLatenessUs_;  // the earliest poll of the window was (nearly) on time
        minLatenessUs_ = UINT32_MAX;
        latenessCount_ = 0;
    }
    return periods - 1 > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(periods - 1);
}

void ImuLossCounter::learnPeriod(uint64_t dtQ16) {
    const uint64_t periods = (dtQ16 + periodQ16_ / 2) / periodQ16_;
    if (periods == 1) {
        const int64_t error = static_cast<int64_t>(dtQ16) - static_cast<int64_t>(periodQ16_);
        int64_t next = static_cast<int64_t>(periodQ16_) + error / (1 << periodAverageShift);
        const int64_t nominal = static_cast<int64_t>(nominalQ16_);
        const int64_t tolerance = nominal / periodToleranceDivisor;
        if (next > nominal + tolerance) {
            next = nominal + tolerance;
        } else if (next < nominal - tolerance) {
            next = nominal - tolerance;
        }
        periodQ16_ = static_cast<uint64_t>(next);
    }
}
