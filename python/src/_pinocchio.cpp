// flexarm._pinocchio: the n-joint arm (built when Pinocchio is found, cpp/pinocchio). Importing it
// hands _core, which is compiled without Pinocchio, the arm's simulate (arm_handle.hpp), so that
// flexarm.simulate() and simulate_batch run plant.kind = "flexible_joint" (and _core.SampledRun the arm
// under a controller of one's own); the rest are the arm's
// own functions.
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "flexarm/arm/arm_dynamics.hpp"
#include "flexarm/arm/arm_linear.hpp"
#include "flexarm/arm/arm_loop.hpp"
#include "flexarm/arm/transmissions.hpp"
#include "flexarm/core/describe.hpp"
#include "flexarm/reference.hpp"
#include "arm_handle.hpp"
#include "scenario_dict.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

flexarm::ArmModel model(const std::string& urdf, const std::vector<std::string>& locked, double gravity) {
    return flexarm::ArmModel({flexarm::locate_urdf(urdf), locked, gravity});
}

/// A resolved scenario dict as the core's Scenario (as _core reads it), validated.
flexarm::Scenario to_scenario(const nb::dict& d) {
    flexarm::Scenario sc = flexarm_python::to_scenario(d);
    sc.validate();
    return sc;
}

}  // namespace

NB_MODULE(_pinocchio, m) {
    m.doc() = "The n-joint elastic-joint arm on Pinocchio (plant.kind = \"flexible_joint\").";
    static const flexarm_python::ArmHandle arm{sizeof(flexarm_python::ArmHandle), sizeof(flexarm::Scenario), sizeof(flexarm::Result),
                                               static_cast<flexarm::Result (*)(const flexarm::Scenario&)>(&flexarm::simulate_arm),
                                               &flexarm::arm_external_run};
    nb::module_::import_("flexarm._core").attr("_set_arm")(nb::capsule(&arm, flexarm_python::kArmCapsule));
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const flexarm::ValidationError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });
    m.def("joint_names", [](const std::string& urdf, const std::vector<std::string>& locked) { return model(urdf, locked, 0.0).joint_names(); },
          "urdf"_a, "locked_joints"_a = std::vector<std::string>{}, "Names of the arm's joints, in the order of every per-joint list.");
    m.def("parameters", [](const std::string& urdf, const std::vector<std::string>& locked) { return Eigen::VectorXd(model(urdf, locked, 0.0).parameters()); },
          "urdf"_a, "locked_joints"_a = std::vector<std::string>{},
          "The URDF's inertial parameters, 10 per body: [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz].");
    m.def("urdf_damping", [](const std::string& urdf, const std::vector<std::string>& locked) { return Eigen::VectorXd(model(urdf, locked, 0.0).urdf_damping()); },
          "urdf"_a, "locked_joints"_a = std::vector<std::string>{}, "The URDF's <dynamics damping> per joint [N·m·s/rad].");
    m.def("regressor",
          [](const std::string& urdf, const std::vector<std::string>& locked, double gravity, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
             const Eigen::VectorXd& v_r, const Eigen::VectorXd& a_r) {
              const auto arm = model(urdf, locked, gravity);
              const int n = arm.n();
              if (q.size() != n || v.size() != n || v_r.size() != n || a_r.size() != n)
                  throw nb::value_error(("q, v, v_r and a_r must have one entry per joint (" + std::to_string(n) + ")").c_str());
              flexarm::ArmData d(arm);
              Eigen::MatrixXd Y(n, flexarm::kBodyParameters * n);
              flexarm::slotine_li_regressor(arm, d, q, v, v_r, a_r, Y);
              return Y;
          },
          "urdf"_a, "locked_joints"_a, "gravity"_a, "q"_a, "v"_a, "v_r"_a, "a_r"_a,
          "The Slotine–Li regressor Y(q, v, v_r, a_r) [n x 10 n] with Y a = M a_r + C(q, v) v_r + g.");
    m.def("control_update_seconds",
          [](const std::string& urdf, const std::vector<std::string>& locked, double gravity, const std::vector<double>& stiffness,
             const std::vector<double>& motor_inertia, int calls) {
              // One controller update (the regressor and the law: arm_control) timed in C++ at
              // states along a sine, best of five batches of `calls`.
              flexarm::Scenario sc;
              sc.plant.kind = "flexible_joint";
              sc.arm.urdf = urdf;
              std::string joined;
              for (const auto& j : locked) joined += (joined.empty() ? "" : ",") + j;
              sc.arm.locked_joints = joined;
              sc.arm.gravity = gravity;
              sc.arm.stiffness = stiffness;
              sc.arm.motor_inertia = motor_inertia;
              sc.sim.dt = 1e-5;
              sc.sim.t_final = 1e-3;
              sc.validate();
              const flexarm::ArmLoopModel L(sc);
              flexarm::ArmLoopData d(L);
              Eigen::VectorXd X = L.initial;
              const int n = L.n;
              double best = 1e300, sink = 0.0;
              for (int batch = 0; batch < 5; ++batch) {
                  const auto t0 = std::chrono::steady_clock::now();
                  for (int k = 0; k < calls; ++k) {
                      const double t = 1e-3 * k;
                      for (int j = 0; j < n; ++j) {
                          X[j] = 0.3 * std::sin(t + j);
                          X[n + j] = 0.3 * std::cos(t + j);
                      }
                      flexarm::arm_control(L, d, flexarm::reference(L.reference, t), X);
                      sink += d.c.u[0];
                  }
                  const auto t1 = std::chrono::steady_clock::now();
                  best = std::min(best, std::chrono::duration<double>(t1 - t0).count() / calls);
              }
              return std::make_pair(best, sink);
          },
          "urdf"_a, "locked_joints"_a, "gravity"_a, "stiffness"_a, "motor_inertia"_a, "calls"_a = 20000,
          "Seconds per controller update (Slotine–Li regressor + two-loop law + adaptation rate), timed in C++; and a checksum.");
    m.def("transmissions",
          [](const std::string& urdf) {
              nb::dict out;
              for (const auto& [joint, d] : flexarm::read_transmissions(flexarm::locate_urdf(urdf))) {
                  nb::dict row;
                  row["transmission"] = d.transmission;
                  auto put = [&](const char* key, const std::optional<double>& v) {
                      if (v) row[key] = *v;
                  };
                  put("rotor_inertia", d.rotor_inertia);
                  put("gear_ratio", d.ratio());
                  put("mechanical_reduction", d.mechanical_reduction);
                  put("motor_inertia", d.motor_inertia());
                  put("stiffness", d.stiffness);
                  put("joint_damping", d.joint_damping);
                  put("motor_damping", d.motor_damping);
                  out[joint.c_str()] = row;
              }
              return out;
          },
          "urdf"_a,
          "The URDF's <transmission> data by joint: rotor_inertia, gear_ratio (drake:gear_ratio, else <mechanicalReduction>), "
          "mechanical_reduction (where given), motor_inertia = N² J_rotor, "
          "stiffness, joint_damping, motor_damping (flexarm's tags), each where given.");
    m.def("locate_urdf", &flexarm::locate_urdf, "name"_a,
          "The file arm.urdf names: as given, else in $FLEXARM_URDF_PATH, the shipped URDFs and example-robot-data's robots folder.");
    m.def("estimate_names", &flexarm::arm_estimate_names, "n"_a, "Trace columns of the 11 n estimates, in the order of arm.initial_estimates.");
    m.def("linearize",
          [](const nb::dict& scenario, double t, std::optional<Eigen::VectorXd> x, std::optional<Eigen::VectorXd> q0) {
              const flexarm::ArmLoopModel L(to_scenario(scenario));
              Eigen::VectorXd X = x ? *x : (q0 ? flexarm::arm_rest_point(L, *q0) : L.initial);
              const flexarm::ArmLinearisation lin = flexarm::arm_linearize(L, t, X);
              nb::dict out;  // copies: lin dies here
              out["X"] = nb::cast(lin.X, nb::rv_policy::copy);
              out["u"] = nb::cast(lin.u, nb::rv_policy::copy);
              out["saturated"] = nb::cast(lin.saturated, nb::rv_policy::copy);
              out["A"] = nb::cast(lin.A, nb::rv_policy::copy);
              out["B"] = nb::cast(lin.B, nb::rv_policy::copy);
              out["F"] = nb::cast(lin.F, nb::rv_policy::copy);
              out["G"] = nb::cast(lin.G, nb::rv_policy::copy);
              out["A_central"] = nb::cast(lin.A_central, nb::rv_policy::copy);
              out["step"] = flexarm::kArmLinearStep;
              out["joints"] = L.arm.joint_names();
              out["sample_period"] = L.sampled() ? static_cast<double>(L.steps_per_sample) * L.dt : 0.0;
              out["delay"] = L.delay;
              return out;
          },
          "scenario"_a, "t"_a = 0.0, "x"_a = nb::none(), "q0"_a = nb::none(),
          "The arm's linearisation at x (the plant state [q, q_dot, theta, theta_dot], optionally with the estimates), else at rest "
          "at q0, else at the initial state: the plant's A (Pinocchio's analytic ABA derivatives) and B over [u, d_l, d_m], the "
          "frozen controller's F = du/dX and G = du/dq_d (central differences), and the plant's central differences A_central.");
    m.def("step",
          [](const nb::dict& scenario, const Eigen::VectorXd& x, long long steps) {
              flexarm::ArmLoopModel L(to_scenario(scenario));
              const int np = 4 * L.n;
              if ((x.size() != np && x.size() != np + L.na) || !x.allFinite())
                  throw nb::value_error(("x must be " + std::to_string(np) + " finite numbers [q, q_dot, theta, theta_dot]").c_str());
              if (steps < 1) throw nb::value_error("steps must be at least 1");
              L.initial.head(x.size()) = x;
              L.steps = steps;
              L.record_every = 1;
              const flexarm::Result res = flexarm::simulate_arm(L);
              Eigen::VectorXd out(np);
              const char* groups[] = {"q_", "q_dot_", "theta_", "theta_dot_"};
              for (int g = 0; g < 4; ++g)
                  for (int j = 0; j < L.n; ++j) {
                      const std::string name = groups[g] + std::to_string(j + 1);
                      const auto it = std::find(res.trace.names.begin(), res.trace.names.end(), name);
                      if (it == res.trace.names.end()) throw std::runtime_error("the arm's trace has no column " + name);
                      const auto& col = res.trace.data[static_cast<std::size_t>(it - res.trace.names.begin())];
                      out[g * L.n + j] = col.back();
                  }
              return out;
          },
          "scenario"_a, "x"_a, "steps"_a = 1,
          "The plant state [q, q_dot, theta, theta_dot] after `steps` steps of the arm's loop as a run integrates it, from x "
          "(the estimates from a_hat(0) unless given, and adapting).");
}
