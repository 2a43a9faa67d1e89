// The FMI 3.0 C interface (co-simulation and model exchange) over a flexarm::fmu::Unit.
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "fmi3Functions.h"
#include "unit.hpp"

using flexarm::fmu::Causality;
using flexarm::fmu::Type;
using flexarm::fmu::Unit;
using flexarm::fmu::Variable;

namespace {

enum class Mode { instantiated, initialization, step, event, continuous, terminated, failed };

struct Instance {
    std::unique_ptr<Unit> unit;
    std::string name;
    fmi3InstanceEnvironment env{nullptr};
    fmi3LogMessageCallback logger{nullptr};
    bool logging{false};
    bool model_exchange{false};
    Mode mode{Mode::instantiated};
    double start_time{0.0};
    bool inputs_changed{true};
    bool parameters_changed{true};

    void log(fmi3Status status, const char* category, const std::string& msg) const {
        if (!logger || (status == fmi3OK && !logging)) return;
        logger(env, status, category, msg.c_str());
    }
    fmi3Status error(const std::string& msg) {
        log(fmi3Error, "logStatusError", msg);
        return fmi3Error;
    }
};

Instance* as_instance(fmi3Instance c) { return static_cast<Instance*>(c); }

template <typename F>
fmi3Status guarded(Instance* in, F&& f) {
    if (!in) return fmi3Error;
    try {
        return f();
    } catch (const std::exception& e) {
        in->mode = Mode::failed;
        return in->error(e.what());
    }
}

bool settable(const Instance* in, const Variable& v) {
    switch (v.causality) {
        case Causality::parameter:
            return in->mode == Mode::instantiated || in->mode == Mode::initialization;
        case Causality::input:
            return in->mode != Mode::terminated && in->mode != Mode::failed;
        default:
            return false;
    }
}

bool running(const Instance* in) { return in->mode == Mode::step || in->mode == Mode::event || in->mode == Mode::continuous; }

template <typename T, typename Assign>
fmi3Status set_values(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const T value[], size_t nv, Type type, Assign&& assign) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (nv != n) return in->error("one value per value reference is expected (scalar variables only)");
        for (size_t i = 0; i < n; ++i) {
            if (vr[i] >= in->unit->vars.size()) return in->error("unknown value reference " + std::to_string(vr[i]));
            auto& v = in->unit->vars[vr[i]];
            if (v.type != type) return in->error(v.name + ": wrong type for this variable");
            if (!settable(in, v)) return in->error(v.name + ": cannot be set now");
            assign(v, value[i]);
            if (v.causality == Causality::input) in->inputs_changed = true;
            if (v.causality == Causality::parameter) in->parameters_changed = true;
        }
        return fmi3OK;
    });
}

/// Makes the computed variables among vr[] current: in initialization mode from the parameters
/// and inputs set so far (the unit set up as at fmi3ExitInitializationMode), later after inputs,
/// time or states changed.
fmi3Status refresh(Instance* in, const fmi3ValueReference vr[], size_t n) {
    bool computed = false;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] >= in->unit->vars.size()) return in->error("unknown value reference " + std::to_string(vr[i]));
        const Causality c = in->unit->vars[vr[i]].causality;
        computed = computed || c == Causality::output || c == Causality::local;
    }
    if (!computed) return fmi3OK;
    if (in->mode == Mode::initialization && (in->parameters_changed || !in->unit->initialized)) {
        try {
            in->unit->initialize(in->start_time);
        } catch (const std::exception& e) {
            return in->error(e.what());  // still in initialization mode: the parameters can be corrected
        }
        in->parameters_changed = false;
        in->inputs_changed = false;
    } else if (in->inputs_changed && in->unit->initialized && (in->mode == Mode::initialization || running(in))) {
        in->unit->update_outputs();
        in->inputs_changed = false;
    }
    return fmi3OK;
}

template <typename T, typename Read>
fmi3Status get_values(fmi3Instance c, const fmi3ValueReference vr[], size_t n, T value[], size_t nv, Type type, Read&& read) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (nv != n) return in->error("one value per value reference is expected (scalar variables only)");
        if (const fmi3Status s = refresh(in, vr, n); s != fmi3OK) return s;
        for (size_t i = 0; i < n; ++i) {
            const auto& v = in->unit->vars[vr[i]];
            if (v.type != type) return in->error(v.name + ": wrong type for this variable");
            value[i] = read(v);
        }
        return fmi3OK;
    });
}

fmi3Instance instantiate(fmi3String instanceName, fmi3String token, fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                         bool model_exchange) {
    try {
        auto in = std::make_unique<Instance>();
        in->name = instanceName ? instanceName : "";
        in->env = env;
        in->logger = logger;
        in->logging = loggingOn;
        in->unit = flexarm::fmu::make_unit();
        in->model_exchange = model_exchange;
        if (model_exchange && !in->unit->model_exchange()) {
            in->log(fmi3Error, "logStatusError", std::string(in->unit->model_name()) + " has no model-exchange interface");
            return nullptr;
        }
        const std::string expected = flexarm::fmu::instantiation_token(*in->unit);
        if (!token || expected != token) {
            in->log(fmi3Error, "logStatusError", "instantiation token " + std::string(token ? token : "(null)") + " does not match this binary's " + expected);
            return nullptr;
        }
        return in.release();
    } catch (...) {
        return nullptr;
    }
}

struct SavedState {
    std::vector<char> bytes;
};

std::vector<char> save_instance(const Instance& in) {
    flexarm::fmu::StateWriter w;
    w.put_text("flexarm fmi3 state 1");
    w.put(static_cast<int>(in.mode));
    w.put(in.start_time);
    flexarm::fmu::save_unit(*in.unit, w);
    return std::move(w.bytes);
}

void load_instance(Instance& in, const std::vector<char>& bytes) {
    flexarm::fmu::StateReader r(bytes.data(), bytes.size());
    if (r.get_text() != "flexarm fmi3 state 1") throw std::runtime_error("FMU state: not a state of this FMU");
    int mode = 0;
    r.get(mode);
    if (mode < 0 || mode > static_cast<int>(Mode::failed)) throw std::runtime_error("FMU state: unknown mode");
    r.get(in.start_time);
    flexarm::fmu::load_unit(*in.unit, r, in.start_time);
    in.mode = static_cast<Mode>(mode);
    in.inputs_changed = true;
    in.parameters_changed = !in.unit->initialized;
}

fmi3Status unsupported(fmi3Instance c, const char* what) {
    Instance* in = as_instance(c);
    return in ? in->error(std::string(what) + " is not supported by this FMU") : fmi3Error;
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t, const fmi3String[]) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    in->logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String, fmi3Boolean, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage) {
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage, true);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String, fmi3Boolean, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean, const fmi3ValueReference[], size_t,
                                         fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback) {
    if (eventModeUsed) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "event mode is not supported (hasEventMode = false)");
        return nullptr;
    }
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage, false);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "scheduled execution is not supported");
    return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) { delete as_instance(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean, fmi3Float64) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    if (in->mode != Mode::instantiated) return in->error("fmi3EnterInitializationMode: not in the instantiated state");
    in->unit->time = startTime;
    in->start_time = startTime;
    in->mode = Mode::initialization;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (in->mode != Mode::initialization) return in->error("fmi3ExitInitializationMode: not in initialization mode");
        in->unit->initialize(in->start_time);
        in->inputs_changed = true;
        in->parameters_changed = false;
        in->mode = in->model_exchange ? Mode::event : Mode::step;
        return fmi3OK;
    });
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    in->mode = Mode::event;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    in->mode = Mode::terminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        in->unit = flexarm::fmu::make_unit();
        in->mode = Mode::instantiated;
        in->inputs_changed = true;
        in->parameters_changed = true;
        return fmi3OK;
    });
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 values[], size_t nv) {
    return get_values(c, vr, n, values, nv, Type::real, [](const Variable& v) { return *v.real; });
}
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 values[], size_t nv) {
    return get_values(c, vr, n, values, nv, Type::integer, [](const Variable& v) { return static_cast<fmi3Int64>(*v.integer); });
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean values[], size_t nv) {
    return get_values(c, vr, n, values, nv, Type::boolean, [](const Variable& v) { return static_cast<fmi3Boolean>(*v.boolean); });
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String values[], size_t nv) {
    return get_values(c, vr, n, values, nv, Type::string, [](const Variable& v) { return v.string->c_str(); });
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 values[], size_t nv) {
    return set_values(c, vr, n, values, nv, Type::real, [](Variable& v, fmi3Float64 x) { *v.real = x; });
}
fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int64 values[], size_t nv) {
    return set_values(c, vr, n, values, nv, Type::integer, [](Variable& v, fmi3Int64 x) { *v.integer = x; });
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean values[], size_t nv) {
    return set_values(c, vr, n, values, nv, Type::boolean, [](Variable& v, fmi3Boolean x) { *v.boolean = x; });
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3String values[], size_t nv) {
    return set_values(c, vr, n, values, nv, Type::string, [](Variable& v, fmi3String x) { *v.string = x ? x : ""; });
}

// Types this FMU has no variables of: any value reference is an error.
#define FLEXARM_NO_TYPE(T)                                                                                                          \
    fmi3Status fmi3Get##T(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3##T[], size_t) {                                \
        return n == 0 ? fmi3OK : unsupported(c, "fmi3Get" #T " (no variable of this type)");                                        \
    }                                                                                                                               \
    fmi3Status fmi3Set##T(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3##T[], size_t) {                          \
        return n == 0 ? fmi3OK : unsupported(c, "fmi3Set" #T " (no variable of this type)");                                        \
    }
FLEXARM_NO_TYPE(Float32)
FLEXARM_NO_TYPE(Int8)
FLEXARM_NO_TYPE(UInt8)
FLEXARM_NO_TYPE(Int16)
FLEXARM_NO_TYPE(UInt16)
FLEXARM_NO_TYPE(Int32)
FLEXARM_NO_TYPE(UInt32)
FLEXARM_NO_TYPE(UInt64)
#undef FLEXARM_NO_TYPE

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, size_t[], fmi3Binary[], size_t) {
    return n == 0 ? fmi3OK : unsupported(c, "fmi3GetBinary");
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, const size_t[], const fmi3Binary[], size_t) {
    return n == 0 ? fmi3OK : unsupported(c, "fmi3SetBinary");
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Clock[]) { return n == 0 ? fmi3OK : unsupported(c, "fmi3GetClock"); }
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Clock[]) { return n == 0 ? fmi3OK : unsupported(c, "fmi3SetClock"); }

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t*) { return unsupported(c, "fmi3GetNumberOfVariableDependencies"); }
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[], fmi3DependencyKind[], size_t) {
    return unsupported(c, "fmi3GetVariableDependencies");
}
// FMU state (canGetAndSetFMUState, canSerializeFMUState): the instance's mode and start time, the
// parameters' and inputs' values and the unit's run state, as bytes.
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* state) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (!state) return in->error("fmi3GetFMUState: FMUState is null");
        if (in->inputs_changed && in->unit->initialized && running(in)) {
            in->unit->update_outputs();
            in->inputs_changed = false;
        }
        auto bytes = save_instance(*in);
        if (*state) static_cast<SavedState*>(*state)->bytes = std::move(bytes);
        else *state = new SavedState{std::move(bytes)};
        return fmi3OK;
    });
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (!state) return in->error("fmi3SetFMUState: FMUState is null");
        load_instance(*in, static_cast<SavedState*>(state)->bytes);
        return fmi3OK;
    });
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState* state) {
    if (!as_instance(c)) return fmi3Error;
    if (state) {
        delete static_cast<SavedState*>(*state);
        *state = nullptr;
    }
    return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t* size) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    if (!state || !size) return in->error("fmi3SerializedFMUStateSize: null argument");
    *size = static_cast<SavedState*>(state)->bytes.size();
    return fmi3OK;
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    if (!state || !bytes) return in->error("fmi3SerializeFMUState: null argument");
    const auto& b = static_cast<SavedState*>(state)->bytes;
    if (size < b.size()) return in->error("fmi3SerializeFMUState: the buffer holds " + std::to_string(size) + " bytes, the state needs " + std::to_string(b.size()));
    std::memcpy(bytes, b.data(), b.size());
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState* state) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    if (!state || (!bytes && size > 0)) return in->error("fmi3DeserializeFMUState: null argument");
    try {
        std::vector<char> b(reinterpret_cast<const char*>(bytes), reinterpret_cast<const char*>(bytes) + size);
        Instance scratch;  // check that it reads back before handing it out
        scratch.unit = flexarm::fmu::make_unit();
        load_instance(scratch, b);
        if (*state) static_cast<SavedState*>(*state)->bytes = std::move(b);
        else *state = new SavedState{std::move(b)};
        return fmi3OK;
    } catch (const std::exception& e) {
        return in->error(e.what());
    }
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t, const fmi3Float64[], size_t,
                                        fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t, const fmi3Float64[], size_t,
                                    fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetAdjointDerivative");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[], fmi3IntervalQualifier[]) {
    return unsupported(c, "clocks");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) { return unsupported(c, "clocks"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return as_instance(c) ? fmi3OK : fmi3Error; }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean* discreteStatesNeedUpdate, fmi3Boolean* terminateSimulation,
                                    fmi3Boolean* nominalsOfContinuousStatesChanged, fmi3Boolean* valuesOfContinuousStatesChanged,
                                    fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    double next = 0.0;
    const bool defined = in->unit->next_time_event(in->unit->time, next);
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = fmi3False;
    if (nextEventTimeDefined) *nextEventTimeDefined = defined;
    if (nextEventTime) *nextEventTime = defined ? next : 0.0;
    return fmi3OK;
}

// ---- Model exchange
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    in->mode = Mode::continuous;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation) {
    if (!as_instance(c)) return fmi3Error;
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        in->unit->set_time(time);
        return fmi3OK;
    });
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (nx != in->unit->state_count()) return in->error("fmi3SetContinuousStates: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->set_states(x);
        return fmi3OK;
    });
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (nx != in->unit->state_count()) return in->error("fmi3GetContinuousStateDerivatives: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->get_derivatives(derivatives);
        return fmi3OK;
    });
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64[], size_t ni) { return ni == 0 ? fmi3OK : unsupported(c, "event indicators"); }

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi3Status {
        if (nx != in->unit->state_count()) return in->error("fmi3GetContinuousStates: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->get_states(x);
        return fmi3OK;
    });
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t nx) {
    if (!as_instance(c)) return fmi3Error;
    for (size_t i = 0; i < nx; ++i) nominals[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
    if (!as_instance(c)) return fmi3Error;
    *n = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    *n = in->unit->state_count();
    return fmi3OK;
}

// ---- Co-simulation
fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    in->mode = Mode::step;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize, fmi3Boolean,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
    Instance* in = as_instance(c);
    if (!in) return fmi3Error;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = in->unit->time;
    if (in->mode != Mode::step) return in->error("fmi3DoStep: the FMU is not in step mode (not initialized, or stopped)");
    try {
        if (in->inputs_changed && in->unit->feedthrough()) in->unit->update_outputs();
        in->unit->do_step(currentCommunicationPoint, communicationStepSize);
        in->inputs_changed = true;
        *lastSuccessfulTime = in->unit->time;
        return fmi3OK;
    } catch (const flexarm::fmu::Stopped& e) {
        // A stop rule ends the run: fmi3OK with terminateSimulation (fmi3Discard would mean "the
        // FMU is as before the call"); the outputs are those of the last sample that passed.
        *lastSuccessfulTime = e.last_time;
        *terminateSimulation = fmi3True;
        in->mode = Mode::terminated;
        in->log(fmi3Warning, "logStatusWarning", e.what());
        return fmi3OK;
    } catch (const std::exception& e) {
        in->mode = Mode::failed;
        return in->error(e.what());
    }
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference, fmi3Float64) { return unsupported(c, "fmi3ActivateModelPartition"); }

}  // extern "C"
