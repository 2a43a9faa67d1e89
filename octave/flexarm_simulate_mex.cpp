// flexarm_simulate_mex: the C++ core (cpp/include/flexarm) behind the MEX API, for MATLAB
// (and for Octave through mkoctfile --mex). Same interface as flexarm_simulate_oct:
//
//   out = flexarm_simulate_mex(sc)   % out.columns, out.trace, out.summary
//
// Build: MATLAB  mex -I../cpp/include CXXFLAGS='$CXXFLAGS -std=c++17' flexarm_simulate_mex.cpp
//        Octave  mkoctfile --mex -I../cpp/include flexarm_simulate_mex.cpp
//        (flexarm_build does the right one.)

#include "mex.h"

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexarm/flexarm.hpp"

namespace {

// Input errors are thrown as this and turned into mexErrMsgIdAndTxt at the top level,
// after every C++ object has been destroyed.
struct InputError : std::runtime_error {
    explicit InputError(const std::string& m) : std::runtime_error(m) {}
};

const mxArray* section(const mxArray* sc, const char* name) {
    const mxArray* v = mxGetField(sc, 0, name);
    if (v == nullptr || !mxIsStruct(v) || mxGetNumberOfElements(v) != 1)
        throw InputError(std::string(name) + ": must be an object of keys");
    return v;
}

const mxArray* field(const mxArray* sec, const char* sec_name, const char* key) {
    const mxArray* v = mxGetField(sec, 0, key);
    if (v == nullptr) throw InputError(std::string(sec_name) + "." + key + ": is missing");
    return v;
}

double number(const mxArray* sec, const char* sec_name, const char* key) {
    const mxArray* v = field(sec, sec_name, key);
    if (!mxIsDouble(v) || mxIsComplex(v) || mxGetNumberOfElements(v) != 1)
        throw InputError(std::string(sec_name) + "." + key + ": must be a number");
    return mxGetScalar(v);
}

std::vector<double> list(const mxArray* sec, const char* sec_name, const char* key) {
    const mxArray* v = field(sec, sec_name, key);
    const std::size_t n = mxGetNumberOfElements(v);
    if (n == 0) return {};
    if (!mxIsDouble(v) || mxIsComplex(v))
        throw InputError(std::string(sec_name) + "." + key + ": must be a list of numbers");
    const double* p = mxGetPr(v);
    return std::vector<double>(p, p + n);
}

std::vector<double> fixed_list(const mxArray* sec, const char* sec_name, const char* key, std::size_t n) {
    std::vector<double> v = list(sec, sec_name, key);
    if (v.size() != n)
        throw InputError(std::string(sec_name) + "." + key + ": must have " + std::to_string(n) + " entries (got " +
                         std::to_string(v.size()) + ")");
    return v;
}

flexarm::Scenario to_scenario(const mxArray* m) {
    flexarm::Scenario sc;
    const mxArray* name = mxGetField(m, 0, "name");
    if (name != nullptr) {
        if (!mxIsChar(name)) throw InputError("name: must be a string");
        char* s = mxArrayToString(name);
        sc.name = s ? s : "";
        mxFree(s);
    }
    const mxArray* plant = section(m, "plant");
    sc.plant.link_inertia = number(plant, "plant", "link_inertia");
    sc.plant.link_damping = number(plant, "plant", "link_damping");
    sc.plant.motor_inertia = number(plant, "plant", "motor_inertia");
    sc.plant.motor_damping = number(plant, "plant", "motor_damping");
    sc.plant.stiffness = number(plant, "plant", "stiffness");

    const mxArray* ctl = section(m, "controller");
    sc.controller.lambda = number(ctl, "controller", "lambda");
    sc.controller.k_s = number(ctl, "controller", "k_s");
    sc.controller.k_pm = number(ctl, "controller", "k_pm");
    sc.controller.k_dm = number(ctl, "controller", "k_dm");

    const mxArray* ad = section(m, "adaptation");
    sc.adaptation.gamma_J = number(ad, "adaptation", "gamma_J");
    sc.adaptation.gamma_b = number(ad, "adaptation", "gamma_b");
    const std::vector<double> jb = fixed_list(ad, "adaptation", "J_bounds", 2);
    const std::vector<double> bb = fixed_list(ad, "adaptation", "b_bounds", 2);
    sc.adaptation.J_min = jb[0];
    sc.adaptation.J_max = jb[1];
    sc.adaptation.b_min = bb[0];
    sc.adaptation.b_max = bb[1];

    const mxArray* init = section(m, "initial");
    const std::vector<double> st = fixed_list(init, "initial", "state", 4);
    for (std::size_t i = 0; i < 4; ++i) sc.initial.state[i] = st[i];
    sc.initial.J_hat = number(init, "initial", "J_hat");
    sc.initial.b_hat = number(init, "initial", "b_hat");

    const mxArray* ref = section(m, "reference");
    sc.reference.amplitudes = list(ref, "reference", "amplitudes");
    sc.reference.frequencies = list(ref, "reference", "frequencies");
    sc.reference.phases = list(ref, "reference", "phases");
    sc.reference.offset = number(ref, "reference", "offset");

    const mxArray* sim = section(m, "sim");
    sc.sim.dt = number(sim, "sim", "dt");
    sc.sim.t_final = number(sim, "sim", "t_final");
    const mxArray* lim = section(m, "limits");
    sc.sim.max_deflection = number(lim, "limits", "max_deflection");
    return sc;
}

mxArray* column(const std::vector<double>& v) {
    mxArray* a = mxCreateDoubleMatrix(v.size(), 1, mxREAL);
    if (!v.empty()) std::memcpy(mxGetPr(a), v.data(), v.size() * sizeof(double));
    return a;
}

mxArray* build_output(const flexarm::Result& res) {
    const auto& names = flexarm::Trace::columns();
    const auto data = res.trace.column_data();
    std::vector<const char*> cnames;
    for (const auto& n : names) cnames.push_back(n.c_str());
    mxArray* cols = mxCreateCellMatrix(1, names.size());
    mxArray* trace = mxCreateStructMatrix(1, 1, static_cast<int>(cnames.size()), cnames.data());
    for (std::size_t j = 0; j < names.size(); ++j) {
        mxSetCell(cols, j, mxCreateString(names[j].c_str()));
        mxSetField(trace, 0, cnames[j], column(*data[j]));
    }
    const flexarm::Summary& s = res.summary;
    const char* snames[] = {"status", "reason", "stop_time", "steps", "rms_error", "max_abs_error",
                            "J_hat_final", "b_hat_final", "q_final", "q_dot_final", "theta_final", "theta_dot_final"};
    mxArray* summary = mxCreateStructMatrix(1, 1, 12, snames);
    mxSetField(summary, 0, "status", mxCreateString(flexarm::to_string(s.status)));
    mxSetField(summary, 0, "reason", mxCreateString(s.reason.c_str()));
    mxSetField(summary, 0, "stop_time", mxCreateDoubleScalar(s.stop_time));
    mxSetField(summary, 0, "steps", mxCreateDoubleScalar(static_cast<double>(s.steps)));
    mxSetField(summary, 0, "rms_error", mxCreateDoubleScalar(s.rms_error));
    mxSetField(summary, 0, "max_abs_error", mxCreateDoubleScalar(s.max_abs_error));
    mxSetField(summary, 0, "J_hat_final", mxCreateDoubleScalar(s.J_hat_final));
    mxSetField(summary, 0, "b_hat_final", mxCreateDoubleScalar(s.b_hat_final));
    mxSetField(summary, 0, "q_final", mxCreateDoubleScalar(s.q_final));
    mxSetField(summary, 0, "q_dot_final", mxCreateDoubleScalar(s.q_dot_final));
    mxSetField(summary, 0, "theta_final", mxCreateDoubleScalar(s.theta_final));
    mxSetField(summary, 0, "theta_dot_final", mxCreateDoubleScalar(s.theta_dot_final));

    const char* onames[] = {"columns", "trace", "summary"};
    mxArray* out = mxCreateStructMatrix(1, 1, 3, onames);
    mxSetField(out, 0, "columns", cols);
    mxSetField(out, 0, "trace", trace);
    mxSetField(out, 0, "summary", summary);
    return out;
}

}  // namespace

void mexFunction(int nlhs, mxArray* plhs[], int nrhs, const mxArray* prhs[]) {
    (void)nlhs;
    std::string id, message;
    mxArray* out = nullptr;
    if (nrhs != 1 || !mxIsStruct(prhs[0]) || mxGetNumberOfElements(prhs[0]) != 1) {
        id = "flexarm:usage";
        message = "usage: out = flexarm_simulate_mex(sc) with a scalar scenario struct";
    } else {
        try {
            const flexarm::Scenario sc = to_scenario(prhs[0]);
            sc.validate();
            const flexarm::Result res = flexarm::simulate(sc);
            out = build_output(res);
        } catch (const InputError& e) {
            id = "flexarm:invalid";
            message = e.what();
        } catch (const flexarm::ValidationError& e) {
            id = "flexarm:invalid";
            message = e.what();
        } catch (const std::exception& e) {
            id = "flexarm:internal";
            message = std::string("flexarm_simulate_mex: ") + e.what();
        }
    }
    if (out == nullptr) mexErrMsgIdAndTxt(id.c_str(), "%s", message.c_str());
    plhs[0] = out;
}
