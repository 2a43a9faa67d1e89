// The flexible link's filters (docs/flexible_link.md, "Notch and low-pass prefilter"): continuous-time
// linear filters whose states the loop integrates by RK4 with the plant, at the plant's step.
//   Notch on the hub torque command: N(s) = (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2),
//     realised as z1' = z2, z2' = u - w^2 z1 - 2 zeta_p w z2, y = u + 2 (zeta_z - zeta_p) w z2.
//   Butterworth low-pass of order n (1 to 4) and -3 dB frequency w_c on the reference:
//     H(s) = 1 / B_n(s / w_c), B_n(p) = prod_k (p - p_k), p_k = exp(i pi (2k + n - 1) / (2n)), k = 1..n,
//     in the phase variables x_k = y^(k-1): y^(n) = w_c^n (r - sum_j a_j y^(j) / w_c^j) (a_j of B_n).
// Both have unit DC gain. The controller needs y, y' and y'' of the filtered reference; those of order
// below n are states, the others follow from the state and the input (and r' for n = 1).
#pragma once

#include <complex>
#include <vector>

namespace flexarm {

/// The notch's model; inactive when w = 0 (link.notch = none).
struct NotchFilter {
    double w{0.0}, zeta_z{0.0}, zeta_p{0.5};
    bool active() const { return w > 0.0; }
    /// Output for state (z1, z2) and input u.
    double output(const double* z, double u) const { return active() ? u + 2.0 * (zeta_z - zeta_p) * w * z[1] : u; }
    /// State derivative for state z and input u.
    void derivative(const double* z, double u, double* zd) const {
        zd[0] = z[1];
        zd[1] = u - w * w * z[0] - 2.0 * zeta_p * w * z[1];
    }
    /// N(i omega) from the realisation: 1 + 2 (zeta_z - zeta_p) w (i omega) / (w^2 - omega^2 + 2 i zeta_p w omega).
    std::complex<double> response(double omega) const {
        const std::complex<double> s(0.0, omega);
        return 1.0 + 2.0 * (zeta_z - zeta_p) * w * s / (s * s + 2.0 * zeta_p * w * s + w * w);
    }
    /// The state at rest under a constant input u: z1 = u / w^2, z2 = 0.
    void rest(double u, double* z) const {
        z[0] = u / (w * w);
        z[1] = 0.0;
    }
};

/// Coefficients a_0..a_{n-1} of the monic normalised Butterworth polynomial B_n(p) = p^n + ... + a_0.
inline std::vector<double> butterworth_coefficients(int n) {
    const double pi = 3.14159265358979323846;
    std::vector<std::complex<double>> c{1.0};  // c[j] = coefficient of p^j
    for (int k = 1; k <= n; ++k) {
        const std::complex<double> pk = std::polar(1.0, pi * (2.0 * k + n - 1.0) / (2.0 * n));
        std::vector<std::complex<double>> next(c.size() + 1, 0.0);
        for (std::size_t j = 0; j < c.size(); ++j) {
            next[j + 1] += c[j];
            next[j] -= pk * c[j];
        }
        c.swap(next);
    }
    std::vector<double> a(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) a[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j)].real();
    return a;
}

/// The reference prefilter's model; inactive when n = 0.
struct Prefilter {
    int n{0};
    double wc{0.0};
    std::vector<double> a;  ///< B_n's a_j, j < n
    Prefilter() = default;
    Prefilter(int order, double cutoff) : n(order), wc(cutoff), a(butterworth_coefficients(order)) {}
    bool active() const { return n > 0; }
    /// y^(n) for state x (x[k] = y^(k)) and input r.
    double top(const double* x, double r) const {
        double acc = r, wj = 1.0;
        for (int j = 0; j < n; ++j) {
            acc -= a[static_cast<std::size_t>(j)] * x[j] / wj;
            wj *= wc;
        }
        return wj * acc;  // wj = wc^n
    }
    void derivative(const double* x, double r, double* xd) const {
        for (int k = 0; k + 1 < n; ++k) xd[k] = x[k + 1];
        xd[n - 1] = top(x, r);
    }
    /// (y, y', y'') of the filtered reference for state x, input r and its rate r_dot.
    void outputs(const double* x, double r, double r_dot, double* y) const {
        y[0] = x[0];
        const double t = top(x, r);
        if (n == 1) {
            y[1] = t;
            y[2] = wc * (r_dot - t);  // (wc (r - y))' = wc (r' - y')
        } else {
            y[1] = x[1];
            y[2] = n == 2 ? t : x[2];
        }
    }
    /// H(i omega) = 1 / B_n(i omega / wc).
    std::complex<double> response(double omega) const {
        const std::complex<double> p(0.0, omega / wc);
        std::complex<double> b = 1.0;  // Horner on p^n + a_{n-1} p^{n-1} + ... + a_0
        for (int j = n - 1; j >= 0; --j) b = b * p + a[static_cast<std::size_t>(j)];
        return 1.0 / b;
    }
};

}  // namespace flexarm
