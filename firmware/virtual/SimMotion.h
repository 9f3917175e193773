/**
 * @file SimMotion.h
 * @brief Plausible head motion for the virtual Teensy: a yaw turn at 30 °/s
 * with a nod (pitch ±20° at 0.2 Hz), seen by a sensor at rest otherwise, so
 * the accelerometer reads gravity, the gyroscope the turn and the
 * magnetometer Earth's field, all in the MPU-9250's body axes.
 * World frame: x east, y north, z up.
 *
 * SimMotionControl replaces that motion, once told to, by commanded moves
 * (the board's --motion-file, for tests that need a user to hold the board
 * still in a pose or turn it, as `imu-bridge doctor` asks):
 *   pose AXIS [SECONDS]           tip the board until body AXIS (+x -x +y -y +z -z)
 *                                 points up, by the smallest rotation, then hold still
 *   turn AXIS DEGREES [SECONDS]   rotate about body AXIS (x y z) by DEGREES
 *                                 (right-handed, signed), then hold still
 * A move takes SECONDS (default 1) with a smooth (1 − cos) profile, so the
 * rate starts and ends at zero like a hand's; the sensor turns about itself
 * (no linear acceleration).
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

/** The default motion until the first command, then commanded moves (see the file header). */
class SimMotionControl {
public:
    explicit SimMotionControl(const SimMotionSettings& settings) : settings_(settings) {}

    /** Runs one command line from time t s (not before the last `at`); false when malformed. */
    bool command(const char* line, double t);

    /** The motion at t seconds. */
    SimMotionSample at(double t) const;

private:
    /** Orientation (body to world, [w x y z]) at t. */
    void orientationAt(double t, double q[4]) const;

    SimMotionSettings settings_;
    bool commanded_ = false;
    double q0_[4] = {1, 0, 0, 0};   ///< orientation where the current move starts
    double axis_[3] = {0, 0, 1};    ///< its rotation axis, world frame
    double angle_ = 0;              ///< its angle, rad
    double t0_ = 0;                 ///< its start, s
    double duration_ = 1;           ///< its length, s
};

#endif
