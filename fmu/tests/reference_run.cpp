// The core's own run of a scenario, for the FMU tests: the default scenario with KEY=VALUE
// overrides (number, integer and choice keys of the description table), trace CSV on stdout.
//   flexarm_fmu_reference [KEY=VALUE ...] > trace.csv
// With --plant-torque U: the plant alone under the constant motor torque U (and the scenario's
// disturbances), RK4 at sim.dt on [q, q', theta, theta']; columns t,q,q_dot,theta,theta_dot. With
// plant.kind=flexible_link: the link alone under U (LinkPlantLoop on the runner), its trace's columns.
#include <cstdlib>
#include <iostream>
#include <string>

#include <flexarm/flexarm.hpp>

int main(int argc, char** argv) {
    using namespace flexarm;
    Scenario sc;
    bool plant_only = false;
    double torque = 0.0;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--plant-torque" && i + 1 < argc) {
                plant_only = true;
                torque = std::stod(argv[++i]);
                continue;
            }
            const auto eq = a.find('=');
            if (eq == std::string::npos) throw ValidationError(a, "expected KEY=VALUE");
            const std::string key = a.substr(0, eq), value = a.substr(eq + 1);
            bool found = false;
            describe(sc, [&](const Field& f, auto&& field) {
                using T = std::decay_t<decltype(field)>;
                if (std::string(f.section) + "." + f.key != key) return;
                if constexpr (std::is_same_v<T, double>) {
                    field = std::stod(value);
                    found = true;
                } else if constexpr (std::is_same_v<T, long long>) {
                    field = std::stoll(value);
                    found = true;
                } else if constexpr (std::is_same_v<T, std::string>) {
                    field = value;
                    found = true;
                } else if constexpr (std::is_same_v<T, std::optional<double>>) {
                    field = std::stod(value);
                    found = true;
                }
            });
            if (!found) throw ValidationError(key, "not a number, integer or choice key");
        }
        sc.validate();
    } catch (const ValidationError& e) {
        std::cerr << e.what() << "\n";
        return 2;
    }
    if (plant_only && sc.plant.kind == "flexible_link") {  // the link alone on the runner (LinkPlantLoop)
        try {
            validate_link_modes(sc);
            validate_flexible_link(sc);
        } catch (const ValidationError& e) {
            std::cerr << e.what() << "\n";
            return 2;
        }
        const LinkLoop L(sc);
        const LinkLoopSignals S(L);
        LinkPlantLoop loop(L, S);
        loop.torque = torque;
        const Result r = run_sampled(loop);
        write_trace_csv(std::cout, r.trace);
        std::cerr << r.summary.status << "\n";
        return r.summary.ok() ? 0 : 3;
    }
    if (plant_only) {
        const FlexibleJoint1 plant(sc.plant);
        using X = FlexibleJoint1::State;
        X x(sc.initial.state[0], sc.initial.state[1], sc.initial.state[2], sc.initial.state[3]), next;
        Rk4Data<X> w;
        auto f = [&](int, double t, const X& xs, X& xd) {
            plant_derivative(plant, xs, {torque, disturbance(sc.disturbance.link, t), disturbance(sc.disturbance.motor, t)}, xd);
        };
        std::cout << "t,q,q_dot,theta,theta_dot\n";
        for (long long k = 0;; ++k) {
            const double t = static_cast<double>(k) * sc.sim.dt;
            std::string line;
            append_number(line, t);
            for (int i = 0; i < 4; ++i) {
                line += ',';
                append_number(line, x[i]);
            }
            std::cout << line << "\n";
            if (k == sc.steps()) break;
            rk4_step(f, t, x, sc.sim.dt, w, next);
            x = next;
        }
        return 0;
    }
    const Result r = simulate(sc);
    write_trace_csv(std::cout, r.trace);
    std::cerr << r.summary.status << "\n";
    return r.summary.ok() ? 0 : 3;
}
