// The composite controller of singular-perturbation design (M. W. Spong, "Modeling and control of
// elastic joint robots", ASME J. Dyn. Syst. Meas. Control 109(4), 1987, 310-319), controller.kind =
// "composite". For a stiff joint the link and the motor move as one rigid body on the slow time
// scale, (J_l + J_m) q'' + (b_l + b_m) q' = u, while the deflection z = theta - q oscillates about
// its slow value on the fast one. The slow control is the rigid model's adaptive law (the lesson's
// outer loop, its J_hat and b_hat now estimating J_l + J_m and b_l + b_m); the fast control damps the
// deflection rate:
//   e = q - q_d,  q_dot_r = q_d' - lambda e,  q_ddot_r = q_d'' - lambda e',  s = q' - q_dot_r
//   u_s = J_hat q_ddot_r + b_hat q_dot_r - k_s s,     u = u_s - k_v (theta' - q')
//   a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0)),  Y = [q_ddot_r, q_dot_r]
// The fast subsystem: in the relative coordinate z (theta = c + (J_l/J) z, q = c - (J_m/J) z, J = J_l + J_m,
// modal inertia J_l J_m / J) the loop linearised with the estimates frozen gives, as K grows,
//   z'' + d z' + omega_e^2 z = slow terms,   d = k_v/J_m - (k_s + J_hat lambda)/J + b_m J_l/(J_m J) + b_l J_m/(J_l J)
// (+ D/J_l + D/J_m with joint damping D): the slow law's link-velocity feedback, applied at the motor,
// takes (k_s + J_hat lambda)/J from the elastic mode's damping, and k_v adds k_v/J_m. With k_v = 0 the
// elastic mode is unstable at every stiffness; it is damped for k_v above
//   k_v,min = J_m (k_s + J_hat lambda)/J - b_m J_l/J - b_l J_m^2/(J_l J)     (docs/composite.md).
// No motor servo, no theta_d; the trace's desired_torque column holds u_s. State: [J_hat, b_hat] (2).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "../core/error.hpp"
#include "../core/field.hpp"
#include "../core/parameters.hpp"
#include "../reference.hpp"
#include "../sensing/sensor.hpp"
#include "projection.hpp"
#include "two_loop_adaptive.hpp"

namespace flexarm {

/// Model of the composite controller: the slow law's gains and adaptation, the fast damping gain.
struct Composite {
    static constexpr int nx = 2;
    using State = Eigen::Matrix<double, nx, 1>;

    double lambda, k_s, k_v;
    double gamma_J, gamma_b, sigma, J_0, b_0;
    BoxSet<2> box;
    bool freeze_on_saturation;

    Composite(const ControllerParameters& c, const AdaptationParameters& a)
        : lambda(c.lambda), k_s(c.k_s), k_v(c.k_v), gamma_J(a.gamma_J), gamma_b(a.gamma_b), sigma(a.leakage), J_0(a.J_nominal),
          b_0(a.b_nominal), box{{a.J_min, a.b_min}, {a.J_max, a.b_max}}, freeze_on_saturation(a.on_saturation == "freeze") {}
};

/// (model, q_d(t), measurement, a_hat[2]) => (signals, u, projected a_hat'); desired_torque is u_s.
inline void composite_control(const Composite& c, const ReferenceSample& r, const Measurement& m, const Composite::State& a_hat,
                              ControlOutput& out) {
    outer_loop(c, r, m, a_hat, out);
    out.theta_d = m.theta;  // no virtual motor command
    out.motor_torque = out.desired_torque - c.k_v * (m.theta_dot - m.q_dot);
    adaptation_rate(c, a_hat, out);
}

/// k_v,min above at J_hat [N·m·s/rad]: the fast damping the elastic mode needs, as K grows (plant
/// inertias and dampings J_l, b_l, J_m, b_m; joint damping D lowers it by J_m D (1/J_l + 1/J_m)).
inline double composite_kv_min(const Composite& c, double J_hat, double J_l, double b_l, double J_m, double b_m, double D) {
    const double J = J_l + J_m;
    return J_m * (c.k_s + J_hat * c.lambda) / J - b_m * J_l / J - b_l * J_m * J_m / (J_l * J) - J_m * D * (1.0 / J_l + 1.0 / J_m);
}

/// The law on the one-joint loops (sim/closed_loop.hpp's Law concept), for continuous and sampled
/// control. `Loop` is the loop model (LoopModel): its initial state and its controller settings.
template <typename Loop>
struct CompositeLaw {
    static constexpr int nx = Composite::nx;
    using State = Composite::State;
    using Output = ControlOutput;
    const Loop& L;
    Composite model;

    explicit CompositeLaw(const Loop& loop) : L(loop), model(loop.controller_settings, loop.adaptation_settings) {}
    State initial() const { return L.initial.template tail<2>(); }
    void control(double, const ReferenceSample& r, const Measurement& m, const State& a, Output& c) const {
        composite_control(model, r, m, a, c);
    }
    static ControlOutput& servo(Output& c) { return c; }
    bool freezes() const { return model.freeze_on_saturation; }
    template <typename R>
    void rates(double, const State&, const Output& c, double, const Measurement&, R&& adot) const {
        adot = c.rate;
    }
    static State estimates(const State& a) { return a; }
    template <typename Signals>
    void write(const Signals&, const State&, const Output&, double*) const {}
    template <typename A>
    void post_step(A&& a) const {
        clamp_into(model.box, a);
    }
};

/// controller.kind = "composite" in the registry (control/registry.hpp): its keys, rules and law.
struct CompositeKind {
    static constexpr const char* name = "composite";
    static constexpr const char* doc =
        "composite is the singular-perturbation composite law (Spong 1987): the rigid model's adaptive law for link and motor "
        "together (J_hat, b_hat estimate J_l + J_m, b_l + b_m) plus damping of the deflection rate, u = u_s - k_v (theta_dot - q_dot) "
        "(docs/composite.md; one joint, continuous or sampled)";
    static std::vector<ControllerKeyRow> keys() {
        return {{Field{"controller", "k_v", Kind::number, Rule::nonnegative, "N·m·s/rad", true, "",
                       "composite: gain of the fast damping u_f = -k_v (theta_dot - q_dot); it adds k_v / J_m to 2 zeta omega_e of the elastic mode."},
                 &ControllerParameters::k_v}};
    }
    static std::vector<const char*> rules() {
        return {"controller.kind = composite: plant.kind = flexible_joint_1, controller.inner_loop = servo (the law has no motor servo), adaptation.stiffness = known."};
    }
    static void check(const Scenario& sc) {
        if (sc.plant.kind != "flexible_joint_1")
            throw ValidationError("controller.kind", "composite is for the one-joint plant (plant.kind = flexible_joint_1) yet (got plant.kind = " +
                                                         sc.plant.kind + ")");
        if (sc.controller.inner_loop != "servo")
            throw ValidationError("controller.inner_loop", "must be servo with controller.kind = composite: the composite law has no motor servo (got '" +
                                                               sc.controller.inner_loop + "')");
        if (sc.adaptation.stiffness != "known")
            throw ValidationError("adaptation.stiffness", "must be known with controller.kind = composite (got '" + sc.adaptation.stiffness + "')");
    }
    template <typename Loop>
    using Law = CompositeLaw<Loop>;
    /// (loop) => advice on a valid scenario: k_v below k_v,min with J_hat anywhere in its bounds.
    template <typename Loop>
    static std::vector<std::pair<std::string, std::string>> advice(const Loop& L) {
        std::vector<std::pair<std::string, std::string>> out;
        const Composite c(L.controller_settings, L.adaptation_settings);
        const auto& p = L.plant;
        const double lo = composite_kv_min(c, c.box.hi[0], p.J_l, p.b_l, p.J_m, p.b_m, p.D);
        if (c.k_v < lo)
            out.emplace_back("controller.k_v", "is below the fast damping the elastic mode needs with J_hat up to adaptation.J_bounds' max, k_v,min = " +
                                                   detail::show(lo) + " N·m·s/rad (docs/composite.md): the loop can oscillate unstably (got " +
                                                   detail::show(c.k_v) + ")");
        return out;
    }
};

}  // namespace flexarm
