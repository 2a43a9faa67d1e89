// The FMI 2.0 C interface (co-simulation and model exchange) over a flexarm::fmu::Unit.
#include <cstdarg>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "fmi2Functions.h"
#include "unit.hpp"

using flexarm::fmu::Causality;
using flexarm::fmu::Type;
using flexarm::fmu::Unit;

namespace {

enum class Mode { instantiated, initialization, running, terminated, failed };

struct Instance {
    std::unique_ptr<Unit> unit;
    std::string name;
    fmi2CallbackFunctions cb{};
    bool logging{false};
    bool model_exchange{false};
    Mode mode{Mode::instantiated};
    double start_time{0.0};
    double last_successful_time{0.0};
    bool terminated_by_unit{false};
    bool inputs_changed{true};
    bool parameters_changed{true};

    void log(fmi2Status status, const char* category, const std::string& msg) const {
        if (!cb.logger) return;
        if (status == fmi2OK && !logging) return;
        cb.logger(cb.componentEnvironment, name.c_str(), status, category, "%s", msg.c_str());
    }
    fmi2Status error(const std::string& msg) {
        log(fmi2Error, "logStatusError", msg);
        return fmi2Error;
    }
};

Instance* as_instance(fmi2Component c) { return static_cast<Instance*>(c); }

/// Runs `f` and turns a C++ exception into a logged fmi2Error.
template <typename F>
fmi2Status guarded(Instance* in, F&& f) {
    if (!in) return fmi2Error;
    try {
        return f();
    } catch (const std::exception& e) {
        in->mode = Mode::failed;
        return in->error(e.what());
    }
}

bool settable(const Instance* in, const flexarm::fmu::Variable& v) {
    switch (v.causality) {
        case Causality::parameter:
            return in->mode == Mode::instantiated || in->mode == Mode::initialization;
        case Causality::input:
            return in->mode != Mode::terminated && in->mode != Mode::failed;
        default:
            return false;
    }
}

template <typename T, typename Assign>
fmi2Status set_values(fmi2Component c, const fmi2ValueReference vr[], size_t n, const T value[], Type type, Assign&& assign) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        for (size_t i = 0; i < n; ++i) {
            if (vr[i] >= in->unit->vars.size()) return in->error("unknown value reference " + std::to_string(vr[i]));
            auto& v = in->unit->vars[vr[i]];
            if (v.type != type) return in->error(v.name + ": wrong type for this variable");
            if (!settable(in, v)) return in->error(v.name + ": cannot be set now");
            assign(v, value[i]);
            if (v.causality == Causality::input) in->inputs_changed = true;
            if (v.causality == Causality::parameter) in->parameters_changed = true;
        }
        return fmi2OK;
    });
}

/// Makes the computed variables among vr[] current: in initialization mode from the parameters
/// and inputs set so far (the unit set up as at fmi2ExitInitializationMode), later after inputs,
/// time or states changed.
fmi2Status refresh(Instance* in, const fmi2ValueReference vr[], size_t n) {
    bool computed = false;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] >= in->unit->vars.size()) return in->error("unknown value reference " + std::to_string(vr[i]));
        const Causality c = in->unit->vars[vr[i]].causality;
        computed = computed || c == Causality::output || c == Causality::local;
    }
    if (!computed) return fmi2OK;
    if (in->mode == Mode::initialization && (in->parameters_changed || !in->unit->initialized)) {
        try {
            in->unit->initialize(in->start_time);
        } catch (const std::exception& e) {
            return in->error(e.what());  // still in initialization mode: the parameters can be corrected
        }
        in->parameters_changed = false;
        in->inputs_changed = false;
    } else if (in->inputs_changed && in->unit->initialized && (in->mode == Mode::initialization || in->mode == Mode::running)) {
        in->unit->update_outputs();
        in->inputs_changed = false;
    }
    return fmi2OK;
}

template <typename T, typename Read>
fmi2Status get_values(fmi2Component c, const fmi2ValueReference vr[], size_t n, T value[], Type type, Read&& read) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (const fmi2Status s = refresh(in, vr, n); s != fmi2OK) return s;
        for (size_t i = 0; i < n; ++i) {
            const auto& v = in->unit->vars[vr[i]];
            if (v.type != type) return in->error(v.name + ": wrong type for this variable");
            value[i] = read(v);
        }
        return fmi2OK;
    });
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t, const fmi2String[]) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    in->logging = loggingOn != fmi2False;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID, fmi2String, const fmi2CallbackFunctions* functions,
                              fmi2Boolean, fmi2Boolean loggingOn) {
    try {
        auto in = std::make_unique<Instance>();
        in->name = instanceName ? instanceName : "";
        if (functions) in->cb = *functions;
        in->logging = loggingOn != fmi2False;
        in->unit = flexarm::fmu::make_unit();
        in->model_exchange = fmuType == fmi2ModelExchange;
        if (in->model_exchange && !in->unit->model_exchange()) {
            in->log(fmi2Error, "logStatusError", std::string(in->unit->model_name()) + " has no model-exchange interface");
            return nullptr;
        }
        const std::string token = flexarm::fmu::instantiation_token(*in->unit);
        if (!fmuGUID || token != fmuGUID) {
            in->log(fmi2Error, "logStatusError", "GUID " + std::string(fmuGUID ? fmuGUID : "(null)") + " does not match this binary's " + token);
            return nullptr;
        }
        return in.release();
    } catch (...) {
        return nullptr;
    }
}

void fmi2FreeInstance(fmi2Component c) { delete as_instance(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (in->mode != Mode::instantiated) return in->error("fmi2SetupExperiment is allowed only after fmi2Instantiate");
    in->start_time = startTime;
    in->unit->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (in->mode != Mode::instantiated) return in->error("fmi2EnterInitializationMode: not in the instantiated state");
    in->mode = Mode::initialization;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (in->mode != Mode::initialization) return in->error("fmi2ExitInitializationMode: not in initialization mode");
        in->unit->initialize(in->start_time);
        in->last_successful_time = in->start_time;
        in->inputs_changed = true;
        in->parameters_changed = false;
        in->mode = Mode::running;
        return fmi2OK;
    });
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    in->mode = Mode::terminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        in->unit = flexarm::fmu::make_unit();
        in->mode = Mode::instantiated;
        in->terminated_by_unit = false;
        in->inputs_changed = true;
        in->parameters_changed = true;
        return fmi2OK;
    });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    return get_values(c, vr, n, value, Type::real, [](const flexarm::fmu::Variable& v) { return *v.real; });
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    return get_values(c, vr, n, value, Type::integer, [](const flexarm::fmu::Variable& v) { return static_cast<fmi2Integer>(*v.integer); });
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    return get_values(c, vr, n, value, Type::boolean, [](const flexarm::fmu::Variable& v) { return *v.boolean ? fmi2True : fmi2False; });
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    return get_values(c, vr, n, value, Type::string, [](const flexarm::fmu::Variable& v) { return v.string->c_str(); });
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    return set_values(c, vr, n, value, Type::real, [](flexarm::fmu::Variable& v, fmi2Real x) { *v.real = x; });
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    return set_values(c, vr, n, value, Type::integer, [](flexarm::fmu::Variable& v, fmi2Integer x) { *v.integer = x; });
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    return set_values(c, vr, n, value, Type::boolean, [](flexarm::fmu::Variable& v, fmi2Boolean x) { *v.boolean = x != fmi2False; });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    return set_values(c, vr, n, value, Type::string, [](flexarm::fmu::Variable& v, fmi2String x) { *v.string = x ? x : ""; });
}

// ---- FMU state (canGetAndSetFMUstate, canSerializeFMUstate): the instance's mode and times, the
// parameters' and inputs' values and the unit's run state, as bytes.
struct SavedState {
    std::vector<char> bytes;
};

static std::vector<char> save_instance(const Instance& in) {
    flexarm::fmu::StateWriter w;
    w.put_text("flexarm fmi2 state 1");
    w.put(static_cast<int>(in.mode));
    w.put(in.start_time);
    w.put(in.last_successful_time);
    w.put(in.terminated_by_unit);
    flexarm::fmu::save_unit(*in.unit, w);
    return std::move(w.bytes);
}

static void load_instance(Instance& in, const std::vector<char>& bytes) {
    flexarm::fmu::StateReader r(bytes.data(), bytes.size());
    if (r.get_text() != "flexarm fmi2 state 1") throw std::runtime_error("FMU state: not a state of this FMU");
    int mode = 0;
    r.get(mode);
    if (mode < 0 || mode > static_cast<int>(Mode::failed)) throw std::runtime_error("FMU state: unknown mode");
    r.get(in.start_time);
    r.get(in.last_successful_time);
    r.get(in.terminated_by_unit);
    flexarm::fmu::load_unit(*in.unit, r, in.start_time);
    in.mode = static_cast<Mode>(mode);
    in.inputs_changed = true;
    in.parameters_changed = !in.unit->initialized;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (!state) return in->error("fmi2GetFMUstate: FMUstate is null");
        if (in->inputs_changed && in->unit->initialized && in->mode == Mode::running) {
            in->unit->update_outputs();
            in->inputs_changed = false;
        }
        auto bytes = save_instance(*in);
        if (*state) static_cast<SavedState*>(*state)->bytes = std::move(bytes);
        else *state = new SavedState{std::move(bytes)};
        return fmi2OK;
    });
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (!state) return in->error("fmi2SetFMUstate: FMUstate is null");
        load_instance(*in, static_cast<SavedState*>(state)->bytes);
        return fmi2OK;
    });
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
    if (!as_instance(c)) return fmi2Error;
    if (state) {
        delete static_cast<SavedState*>(*state);
        *state = nullptr;
    }
    return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (!state || !size) return in->error("fmi2SerializedFMUstateSize: null argument");
    *size = static_cast<SavedState*>(state)->bytes.size();
    return fmi2OK;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (!state || !bytes) return in->error("fmi2SerializeFMUstate: null argument");
    const auto& b = static_cast<SavedState*>(state)->bytes;
    if (size < b.size()) return in->error("fmi2SerializeFMUstate: the buffer holds " + std::to_string(size) + " bytes, the state needs " + std::to_string(b.size()));
    std::memcpy(bytes, b.data(), b.size());
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate* state) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (!state || (!bytes && size > 0)) return in->error("fmi2DeSerializeFMUstate: null argument");
    try {
        std::vector<char> b(bytes, bytes + size);
        // Check that it reads back (into a scratch instance) before handing it out.
        Instance scratch;
        scratch.unit = flexarm::fmu::make_unit();
        load_instance(scratch, b);
        if (*state) static_cast<SavedState*>(*state)->bytes = std::move(b);
        else *state = new SavedState{std::move(b)};
        return fmi2OK;
    } catch (const std::exception& e) {
        return in->error(e.what());
    }
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]) {
    return as_instance(c) ? as_instance(c)->error("fmi2GetDirectionalDerivative is not supported") : fmi2Error;
}

// ---- Co-simulation
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], const fmi2Real[]) {
    return as_instance(c) ? as_instance(c)->error("input derivatives are not supported") : fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], fmi2Real[]) {
    return as_instance(c) ? as_instance(c)->error("output derivatives are not supported") : fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (in->mode != Mode::running) return in->error("fmi2DoStep: the FMU is not initialized or has stopped");
    try {
        if (in->inputs_changed && in->unit->feedthrough()) in->unit->update_outputs();
        in->unit->do_step(currentCommunicationPoint, communicationStepSize);
        in->inputs_changed = true;
        in->last_successful_time = in->unit->time;
        return fmi2OK;
    } catch (const flexarm::fmu::Stopped& e) {
        in->last_successful_time = e.last_time;
        in->terminated_by_unit = true;
        in->mode = Mode::terminated;
        in->log(fmi2Discard, "logStatusDiscard", e.what());
        return fmi2Discard;
    } catch (const std::exception& e) {
        in->mode = Mode::failed;
        return in->error(e.what());
    }
}

fmi2Status fmi2CancelStep(fmi2Component c) { return as_instance(c) ? as_instance(c)->error("fmi2CancelStep: steps are synchronous") : fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) { return as_instance(c) ? as_instance(c)->error("fmi2GetStatus is not supported") : fmi2Error; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return in->error("fmi2GetRealStatus: only fmi2LastSuccessfulTime is available");
    *value = in->last_successful_time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) { return as_instance(c) ? as_instance(c)->error("fmi2GetIntegerStatus is not supported") : fmi2Error; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    if (s != fmi2Terminated) return in->error("fmi2GetBooleanStatus: only fmi2Terminated is available");
    *value = in->terminated_by_unit ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) { return as_instance(c) ? as_instance(c)->error("fmi2GetStringStatus is not supported") : fmi2Error; }

// ---- Model exchange
fmi2Status fmi2EnterEventMode(fmi2Component c) { return as_instance(c) ? fmi2OK : fmi2Error; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    double next = 0.0;
    const bool defined = in->unit->next_time_event(in->unit->time, next);
    info->nextEventTimeDefined = defined ? fmi2True : fmi2False;
    info->nextEventTime = defined ? next : 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return as_instance(c) ? fmi2OK : fmi2Error; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean* enterEventMode, fmi2Boolean* terminateSimulation) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        in->unit->set_time(time);
        return fmi2OK;
    });
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (nx != in->unit->state_count()) return in->error("fmi2SetContinuousStates: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->set_states(x);
        return fmi2OK;
    });
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (nx != in->unit->state_count()) return in->error("fmi2GetDerivatives: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->get_derivatives(derivatives);
        return fmi2OK;
    });
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t ni) {
    Instance* in = as_instance(c);
    if (!in) return fmi2Error;
    return ni == 0 ? fmi2OK : in->error("this FMU has no event indicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Instance* in = as_instance(c);
    return guarded(in, [&]() -> fmi2Status {
        if (nx != in->unit->state_count()) return in->error("fmi2GetContinuousStates: expected " + std::to_string(in->unit->state_count()) + " states");
        in->unit->get_states(x);
        return fmi2OK;
    });
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    if (!as_instance(c)) return fmi2Error;
    for (size_t i = 0; i < nx; ++i) x_nominal[i] = 1.0;
    return fmi2OK;
}

}  // extern "C"
