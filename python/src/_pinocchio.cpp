// flexarm._pinocchio: the n-joint arm's own functions (built when Pinocchio is found). Running an
// arm scenario needs nothing from here: flexarm.simulate() reaches it through the core's
// simulate(), which _core links when this module is built (cpp/pinocchio).
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "flexarm/arm/arm_dynamics.hpp"
#include "flexarm/arm/arm_loop.hpp"
#include "flexarm/arm/transmissions.hpp"
#include "flexarm/reference.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

flexarm::ArmModel model(const std::string& urdf, const std::vector<std::string>& locked, double gravity) {
    return flexarm::ArmModel({flexarm::locate_urdf(urdf), locked, gravity});
}

}  // namespace

NB_MODULE(_pinocchio, m) {
    m.doc() = "The n-joint elastic-joint arm on Pinocchio (plant.kind = \"flexible_joint\").";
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
}
