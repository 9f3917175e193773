/**
 * @file ImuLed.h
 * @brief The status LED's patterns (firmware/README.md "LED"): one pattern per
 * state, each repeating every 2 s, so a user can tell the states apart without
 * a host.
 */

#ifndef IMU_LED_H
#define IMU_LED_H

#include <stdint.h>

/** What the LED shows; values of setupCode are the info frame's SETUP field. */
struct ImuLedState {
    bool imuOk;         ///< set-up done: accel and gyro stream
    bool streaming;     ///< START (not STOP)
    bool intPolling;    ///< no INT edge: polling INT_STATUS
    uint8_t setupCode;  ///< 0 done, 1 bus stuck, 2 no MPU, 3 wrong chip, 4 set-up error
};

/**
 * Whether the LED is on at nowMs:
 * streaming 1 Hz even blink; streaming by polling two short flashes a second;
 * stopped a 50 ms blip every 2 s; set-up failing setupCode + 1 fast flashes every 2 s.
 */
bool imuLedOn(const ImuLedState& state, uint32_t nowMs);

#endif
