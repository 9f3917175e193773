/**
 * @file test_bus_clear.cpp
 * @brief imuBusClear on FakeI2cBus's pins, the loss counter and the LED patterns.
 */

#include "FakeI2cBus.h"
#include "ImuBusClear.h"
#include "ImuLed.h"
#include "ImuLossCounter.h"
#include "ImuTest.h"

TEST(bus_clear_leaves_an_idle_bus_alone) {
    FakeI2cBus bus;
    const ImuBusClearResult r = imuBusClear(bus);
    CHECK(r.status == ImuBusClearStatus::idle);
    CHECK_EQ(r.pulses, 0);
    CHECK_EQ(bus.sclPulses, 0);
    CHECK_EQ(bus.stopConditions, 0);
}

TEST(bus_clear_clocks_until_sda_is_free_then_sends_stop) {
    FakeI2cBus bus;
    bus.sdaHeldPulses = 4;  // the slave was reset 4 bits before the end of a byte
    const ImuBusClearResult r = imuBusClear(bus);
    CHECK(r.status == ImuBusClearStatus::freed);
    CHECK_EQ(r.pulses, 4);
    CHECK_EQ(bus.sclPulses, 5);  // 4 clock pulses and the SCL rise of the STOP
    CHECK_EQ(bus.stopConditions, 1);
    CHECK(bus.readSda() && bus.readScl());
    CHECK(bus.nowUs < 200u);  // 5 µs half periods: ~100 µs in all
}

TEST(bus_clear_gives_up_after_nine_pulses) {
    FakeI2cBus bus;
    bus.sdaHeldPulses = -1;
    const ImuBusClearResult r = imuBusClear(bus);
    CHECK(r.status == ImuBusClearStatus::sdaStuck);
    CHECK_EQ(r.pulses, 9);
    CHECK_EQ(bus.sclPulses, 9);
    CHECK_EQ(bus.stopConditions, 0);
}

TEST(bus_clear_reports_scl_held_low_within_its_wait) {
    FakeI2cBus bus;
    bus.sclHeldLow = true;
    const ImuBusClearResult r = imuBusClear(bus);
    CHECK(r.status == ImuBusClearStatus::sclStuck);
    CHECK(bus.nowUs >= 1000u && bus.nowUs < 1100u);  // bounded by sclWaitUs
}

TEST(loss_counter_counts_missed_periods_from_time) {
    ImuLossCounter loss;
    loss.restartAt(1000, 0);
    CHECK_EQ(loss.onEvent(1000), 0u);
    CHECK_EQ(loss.onEvent(2000), 0u);
    CHECK_EQ(loss.onEvent(18000), 15u);   // a 16 ms stall: 15 samples never read
    CHECK_EQ(loss.onEvent(18400), 0u);    // an early (jittered) event is not a loss
    CHECK_EQ(loss.onEvent(19000), 0u);
    CHECK_EQ(loss.onEvent(20600), 1u);    // 1.6 periods rounds to 2: one lost
}

TEST(loss_counter_learns_a_slow_mpu_clock) {
    // The MPU's clock runs 1 % slow: 1010 µs per sample. Without learning, a
    // 200-period gap would read as 202.
    ImuLossCounter loss;
    loss.restart(1000);
    uint32_t t = 0;
    for (int i = 0; i < 2000; i++) {
        CHECK_EQ(loss.onEvent(t), 0u);
        t += 1010;
    }
    CHECK(loss.periodQ4() > 1008 * 16 && loss.periodQ4() < 1012 * 16);
    t += 199 * 1010;
    CHECK_EQ(loss.onEvent(t), 199u);
}

TEST(loss_counter_handles_micros_wrap_and_restart) {
    ImuLossCounter loss;
    loss.restartAt(500, 0xFFFFF000u);
    CHECK_EQ(loss.onEvent(0xFFFFF000u + 2000u), 0u);
    CHECK_EQ(loss.onEvent(0xFFFFF000u + 10000u), 3u);  // across 2^32
    loss.restart(100);
    CHECK_EQ(loss.onEvent(5), 0u);  // no reference after a rate change
    CHECK_EQ(loss.onEvent(20005), 1u);
}

TEST(loss_counter_counts_polled_samples_on_their_grid) {
    // Samples every 1000 µs; each poll sees one up to 900 µs late (a slow loop
    // pass). Rounding Δt would count phantom losses; the grid does not.
    ImuLossCounter loss;
    loss.restartAt(1000, 0);
    const uint32_t late[12] = {100, 800, 50, 900, 10, 700, 300, 850, 20, 600, 400, 880};
    uint32_t lost = 0;
    for (uint32_t i = 0; i < 12; i++) {
        lost += loss.onPolledEvent((i + 1) * 1000 + late[i]);
    }
    CHECK_EQ(lost, 0u);
    // Three samples are never polled (a stall): exactly three lost, even with a late poll.
    CHECK_EQ(loss.onPolledEvent(16000 + 850), 3u);  // 13, 14 and 15 ms never polled
    CHECK_EQ(loss.onPolledEvent(17000 + 5), 0u);
}

TEST(loss_counter_polled_grid_follows_a_slow_clock) {
    ImuLossCounter loss;
    loss.restart(1000);
    uint32_t t = 0;
    uint32_t lost = 0;
    for (uint32_t i = 0; i < 5000; i++) {
        t += 1010;  // 1 % slow MPU clock
        lost += loss.onPolledEvent(t + (i * 7919u) % 600);  // lateness 0..599 µs
    }
    CHECK_EQ(lost, 0u);
}

namespace {

/** On-time (ms) of the LED over one 2 s cycle, and how many separate flashes. */
struct Pattern {
    int onMs;
    int flashes;
};

Pattern pattern(const ImuLedState& s) {
    Pattern p = {0, 0};
    bool was = false;
    for (uint32_t ms = 0; ms < 2000; ms++) {
        const bool on = imuLedOn(s, ms);
        p.onMs += on ? 1 : 0;
        p.flashes += (on && !was) ? 1 : 0;
        was = on;
    }
    return p;
}

}  // namespace

TEST(led_patterns_are_distinct_per_state) {
    const Pattern streaming = pattern({true, true, false, 0});
    const Pattern polling = pattern({true, true, true, 0});
    const Pattern stopped = pattern({true, false, false, 0});
    CHECK(streaming.flashes == 2 && streaming.onMs == 1000);  // 1 Hz, even
    CHECK(polling.flashes == 4 && polling.onMs == 400);       // two short flashes a second
    CHECK(stopped.flashes == 1 && stopped.onMs == 50);        // a blip every 2 s
    for (uint8_t code = 0; code <= 4; code++) {
        const Pattern failing = pattern({false, true, false, code});
        CHECK_EQ(failing.flashes, code + 1);
        CHECK_EQ(failing.onMs, (code + 1) * 150);
    }
}
