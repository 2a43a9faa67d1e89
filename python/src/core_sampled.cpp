// flexarm._core's one-joint loop driven from Python: derivative, rk4_step and SampledRun (a
// controller of your own, one sample at a time). A translation unit of its own, so that the core's
// parts compile side by side.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core_numpy.hpp"
#include "flexarm/flexarm.hpp"
#include "scenario_dict.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using flexarm_python::result_to_python;
using flexarm_python::to_numpy;
using flexarm_python::to_scenario;

namespace {

std::vector<double> derivative(const nb::dict& d, double t, const std::vector<double>& x) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const flexarm::LoopModel L(sc);
    const flexarm::LoopSignals S(L);
    flexarm::LoopModel::State X, Xd;
    for (int i = 0; i < 6; ++i) X[i] = x[static_cast<std::size_t>(i)];
    flexarm::with_joint_law(L, [&](const auto& law) {  // the lesson's law, or controller.kind's (control/registry.hpp)
        if constexpr (std::decay_t<decltype(law)>::nx == 2) flexarm::joint_derivative(L, S, law, t, flexarm::reference(sc.reference, t), X, Xd);
    });
    return {Xd.data(), Xd.data() + 6};
}

std::vector<double> step(const nb::dict& d, double t, const std::vector<double>& x, double dt) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const flexarm::LoopModel L(sc);
    const flexarm::LoopSignals S(L);
    using X = flexarm::LoopModel::State;
    X x0, next;
    for (int i = 0; i < 6; ++i) x0[i] = x[static_cast<std::size_t>(i)];
    const auto r0 = flexarm::reference(sc.reference, t), rh = flexarm::reference(sc.reference, t + 0.5 * dt),
               r1 = flexarm::reference(sc.reference, t + dt);
    flexarm::Rk4Data<X> w;
    flexarm::with_joint_law(L, [&](const auto& law) {  // the lesson's law, or controller.kind's (control/registry.hpp)
        if constexpr (std::decay_t<decltype(law)>::nx == 2) {
            flexarm::rk4_step(
                [&](int stage, double ts, const X& xs, X& xd) { flexarm::joint_derivative(L, S, law, ts, stage == 0 ? r0 : (stage == 3 ? r1 : rh), xs, xd); },
                t, x0, dt, w, next);
            law.post_step(next.template tail<2>());
        }
    });
    return {next.data(), next.data() + 6};
}

/// The sampled loop driven from Python, one controller sample at a time.
class PySampledRun {
public:
    explicit PySampledRun(const nb::dict& d) : sc_(to_scenario(d)) {
        sc_.validate();
        if (sc_.plant.kind != "flexible_joint_1")  // the loop below is the one-joint plant's: another kind would run as it, silently
            throw flexarm::ValidationError("plant.kind", "a controller of your own runs the one-joint plant (flexible_joint_1) only (got '" +
                                                             sc_.plant.kind + "')");
        if (sc_.controller.sample_period <= 0.0)
            throw flexarm::ValidationError("controller.sample_period", "must be > 0 for a controller of your own (it runs sampled)");
        model_ = std::make_unique<flexarm::LoopModel>(sc_);
        run_ = std::make_unique<flexarm::SampledRun>(*model_);
    }
    bool done() const { return run_->done(); }
    double time() const { return run_->time(); }
    std::vector<double> measurement() const {
        const auto& m = run_->measurement();
        return {m.q, m.q_dot, m.theta, m.theta_dot};
    }
    std::vector<double> reference() const {
        const auto& r = run_->reference_now();
        return {r.q, r.q_dot, r.q_ddot};
    }
    void advance(double u, double J_hat, double b_hat, double filtered_error, double desired_torque) {
        if (run_->done()) throw flexarm::ValidationError("advance", "the run is done: call finish()");
        if (!std::isfinite(u)) throw flexarm::ValidationError("u", "must be a finite number (got " + flexarm::detail::show(u) + ")");
        flexarm::ExternalSignals s;
        s.J_hat = J_hat;
        s.b_hat = b_hat;
        s.filtered_error = filtered_error;
        s.desired_torque = desired_torque;
        run_->advance(u, s);
    }
    nb::tuple finish() {
        if (!run_->done()) throw flexarm::ValidationError("finish", "the run is not done: advance it until done()");
        if (finished_) throw flexarm::ValidationError("finish", "called twice: the run's result was returned already");
        finished_ = true;
        auto res = run_->finish();
        res.warnings = flexarm::warnings(sc_);
        return result_to_python(std::move(res));
    }

private:
    flexarm::Scenario sc_;
    std::unique_ptr<flexarm::LoopModel> model_;
    std::unique_ptr<flexarm::SampledRun> run_;
    bool finished_{false};
};

}  // namespace

void bind_sampled(nb::module_& m) {
    m.def("derivative", &derivative, "scenario"_a, "t"_a, "x"_a, "Continuous closed-loop derivative x' at (t, x), x = [q, q_dot, theta, theta_dot, J_hat, b_hat].");
    m.def("rk4_step", &step, "scenario"_a, "t"_a, "x"_a, "dt"_a, "One canonical RK4 step with the estimate clamp.");
    nb::class_<PySampledRun>(m, "SampledRun", "The sampled closed loop, advanced one controller sample at a time.")
        .def(nb::init<const nb::dict&>(), "scenario"_a)
        .def("done", &PySampledRun::done)
        .def("time", &PySampledRun::time, "t of the current controller sample [s].")
        .def("measurement", &PySampledRun::measurement, "[q, q_dot, theta, theta_dot] as the sensors give them now.")
        .def("reference", &PySampledRun::reference, "[q_d, q_d', q_d''] now.")
        .def("advance", &PySampledRun::advance, "u"_a, "J_hat"_a, "b_hat"_a, "filtered_error"_a, "desired_torque"_a,
             "Apply the command u (held, delayed, saturated) and integrate to the next sample; the other values are recorded.")
        .def("finish", &PySampledRun::finish, "(column names, columns dict, summary dict, warnings) after done().");
}
