/**
 * @file SimMotion.cpp
 * @brief Orientation R = Rz(ψ) · Ry(θ) (body to world), ψ = ψ' t,
 * θ = A sin(2π f t). Body rate ω_b = ψ' · Ry(θ)ᵀ ẑ + θ' ŷ; body vectors
 * v_b = Rᵀ v_w. Commanded moves: q(t) = exp(s(τ) · angle · axis / 2) ⊗ q0
 * with s(τ) = (1 − cos πτ) / 2, τ = (t − t0) / T; ω_w = axis · angle · s'(t).
 */

#include "SimMotion.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace {

constexpr double pi = 3.14159265358979323846;

/** v_b = Ry(θ)ᵀ Rz(ψ)ᵀ v_w. */
void worldToBody(double psi, double theta, const double w[3], double b[3]) {
    // Rz(ψ)ᵀ
    const double x1 = std::cos(psi) * w[0] + std::sin(psi) * w[1];
    const double y1 = -std::sin(psi) * w[0] + std::cos(psi) * w[1];
    const double z1 = w[2];
    // Ry(θ)ᵀ
    b[0] = std::cos(theta) * x1 - std::sin(theta) * z1;
    b[1] = y1;
    b[2] = std::sin(theta) * x1 + std::cos(theta) * z1;
}

void quatMultiply(const double a[4], const double b[4], double out[4]) {
    const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
}

void quatFromAxisAngle(const double axis[3], double angle, double q[4]) {
    const double s = std::sin(angle / 2);
    q[0] = std::cos(angle / 2);
    q[1] = axis[0] * s;
    q[2] = axis[1] * s;
    q[3] = axis[2] * s;
}

/** v' = R(q) v (body to world). */
void rotate(const double q[4], const double v[3], double out[3]) {
    const double p[4] = {0, v[0], v[1], v[2]};
    const double qc[4] = {q[0], -q[1], -q[2], -q[3]};
    double t[4];
    double r[4];
    quatMultiply(q, p, t);
    quatMultiply(t, qc, r);
    out[0] = r[1];
    out[1] = r[2];
    out[2] = r[3];
}

/** v' = R(q)ᵀ v (world to body). */
void rotateInverse(const double q[4], const double v[3], double out[3]) {
    const double qc[4] = {q[0], -q[1], -q[2], -q[3]};
    rotate(qc, v, out);
}

/** Unit body axis of "x", "+y", "-z", …; false when not one. */
bool parseAxis(const char* name, bool signedOnly, double axis[3]) {
    double sign = 1;
    if (name[0] == '+' || name[0] == '-') {
        sign = name[0] == '-' ? -1 : 1;
        name++;
    } else if (signedOnly) {
        return false;
    }
    if (name[0] < 'x' || name[0] > 'z' || name[1] != '\0') {
        return false;
    }
    axis[0] = axis[1] = axis[2] = 0;
    axis[name[0] - 'x'] = sign;
    return true;
}

}  // namespace

SimMotionSample simMotionAt(const SimMotionSettings& s, double t) {
    const double yawRate = s.yawRateDps * pi / 180.0;
    const double amplitude = s.nodAmplitudeDeg * pi / 180.0;
    const double omega = 2.0 * pi * s.nodHz;
    const double psi = yawRate * t;
    const double theta = amplitude * std::sin(omega * t);
    const double thetaRate = amplitude * omega * std::cos(omega * t);

    SimMotionSample m;
    const double up[3] = {0.0, 0.0, 1.0};
    worldToBody(psi, theta, up, m.accG);  // at rest the accelerometer reads -g, i.e. +1 g up
    // ω_b = ψ' Ry(θ)ᵀ ẑ + θ' ŷ
    m.gyrDps[0] = (-std::sin(theta) * yawRate) * 180.0 / pi;
    m.gyrDps[1] = thetaRate * 180.0 / pi;
    m.gyrDps[2] = (std::cos(theta) * yawRate) * 180.0 / pi;
    worldToBody(psi, theta, s.fieldUt, m.magUt);
    return m;
}

void SimMotionControl::orientationAt(double t, double q[4]) const {
    if (!commanded_) {
        // Rz(ψ) · Ry(θ) as a quaternion.
        const double psi = settings_.yawRateDps * pi / 180.0 * t;
        const double theta = settings_.nodAmplitudeDeg * pi / 180.0 * std::sin(2.0 * pi * settings_.nodHz * t);
        const double qz[4] = {std::cos(psi / 2), 0, 0, std::sin(psi / 2)};
        const double qy[4] = {std::cos(theta / 2), 0, std::sin(theta / 2), 0};
        quatMultiply(qz, qy, q);
        return;
    }
    const double tau = duration_ > 0 ? std::fmin(1.0, std::fmax(0.0, (t - t0_) / duration_)) : 1.0;
    double dq[4];
    quatFromAxisAngle(axis_, angle_ * (1.0 - std::cos(pi * tau)) / 2.0, dq);
    quatMultiply(dq, q0_, q);
}

bool SimMotionControl::command(const char* line, double t) {
    char verb[16] = {};
    char axisName[8] = {};
    double a = 0;
    double b = 0;
    const int n = std::sscanf(line, "%15s %7s %lf %lf", verb, axisName, &a, &b);
    double bodyAxis[3];
    double worldAxis[3];
    double angle = 0;
    double seconds = 1;
    double q0[4];
    orientationAt(t, q0);
    if (n >= 2 && std::strcmp(verb, "pose") == 0 && parseAxis(axisName, true, bodyAxis)) {
        if (n >= 3) {
            seconds = a;
        }
        // The smallest rotation taking the axis's world direction d to up (ẑ): about d × ẑ.
        double d[3];
        rotate(q0, bodyAxis, d);
        const double cross[3] = {d[1], -d[0], 0.0};
        const double norm = std::sqrt(cross[0] * cross[0] + cross[1] * cross[1]);
        angle = std::acos(std::fmax(-1.0, std::fmin(1.0, d[2])));
        if (norm > 1e-9) {
            worldAxis[0] = cross[0] / norm;
            worldAxis[1] = cross[1] / norm;
        } else {  // already up, or straight down: turn over about world x
            worldAxis[0] = 1;
            worldAxis[1] = 0;
        }
        worldAxis[2] = 0;
    } else if (n >= 3 && std::strcmp(verb, "turn") == 0 && parseAxis(axisName, false, bodyAxis)) {
        if (n >= 4) {
            seconds = b;
        }
        angle = a * pi / 180.0;
        rotate(q0, bodyAxis, worldAxis);  // a body axis, seen from the world at the start
    } else {
        return false;
    }
    if (!(seconds >= 0) || !std::isfinite(angle)) {
        return false;
    }
    std::memcpy(q0_, q0, sizeof q0_);
    std::memcpy(axis_, worldAxis, sizeof axis_);
    angle_ = angle;
    t0_ = t;
    duration_ = seconds;
    commanded_ = true;
    return true;
}

SimMotionSample SimMotionControl::at(double t) const {
    if (!commanded_) {
        return simMotionAt(settings_, t);
    }
    SimMotionSample m;
    double q[4];
    orientationAt(t, q);
    const double up[3] = {0.0, 0.0, 1.0};
    rotateInverse(q, up, m.accG);
    rotateInverse(q, settings_.fieldUt, m.magUt);
    // ω_w = axis · angle · s'(t), s'(t) = π/(2T) sin(πτ) inside the move.
    double rate = 0;
    if (duration_ > 0 && t > t0_ && t < t0_ + duration_) {
        rate = angle_ * pi / (2.0 * duration_) * std::sin(pi * (t - t0_) / duration_);
    }
    const double wWorld[3] = {axis_[0] * rate, axis_[1] * rate, axis_[2] * rate};
    double wBody[3];
    rotateInverse(q, wWorld, wBody);
    for (int i = 0; i < 3; i++) {
        m.gyrDps[i] = wBody[i] * 180.0 / pi;
    }
    return m;
}
