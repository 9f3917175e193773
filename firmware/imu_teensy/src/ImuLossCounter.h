/**
 * @file ImuLossCounter.h
 * @brief Counts the samples the MPU produced between two data-ready events
 * that were seen, from their time difference and the sample period. The
 * MPU-9250 keeps only the newest sample in its data registers and has no
 * counter of missed data-ready events (docs/protocol.md "Losses on the device"),
 * so time is the only record of what was missed.
 */

#ifndef IMU_LOSS_COUNTER_H
#define IMU_LOSS_COUNTER_H

#include <stdint.h>

class ImuLossCounter {
public:
    /** Forgets the previous event (a new rate): the next event counts no loss. */
    void restart(uint16_t rateHz);

    /**
     * Restarts as if an event had come at tUs: for the moment data-ready is
     * enabled (set-up) or streaming starts, after which the first sample comes
     * within one period, so a longer wait is counted as loss.
     */
    void restartAt(uint16_t rateHz, uint32_t tUs);

    /** A data-ready edge at tUs (micros(), wraps): returns how many samples were missed before it. */
    uint32_t onEvent(uint32_t tUs);

    /**
     * A sample found by polling INT_STATUS at tUs. A poll is always late, by up
     * to a loop pass, never early, so the samples' real times are tracked as a
     * grid of periods (its phase pulled to the earliest lateness seen) and the
     * missed count is the grid points passed, minus one: exact while a poll is
     * less than a period late, where rounding Δt would miscount beyond half a period.
     */
    uint32_t onPolledEvent(uint32_t tUs);

    /** The sample period as measured in micros(), 1/16 µs units. */
    uint32_t periodQ4() const { return static_cast<uint32_t>(periodQ16_ >> 12); }

private:
    // 1/65536 µs units: fine enough that the learned period's rounding error
    // stays far below a period over thousands of periods.
    uint64_t nominalQ16_ = 1000ull << 16;
    uint64_t periodQ16_ = 1000ull << 16;
    void learnPeriod(uint64_t dtQ16);

    uint32_t lastUs_ = 0;       // the previous event (edges), or the grid point of the previous sample (polls)
    uint32_t gridFracQ16_ = 0;  // sub-µs part of the grid point
    uint32_t minLatenessUs_ = UINT32_MAX;
    uint8_t latenessCount_ = 0;
    bool haveLast_ = false;
};

#endif
