// What every flexarm FMU is, independent of the FMI version: its variables, its lifecycle
// (parameters set, then initialize once, then steps) and, for model exchange, its states.
// fmi2.cpp and fmi3.cpp wrap a Unit in each standard's C interface.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace flexarm::fmu {

enum class Type { real, integer, boolean, string };
enum class Causality { independent, parameter, input, output, local };

/// One FMI variable; its value reference is its index in Unit::vars.
struct Variable {
    std::string name;
    Type type{Type::real};
    Causality causality{Causality::parameter};
    std::string unit;
    std::string description;
    double* real{nullptr};
    long long* integer{nullptr};
    bool* boolean{nullptr};
    std::string* string{nullptr};
    std::string start;  ///< the start value as XML text; empty when the variable has none
    int derivative_of{-1};  ///< model exchange: index of the state this variable is the derivative of
    bool state{false};      ///< model exchange: a continuous state
};

/// The shortest decimal text that reads back as exactly `v` (0.35, not 0.34999999999999998).
inline std::string number_text(double v) {
    char buf[32];
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

/// An FMU state as bytes (fmi2GetFMUstate, fmi3SerializeFMUState): values in the machine's own
/// representation, read back only by the same binary.
class StateWriter {
public:
    template <typename T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const char*>(&v);
        bytes.insert(bytes.end(), p, p + sizeof(T));
    }
    void put_text(const std::string& s) {
        put(static_cast<std::uint64_t>(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }
    std::vector<char> bytes;
};

class StateReader {
public:
    StateReader(const char* p, std::size_t n) : p_(p), end_(p + n) {}
    template <typename T>
    void get(T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        std::memcpy(&v, p_, sizeof(T));
        p_ += sizeof(T);
    }
    std::string get_text() {
        std::uint64_t n = 0;
        get(n);
        need(n);
        std::string s(p_, p_ + n);
        p_ += n;
        return s;
    }
    bool done() const { return p_ == end_; }

private:
    void need(std::uint64_t n) const {
        if (static_cast<std::uint64_t>(end_ - p_) < n) throw std::runtime_error("FMU state: the serialized state is truncated");
    }
    const char* p_;
    const char* end_;
};

/// A step that cannot be taken (bad communication point or step size): the FMU reports an error.
struct StepError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// A run stopped by the core's stop rules (diverged, safety limit): the FMU reports that it
/// computed only up to `last_time` and terminates.
struct Stopped : std::runtime_error {
    double last_time;
    Stopped(const std::string& what, double t) : std::runtime_error(what), last_time(t) {}
};

class Unit {
public:
    virtual ~Unit() = default;
    Unit() = default;
    Unit(const Unit&) = delete;
    Unit& operator=(const Unit&) = delete;

    std::vector<Variable> vars;  ///< value reference = index; 0 is time

    virtual const char* model_name() const = 0;
    virtual const char* description() const = 0;
    /// Whether a co-simulation output depends on the inputs at the same instant.
    virtual bool feedthrough() const { return false; }

    /// Validates the parameters (throws ValidationError naming the key) and sets up the run at t0.
    virtual void initialize(double t0) = 0;
    /// Co-simulation: advances from t to t + h (throws StepError or Stopped).
    virtual void do_step(double t, double h) = 0;
    /// Recomputes the outputs and derivatives after inputs, time or states changed.
    virtual void update_outputs() {}
    /// The run's internal state (after initialize), beyond the variables' values; load() ends with
    /// the outputs recomputed.
    virtual void save(StateWriter&) const {}
    virtual void load(StateReader&) {}

    // Model exchange (units with continuous states only).
    virtual bool model_exchange() const { return false; }
    virtual std::size_t state_count() const { return 0; }
    virtual void get_states(double*) const {}
    virtual void set_states(const double*) {}
    virtual void get_derivatives(double*) {}
    virtual void set_time(double t) { time = t; }
    /// Model exchange: the next time event after t (a disturbance step), if any.
    virtual bool next_time_event(double /*t*/, double& /*next*/) const { return false; }

    double time{0.0};
    bool initialized{false};

protected:
    Variable& add_time() {
        Variable v;
        v.name = "time";
        v.type = Type::real;
        v.causality = Causality::independent;
        v.unit = "s";
        v.description = "Simulation time.";
        v.real = &time;
        vars.push_back(std::move(v));
        return vars.back();
    }
    void add_signal(Causality c, const std::string& name, const std::string& unit, const std::string& doc, double* p,
                    bool with_start = false) {
        Variable v;
        v.name = name;
        v.type = Type::real;
        v.causality = c;
        v.unit = unit;
        v.description = doc;
        v.real = p;
        if (with_start) v.start = number_text(*p);
        vars.push_back(std::move(v));
    }
};

/// A new instance of the unit this library is built for (defined by the unit's source file).
std::unique_ptr<Unit> make_unit();

/// A token that changes whenever the variables do: FNV-1a over names, types, causalities, units
/// and start values, written as a GUID. The XML and the binary compute it from the same list.
inline std::string instantiation_token(const Unit& u) {
    std::uint64_t h1 = 1469598103934665603ULL, h2 = 1099511628211ULL ^ 0x9e3779b97f4a7c15ULL;
    auto mix = [&](const std::string& s) {
        for (unsigned char c : s) {
            h1 = (h1 ^ c) * 1099511628211ULL;
            h2 = (h2 ^ c) * 0x100000001b3ULL + 0x9e37ULL;
        }
        h1 = (h1 ^ 0xff) * 1099511628211ULL;
    };
    mix(u.model_name());
    for (const auto& v : u.vars) {
        mix(v.name);
        mix(std::to_string(static_cast<int>(v.type)) + std::to_string(static_cast<int>(v.causality)));
        mix(v.unit);
        mix(v.start);
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(h1 >> 32),
                  static_cast<unsigned>((h1 >> 16) & 0xffff), static_cast<unsigned>(h1 & 0xffff), static_cast<unsigned>(h2 >> 48),
                  static_cast<unsigned long long>(h2 & 0xffffffffffffULL));
    return buf;
}

/// Writes what an FMU state holds beyond the wrapper's own fields: the parameters' and inputs'
/// values, then (after initialization) the unit's run state.
inline void save_unit(const Unit& u, StateWriter& w) {
    w.put_text(instantiation_token(u));
    for (const auto& v : u.vars) {
        if (v.causality != Causality::parameter && v.causality != Causality::input) continue;
        switch (v.type) {
            case Type::real: w.put(*v.real); break;
            case Type::integer: w.put(*v.integer); break;
            case Type::boolean: w.put(*v.boolean); break;
            case Type::string: w.put_text(*v.string); break;
        }
    }
    w.put(u.initialized);
    if (u.initialized) u.save(w);
}

/// Restores what save_unit wrote; an initialized state is set up again from its parameters
/// (initialize at the run's start time t0) and then takes the saved run state.
inline void load_unit(Unit& u, StateReader& r, double t0) {
    if (r.get_text() != instantiation_token(u)) throw std::runtime_error("FMU state: saved by another FMU (the instantiation token differs)");
    for (auto& v : u.vars) {
        if (v.causality != Causality::parameter && v.causality != Causality::input) continue;
        switch (v.type) {
            case Type::real: r.get(*v.real); break;
            case Type::integer: r.get(*v.integer); break;
            case Type::boolean: r.get(*v.boolean); break;
            case Type::string: *v.string = r.get_text(); break;
        }
    }
    bool initialized = false;
    r.get(initialized);
    if (initialized) {
        u.initialize(t0);
        u.load(r);
    }
    if (!r.done()) throw std::runtime_error("FMU state: the serialized state has trailing bytes");
}

/// The most RK4 steps one communication step may take (about a second of work): a longer step is
/// refused with an error before any work is done.
constexpr long long kMaxStepsPerCommunicationStep = 1000000;

/// Refuses a communication step `h` that is not a finite number > 0 or that needs more than
/// kMaxStepsPerCommunicationStep steps of `dt` (StepError), before any work is done. The runner
/// (flexarm/sim/runner.hpp, HostSteps) takes the step itself.
inline void check_step(double h, double dt, const char* what) {
    if (!(h > 0.0) || !std::isfinite(h))
        throw StepError(std::string("communication step must be a finite number > 0 (got ") + number_text(h) + ")");
    const double steps = std::ceil(h / dt - 1e-9);
    if (!(steps <= static_cast<double>(kMaxStepsPerCommunicationStep)))
        throw StepError(std::string("communication step ") + number_text(h) + " s needs " + number_text(steps) + " RK4 steps of " + what + " = " +
                        number_text(dt) + " s; at most " + std::to_string(kMaxStepsPerCommunicationStep) + " are taken in one step");
}

}  // namespace flexarm::fmu
