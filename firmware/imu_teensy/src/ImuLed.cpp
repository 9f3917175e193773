/**
 * @file ImuLed.cpp
 * @brief LED patterns as pure functions of state and time (host-tested).
 */

#include "ImuLed.h"

namespace {

constexpr uint32_t cycleMs = 2000;
constexpr uint32_t flashMs = 150;  // a failure-code flash and the gap after it

}  // namespace

bool imuLedOn(const ImuLedState& state, uint32_t nowMs) {
    const uint32_t t = nowMs % cycleMs;
    if (!state.imuOk) {
        // setupCode + 1 flashes, so even code 1 is two flashes and never looks like the stopped blip.
        const uint32_t flashes = static_cast<uint32_t>(state.setupCode) + 1;
        return t < flashes * 2 * flashMs && (t / flashMs) % 2 == 0;
    }
    if (!state.streaming) {
        return t < 50;
    }
    const uint32_t inSecond = t % 1000;
    if (state.intPolling) {
        return inSecond < 100 || (inSecond >= 200 && inSecond < 300);
    }
    return inSecond < 500;
}
