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
#include <type_traits>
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

flexarm::Scenario to_scenario(const octave_scalar_map& m) {
    flexarm::Scenario sc;
    const octave_value name = m.getfield("name");
    if (name.is_defined()) {
        if (!name.is_string()) error_with_id("flexarm:invalid", "name: must be a string");
        sc.name = name.string_value();
    }
    flexarm::assign_scenario_fields(
        sc, [&](const char* sec_name, const char* key) { return number(section(m, sec_name), sec_name, key); },
        [&](const char* sec_name, const char* key) { return list(section(m, sec_name), sec_name, key); });
    return sc;
}

ColumnVector column(const flexarm::Column& v) {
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
    flexarm::Scenario sc;
    try {
        sc = to_scenario(args(0).scalar_map_value());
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

    octave_scalar_map summary;
    flexarm::visit_summary_fields(res.summary, [&](const char* name, const auto& value) {
        if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>) summary.assign(name, value);
        else summary.assign(name, static_cast<double>(value));
    });

    octave_scalar_map out;
    out.assign("columns", cols);
    out.assign("trace", trace);
    out.assign("summary", summary);
    return ovl(out);
}
