// flexarm._core's simulate_batch: many scenarios on threads with the GIL released
// (cpp/include/flexarm/sim/batch.hpp). A translation unit of its own, so that the core's parts compile
// side by side (python/CMakeLists.txt).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <string>
#include <utility>
#include <vector>

#include "core_numpy.hpp"
#include "flexarm/flexarm.hpp"
#include "flexarm/sim/batch.hpp"
#include "scenario_dict.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using flexarm_python::to_numpy;
using flexarm_python::to_scenario;

namespace {

/// The summary figures of a batch, one numpy column per figure, one entry per scenario.
nb::dict batch_to_python(std::vector<flexarm::Result>&& results, bool keep_traces) {
    const std::size_t n = results.size();
    nb::dict out;
    nb::list status, reason, warns, traces;
    std::vector<double> stop_time(n), rms(n), max_abs(n), J(n), b(n), q(n), qd(n), th(n), thd(n), defl(n), tau(n), sat(n);
    std::vector<double> steps(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& s = results[i].summary;
        status.append(s.status);
        reason.append(s.reason);
        nb::list w;
        for (const auto& [key, msg] : results[i].warnings) w.append(nb::make_tuple(key, msg));
        warns.append(w);
        stop_time[i] = s.stop_time;
        steps[i] = static_cast<double>(s.steps);
        rms[i] = s.rms_error;
        max_abs[i] = s.max_abs_error;
        J[i] = s.J_hat_final;
        b[i] = s.b_hat_final;
        q[i] = s.q_final;
        qd[i] = s.q_dot_final;
        th[i] = s.theta_final;
        thd[i] = s.theta_dot_final;
        defl[i] = s.peak_deflection;
        tau[i] = s.peak_elastic_torque;
        sat[i] = s.saturation_fraction;
        if (keep_traces) {
            nb::dict cols;
            nb::list names;
            auto& tr = results[i].trace;
            for (std::size_t j = 0; j < tr.names.size(); ++j) {
                names.append(tr.names[j]);
                cols[tr.names[j].c_str()] = to_numpy(std::move(tr.data[j]));
            }
            traces.append(nb::make_tuple(names, cols));
        }
    }
    out["status"] = status;
    out["reason"] = reason;
    out["stop_time"] = to_numpy(std::move(stop_time));
    out["steps"] = to_numpy(std::move(steps));
    out["rms_error"] = to_numpy(std::move(rms));
    out["max_abs_error"] = to_numpy(std::move(max_abs));
    out["J_hat_final"] = to_numpy(std::move(J));
    out["b_hat_final"] = to_numpy(std::move(b));
    out["q_final"] = to_numpy(std::move(q));
    out["q_dot_final"] = to_numpy(std::move(qd));
    out["theta_final"] = to_numpy(std::move(th));
    out["theta_dot_final"] = to_numpy(std::move(thd));
    out["peak_deflection"] = to_numpy(std::move(defl));
    out["peak_elastic_torque"] = to_numpy(std::move(tau));
    out["saturation_fraction"] = to_numpy(std::move(sat));
    out["warnings"] = warns;
    if (keep_traces) out["traces"] = traces;
    return out;
}

nb::dict simulate_batch(const nb::list& scenarios, unsigned threads, bool keep_traces) {
    std::vector<flexarm::Scenario> scs;
    scs.reserve(nb::len(scenarios));
    for (nb::handle d : scenarios) scs.push_back(to_scenario(nb::cast<nb::dict>(d)));
    std::vector<flexarm::Result> results;
    {
        nb::gil_scoped_release release;
        results = flexarm::simulate_batch(scs, flexarm::BatchOptions{threads, keep_traces});
    }
    return batch_to_python(std::move(results), keep_traces);
}

}  // namespace

void bind_batch(nb::module_& m) {
    m.def("simulate_batch", &simulate_batch, "scenarios"_a, "threads"_a = 0, "keep_traces"_a = false,
          "Run resolved scenario dicts on `threads` threads (0 = all cores) with the GIL released. Returns a dict of "
          "columns, one entry per scenario: status, reason, warnings (lists) and the summary figures (numpy arrays); "
          "a scenario breaking a rule has status 'invalid' and reason 'key: rule'. With keep_traces, also 'traces': "
          "(column names, columns dict) per scenario.");
}
