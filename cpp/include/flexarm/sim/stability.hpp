// Step-size stability of continuous control: the closed loop linearised at the initial point with
// the estimates frozen, and each eigenvalue's lambda dt against the RK4 stability region
// |1 + z + z²/2 + z³/6 + z⁴/24| <= 1. The rule dt <= 2 pi / (20 omega_e) only makes the step resolve
// the elastic mode; a stiff motor servo (k_pm = 2000, k_dm = 60: lambda ≈ -1167) can still leave the
// region at an accepted dt, and the run then blows up.
#pragma once

#include <cmath>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "../core/error.hpp"
#include "../core/linalg.hpp"
#include "closed_loop.hpp"

namespace flexarm {

/// |R(z)| of classical RK4.
inline double rk4_amplification(std::complex<double> z) {
    return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
}

/// Eigenvalues of the loop linearised in the plant state at (t = 0, x0), estimates frozen [1/s], under
/// a law (sim/closed_loop.hpp; the lesson's by default).
template <typename Law = TwoLoopLaw>
inline Eigen::Vector4cd linearised_eigenvalues(const LoopModel& L) {
    const LoopSignals S(L);
    const Law law{L};
    const ReferenceSample r = reference(L.reference, 0.0);
    JointLoopState<Law> x0;
    x0 << L.initial.template head<4>(), law.initial();
    Eigen::Matrix4d A;
    for (int j = 0; j < 4; ++j) {
        const double h = 1e-6 * (1.0 + std::fabs(L.initial[j]));
        JointLoopState<Law> xp = x0, xm = x0, fp, fm;
        xp[j] += h;
        xm[j] -= h;
        joint_derivative(L, S, law, 0.0, r, xp, fp);
        joint_derivative(L, S, law, 0.0, r, xm, fm);
        A.col(j) = (fp.template head<4>() - fm.template head<4>()) / (2.0 * h);
    }
    return linalg::eigenvalues(A);
}

/// Largest dt whose every lambda dt lies in the RK4 region (bisection on each eigenvalue) [s].
inline double largest_stable_step(const Eigen::Vector4cd& eig) {
    double best = 1e9;
    for (int i = 0; i < eig.size(); ++i) {
        const std::complex<double> l = eig[i];
        if (l.real() >= 0.0) continue;  // neutral or unstable modes are not the step's doing
        double lo = 0.0, hi = 10.0 / std::abs(l);
        for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            (rk4_amplification(l * mid) <= 1.0 ? lo : hi) = mid;
        }
        best = std::min(best, lo);
    }
    return best;
}

/// (loop) => a warning when continuous control's dt leaves the RK4 region at the initial point.
template <typename Law = TwoLoopLaw>
inline std::vector<std::pair<std::string, std::string>> step_stability_warnings(const LoopModel& L) {
    std::vector<std::pair<std::string, std::string>> out;
    if (L.sampled()) return out;
    const auto eig = linearised_eigenvalues<Law>(L);
    const double h = largest_stable_step(eig);
    if (L.dt > h) {
        double fastest = 0.0;
        for (int i = 0; i < 4; ++i) fastest = std::max(fastest, std::abs(eig[i]));
        out.emplace_back("sim.dt", "lies outside RK4's stability region for the loop linearised at t = 0 (fastest eigenvalue |lambda| = " +
                                       detail::show(fastest) + " 1/s): the largest stable step is " + detail::show(h) +
                                       " s (got " + detail::show(L.dt) + ")");
    }
    return out;
}

}  // namespace flexarm
