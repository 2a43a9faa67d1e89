// flexarm-arm-pd-loop: the baseline of make bench's fixed-step arm rows. The loop an engineer writes
// on Pinocchio without flexarm: the same elastic-joint plant as flexarm's arm (links by
// pinocchio::aba, motors J_m theta'' = u - tau_s - b_m theta', tau_s = K (theta - q) + D (theta' - q'),
// link damping b_l), RK4 at a fixed step, the state kept at every step, and a plain motor PD with
// gravity feed-forward instead of flexarm's adaptive law:
//   theta_d = q_d + K^-1 g(q_d),  u = g(q_d) + k_pm (theta_d - theta) + k_dm (q_d' - theta')
// ("gravity_feedforward": false drops g: u = k_pm (q_d - theta) + k_dm (q_d' - theta'), the cheapest loop, which
// lets the arm sag), evaluated at every RK4 stage (continuous) or once per controller sample and held
// (sampled).
//   flexarm-arm-pd-loop '<json>' prints {"cpu_s": [..], "q_final": [..]}: the process CPU time of
//   each of `repeats` runs. The JSON (written by bench/bench.py from the scenario) holds urdf,
//   locked (joint names), gravity, K, D, J_m, b_m, b_l, k_pm, k_dm, q0, offset, scale, amplitudes,
//   frequencies, phases, ref_offset, dt, steps, sample_steps (0: continuous), gravity_feedforward,
//   repeats; an empty b_l takes the URDF's joint damping, as flexarm does.
#include <cmath>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace {

using Vec = Eigen::VectorXd;

Vec vec(const nlohmann::json& j) {
    Vec v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    return v;
}

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Loop {
    pinocchio::Model model;
    mutable pinocchio::Data data;
    Vec K, D, Jm, bm, bl, kpm, kdm, off, scale, amp, w, ph;
    double ref_offset = 0.0;
    bool gravity = true;
    int n = 0;

    /// q_d, q_d', q_d'' at t (flexarm's arm reference: offset + scale * r(t)).
    void reference(double t, Vec& qd, Vec& qdd, Vec& qddd) const {
        double r = ref_offset, rd = 0.0, rdd = 0.0;
        for (Eigen::Index i = 0; i < amp.size(); ++i) {
            const double a = w[i] * t + ph[i];
            r += amp[i] * std::sin(a);
            rd += amp[i] * w[i] * std::cos(a);
            rdd -= amp[i] * w[i] * w[i] * std::sin(a);
        }
        qd = off + scale * r;
        qdd = scale * rd;
        qddd = scale * rdd;
    }

    /// The plain PD with gravity feed-forward at q_d.
    void control(double t, const Vec& x, Vec& u) const {
        Vec qd(n), vd(n), ad(n);
        reference(t, qd, vd, ad);
        if (!gravity) {
            u = (kpm.array() * (qd - x.segment(2 * n, n)).array() + kdm.array() * (vd - x.segment(3 * n, n)).array()).matrix();
            return;
        }
        const Vec g = pinocchio::computeGeneralizedGravity(model, data, qd);
        const Vec th_d = qd + (g.array() / K.array()).matrix();
        u = g + (kpm.array() * (th_d - x.segment(2 * n, n)).array() + kdm.array() * (vd - x.segment(3 * n, n)).array()).matrix();
    }

    void derivative(const Vec& x, const Vec& u, Vec& dx) const {
        const auto q = x.segment(0, n), v = x.segment(n, n), th = x.segment(2 * n, n), thd = x.segment(3 * n, n);
        const Vec tau_s = (K.array() * (th - q).array() + D.array() * (thd - v).array()).matrix();
        const Vec tau_l = tau_s - (bl.array() * v.array()).matrix();
        pinocchio::aba(model, data, q, v, tau_l);
        dx.segment(0, n) = v;
        dx.segment(n, n) = data.ddq;
        dx.segment(2 * n, n) = thd;
        dx.segment(3 * n, n) = ((u - tau_s - (bm.array() * thd.array()).matrix()).array() / Jm.array()).matrix();
    }
};

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: flexarm-arm-pd-loop '<json>' (bench/bench.py writes it)\n";
        return 2;
    }
    const auto j = nlohmann::json::parse(argv[1]);
    Loop L;
    pinocchio::Model full;
    pinocchio::urdf::buildModel(j["urdf"].get<std::string>(), full);
    std::vector<pinocchio::JointIndex> locked;
    for (const auto& name : j["locked"]) locked.push_back(full.getJointId(name.get<std::string>()));
    L.model = locked.empty() ? full : pinocchio::buildReducedModel(full, locked, pinocchio::neutral(full));
    L.model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -j["gravity"].get<double>()));
    L.data = pinocchio::Data(L.model);
    L.n = L.model.nv;
    L.K = vec(j["K"]), L.D = vec(j["D"]), L.Jm = vec(j["J_m"]), L.bm = vec(j["b_m"]);
    L.bl = j["b_l"].empty() ? Vec(L.model.damping) : vec(j["b_l"]);
    L.kpm = vec(j["k_pm"]), L.kdm = vec(j["k_dm"]), L.off = vec(j["offset"]), L.scale = vec(j["scale"]);
    L.amp = vec(j["amplitudes"]), L.w = vec(j["frequencies"]), L.ph = vec(j["phases"]);
    L.ref_offset = j["ref_offset"].get<double>();
    L.gravity = j["gravity_feedforward"].get<bool>();
    const int n = L.n;
    const double dt = j["dt"].get<double>();
    const long steps = j["steps"].get<long>();
    const long sample_steps = j["sample_steps"].get<long>();
    const int repeats = j["repeats"].get<int>();
    const Vec q0 = vec(j["q0"]);

    nlohmann::json out;
    out["cpu_s"] = nlohmann::json::array();
    std::vector<double> trace;
    Vec x(4 * n), xs(4 * n), k1(4 * n), k2(4 * n), k3(4 * n), k4(4 * n), u(n), held(n);
    for (int rep = 0; rep < repeats; ++rep) {
        x.setZero();
        x.segment(0, n) = q0;
        x.segment(2 * n, n) = q0 + (pinocchio::computeGeneralizedGravity(L.model, L.data, q0).array() / L.K.array()).matrix();
        trace.assign(static_cast<std::size_t>((steps + 1) * 4 * n), 0.0);
        const double c0 = cpu_seconds();
        std::copy(x.data(), x.data() + 4 * n, trace.begin());
        for (long k = 0; k < steps; ++k) {
            const double t = static_cast<double>(k) * dt;
            auto law = [&](double ts, const Vec& xs, Vec& us) {
                if (sample_steps > 0) us = held;
                else L.control(ts, xs, us);
            };
            if (sample_steps > 0 && k % sample_steps == 0) L.control(t, x, held);
            law(t, x, u);
            L.derivative(x, u, k1);
            xs = x + 0.5 * dt * k1;
            law(t + 0.5 * dt, xs, u);
            L.derivative(xs, u, k2);
            xs = x + 0.5 * dt * k2;
            law(t + 0.5 * dt, xs, u);
            L.derivative(xs, u, k3);
            xs = x + dt * k3;
            law(t + dt, xs, u);
            L.derivative(xs, u, k4);
            x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            std::copy(x.data(), x.data() + 4 * n, trace.begin() + static_cast<std::ptrdiff_t>((k + 1) * 4 * n));
        }
        out["cpu_s"].push_back(cpu_seconds() - c0);
    }
    out["q_final"] = std::vector<double>(x.data(), x.data() + n);
    out["finite"] = x.allFinite();
    std::cout << out.dump() << "\n";
    return 0;
}
