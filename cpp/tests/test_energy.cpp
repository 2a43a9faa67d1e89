// The unforced plant: energy balance, and the elastic frequency of lesson problem 1.
#include <gtest/gtest.h>

#include <cmath>

#include "common.hpp"

namespace {

using flexarm::PlantParameters;
using Aug = std::array<double, 5>;  // q, q', theta, theta', dissipated energy

Aug unforced(const PlantParameters& p, double, const Aug& y) {
    const auto a = flexarm::plant_dynamics<double>(p, y[0], y[1], y[2], y[3], 0.0);
    return {y[1], a.q_ddot, y[3], a.theta_ddot, p.link_damping * y[1] * y[1] + p.motor_damping * y[3] * y[3]};
}

double energy(const PlantParameters& p, const Aug& y) { return flexarm::plant_energy<double>(p, {y[0], y[1], y[2], y[3], 0, 0}); }

TEST(Energy, StoredPlusDissipatedIsConstant) {
    const PlantParameters p{};  // lesson values, damped
    auto f = [&](double t, const Aug& y) { return unforced(p, t, y); };
    Aug y{0.0, 0.3, 0.1, -0.5, 0.0};
    const double e0 = energy(p, y);
    const double dt = 1e-4;
    for (int k = 0; k < 20000; ++k) y = flexarm::rk4_generic(f, k * dt, y, dt);
    const double e1 = energy(p, y);
    EXPECT_LT(e1, 0.5 * e0);  // damping really removed energy
    EXPECT_NEAR(e1 + y[4], e0, 1e-10 * e0);
}

TEST(Energy, ElasticFrequencyOfTheUndampedPair) {
    PlantParameters p{};
    p.link_damping = p.motor_damping = 0.0;
    const double omega_e = flexarm::elastic_frequency(p);
    EXPECT_NEAR(omega_e, std::sqrt(40.0 * (1 / 0.05 + 1 / 0.35)), 1e-12);
    // Zero momentum and an initial deflection excite the elastic mode alone: theta - q oscillates
    // as cos(omega_e t). Measure the period from interpolated zero crossings.
    auto f = [&](double t, const Aug& y) { return unforced(p, t, y); };
    Aug y{-0.05 * p.motor_inertia, 0.0, 0.05 * p.link_inertia, 0.0, 0.0};  // J_l q + J_m theta = 0
    const double dt = 1e-5;
    std::vector<double> crossings;
    double prev = y[2] - y[0];
    for (int k = 0; k < 200000 && crossings.size() < 9; ++k) {
        y = flexarm::rk4_generic(f, k * dt, y, dt);
        const double d = y[2] - y[0];
        if ((prev < 0) != (d < 0)) crossings.push_back((k + prev / (prev - d)) * dt);
        prev = d;
    }
    ASSERT_EQ(crossings.size(), 9u);
    const double period = (crossings[8] - crossings[0]) / 4.0;
    EXPECT_NEAR(period, 2 * M_PI / omega_e, 1e-7);
    EXPECT_NEAR(energy(p, y), 0.5 * p.stiffness * std::pow(0.05 * (p.link_inertia + p.motor_inertia), 2), 1e-12);
}

}  // namespace
