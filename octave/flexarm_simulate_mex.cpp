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
#include <type_traits>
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

flexarm::Scenario to_scenario(const mxArray* m) {
    flexarm::Scenario sc;
    const mxArray* name = mxGetField(m, 0, "name");
    if (name != nullptr) {
        if (!mxIsChar(name)) throw InputError("name: must be a string");
        char* s = mxArrayToString(name);
        sc.name = s ? s : "";
        mxFree(s);
    }
    flexarm::assign_scenario_fields(
        sc, [&](const char* sec_name, const char* key) { return number(section(m, sec_name), sec_name, key); },
        [&](const char* sec_name, const char* key) { return list(section(m, sec_name), sec_name, key); });
    return sc;
}

mxArray* column(const flexarm::Column& v) {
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
    mxArray* summary = mxCreateStructMatrix(1, 1, 0, nullptr);
    flexarm::visit_summary_fields(res.summary, [&](const char* name, const auto& value) {
        mxAddField(summary, name);
        if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>) mxSetField(summary, 0, name, mxCreateString(value.c_str()));
        else mxSetField(summary, 0, name, mxCreateDoubleScalar(static_cast<double>(value)));
    });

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
