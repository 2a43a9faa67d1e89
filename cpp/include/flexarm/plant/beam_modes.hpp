// Euler–Bernoulli beam modes (lesson §3): rho A w_tt + EI w_xxxx = 0 on 0 <= x <= L.
// Non-dimensional form: xi = x / L, beta = beta_n L, omega_n = beta^2 sqrt(EI / (rho A L^4)).
//   root (xi = 0): W = 0 and  clamped  W' = 0
//                             pinned   W'' = 0
//                             hub      W'' + iota beta^4 W' = 0    (hub of inertia iota rho A L^3;
//                                                                  iota -> infinity is clamped, 0 pinned)
//   tip  (xi = 1): W'' - j beta^4 W' = 0,  W''' + mu beta^4 W = 0  (tip mass mu rho A L, tip rotary
//                                                                  inertia j rho A L^3; 0, 0 is free)
// Roots: the Wittrick–Williams count of the frequencies below beta brackets each root exactly (none
// missed, none counted twice), then bisection on a bounded frequency determinant refines it.
// Mode shapes are mass-normalised in the inner product the boundary conditions make self-adjoint:
//   <u, v> = int_0^1 u v dxi + mu u(1) v(1) + j u'(1) v'(1) + iota u'(0) v'(0).
// Also: the Hermite-cubic finite-element model of the same beam, and the modal matrices of the
// hub-actuated link built on the clamped (hub-fixed) modes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "../core/linalg.hpp"

namespace flexarm::beam {

/// How the beam is held at xi = 0.
enum class Root { clamped, pinned, hub };

/// A non-dimensional boundary-value problem.
struct Problem {
    Root root{Root::clamped};
    double hub_ratio{0.0};      ///< iota = J_hub / (rho A L^3), Root::hub only; +inf is clamped
    double mass_ratio{0.0};     ///< mu = m_tip / (rho A L)
    double inertia_ratio{0.0};  ///< j = J_tip / (rho A L^3)

    /// The root condition actually in force (a hub of infinite inertia clamps the beam).
    Root effective_root() const { return (root == Root::hub && std::isinf(hub_ratio)) ? Root::clamped : root; }
    /// Rigid-body modes at omega = 0: one when the beam can rotate about its root.
    int zero_modes() const { return effective_root() == Root::clamped ? 0 : 1; }
    /// iota as it enters the inner product (0 unless a finite hub).
    double hub_weight() const { return effective_root() == Root::hub ? hub_ratio : 0.0; }
};

namespace detail {

/// W^(n)(xi) / beta^n of the four bounded basis functions cos(beta xi), sin(beta xi), exp(-beta xi),
/// exp(beta (xi - 1)), for n = 0..3.
inline std::array<double, 4> basis(double beta, double xi, int n) {
    const double c = std::cos(beta * xi), s = std::sin(beta * xi);
    const double e0 = std::exp(-beta * xi), e1 = std::exp(beta * (xi - 1.0));
    const double sign = (n % 2 == 0) ? 1.0 : -1.0;
    switch (n) {
        case 0: return {c, s, e0, e1};
        case 1: return {-s, c, sign * e0, e1};
        case 2: return {-c, -s, sign * e0, e1};
        default: return {s, -c, sign * e0, e1};
    }
}

/// The boundary-condition matrix A(beta) (4 x 4, every entry bounded): A a = 0 for an eigenfunction.
inline Eigen::Matrix4d condition_matrix(const Problem& p, double beta) {
    Eigen::Matrix4d A;
    const auto put = [&](int row, const std::array<double, 4>& v, double w, const std::array<double, 4>& u, double wu) {
        for (int k = 0; k < 4; ++k) A(row, k) = w * v[static_cast<std::size_t>(k)] + wu * u[static_cast<std::size_t>(k)];
    };
    const auto z0 = basis(beta, 0.0, 0), d0 = basis(beta, 0.0, 1), m0 = basis(beta, 0.0, 2);
    const auto z1 = basis(beta, 1.0, 0), d1 = basis(beta, 1.0, 1), m1 = basis(beta, 1.0, 2), v1 = basis(beta, 1.0, 3);
    const double b3 = beta * beta * beta;
    put(0, z0, 1.0, z0, 0.0);
    switch (p.effective_root()) {
        case Root::clamped: put(1, d0, 1.0, d0, 0.0); break;
        case Root::pinned: put(1, m0, 1.0, m0, 0.0); break;
        case Root::hub: {  // (W'' + iota beta^4 W') / (beta^2 (1 + iota beta^3))
            const double w = p.hub_ratio * b3;
            put(1, m0, 1.0 / (1.0 + w), d0, w / (1.0 + w));
            break;
        }
    }
    const double wj = p.inertia_ratio * b3;  // (W'' - j beta^4 W') / (beta^2 (1 + j beta^3))
    put(2, m1, 1.0 / (1.0 + wj), d1, -wj / (1.0 + wj));
    const double wm = p.mass_ratio * beta;  // (W''' + mu beta^4 W) / (beta^3 (1 + mu beta))
    put(3, v1, 1.0 / (1.0 + wm), z1, wm / (1.0 + wm));
    return A;
}

/// Clamped–clamped frequencies below beta of one uniform member (the J_0 of Wittrick–Williams):
/// i - (1 - (-1)^i sgn(1 - cos beta cosh beta)) / 2, i = floor(beta / pi).
inline int clamped_clamped_count(double beta) {
    const int i = static_cast<int>(std::floor(beta / 3.14159265358979323846));
    const double g = 1.0 / std::cosh(beta) - std::cos(beta);  // sgn(1 - cos cosh) for cosh > 0
    const int sgn = g > 0.0 ? 1 : (g < 0.0 ? -1 : 0);
    const int parity = (i % 2 == 0) ? 1 : -1;
    return i - (1 - parity * sgn) / 2;
}

/// Dynamic stiffness of the member at beta (non-dimensional, EI = L = 1), on the end
/// displacements (W(0), W'(0), W(1), W'(1)) with end forces (W'''(0), -W''(0), -W'''(1), W''(1)).
inline Eigen::Matrix4d member_stiffness(double beta) {
    Eigen::Matrix4d D, F;
    const double b = beta, b2 = b * b, b3 = b2 * b;
    const auto z0 = basis(beta, 0.0, 0), d0 = basis(beta, 0.0, 1), m0 = basis(beta, 0.0, 2), v0 = basis(beta, 0.0, 3);
    const auto z1 = basis(beta, 1.0, 0), d1 = basis(beta, 1.0, 1), m1 = basis(beta, 1.0, 2), v1 = basis(beta, 1.0, 3);
    for (int k = 0; k < 4; ++k) {
        const auto K = static_cast<std::size_t>(k);
        D(0, k) = z0[K];
        D(1, k) = b * d0[K];
        D(2, k) = z1[K];
        D(3, k) = b * d1[K];
        F(0, k) = b3 * v0[K];
        F(1, k) = -b2 * m0[K];
        F(2, k) = -b3 * v1[K];
        F(3, k) = b2 * m1[K];
    }
    // K = F D^-1, i.e. K^T = D^-T F^T.
    Eigen::Matrix4d K = linalg::solve(D.transpose(), F.transpose()).transpose();
    return 0.5 * (K + K.transpose());
}

}  // namespace detail

/// Frequencies (rigid-body modes included) strictly below beta: the Wittrick–Williams count
/// J_0(beta) + (negative eigenvalues of the constrained dynamic stiffness with the end inertias).
inline int count_below(const Problem& p, double beta) {
    Eigen::Matrix4d K = detail::member_stiffness(beta);
    const double b4 = beta * beta * beta * beta;
    K(2, 2) -= p.mass_ratio * b4;
    K(3, 3) -= p.inertia_ratio * b4;
    const Root root = p.effective_root();
    if (root == Root::hub) K(1, 1) -= p.hub_ratio * b4;
    const int first = root == Root::clamped ? 2 : 1;  // W(0) = 0 always; W'(0) = 0 when clamped
    const int n = 4 - first;
    const Eigen::MatrixXd Ks = K.bottomRightCorner(n, n);
    const Eigen::VectorXd ev = linalg::symmetric_eigenvalues(Ks);
    int negative = 0;
    for (int i = 0; i < n; ++i)
        if (ev[i] < 0.0) ++negative;
    return detail::clamped_clamped_count(beta) + negative;
}

/// The bounded frequency determinant det A(beta); its zeros in beta > 0 are the roots.
inline double frequency_function(const Problem& p, double beta) { return detail::condition_matrix(p, beta).determinant(); }

/// The first r non-zero roots beta_n L of the frequency equation, increasing.
inline std::vector<double> roots(const Problem& p, int r) {
    if (!(p.mass_ratio >= 0.0) || !(p.inertia_ratio >= 0.0) || !(p.hub_ratio >= 0.0))
        throw std::invalid_argument("beam::roots: ratios must be >= 0");
    std::vector<double> out;
    const int n0 = p.zero_modes();
    // The search steps by 0.5, a length unrelated to pi: the roots and the clamped-clamped poles of
    // the member stiffness lie near multiples of pi / 4, where the count is ill-conditioned.
    const double step = 0.5;
    double lo = 0.5;  // below the first elastic root: halve until the count says so
    while (count_below(p, lo) > n0 && lo > 1e-6) lo *= 0.5;
    for (int n = 1; n <= r; ++n) {
        const int want = n0 + n;  // the n-th elastic root is the smallest beta with count >= want
        double a = lo, b = lo + step;
        while (count_below(p, b) < want) {
            a = b;
            b += step;
        }
        // Bisection on the count until [a, b] holds exactly this one root and the bounded determinant
        // changes sign across it. (Only a and b are trusted, never the count at a pole of the member
        // stiffness, which high roots approach within exp(-beta).)
        int ca = count_below(p, a), cb = count_below(p, b);
        double fa = frequency_function(p, a), fb = frequency_function(p, b);
        for (int it = 0; it < 200 && !(ca == want - 1 && cb == want && (fa < 0.0) != (fb < 0.0)) && b - a > 1e-13 * b; ++it) {
            const double m = 0.5 * (a + b);
            const int cm = count_below(p, m);
            if (cm >= want) {
                b = m;
                cb = cm;
                fb = frequency_function(p, b);
            } else {
                a = m;
                ca = cm;
                fa = frequency_function(p, a);
            }
        }
        // Then bisection on the determinant's sign, to the last bit.
        if ((fa < 0.0) != (fb < 0.0)) {
            for (int it = 0; it < 200 && b - a > 4.0 * std::numeric_limits<double>::epsilon() * b; ++it) {
                const double m = 0.5 * (a + b);
                const double fm = frequency_function(p, m);
                if (fm == 0.0) {
                    a = b = m;
                    break;
                }
                if ((fm < 0.0) == (fa < 0.0)) {
                    a = m;
                    fa = fm;
                } else {
                    b = m;
                }
            }
        }
        const double root = 0.5 * (a + b);
        out.push_back(root);
        lo = root;
    }
    return out;
}

/// Gauss–Legendre nodes and weights on [-1, 1].
inline void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
    x.assign(static_cast<std::size_t>(n), 0.0);
    w.assign(static_cast<std::size_t>(n), 0.0);
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < n; ++i) {
        double z = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = 0.0;
            for (int k = 1; k <= n; ++k) {
                const double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            const double dz = p0 / dp;
            z -= dz;
            if (std::fabs(dz) < 1e-16) break;
        }
        x[static_cast<std::size_t>(i)] = z;
        w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/// One mass-normalised mode W(xi) = sum_k a_k g_k(xi) (non-dimensional).
struct Mode {
    double beta{0.0};
    std::array<double, 4> a{};
    /// d^n W / dxi^n at xi, n = 0..3.
    double operator()(double xi, int n = 0) const {
        const auto g = detail::basis(beta, xi, n);
        double s = 0.0;
        for (std::size_t k = 0; k < 4; ++k) s += a[k] * g[k];
        return s * std::pow(beta, n);
    }
};

/// int_0^1 f(xi) dxi by composite Gauss–Legendre, fine enough for oscillations of wavenumber beta.
template <typename F>
double integrate(F&& f, double beta) {
    static thread_local std::vector<double> x, w;
    if (x.empty()) gauss_legendre(10, x, w);
    const int panels = std::max(8, static_cast<int>(std::ceil(beta)));
    const double h = 1.0 / panels;
    double s = 0.0;
    for (int p = 0; p < panels; ++p)
        for (std::size_t i = 0; i < x.size(); ++i) s += w[i] * f(h * (p + 0.5 * (1.0 + x[i])));
    return 0.5 * h * s;
}

/// <u, v> of the problem (see the file's head).
template <typename U, typename V>
double inner(const Problem& p, const U& u, const V& v, double beta_max) {
    double s = integrate([&](double xi) { return u(xi, 0) * v(xi, 0); }, beta_max);
    s += p.mass_ratio * u(1.0, 0) * v(1.0, 0) + p.inertia_ratio * u(1.0, 1) * v(1.0, 1);
    s += p.hub_weight() * u(0.0, 1) * v(0.0, 1);
    return s;
}

/// The mode of root beta: the null vector of A(beta), scaled to <W, W> = 1 and W'''(0)... sign fixed
/// so that the tip deflection W(1) is positive (or W'(1), should W(1) vanish).
inline Mode mode(const Problem& p, double beta) {
    const Eigen::Vector4d v = linalg::null_vector(detail::condition_matrix(p, beta));
    Mode m;
    m.beta = beta;
    for (int k = 0; k < 4; ++k) m.a[static_cast<std::size_t>(k)] = v[k];
    const double norm = std::sqrt(inner(p, m, m, beta));
    const double tip = std::fabs(m(1.0)) > 1e-8 ? m(1.0) : m(1.0, 1);
    const double scale = (tip < 0.0 ? -1.0 : 1.0) / norm;
    for (auto& a : m.a) a *= scale;
    return m;
}

/// The first r modes.
inline std::vector<Mode> modes(const Problem& p, int r) {
    std::vector<Mode> out;
    for (double b : roots(p, r)) out.push_back(mode(p, b));
    return out;
}

/// Hermite-cubic finite-element model of the same beam (n equal elements, consistent mass, the
/// end inertias lumped at their nodes): the first r non-zero beta L = (lambda)^(1/4), increasing.
inline std::vector<double> finite_element_roots(const Problem& p, int elements, int r) {
    const int n = elements, dofs = 2 * (n + 1);
    const double h = 1.0 / n;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dofs, dofs), M = Eigen::MatrixXd::Zero(dofs, dofs);
    Eigen::Matrix4d ke, me;
    ke << 12, 6 * h, -12, 6 * h, 6 * h, 4 * h * h, -6 * h, 2 * h * h, -12, -6 * h, 12, -6 * h, 6 * h, 2 * h * h, -6 * h, 4 * h * h;
    ke /= h * h * h;
    me << 156, 22 * h, 54, -13 * h, 22 * h, 4 * h * h, 13 * h, -3 * h * h, 54, 13 * h, 156, -22 * h, -13 * h, -3 * h * h, -22 * h,
        4 * h * h;
    me *= h / 420.0;
    for (int e = 0; e < n; ++e) {
        K.block<4, 4>(2 * e, 2 * e) += ke;
        M.block<4, 4>(2 * e, 2 * e) += me;
    }
    M(2 * n, 2 * n) += p.mass_ratio;
    M(2 * n + 1, 2 * n + 1) += p.inertia_ratio;
    const Root root = p.effective_root();
    if (root == Root::hub) M(1, 1) += p.hub_ratio;
    const int first = root == Root::clamped ? 2 : 1;
    const int m = dofs - first;
    const Eigen::VectorXd ev = linalg::generalized_eigenvalues(K.bottomRightCorner(m, m), M.bottomRightCorner(m, m));
    std::vector<double> out;
    const int skip = p.zero_modes();
    for (int i = skip; i < m && static_cast<int>(out.size()) < r; ++i) out.push_back(std::pow(std::max(ev[i], 0.0), 0.25));
    return out;
}

/// Dimensional description of a slender link on a hub.
struct LinkGeometry {
    double length;          ///< L [m]
    double mass;            ///< rho A L [kg]
    double EI;              ///< flexural rigidity [N·m²]
    double tip_mass{0.0};   ///< [kg]
    double tip_inertia{0.0};  ///< about the tip's centre of mass [kg·m²]
    double hub_inertia{0.0};  ///< [kg·m²]

    double rho_A() const { return mass / length; }
    /// sqrt(EI / (rho A L^4)) [1/s]: omega_n = beta_n^2 times this.
    double frequency_scale() const { return std::sqrt(EI / (rho_A() * length * length * length * length)); }
    /// The problem with the hub held still (the hub-fixed, clamped basis of the assumed modes).
    Problem clamped() const {
        return {Root::clamped, 0.0, tip_mass / mass, tip_inertia / (mass * length * length)};
    }
    /// The problem with the hub free to turn (the rotating arm's exact frequencies).
    Problem on_hub() const {
        return {Root::hub, hub_inertia / (mass * length * length), tip_mass / mass, tip_inertia / (mass * length * length)};
    }
    /// Rigid-body inertia about the hub: J_h + rho A L^3 / 3 + m_t L^2 + J_t [kg·m²].
    double rigid_inertia() const { return hub_inertia + mass * length * length / 3.0 + tip_mass * length * length + tip_inertia; }
};

/// The lesson's assumed-modes model of the hub-actuated link on r clamped modes phi_i(x) (mass-
/// normalised: int rho A phi_i phi_j + m_t phi_i(L) phi_j(L) + J_t phi_i'(L) phi_j'(L) = delta_ij):
///   [M_qq  M_qe^T] [q'']   [0    0  ] [q]   [b_h  0  ] [q']   [1]
///   [M_qe  I     ] [e''] + [0  K_eta] [e] + [0  D_eta] [e'] = [0] u
/// M_qq = J_h + rho A L^3/3 + m_t L^2 + J_t, M_qe_i = int rho A x phi_i + m_t L phi_i(L) + J_t phi_i'(L),
/// K_eta = diag(omega_i^2), D_eta = diag(2 zeta omega_i). Outputs: w(L) = sum phi_i(L) eta_i, tip
/// position L q + w(L), root curvature w''(0) = sum phi_i''(0) eta_i.
struct ModalModel {
    int r{0};
    double M_qq{0.0};
    Eigen::VectorXd M_qe;            ///< (r)
    Eigen::VectorXd omega;           ///< clamped natural frequencies (r) [rad/s]
    Eigen::VectorXd beta;            ///< beta_i L (r)
    Eigen::VectorXd phi_tip;         ///< phi_i(L) (r) [1/sqrt(kg)]
    Eigen::VectorXd phi_tip_slope;   ///< phi_i'(L) (r) [1/(m sqrt(kg))]
    Eigen::VectorXd phi_root_curv;   ///< phi_i''(0) (r) [1/(m² sqrt(kg))]
    std::vector<Mode> shapes;        ///< non-dimensional shapes: phi_i(x) = shapes[i](x/L) / sqrt(rho A L)

    /// The full mass matrix [[M_qq, M_qe^T], [M_qe, I]] ((r+1) x (r+1)).
    Eigen::MatrixXd mass_matrix() const {
        Eigen::MatrixXd M = Eigen::MatrixXd::Identity(r + 1, r + 1);
        M(0, 0) = M_qq;
        M.block(1, 0, r, 1) = M_qe;
        M.block(0, 1, 1, r) = M_qe.transpose();
        return M;
    }
    /// diag(0, omega_i^2).
    Eigen::MatrixXd stiffness_matrix() const {
        Eigen::MatrixXd K = Eigen::MatrixXd::Zero(r + 1, r + 1);
        for (int i = 0; i < r; ++i) K(i + 1, i + 1) = omega[i] * omega[i];
        return K;
    }
};

/// (geometry, r) => the assumed-modes model on the first r clamped modes.
inline ModalModel modal_model(const LinkGeometry& g, int r) {
    ModalModel m;
    m.r = r;
    const Problem p = g.clamped();
    m.shapes = modes(p, r);
    const double L = g.length, s = 1.0 / std::sqrt(g.mass);  // phi(x) = W(x/L) s
    m.M_qq = g.rigid_inertia();
    m.M_qe.resize(r);
    m.omega.resize(r);
    m.beta.resize(r);
    m.phi_tip.resize(r);
    m.phi_tip_slope.resize(r);
    m.phi_root_curv.resize(r);
    for (int i = 0; i < r; ++i) {
        const Mode& W = m.shapes[static_cast<std::size_t>(i)];
        m.beta[i] = W.beta;
        m.omega[i] = W.beta * W.beta * g.frequency_scale();
        m.phi_tip[i] = W(1.0) * s;
        m.phi_tip_slope[i] = W(1.0, 1) * s / L;
        m.phi_root_curv[i] = W(0.0, 2) * s / (L * L);
        // int_0^L rho A x phi dx = rho A L^2 s int_0^1 xi W dxi
        const double first_moment = integrate([&](double xi) { return xi * W(xi); }, W.beta);
        m.M_qe[i] = g.rho_A() * L * L * s * first_moment + g.tip_mass * L * m.phi_tip[i] + g.tip_inertia * m.phi_tip_slope[i];
    }
    return m;
}

}  // namespace flexarm::beam
