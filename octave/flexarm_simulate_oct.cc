// flexarm_simulate_oct: the C++ core (cpp/include/flexarm) as an Octave .oct function.
//
//   out = flexarm_simulate_oct (sc)
//
// SC is a scenario struct as returned by flexarm_validate (sections plant, controller,
// adaptation, initial, reference, sim, limits). OUT has fields
//   columns  1x13 cell of column names (flexarm::Trace::columns())
//   trace    struct, one column vector per name
//   summary  struct: status, reason, stop_time, steps, rms_error, max_abs_error,
//            J_hat_final, b_hat_final, q_final, q_dot_final, theta_final, theta_dot_final
// The scenario is validated again by flexarm::Scenario::validate(); a broken rule raises
// an error with identifier flexarm:invalid and message "key: rule".
//
// Build: mkoctfile -I../cpp/include flexarm_simulate_oct.cc   (or flexarm_build in Octave)

#include <octave/oct.h>
#include <octave/ov-struct.h>
#include <octave/Cell.h>

#include <string>
#include <vector>

#include "flexarm/flexarm.hpp"

namespace {

octave_scalar_map section(const octave_scalar_map& sc, const std::string& name) {
    const octave_value v = sc.getfield(name);
    if (!v.isstruct() || v.numel() != 1)
        error_with_id("flexarm:invalid", "%s: must be an object of keys", name.c_str());
    return v.scalar_map_value();
}

double number(const octave_scalar_map& sec, const std::string& sec_name, const std::string& key) {
    const octave_value v = sec.getfield(key);
    const std::string dotted = sec_name + "." + key;
    if (!v.is_defined())
        error_with_id("flexarm:invalid", "%s: is missing", dotted.c_str());
    if (!(v.isnumeric() && v.isreal() && v.numel() == 1))
        error_with_id("flexarm:invalid", "%s: must be a number", dotted.c_str());
    return v.double_value();
}

std::vector<double> list(const octave_scalar_map& sec, const std::string& sec_name, const std::string& key) {
    const octave_value v = sec.getfield(key);
    const std::string dotted = sec_name + "." + key;
    if (!v.is_defined())
        error_with_id("flexarm:invalid", "%s: is missing", dotted.c_str());
    if (v.isempty()) return {};
    if (!(v.isnumeric() && v.isreal()))
        error_with_id("flexarm:invalid", "%s: must be a list of numbers", dotted.c_str());
    const NDArray a = v.array_value();
    std::vector<double> out(static_cast<std::size_t>(a.numel()));
    for (octave_idx_type i = 0; i < a.numel(); ++i) out[static_cast<std::size_t>(i)] = a(i);
    return out;
}

std::vector<double> fixed_list(const octave_scalar_map& sec, const std::string& sec_name, const std::string& key,
                               std::size_t n) {
    std::vector<double> v = list(sec, sec_name, key);
    if (v.size() != n)
        error_with_id("flexarm:invalid", "%s.%s: must have %d entries (got %d)", sec_name.c_str(), key.c_str(),
                      static_cast<int>(n), static_cast<int>(v.size()));
    return v;
}

flexarm::Scenario to_scenario(const octave_scalar_map& m) {
    flexarm::Scenario sc;
    const octave_value name = m.getfield("name");
    if (name.is_defined()) {
        if (!name.is_string()) error_with_id("flexarm:invalid", "name: must be a string");
        sc.name = name.string_value();
    }
    const octave_scalar_map plant = section(m, "plant");
    sc.plant.link_inertia = number(plant, "plant", "link_inertia");
    sc.plant.link_damping = number(plant, "plant", "link_damping");
    sc.plant.motor_inertia = number(plant, "plant", "motor_inertia");
    sc.plant.motor_damping = number(plant, "plant", "motor_damping");
    sc.plant.stiffness = number(plant, "plant", "stiffness");

    const octave_scalar_map ctl = section(m, "controller");
    sc.controller.lambda = number(ctl, "controller", "lambda");
    sc.controller.k_s = number(ctl, "controller", "k_s");
    sc.controller.k_pm = number(ctl, "controller", "k_pm");
    sc.controller.k_dm = number(ctl, "controller", "k_dm");

    const octave_scalar_map ad = section(m, "adaptation");
    sc.adaptation.gamma_J = number(ad, "adaptation", "gamma_J");
    sc.adaptation.gamma_b = number(ad, "adaptation", "gamma_b");
    const std::vector<double> jb = fixed_list(ad, "adaptation", "J_bounds", 2);
    const std::vector<double> bb = fixed_list(ad, "adaptation", "b_bounds", 2);
    sc.adaptation.J_min = jb[0];
    sc.adaptation.J_max = jb[1];
    sc.adaptation.b_min = bb[0];
    sc.adaptation.b_max = bb[1];

    const octave_scalar_map init = section(m, "initial");
    const std::vector<double> st = fixed_list(init, "initial", "state", 4);
    for (std::size_t i = 0; i < 4; ++i) sc.initial.state[i] = st[i];
    sc.initial.J_hat = number(init, "initial", "J_hat");
    sc.initial.b_hat = number(init, "initial", "b_hat");

    const octave_scalar_map ref = section(m, "reference");
    sc.reference.amplitudes = list(ref, "reference", "amplitudes");
    sc.reference.frequencies = list(ref, "reference", "frequencies");
    sc.reference.phases = list(ref, "reference", "phases");
    sc.reference.offset = number(ref, "reference", "offset");

    const octave_scalar_map sim = section(m, "sim");
    sc.sim.dt = number(sim, "sim", "dt");
    sc.sim.t_final = number(sim, "sim", "t_final");
    const octave_scalar_map lim = section(m, "limits");
    sc.sim.max_deflection = number(lim, "limits", "max_deflection");
    return sc;
}

ColumnVector column(const std::vector<double>& v) {
    ColumnVector c(static_cast<octave_idx_type>(v.size()));
    double* p = c.fortran_vec();
    for (std::size_t i = 0; i < v.size(); ++i) p[i] = v[i];
    return c;
}

}  // namespace

DEFUN_DLD(flexarm_simulate_oct, args, ,
          "-*- texinfo -*-\n"
          "@deftypefn {} {@var{out} =} flexarm_simulate_oct (@var{sc})\n"
          "Run a validated flexarm scenario struct with the C++ core.\n"
          "@var{out} has fields @code{columns}, @code{trace} and @code{summary}.\n"
          "Use @code{flexarm_simulate (sc, 'oct')} rather than calling this directly.\n"
          "@end deftypefn")
{
    if (args.length() != 1 || !args(0).isstruct() || args(0).numel() != 1)
        print_usage();
    const flexarm::Scenario sc = to_scenario(args(0).scalar_map_value());
    try {
        sc.validate();
    } catch (const flexarm::ValidationError& e) {
        error_with_id("flexarm:invalid", "%s", e.what());
    }
    flexarm::Result res;
    try {
        res = flexarm::simulate(sc);
    } catch (const std::exception& e) {
        error_with_id("flexarm:internal", "flexarm_simulate_oct: %s", e.what());
    }

    const auto& names = flexarm::Trace::columns();
    const auto data = res.trace.column_data();
    Cell cols(1, static_cast<octave_idx_type>(names.size()));
    octave_scalar_map trace;
    for (std::size_t j = 0; j < names.size(); ++j) {
        cols(static_cast<octave_idx_type>(j)) = names[j];
        trace.assign(names[j], column(*data[j]));
    }

    const flexarm::Summary& s = res.summary;
    octave_scalar_map summary;
    summary.assign("status", std::string(flexarm::to_string(s.status)));
    summary.assign("reason", s.reason);
    summary.assign("stop_time", s.stop_time);
    summary.assign("steps", static_cast<double>(s.steps));
    summary.assign("rms_error", s.rms_error);
    summary.assign("max_abs_error", s.max_abs_error);
    summary.assign("J_hat_final", s.J_hat_final);
    summary.assign("b_hat_final", s.b_hat_final);
    summary.assign("q_final", s.q_final);
    summary.assign("q_dot_final", s.q_dot_final);
    summary.assign("theta_final", s.theta_final);
    summary.assign("theta_dot_final", s.theta_dot_final);

    octave_scalar_map out;
    out.assign("columns", cols);
    out.assign("trace", trace);
    out.assign("summary", summary);
    return ovl(out);
}
