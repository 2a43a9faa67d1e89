// Error-controlled integration (sim.integrator = "dopri5"; spec/SEMANTICS.md "Integration"): the
// embedded Dormand–Prince 5(4) pair with its 4th-order dense output and Hairer's step-size control
// (E. Hairer, S. P. Nørsett, G. Wanner, Solving Ordinary Differential Equations I, II.4 and II.6;
// the code DOPRI5): the error norm sqrt(mean((err_i / sc_i)^2)), sc_i = atol + rtol max(|y0_i|, |y1_i|),
// safety 0.9, the new step within [0.2, 10] times the old one with Lund's stabilisation (beta = 0.04),
// no growth right after a rejection, first-same-as-last. The runner (sim/runner.hpp) drives it: the
// output grid t_k = k dt comes from the dense output, a controller sample or t_N ends a step.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flexarm {

/// What a run integrates with (from the scenario's sim.integrator, sim.rtol, sim.atol).
struct IntegratorSettings {
    bool adaptive{false};  ///< false: the classical RK4 at dt ("rk4"); true: dopri5 below
    double rtol{1e-6};
    double atol{1e-9};
};

/// The step-size history of an error-controlled run (summary "integration" figures).
struct IntegrationFigures {
    long long accepted{0}, rejected{0};
    double min_step{0.0}, max_step{0.0}, median_step{0.0};  ///< over the accepted steps [s]
    long long evaluations{0};  ///< derivative evaluations, those of the output grid's signals included
};

/// Dormand–Prince 5(4) for an Eigen vector state X (fixed or dynamic size). Workspace allocated once.
template <typename X>
class Dopri5 {
public:
    /// (settings, the run's t_final, a state of the right size) => an integrator; start() sets (t0, x0).
    Dopri5(const IntegratorSettings& s, double t_final, const X& like) : s_(s), t_final_(t_final), floor_(1e-12 * t_final) {
        for (X* v : {&x_, &y1_, &k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &ys_, &r1_, &r2_, &r3_, &r4_, &r5_}) v->setZero(like.size());
        steps_.reserve(1024);
    }

    /// Restarts at (t, x): the derivative there is evaluated afresh (a held command changed, say).
    void start(double t, const X& x) {
        t_ = t;
        x_ = x;
        fsal_ = false;
    }
    /// The state at the end of the last accepted step was changed (a projection): re-evaluate.
    void state_changed() { fsal_ = false; }
    double t() const { return t_; }
    const X& x() const { return x_; }
    X& x() { return x_; }
    double t_old() const { return t_old_; }
    /// Why step() failed (empty while it has not).
    const std::string& failure() const { return failure_; }

    /// One accepted step from (t, x) towards t_end (never past it; a step that would end within 1 %
    /// of t_end ends on it exactly). f(t, x, xdot). False when the step size fell below the floor
    /// 1e-12 t_final (failure() says so).
    template <typename F>
    bool step(F&& f, double t_end) {
        if (!fsal_) {
            f(t_, x_, k1_);
            ++evals_;
            fsal_ = true;
            if (h_ <= 0.0) h_ = initial_step(f, t_end);
        }
        bool rejected_last = false;
        for (;;) {
            double h = std::min(h_, t_end - t_);
            const bool to_end = t_ + 1.01 * h >= t_end;
            if (to_end) h = t_end - t_;
            if (!(h >= floor_) || t_ + h == t_) {
                failure_ = "the step size fell below 1e-12 t_final = " + show(floor_) + " s at t = " + show(t_) + " s";
                return false;
            }
            const double err = attempt(f, h);
            if (err <= 1.0) {  // accepted
                const double fac11 = std::pow(err, 0.2 - 0.04 * 0.75);
                double fac = fac11 / std::pow(facold_, 0.04);
                fac = std::max(1.0 / 10.0, std::min(1.0 / 0.2, fac / 0.9));
                double hnew = h / fac;
                if (rejected_last) hnew = std::min(hnew, h);
                facold_ = std::max(err, 1e-4);
                dense(h);
                t_old_ = t_;
                h_old_ = h;
                // a step shortened to end on t_end keeps the proposal of the unshortened one
                h_ = to_end && h < h_ ? std::max(hnew, h_) : hnew;
                t_ = to_end ? t_end : t_ + h;
                x_.swap(y1_);
                k1_.swap(k7_);
                ++accepted_;
                steps_.push_back(h);
                return true;
            }
            // rejected (a non-finite error too)
            ++rejected_;
            rejected_last = true;
            const double fac11 = std::isfinite(err) ? std::pow(err, 0.2 - 0.04 * 0.75) : 10.0;
            h_ = h / std::min(1.0 / 0.2, fac11 / 0.9);
        }
    }

    /// (t in [t_old, t]) => the 4th-order dense output of the last accepted step there.
    void interpolate(double t, X& out) const {
        const double th = (t - t_old_) / h_old_, th1 = 1.0 - th;
        out = r1_ + th * (r2_ + th1 * (r3_ + th * (r4_ + th1 * r5_)));
    }

    /// Counts derivative evaluations made outside the integrator (the output grid's signals).
    void count_evaluations(long long n) { evals_ += n; }

    IntegrationFigures figures() const {
        IntegrationFigures f;
        f.accepted = accepted_;
        f.rejected = rejected_;
        f.evaluations = evals_;
        if (!steps_.empty()) {
            std::vector<double> s = steps_;
            const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
            std::nth_element(s.begin(), mid, s.end());
            f.median_step = *mid;
            if (s.size() % 2 == 0) f.median_step = 0.5 * (f.median_step + *std::max_element(s.begin(), mid));
            f.min_step = *std::min_element(s.begin(), s.end());
            f.max_step = *std::max_element(s.begin(), s.end());
        }
        return f;
    }

private:
    static std::string show(double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.6g", v);
        return b;
    }
    double scale(double a, double b) const { return s_.atol + s_.rtol * std::max(std::fabs(a), std::fabs(b)); }

    /// Hairer's starting step (hinit): one extra evaluation.
    template <typename F>
    double initial_step(F&& f, double t_end) {
        const auto n = static_cast<double>(x_.size());
        double d0 = 0.0, d1 = 0.0;
        for (Eigen::Index i = 0; i < x_.size(); ++i) {
            const double sk = scale(x_[i], x_[i]);
            d0 += (x_[i] / sk) * (x_[i] / sk);
            d1 += (k1_[i] / sk) * (k1_[i] / sk);
        }
        d0 = std::sqrt(d0 / n);
        d1 = std::sqrt(d1 / n);
        const double span = std::max(t_end - t_, 1e-300);
        double h = (d0 <= 1e-10 || d1 <= 1e-10) ? 1e-6 * span : 0.01 * d0 / d1;
        h = std::min(h, span);
        ys_ = x_ + h * k1_;
        f(t_ + h, ys_, k2_);
        ++evals_;
        double d2 = 0.0;
        for (Eigen::Index i = 0; i < x_.size(); ++i) {
            const double v = (k2_[i] - k1_[i]) / scale(x_[i], x_[i]);
            d2 += v * v;
        }
        d2 = std::sqrt(d2 / n) / h;
        const double dm = std::max(d1, d2);
        const double h1 = dm <= 1e-15 ? std::max(1e-6 * span, h * 1e-3) : std::pow(0.01 / dm, 0.2);
        return std::min({100.0 * h, h1, span});
    }

    /// One trial step of size h from (t, x), k1 given: y1, k7 = f(t + h, y1) and the error norm.
    template <typename F>
    double attempt(F&& f, double h) {
        constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
        constexpr double a21 = 1.0 / 5;
        constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
        constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
        constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
        constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176, a65 = -5103.0 / 18656;
        constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784, a76 = 11.0 / 84;
        constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
        const double t = t_;
        ys_ = x_ + h * a21 * k1_;
        f(t + c2 * h, ys_, k2_);
        ys_ = x_ + h * (a31 * k1_ + a32 * k2_);
        f(t + c3 * h, ys_, k3_);
        ys_ = x_ + h * (a41 * k1_ + a42 * k2_ + a43 * k3_);
        f(t + c4 * h, ys_, k4_);
        ys_ = x_ + h * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
        f(t + c5 * h, ys_, k5_);
        ys_ = x_ + h * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
        f(t + h, ys_, k6_);
        y1_ = x_ + h * (a71 * k1_ + a73 * k3_ + a74 * k4_ + a75 * k5_ + a76 * k6_);
        f(t + h, y1_, k7_);
        evals_ += 6;
        ys_ = h * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);
        double sum = 0.0;
        for (Eigen::Index i = 0; i < x_.size(); ++i) {
            const double v = ys_[i] / scale(x_[i], y1_[i]);
            sum += v * v;
        }
        const double err = std::sqrt(sum / static_cast<double>(x_.size()));
        return std::isfinite(err) ? err : std::numeric_limits<double>::infinity();
    }

    /// The dense-output coefficients of the step just accepted (before x, k1 move on).
    void dense(double h) {
        constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799, d4 = -10690763975.0 / 1880347072,
                         d5 = 701980252875.0 / 199316789632, d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;
        r1_ = x_;
        r2_ = y1_ - x_;
        r3_ = h * k1_ - r2_;
        r4_ = r2_ - h * k7_ - r3_;
        r5_ = h * (d1 * k1_ + d3 * k3_ + d4 * k4_ + d5 * k5_ + d6 * k6_ + d7 * k7_);
    }

    IntegratorSettings s_;
    double t_final_, floor_;
    X x_, y1_, k1_, k2_, k3_, k4_, k5_, k6_, k7_, ys_, r1_, r2_, r3_, r4_, r5_;
    double t_{0.0}, t_old_{0.0}, h_old_{1.0}, h_{0.0}, facold_{1e-4};
    bool fsal_{false};
    long long accepted_{0}, rejected_{0}, evals_{0};
    std::vector<double> steps_;
    std::string failure_;
};

}  // namespace flexarm
