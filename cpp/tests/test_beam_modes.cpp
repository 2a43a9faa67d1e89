// Beam modes (plant/beam_modes.hpp): published roots, the bracketing never missing or repeating a
// root, the tip-mass and hub-inertia limits, orthogonality, and a Hermite-cubic finite-element model
// of the same beam converging from above at the element's rate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common.hpp"
#include "flexarm/plant/beam_modes.hpp"

using namespace flexarm::beam;

namespace {

using flexarm::test::kPi;
const double kInf = std::numeric_limits<double>::infinity();

std::vector<Problem> problem_grid() {
    std::vector<Problem> out;
    for (double mu : {0.0, 0.1, 1.0, 10.0, 1000.0})
        for (double j : {0.0, 0.01, 1.0}) {
            out.push_back({Root::clamped, 0.0, mu, j});
            out.push_back({Root::pinned, 0.0, mu, j});
            for (double iota : {0.01, 0.3, 10.0, 1e4}) out.push_back({Root::hub, iota, mu, j});
        }
    return out;
}

}  // namespace

TEST(BeamModes, ClampedFreeRootsAreThePublishedOnes) {
    // beta_n L of the cantilever: 1 + cos(b) cosh(b) = 0.
    const double published[] = {1.875104068711961, 4.694091132974175, 7.854757438237613, 10.99554073487547};
    const auto r = roots({Root::clamped, 0.0, 0.0, 0.0}, 20);
    ASSERT_EQ(r.size(), 20u);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], published[i], 1e-8) << i;
    const double four_places[] = {1.8751, 4.6941, 7.8548, 10.9955};
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], four_places[i], 5e-5) << i;
    for (int n = 8; n <= 20; ++n) EXPECT_NEAR(r[n - 1], (2 * n - 1) * kPi / 2, 1e-6) << n;  // |error| ~ 2 exp(-beta)
    for (double b : r) EXPECT_NEAR(1.0 / std::cosh(b) + std::cos(b), 0.0, 1e-13);
}

TEST(BeamModes, PinnedFreeRootsSolveTanEqualsTanh) {
    const double published[] = {3.926602312047919, 7.068582745628732, 10.21017612281303, 13.35176877775662};
    const auto r = roots({Root::pinned, 0.0, 0.0, 0.0}, 20);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], published[i], 1e-8) << i;
    for (int n = 8; n <= 20; ++n) EXPECT_NEAR(r[n - 1], (4 * n + 1) * kPi / 4, 1e-6) << n;
    for (double b : r) EXPECT_NEAR(std::tan(b) - std::tanh(b), 0.0, 1e-10);
}

TEST(BeamModes, TheClampedClampedCountMatchesItsRoots) {
    // cos(b) cosh(b) = 1: 4.730040744862704, 7.853204624095838, 10.99560783800167
    const double cc[] = {4.730040744862704, 7.853204624095838, 10.99560783800167};
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(detail::clamped_clamped_count(cc[i] - 1e-9), i);
        EXPECT_EQ(detail::clamped_clamped_count(cc[i] + 1e-9), i + 1);
    }
}

TEST(BeamModes, TwentyRootsAreNeverMissedOrRepeated) {
    for (const Problem& p : problem_grid()) {
        const auto r = roots(p, 20);
        ASSERT_EQ(r.size(), 20u);
        const int n0 = p.zero_modes();
        for (int n = 1; n <= 20; ++n) {
            const double b = r[n - 1];
            if (n > 1) EXPECT_GT(b, r[n - 2] * (1 + 1e-12)) << "repeated root, mu " << p.mass_ratio;
            EXPECT_EQ(count_below(p, b * (1 - 1e-7)), n0 + n - 1) << n;
            EXPECT_EQ(count_below(p, b * (1 + 1e-7)), n0 + n) << n;
        }
        // Independently of the count: every sign change of the bounded determinant on a fine grid
        // below the 20th root holds exactly one returned root, and there are 20 of them.
        int changes = 0;
        const double top = r.back() * (1 + 1e-9), step = 0.01;
        double prev = frequency_function(p, 0.05);
        std::size_t k = 0;
        for (double b = 0.05 + step; b <= top + step; b += step) {
            const double f = frequency_function(p, std::min(b, top));
            if ((f < 0) != (prev < 0)) {
                ++changes;
                while (k < r.size() && r[k] < std::min(b, top) - step) ++k;
                ASSERT_LT(k, r.size());
                EXPECT_GE(r[k], std::min(b, top) - step - 1e-12);
                EXPECT_LE(r[k], std::min(b, top) + 1e-12);
            }
            prev = f;
            if (b >= top) break;
        }
        EXPECT_EQ(changes, 20) << "mu " << p.mass_ratio << " j " << p.inertia_ratio << " iota " << p.hub_ratio;
    }
}

TEST(BeamModes, TipMassLimits) {
    // A small tip mass changes little; a heavy one gives the Rayleigh root beta^4 = 3 / (mu + 33/140)
    // and the remaining roots tend to those of the clamped-pinned beam, tan(b) = tanh(b).
    const auto free_end = roots({Root::clamped, 0.0, 0.0, 0.0}, 3);
    const auto light = roots({Root::clamped, 0.0, 1e-9, 0.0}, 3);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(light[i], free_end[i], 1e-8);
    const double mu = 1e5;
    const auto heavy = roots({Root::clamped, 0.0, mu, 0.0}, 3);
    EXPECT_NEAR(heavy[0], std::pow(3.0 / (mu + 33.0 / 140.0), 0.25), 1e-6 * heavy[0]);
    EXPECT_NEAR(heavy[1], 3.926602312047919, 1e-4);
    EXPECT_NEAR(heavy[2], 7.068582745628732, 1e-4);
    // Roots fall as tip mass or tip inertia grows (Rayleigh).
    double last = kInf;
    for (double m : {0.0, 0.5, 2.0, 8.0}) {
        const double b = roots({Root::clamped, 0.0, m, 0.0}, 1)[0];
        EXPECT_LT(b, last);
        last = b;
    }
    last = kInf;
    for (double j : {0.0, 0.05, 0.5, 5.0}) {
        const double b = roots({Root::clamped, 0.0, 0.0, j}, 2)[1];
        EXPECT_LT(b, last);
        last = b;
    }
}

TEST(BeamModes, HubInertiaLimits) {
    const auto clamped = roots({Root::clamped, 0.0, 0.3, 0.02}, 10);
    const auto pinned = roots({Root::pinned, 0.0, 0.3, 0.02}, 10);
    const auto infinite = roots({Root::hub, kInf, 0.3, 0.02}, 10);
    const auto huge = roots({Root::hub, 1e12, 0.3, 0.02}, 10);
    const auto none = roots({Root::hub, 0.0, 0.3, 0.02}, 10);
    for (int i = 0; i < 10; ++i) {
        EXPECT_EQ(infinite[i], clamped[i]);
        EXPECT_NEAR(huge[i], clamped[i], 1e-8) << i;
        EXPECT_NEAR(none[i], pinned[i], 1e-12) << i;
    }
    // In between, each root lies between its clamped and its pinned value and falls as iota grows.
    double last = kInf;
    for (double iota : {0.001, 0.01, 0.1, 1.0, 10.0, 100.0}) {
        const double b = roots({Root::hub, iota, 0.3, 0.02}, 1)[0];
        EXPECT_GT(b, clamped[0]);
        EXPECT_LT(b, pinned[0]);
        EXPECT_LT(b, last);
        last = b;
    }
}

TEST(BeamModes, ModesAreOrthogonalInMassAndStiffness) {
    for (const Problem& p : {Problem{Root::clamped, 0.0, 0.0, 0.0}, Problem{Root::pinned, 0.0, 0.5, 0.0},
                             Problem{Root::clamped, 0.0, 2.0, 0.1}, Problem{Root::hub, 0.25, 0.3, 0.02}, Problem{Root::hub, 40.0, 0.0, 1.0}}) {
        const auto m = modes(p, 20);
        const double bmax = m.back().beta;
        for (int i = 0; i < 20; ++i)
            for (int j = 0; j <= i; ++j) {
                const double mass = inner(p, m[i], m[j], bmax);
                EXPECT_NEAR(mass, i == j ? 1.0 : 0.0, 1e-10) << i << "," << j;
                const double stiff = integrate([&](double xi) { return m[i](xi, 2) * m[j](xi, 2); }, bmax);
                const double scale = m[i].beta * m[i].beta * m[j].beta * m[j].beta;
                EXPECT_NEAR(stiff / scale, i == j ? 1.0 : 0.0, 1e-10) << i << "," << j;
            }
        if (p.zero_modes() == 1)  // also orthogonal to the rigid rotation W = xi
            for (const Mode& w : m) {
                const auto rigid = [](double xi, int n) { return n == 0 ? xi : (n == 1 ? 1.0 : 0.0); };
                EXPECT_NEAR(inner(p, w, rigid, bmax), 0.0, 1e-10);
            }
    }
}

TEST(BeamModes, FiniteElementsConvergeFromAboveAtTheFourthOrder) {
    // Hermite cubics with a consistent mass are a Rayleigh–Ritz method: every frequency is an upper
    // bound, and eigenvalue errors fall as h^(2(p + 1 - m)) = h^4 (p = 3, m = 2).
    for (const Problem& p : {Problem{Root::clamped, 0.0, 0.0, 0.0}, Problem{Root::pinned, 0.0, 0.0, 0.0},
                             Problem{Root::clamped, 0.0, 1.0, 0.05}, Problem{Root::hub, 0.22, 0.3, 0.0}}) {
        const auto exact = roots(p, 3);
        std::vector<std::vector<double>> err;  // relative eigenvalue errors at 8, 16, 32 elements
        for (int n : {8, 16, 32}) {
            const auto fe = finite_element_roots(p, n, 3);
            std::vector<double> e;
            for (int i = 0; i < 3; ++i) e.push_back((std::pow(fe[i], 4) - std::pow(exact[i], 4)) / std::pow(exact[i], 4));
            err.push_back(e);
        }
        int checked = 0;
        for (int i = 0; i < 3; ++i)
            for (std::size_t k = 0; k < err.size(); ++k) {
                if (err[k][i] < 1e-7) continue;  // the eigen-solver's round-off floor is about 1e-8
                EXPECT_GT(err[k][i], 0.0) << "from above: mode " << i;
                if (k + 1 < err.size() && err[k + 1][i] > 1e-7) {
                    EXPECT_NEAR(std::log2(err[k][i] / err[k + 1][i]), 4.0, 0.25) << "mode " << i << " from " << (8 << k) << " elements";
                    ++checked;
                }
            }
        EXPECT_GE(checked, 3);
        EXPECT_NEAR(finite_element_roots(p, 64, 1)[0], exact[0], 1e-7 * exact[0]);
    }
}

TEST(BeamModes, AssumedModesOnTheHubConvergeFromAboveToTheHubFrequencies) {
    // Clamped modes plus the rigid rotation are admissible for the link on a free hub: the eigen-
    // frequencies of (K, M) are upper bounds on the hub problem's, falling towards them as r grows.
    const LinkGeometry g{0.381, 0.065, 0.1, 0.01, 2e-5, 2.08e-3};
    const auto exact = roots(g.on_hub(), 3);
    double last = kInf;
    for (int r : {1, 2, 4, 8, 12}) {
        const ModalModel m = modal_model(g, r);
        const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.stiffness_matrix(), m.mass_matrix(), Eigen::EigenvaluesOnly);
        const double w1 = std::sqrt(es.eigenvalues()[1]);
        const double w_exact = exact[0] * exact[0] * g.frequency_scale();
        EXPECT_GE(w1, w_exact * (1 - 1e-12));
        EXPECT_LE(w1, last * (1 + 1e-12));
        last = w1;
        if (r == 12) EXPECT_NEAR(w1, w_exact, 1e-3 * w_exact);
    }
}
