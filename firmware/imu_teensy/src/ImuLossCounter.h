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

    /** A data-ready event at tUs (micros(), wraps): returns how many samples were missed before it. */
    uint32_t onEvent(uint32_t tUs);

    /** The sample period as measured in micros(), 1/16 µs units. */
    uint32_t periodQ4() const { return static_cast<uint32_t>(periodQ16_ >> 12); }

private:
    // 1/65536 µs units: fine enough that the learned period's rounding error
    // stays far below a period over thousands of periods.
    uint64_t nominalQ16_ = 1000ull << 16;
    uint64_t periodQ16_ = 1000ull << 16;
    uint32_t lastUs_ = 0;
    bool haveLast_ = false;
};

#endif
