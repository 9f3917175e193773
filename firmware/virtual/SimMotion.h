/**
 * @file SimMotion.h
 * @brief Plausible head motion for the virtual Teensy: a yaw turn at 30 °/s
 * with a nod (pitch ±20° at 0.2 Hz), seen by a sensor at rest otherwise, so
 * the accelerometer reads gravity, the gyroscope the turn and the
 * magnetometer Earth's field, all in the MPU-9250's body axes.
 * World frame: x east, y north, z up.
 */

#ifndef SIM_MOTION_H
#define SIM_MOTION_H

struct SimMotionSample {
    double accG[3];   ///< specific force, g (reads +1 on z lying flat)
    double gyrDps[3]; ///< angular rate, °/s
    double magUt[3];  ///< field, µT, MPU axes
};

struct SimMotionSettings {
    double yawRateDps;     ///< 30
    double nodAmplitudeDeg;///< 20
    double nodHz;          ///< 0.2
    double fieldUt[3];     ///< world field: (0, 22, -42) µT, a mid-latitude northern field
};

constexpr SimMotionSettings simMotionDefaultSettings = {30.0, 20.0, 0.2, {0.0, 22.0, -42.0}};

/** The motion at t seconds. */
SimMotionSample simMotionAt(const SimMotionSettings& settings, double t);

#endif
