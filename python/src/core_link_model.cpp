// flexarm._core's link_model: the flexible link's modal model for a scenario. A translation unit of
// its own (Eigen's generalized eigensolvers), so that the core's parts compile side by side.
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

/// The flexible link's modal model, as the core builds it for a scenario (plant.kind = flexible_link):
/// the clamped basis, the model's frequencies and modes on its hub, the exact hub roots of the frequency
/// equation (`exact_modes` of them), the drive train's frequencies (omega_drive: with plant.drive = elastic
/// those of motor, joint and link) and the clamped shapes phi_i(x) sampled at x = xi L.
nb::dict link_model(const nb::dict& d, int exact_modes, const std::vector<double>& xi) {
    const flexarm::Scenario sc = to_scenario(d);
    sc.validate();
    flexarm::validate_link_modes(sc);
    const flexarm::FlexibleLink m(sc.plant);
    const int r = m.r;
    nb::dict out;
    auto vec = [](const Eigen::VectorXd& v) { return to_numpy(std::vector<double>(v.data(), v.data() + v.size())); };
    out["M_qq"] = m.modal.M_qq;
    out["M_qe"] = vec(m.modal.M_qe);
    out["beta_clamped"] = vec(m.modal.beta);
    out["omega_clamped"] = vec(m.modal.omega);
    out["phi_tip"] = vec(m.modal.phi_tip);
    out["phi_tip_slope"] = vec(m.modal.phi_tip_slope);
    out["phi_root_curvature"] = vec(m.modal.phi_root_curv);
    out["frequency_scale"] = m.geometry.frequency_scale();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.modal.stiffness_matrix(), m.modal.mass_matrix());
    Eigen::VectorXd w = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    out["omega_model_hub"] = vec(w.tail(r));
    std::vector<double> vecs;  // (r + 1) x r, column i the mode of omega_model_hub[i], row-major
    for (int a = 0; a <= r; ++a)
        for (int i = 1; i <= r; ++i) vecs.push_back(es.eigenvectors()(a, i));
    out["modes_model_hub"] = to_numpy(std::move(vecs));
    // The whole drive train (with an elastic drive: motor, joint and link, the motor free; else the same).
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ed(m.stiffness_matrix(), m.mass_matrix(), Eigen::EigenvaluesOnly);
    const Eigen::VectorXd wd = ed.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    out["omega_drive"] = vec(wd.tail(m.dofs() - 1));
    const std::vector<double> roots = flexarm::beam::roots(m.geometry.on_hub(), exact_modes);
    std::vector<double> beta_hub(roots), omega_hub;
    for (double b : roots) omega_hub.push_back(b * b * m.geometry.frequency_scale());
    out["beta_hub"] = to_numpy(std::move(beta_hub));
    out["omega_hub"] = to_numpy(std::move(omega_hub));
    std::vector<double> shapes;  // r x len(xi), row-major, [1/sqrt(kg)]
    const double s = 1.0 / std::sqrt(m.geometry.mass);
    for (int i = 0; i < r; ++i)
        for (double x : xi) shapes.push_back(m.modal.shapes[static_cast<std::size_t>(i)](x) * s);
    out["shapes"] = to_numpy(std::move(shapes));
    return out;
}

}  // namespace

void bind_link_model(nb::module_& m) {
    m.def("link_model", &link_model, "scenario"_a, "exact_modes"_a, "xi"_a,
          "The flexible link's modal model for a scenario: clamped basis, model frequencies and modes on the hub, exact hub roots, shapes at xi.");
}
