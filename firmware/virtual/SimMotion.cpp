/**
 * @file SimMotion.cpp
 * @brief Orientation R = Rz(ψ) · Ry(θ) (body to world), ψ = ψ' t,
 * θ = A sin(2π f t). Body rate ω_b = ψ' · Ry(θ)ᵀ ẑ + θ' ŷ; body vectors
 * v_b = Rᵀ v_w.
 */

#include "SimMotion.h"

#include <cmath>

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
