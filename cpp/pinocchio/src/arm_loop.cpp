// The n-joint arm's closed loop (arm_loop.hpp): the scenario's [arm] section checked against the
// URDF, the controller, the plant, and its continuous and sampled loops, which the one runner
// (sim/runner.hpp) steps with the canonical grid, stop rules, trace and summary of spec/SEMANTICS.md.
// Pinocchio is reached only through arm_dynamics.hpp.
#include "flexarm/arm/arm_loop.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <cctype>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>
#include <sstream>
#include <utility>

#include "flexarm/arm/transmissions.hpp"
#include "flexarm/core/error.hpp"
#include "flexarm/core/validate.hpp"
#include "flexarm/plant/disturbance.hpp"
#include "flexarm/sensing/sensor.hpp"
#include "flexarm/sim/recorder.hpp"
#include "flexarm/sim/rk4.hpp"
#include "flexarm/sim/signals.hpp"
#include "flexarm/sim/stop_rules.hpp"

namespace flexarm {

using Eigen::VectorXd;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kParameterNames[kBodyParameters] = {"m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"};

std::vector<std::string> split_names(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ',')) {
        const auto a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
        if (a != std::string::npos) out.push_back(item.substr(a, b - a + 1));
    }
    return out;
}

/// The folder of the binary holding this code (the Python package's flexarm/ folder, say).
std::filesystem::path own_folder() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&split_names), &info) && info.dli_fname) return std::filesystem::path(info.dli_fname).parent_path();
    return {};
}

}  // namespace

std::string locate_urdf(const std::string& name) {
    namespace fs = std::filesystem;
    if (name.empty()) throw ValidationError("arm.urdf", "must name a URDF file when plant.kind = flexible_joint");
    std::error_code ec;  // a name that cannot be looked at (a link loop, too long) is returned as given: reading it says why
    if (fs::path(name).is_absolute() || fs::exists(name, ec) || (ec && ec != std::errc::no_such_file_or_directory)) return name;
    std::vector<fs::path> dirs;
    if (const char* env = std::getenv("FLEXARM_URDF_PATH")) {
        std::stringstream in(env);
        std::string d;
        while (std::getline(in, d, ':'))
            if (!d.empty()) dirs.emplace_back(d);
    }
    if (const auto own = own_folder(); !own.empty()) dirs.push_back(own / "data" / "urdf");
#ifdef FLEXARM_SHIPPED_URDF_DIR
    dirs.emplace_back(FLEXARM_SHIPPED_URDF_DIR);
#endif
#ifdef FLEXARM_ROBOTS_DIR
    dirs.emplace_back(FLEXARM_ROBOTS_DIR);
#endif
    for (const auto& d : dirs)
        if (fs::exists(d / name, ec)) return (d / name).string();
    return name;  // ArmModel reports it cannot be read
}

namespace {

// ---- The URDF file checked before a model is built (spec/CLI.md "URDF files"), in the words of the
// Python tool's flexarm/urdf.py: "arm.urdf: FILE: link 'NAME': RULE".

constexpr long long kMaxUrdfBytes = 16LL << 20;  ///< 16,777,216 bytes, the largest URDF file read
constexpr double kInertiaTol = 1e-6;               ///< relative tolerance of the inertia rules

std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// Python's ascii() of a text: control characters and bytes above 0x7e as escapes.
std::string ascii_repr(const std::string& s) {
    std::string out = "'";
    for (unsigned char c : s) {
        char buf[8];
        if (c == '\t') out += "\\t";
        else if (c == '\n') out += "\\n";
        else if (c == '\r') out += "\\r";
        else if (c == '\\') out += "\\\\";
        else if (c == '\'') out += "\\'";
        else if (c < 0x20 || c >= 0x7f) {
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        } else out += static_cast<char>(c);
    }
    return out + "'";
}

bool has_control(const std::string& s) {
    return std::any_of(s.begin(), s.end(), [](char ch) {
        const auto c = static_cast<unsigned char>(ch);
        return c < 0x20 || c == 0x7f;
    });
}

void check_text(const std::string& key, const std::string& text) {
    const auto bad = std::find_if(text.begin(), text.end(), [](char ch) {
        const auto c = static_cast<unsigned char>(ch);
        return c < 0x20 || c == 0x7f;
    });
    if (bad != text.end())
        throw ValidationError(key, "must not hold control characters (got " + ascii_repr(std::string(1, *bad)) + " in " +
                                       ascii_repr(text.substr(0, 60)) + ")");
}

std::string commas(long long v) {
    std::string d = std::to_string(v), out;
    for (std::size_t i = 0; i < d.size(); ++i) {
        if (i > 0 && (d.size() - i) % 3 == 0) out += ',';
        out += d[i];
    }
    return out;
}

std::string g(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

const char* kind_of(mode_t m) {
    if (S_ISLNK(m)) return "a symbolic link";
    if (S_ISDIR(m)) return "a folder";
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

/// The bytes of a URDF file: a regular file (opened without blocking: a FIFO or device is never
/// read) of at most kMaxUrdfBytes.
std::string read_urdf(const std::string& path, const std::string& shown) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT)
            throw ValidationError("arm.urdf", "no URDF file " + quoted(shown) +
                                                  " (as given, nor in $FLEXARM_URDF_PATH, the shipped URDFs or example-robot-data's robots folder)");
        throw ValidationError("arm.urdf", "cannot read " + quoted(shown) + ": " + std::strerror(errno));
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) throw ValidationError("arm.urdf", "cannot read " + quoted(shown) + ": " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw ValidationError("arm.urdf", quoted(shown) + " must be a regular file (it is " + kind_of(st.st_mode) + ")");
    if (st.st_size > kMaxUrdfBytes)
        throw ValidationError("arm.urdf", quoted(shown) + " is larger than " + commas(kMaxUrdfBytes) + " bytes (" + commas(st.st_size) +
                                              "), the largest URDF file read");
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    std::string data;
    char buf[1 << 16];
    while (static_cast<long long>(data.size()) <= kMaxUrdfBytes) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw ValidationError("arm.urdf", "cannot read " + quoted(shown) + ": " + std::strerror(errno));
        }
        if (n == 0) break;
        data.append(buf, static_cast<std::size_t>(n));
    }
    if (static_cast<long long>(data.size()) > kMaxUrdfBytes)
        throw ValidationError("arm.urdf", quoted(shown) + " is larger than " + commas(kMaxUrdfBytes) + " bytes, the largest URDF file read");
    return data;
}

/// A finite number from an attribute's text (nullptr: none given).
double urdf_number(const char* text, const std::string& where) {
    if (!text) throw ValidationError("arm.urdf", where + " must be a number (got None)");
    const std::string t(text);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    const char* rest = end;
    const bool blank_after = rest && std::all_of(rest, t.c_str() + t.size(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
    if (t.empty() || end == t.c_str() || !blank_after) throw ValidationError("arm.urdf", where + " must be a number (got " + quoted(t) + ")");
    if (!std::isfinite(v)) throw ValidationError("arm.urdf", where + " must be finite (got " + quoted(t) + ")");
    return v;
}

/// The link's mass, after checking its <inertial>: one a rigid body can have.
double check_inertial(const std::string& link, const tinyxml2::XMLElement* inertial, const std::string& shown) {
    const std::string where = shown + ": link " + quoted(link);
    const auto* m_el = inertial->FirstChildElement("mass");
    const double mass = urdf_number(m_el ? m_el->Attribute("value") : nullptr, where + ": <mass value>");
    if (mass < 0) throw ValidationError("arm.urdf", where + ": mass must be >= 0 (got " + g(mass) + ")");
    const auto* i_el = inertial->FirstChildElement("inertia");
    auto at = [&](const char* n) {
        const char* t = i_el ? i_el->Attribute(n) : nullptr;
        return urdf_number(t ? t : "0", where + ": <inertia " + n + ">");
    };
    const double xx = at("ixx"), xy = at("ixy"), xz = at("ixz"), yy = at("iyy"), yz = at("iyz"), zz = at("izz");
    const double scale = std::max({std::fabs(xx), std::fabs(xy), std::fabs(xz), std::fabs(yy), std::fabs(yz), std::fabs(zz)});
    if (mass == 0) {
        if (scale != 0)
            throw ValidationError("arm.urdf", where + ": a mass of 0 needs an inertia of 0 (a massless frame); got ixx=" + g(xx) + " iyy=" + g(yy) +
                                                  " izz=" + g(zz));
        return 0.0;
    }
    Eigen::Matrix3d I;
    I << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const double low = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues()[0];
    const double slack = kInertiaTol * scale + 1e-12;
    if (!(low >= -slack)) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.6g", low);
        throw ValidationError("arm.urdf", where + ": the inertia must be positive semi-definite (its smallest principal moment is " + buf +
                                              " kg\u00b7m\u00b2); no rigid body has it");
    }
    const struct { double a, b, c; const char *an, *bn, *cn; } sides[] = {
        {xx, yy, zz, "ixx", "iyy", "izz"}, {yy, zz, xx, "iyy", "izz", "ixx"}, {xx, zz, yy, "ixx", "izz", "iyy"}};
    for (const auto& t : sides)
        if (t.a + t.b < t.c - slack)
            throw ValidationError("arm.urdf", where + ": the inertia breaks the triangle inequality " + t.an + " + " + t.bn + " >= " + t.cn + " (" +
                                                  g(t.a) + " + " + g(t.b) + " < " + g(t.c) + "); no rigid body has it");
    return mass;
}

/// The checks of spec/CLI.md "URDF files" on the text of a URDF file.
void check_urdf_text(const std::string& data, const std::string& shown, const std::vector<std::string>& locked) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(data.data(), data.size()) != tinyxml2::XML_SUCCESS)
        throw ValidationError("arm.urdf", quoted(shown) + " is not well-formed XML: " + std::string(doc.ErrorStr() ? doc.ErrorStr() : "parse error"));
    const auto* root = doc.RootElement();
    if (!root) throw ValidationError("arm.urdf", quoted(shown) + " is not well-formed XML: no element found");
    if (std::string(root->Name()) != "robot")
        throw ValidationError("arm.urdf", quoted(shown) + " is not a URDF file (its root element is <" + root->Name() + ">, not <robot>)");
    auto check_name = [&](const tinyxml2::XMLElement* el) {
        if (const char* n = el->Attribute("name"); n && has_control(n))
            throw ValidationError("arm.urdf", shown + ": the " + el->Name() + " name " + ascii_repr(n) + " must not hold control characters");
    };
    check_name(root);
    std::map<std::string, double> masses;
    std::vector<std::string> order;
    for (const auto* link = root->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
        check_name(link);
        const std::string name = link->Attribute("name") ? link->Attribute("name") : "";
        const auto* inertial = link->FirstChildElement("inertial");
        masses[name] = inertial ? check_inertial(name, inertial, shown) : 0.0;
    }
    struct Joint { std::string name, type, child; bool has_child; };
    std::vector<Joint> joints;
    std::map<std::string, std::vector<std::string>> children;
    for (const auto* j = root->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
        check_name(j);
        const auto* parent = j->FirstChildElement("parent");
        const auto* child = j->FirstChildElement("child");
        const std::string c = child && child->Attribute("link") ? child->Attribute("link") : "";
        if (parent && child) children[parent->Attribute("link") ? parent->Attribute("link") : ""].push_back(c);
        joints.push_back({j->Attribute("name") ? j->Attribute("name") : "", j->Attribute("type") ? j->Attribute("type") : "", c, child != nullptr});
    }
    auto carried = [&](const std::string& start) {
        std::vector<std::string> stack{start};
        std::map<std::string, bool> seen;
        double total = 0.0;
        while (!stack.empty()) {
            const std::string x = stack.back();
            stack.pop_back();
            if (seen[x]) continue;
            seen[x] = true;
            if (const auto it = masses.find(x); it != masses.end()) total += it->second;
            if (const auto it = children.find(x); it != children.end()) stack.insert(stack.end(), it->second.begin(), it->second.end());
        }
        return total;
    };
    for (const auto& j : joints) {
        const bool moving = j.type != "fixed" && j.type != "floating" && j.type != "planar";
        const bool is_locked = std::find(locked.begin(), locked.end(), j.name) != locked.end();
        if (moving && !is_locked && j.has_child && !(carried(j.child) > 0))
            throw ValidationError("arm.urdf", shown + ": joint " + quoted(j.name) + " moves link " + quoted(j.child) +
                                                  ", which has no mass (a moving joint must carry a mass > 0, or be in arm.locked_joints)");
    }
}

/// What the URDF parser (urdfdom, through console_bridge) prints on the standard error stream while `f`
/// runs is captured, not shown: its first line is added to an arm.urdf error, so the error is one line.
template <typename F>
auto with_console_captured(F&& f) -> decltype(f()) {
    std::fflush(stderr);
    const int saved = ::dup(2);
    std::FILE* tmp = saved >= 0 ? std::tmpfile() : nullptr;
    if (!tmp) {
        if (saved >= 0) ::close(saved);
        return f();
    }
    ::dup2(::fileno(tmp), 2);
    auto restore = [&]() -> std::string {
        std::fflush(stderr);
        ::dup2(saved, 2);
        ::close(saved);
        std::rewind(tmp);
        char line[1024];
        std::string first;
        while (first.empty() && std::fgets(line, sizeof line, tmp)) {
            std::string l(line);
            const auto a = l.find_first_not_of(" \t\r\n"), b = l.find_last_not_of(" \t\r\n");
            if (a == std::string::npos) continue;
            l = l.substr(a, b - a + 1);
            if (l.rfind("at line ", 0) != 0) first = l;
        }
        std::fclose(tmp);
        return first;
    };
    try {
        auto out = f();
        (void)restore();
        return out;
    } catch (const ValidationError& e) {
        const std::string said = restore();
        if (said.empty() || e.key() != "arm.urdf") throw;
        throw ValidationError(e.key(), e.rule() + " (the URDF parser: " + said + ")");
    } catch (...) {
        (void)restore();
        throw;
    }
}

/// The arm's model from its checked URDF file (spec/CLI.md "URDF files").
ArmModel build_arm(const Scenario& sc) {
    check_text("arm.urdf", sc.arm.urdf);
    check_text("arm.locked_joints", sc.arm.locked_joints);
    const auto locked = split_names(sc.arm.locked_joints);
    const std::string path = locate_urdf(sc.arm.urdf);
    check_urdf_text(read_urdf(path, sc.arm.urdf), sc.arm.urdf, locked);
    return with_console_captured([&] { return ArmModel({path, locked, sc.arm.gravity}); });
}

/// A per-joint list: n entries, or the default when empty (and one is allowed).
VectorXd per_joint(const std::vector<double>& v, int n, const char* key, const ArmModel& arm, bool required, double fallback) {
    if (v.empty() && !required) return VectorXd::Constant(n, fallback);
    if (static_cast<int>(v.size()) != n) {
        std::string names;
        for (const auto& j : arm.joint_names()) names += (names.empty() ? "" : ", ") + j;
        throw ValidationError(std::string("arm.") + key, "must have one entry per joint: " + std::to_string(n) + " (" + names + ")" +
                                                             (required ? "" : " or none") + " (got " + std::to_string(v.size()) + ")");
    }
    return Eigen::Map<const VectorXd>(v.data(), n);
}

VectorXd per_estimate(const std::vector<double>& v, int na, const char* key, const VectorXd& fallback) {
    if (v.empty()) return fallback;
    if (static_cast<int>(v.size()) != na)
        throw ValidationError(std::string("arm.") + key, "must have 11 entries per joint (" + std::to_string(na) + ") or none (got " +
                                                             std::to_string(v.size()) + ")");
    return Eigen::Map<const VectorXd>(v.data(), na);
}

/// Every transmission names a joint of the arm or a locked one.
void check_transmission_joints(const std::map<std::string, TransmissionData>& tr, const ArmModel& arm, const std::vector<std::string>& locked) {
    for (const auto& [joint, data] : tr) {
        const auto& names = arm.joint_names();
        if (std::find(names.begin(), names.end(), joint) == names.end() && std::find(locked.begin(), locked.end(), joint) == locked.end())
            throw ValidationError("arm.urdf", "transmission '" + data.transmission + "' names joint '" + joint + "', which the arm does not have");
    }
}

/// One per-joint value: the scenario's list (n entries) when given, else the joint's transmission,
/// else `fallback`; with no fallback a joint without either is an error naming it.
template <typename Get>
VectorXd joint_data(const std::vector<double>& list, const std::map<std::string, TransmissionData>& tr, const ArmModel& arm, const char* key,
                    const char* tags, Get get, std::optional<double> fallback) {
    const int n = arm.n();
    if (!list.empty()) return per_joint(list, n, key, arm, true, 0.0);
    VectorXd out(n);
    for (int j = 0; j < n; ++j) {
        const std::string& name = arm.joint_names()[static_cast<std::size_t>(j)];
        std::optional<double> v;
        if (const auto it = tr.find(name); it != tr.end()) {
            if constexpr (std::is_member_object_pointer_v<Get>) v = it->second.*get;
            else v = get(it->second);
        }
        if (!v) v = fallback;
        if (!v)
            throw ValidationError(std::string("arm.") + key, "joint '" + name + "' has no " + key + ": give arm." + key + " (one entry per joint: " +
                                                                 std::to_string(n) + ") or " + tags + " in the joint's URDF <transmission>");
        out[j] = *v;
    }
    return out;
}

void reject_unsupported(const Scenario& sc) {
    const char* plant = "must be \"plant\" with plant.kind = flexible_joint (the controller uses the [arm] values)";
    if (sc.controller.stiffness) throw ValidationError("controller.stiffness", plant);
    if (sc.controller.motor_inertia) throw ValidationError("controller.motor_inertia", plant);
    if (sc.controller.motor_damping) throw ValidationError("controller.motor_damping", plant);
}

}  // namespace

std::vector<std::string> arm_estimate_names(int n) {
    std::vector<std::string> out;
    for (int j = 1; j <= n; ++j)
        for (const char* p : kParameterNames) out.push_back(std::string(p) + "_hat_" + std::to_string(j));
    for (int j = 1; j <= n; ++j) out.push_back("b_hat_" + std::to_string(j));
    return out;
}

ArmLoopModel::ArmLoopModel(const Scenario& sc)
    : ArmLoopModel(build_arm(sc), sc) {}

ArmLoopModel::ArmLoopModel(ArmModel model, const Scenario& sc)
    : arm(std::move(model)), n(arm.n()), na((kBodyParameters + 1) * arm.n()), lambda(sc.controller.lambda), k_s(sc.controller.k_s),
      feedforward(sc.controller.inner_loop == "servo_feedforward"), sigma(sc.adaptation.leakage),
      freeze_on_saturation(sc.adaptation.on_saturation == "freeze"), actuator(sc.actuator), disturbance(sc.disturbance),
      disturbed(!is_zero(sc.disturbance.link) || !is_zero(sc.disturbance.motor)), sensor(sc.sensing), reference(sc.reference), limits(sc.limits),
      dt(sc.sim.dt), steps(sc.steps()), record_every(sc.sim.record_every), steps_per_sample(sc.steps_per_sample()),
      delay(sc.controller.delay_samples),
      sample_period(static_cast<double>(sc.steps_per_sample()) * sc.sim.dt), integrator(integrator_settings(sc.sim)) {
    reject_unsupported(sc);
    const auto& a = sc.arm;
    // The scenario's list when given, else each joint's URDF <transmission>, else the default.
    const auto tr = a.urdf.empty() ? std::map<std::string, TransmissionData>{} : read_transmissions(locate_urdf(a.urdf));
    check_transmission_joints(tr, arm, split_names(a.locked_joints));
    K = joint_data(a.stiffness, tr, arm, "stiffness", "<flexarm:stiffness>", &TransmissionData::stiffness, std::nullopt);
    J_m = joint_data(a.motor_inertia, tr, arm, "motor_inertia", "<drake:rotor_inertia> and <drake:gear_ratio>",
                     [](const TransmissionData& d) { return d.motor_inertia(); }, std::nullopt);
    D = joint_data(a.joint_damping, tr, arm, "joint_damping", "", &TransmissionData::joint_damping, 0.0);
    B_m = joint_data(a.motor_damping, tr, arm, "motor_damping", "", &TransmissionData::motor_damping, 0.0);
    B_l = a.link_damping.empty() ? arm.urdf_damping() : per_joint(a.link_damping, n, "link_damping", arm, false, 0.0);
    k_pm = per_joint(a.k_pm, n, "k_pm", arm, false, sc.controller.k_pm);
    k_dm = per_joint(a.k_dm, n, "k_dm", arm, false, sc.controller.k_dm);
    ref_offset = per_joint(a.reference_offset, n, "reference_offset", arm, false, 0.0);
    ref_scale = per_joint(a.reference_scale, n, "reference_scale", arm, false, 1.0);
    const VectorXd q0 = per_joint(a.initial_q, n, "initial_q", arm, false, 0.0);

    VectorXd truth(na);
    truth << arm.parameters(), B_l;
    VectorXd lo = VectorXd::Constant(na, -kInf);
    for (int j = 0; j < n; ++j)
        for (int i : {0, 4, 6, 9}) lo[kBodyParameters * j + i] = 0.0;
    lo.tail(n).setZero();
    a_0 = per_estimate(a.initial_estimates, na, "initial_estimates", a.estimate_scale * truth);
    a_min = per_estimate(a.estimate_min, na, "estimate_min", lo);
    a_max = per_estimate(a.estimate_max, na, "estimate_max", VectorXd::Constant(na, kInf));
    const auto names = arm_estimate_names(n);
    for (int i = 0; i < na; ++i) {
        if (a_min[i] > a_max[i])
            throw ValidationError("arm.estimate_min", "must be <= arm.estimate_max (" + names[i] + ": " + detail::show(a_min[i]) + " > " +
                                                          detail::show(a_max[i]) + ")");
        if (a_0[i] < a_min[i] || a_0[i] > a_max[i])
            throw ValidationError(a.initial_estimates.empty() ? "arm.estimate_scale" : "arm.initial_estimates",
                                  "gives an initial estimate outside [estimate_min, estimate_max] (" + names[i] + " = " + detail::show(a_0[i]) +
                                      ")");
    }
    if (a.physical_consistency == "pseudo_inertia") {
        consistent = true;
        for (int j = 0; j < n; ++j)
            if (!physically_consistent(a_0.segment(kBodyParameters * j, kBodyParameters)))
                throw ValidationError(a.initial_estimates.empty() ? "arm.estimate_scale" : "arm.initial_estimates",
                                      "gives body " + std::to_string(j + 1) + " (joint '" + arm.joint_names()[static_cast<std::size_t>(j)] +
                                          "') initial estimates that are not physically consistent (pseudo-inertia not positive definite), "
                                          "which arm.physical_consistency = \"pseudo_inertia\" needs");
    } else if (a.physical_consistency != "off") {
        throw ValidationError("arm.physical_consistency", "must be one of off, pseudo_inertia (got '" + a.physical_consistency + "')");
    }
    gamma.resize(na);
    gamma.head(kBodyParameters * n).setConstant(sc.adaptation.gamma_J);
    gamma.tail(n).setConstant(sc.adaptation.gamma_b);

    ArmData d(arm);
    initial = VectorXd::Zero(4 * n + na);
    initial.head(n) = q0;
    initial.segment(2 * n, n) = q0 + (generalized_gravity(arm, d, q0).array() / K.array()).matrix();  // static equilibrium
    initial.tail(na) = a_0;
    const double w = elastic_frequency(), h_max = 2.0 * 3.14159265358979323846 / (20.0 * w);
    if (dt > h_max)
        throw ValidationError("sim.dt", "must resolve the arm's fastest elastic mode: dt <= 2*pi/(20*omega_max) = " + detail::show(h_max) +
                                            " s for omega_max = " + detail::show(w) + " rad/s (got " + detail::show(dt) + ")");
}

double ArmLoopModel::elastic_frequency() const {
    ArmData d(arm);
    const auto M = mass_matrix(arm, d, initial.head(n));
    double w = 0.0;
    for (int j = 0; j < n; ++j) w = std::max(w, std::sqrt(K[j] * (1.0 / J_m[j] + 1.0 / M(j, j))));
    return w;
}

Eigen::VectorXd ArmLoopModel::elastic_modes() const {
    ArmData d(arm);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n), S = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    M.topLeftCorner(n, n) = mass_matrix(arm, d, initial.head(n));
    M.bottomRightCorner(n, n) = J_m.asDiagonal();
    for (int j = 0; j < n; ++j) S(j, j) = S(n + j, n + j) = K[j], S(j, n + j) = S(n + j, j) = -K[j];
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(S, M, Eigen::EigenvaluesOnly);
    return es.eigenvalues().tail(n).cwiseMax(0.0).cwiseSqrt();  // the first n are the free rigid motions (0)
}

ArmControl::ArmControl(int n)
    : q_d(n), q_dot_r(n), q_ddot_r(n), s(n), desired_torque(n), theta_d(n), u(n), rate((kBodyParameters + 1) * n) {}

ArmLoopData::ArmLoopData(const ArmLoopModel& L)
    : dyn(L.arm), c(L.n), tau_s(L.n), link(L.n), qdd(L.n), u_applied(L.n), meas(4 * L.n + L.na), rng(L.sensor.seed),
      prev(VectorXd::Zero(2 * L.n)), rate_f(VectorXd::Zero(2 * L.n)) {}

const VectorXd& arm_measure(const ArmLoopModel& L, ArmLoopData& d, const VectorXd& X, bool sampled) {
    if (L.sensor.exact) return X;
    const int n = L.n;
    d.meas = X;
    for (int j = 0; j < n; ++j) {  // per joint q then theta, as the one-joint sensor
        double& q = d.meas[j];
        double& th = d.meas[2 * n + j];
        q = quantize(L.sensor.link_step, q);
        th = quantize(L.sensor.motor_step, th);
        if (sampled && L.sensor.link_noise > 0.0) q += L.sensor.link_noise * d.normal(d.rng);
        if (sampled && L.sensor.motor_noise > 0.0) th += L.sensor.motor_noise * d.normal(d.rng);
    }
    if (sampled && L.sensor.filtered_velocity) {
        // v_k = a v_(k-1) + (1 - a)(y_k - y_(k-1))/T, a = exp(-cutoff T), from rest at the first sample.
        const double T = L.sample_period, a = std::exp(-L.sensor.cutoff * T);
        for (int j = 0; j < n; ++j) {
            const double y[2] = {d.meas[j], d.meas[2 * n + j]};
            for (int i = 0; i < 2; ++i) {
                double& prev = d.prev[2 * j + i];
                double& v = d.rate_f[2 * j + i];
                if (!d.sensing_started) prev = y[i];
                v = a * v + (1.0 - a) * (y[i] - prev) / T;
                prev = y[i];
            }
            d.meas[n + j] = d.rate_f[2 * j];
            d.meas[3 * n + j] = d.rate_f[2 * j + 1];
        }
        d.sensing_started = true;
    }
    return d.meas;
}

void arm_control(const ArmLoopModel& L, ArmLoopData& d, const ReferenceSample& r, const VectorXd& X) {
    const int n = L.n;
    const auto q = X.segment(0, n), v = X.segment(n, n), th = X.segment(2 * n, n), thd = X.segment(3 * n, n);
    const auto a = X.tail(L.na);
    ArmControl& c = d.c;
    for (int j = 0; j < n; ++j) {
        c.q_d[j] = L.ref_offset[j] + L.ref_scale[j] * r.q;
        const double e = q[j] - c.q_d[j], e_dot = v[j] - L.ref_scale[j] * r.q_dot;
        c.q_dot_r[j] = L.ref_scale[j] * r.q_dot - L.lambda * e;
        c.q_ddot_r[j] = L.ref_scale[j] * r.q_ddot - L.lambda * e_dot;
        c.s[j] = v[j] - c.q_dot_r[j];
    }
    auto rate_pi = c.rate.head(kBodyParameters * n);
    // tau_s,d's regressor part Y pi_hat and Y^T s in O(n), without forming Y
    slotine_li_apply(L.arm, d.dyn, q, v, c.q_dot_r, c.q_ddot_r, a.head(kBodyParameters * n), c.s, c.desired_torque, rate_pi);
    for (int j = 0; j < n; ++j) {
        c.desired_torque[j] += a[kBodyParameters * n + j] * c.q_dot_r[j];
        c.desired_torque[j] -= L.k_s * c.s[j];
        c.theta_d[j] = q[j] + c.desired_torque[j] / L.K[j];
        c.u[j] = L.K[j] * (th[j] - q[j]) - L.k_pm[j] * (th[j] - c.theta_d[j]) - L.k_dm[j] * (thd[j] - c.q_dot_r[j]);
        if (L.feedforward) c.u[j] += L.J_m[j] * c.q_ddot_r[j] + L.B_m[j] * c.q_dot_r[j];
    }
    for (int i = 0; i < kBodyParameters * n; ++i) rate_pi[i] *= -L.gamma[i];
    for (int j = 0; j < n; ++j) c.rate[kBodyParameters * n + j] = -L.gamma[kBodyParameters * n + j] * c.q_dot_r[j] * c.s[j];
    if (L.sigma != 0.0)
        for (int i = 0; i < L.na; ++i) c.rate[i] -= L.sigma * L.gamma[i] * (a[i] - L.a_0[i]);
    for (int i = 0; i < L.na; ++i)  // box projection (control/projection.hpp), per coordinate
        if ((a[i] <= L.a_min[i] && c.rate[i] < 0) || (a[i] >= L.a_max[i] && c.rate[i] > 0)) c.rate[i] = 0.0;
}

void arm_elastic_torque(const ArmLoopModel& L, const VectorXd& X, VectorXd& tau) {
    const int n = L.n;
    for (int j = 0; j < n; ++j) tau[j] = L.K[j] * (X[2 * n + j] - X[j]) + L.D[j] * (X[3 * n + j] - X[n + j]);
}

VectorXd arm_elastic_torque(const ArmLoopModel& L, const VectorXd& X) {
    VectorXd tau(L.n);
    arm_elastic_torque(L, X, tau);
    return tau;
}

bool physically_consistent(const Eigen::Ref<const VectorXd>& body) {
    const Eigen::Matrix4d P = pseudo_inertia(body);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(P, Eigen::EigenvaluesOnly);
    return eig.eigenvalues()[0] > 0.0;
}

Eigen::Matrix4d pseudo_inertia(const Eigen::Ref<const VectorXd>& p) {
    Eigen::Matrix3d I;
    I << p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9];
    Eigen::Matrix4d P;
    P.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
    P.topRightCorner<3, 1>() << p[1], p[2], p[3];
    P.bottomLeftCorner<1, 3>() << p[1], p[2], p[3];
    P(3, 3) = p[0];
    return P;
}

namespace {

/// P's eigenvalues clipped at `floor` and mapped back to parameters (the Frobenius-nearest point in P).
void clip_pseudo_inertia(Eigen::Ref<VectorXd> p, double floor) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(pseudo_inertia(p));
    const Eigen::Vector4d clipped = eig.eigenvalues().cwiseMax(floor);
    const Eigen::Matrix4d Q = eig.eigenvectors() * clipped.asDiagonal() * eig.eigenvectors().transpose();
    const Eigen::Matrix3d S = 0.5 * (Q.topLeftCorner<3, 3>() + Q.topLeftCorner<3, 3>().transpose());
    const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;  // inverse of Sigma = tr(I)/2 - I
    p << Q(3, 3), 0.5 * (Q(0, 3) + Q(3, 0)), 0.5 * (Q(1, 3) + Q(3, 1)), 0.5 * (Q(2, 3) + Q(3, 2)), I(0, 0), I(0, 1), I(1, 1), I(0, 2),
        I(1, 2), I(2, 2);
}

using Mat16x10 = Eigen::Matrix<double, 16, 10>;
using Vec10 = Eigen::Matrix<double, 10, 1>;
using Vec16 = Eigen::Matrix<double, 16, 1>;

/// The linear map p -> vec(P(p)) and (1 + A^T A)^-1, built once.
struct PseudoInertiaMap {
    Mat16x10 A;
    Eigen::Matrix<double, 10, 10> solve;
    PseudoInertiaMap() {
        for (int i = 0; i < 10; ++i) {
            Vec10 e = Vec10::Zero();
            e[i] = 1.0;
            const Eigen::Matrix4d Pi = pseudo_inertia(e);
            A.col(i) = Eigen::Map<const Vec16>(Pi.data());
        }
        solve = (Eigen::Matrix<double, 10, 10>::Identity() + A.transpose() * A).inverse();
    }
};

/// The symmetric matrix with M's eigenvectors and its eigenvalues clipped at floor.
Eigen::Matrix4d clip(const Eigen::Matrix4d& M, double floor) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(0.5 * (M + M.transpose()));
    return eig.eigenvectors() * eig.eigenvalues().cwiseMax(floor).asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

bool project_physically_consistent(Eigen::Ref<VectorXd> p) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> first(pseudo_inertia(p));
    const double floor = std::max(kConsistencyFloor * first.eigenvalues()[3], 1e-12);
    if (first.eigenvalues()[0] >= floor) return false;
    // The Euclidean projection of p (the metric of Gamma^-1 on a body, whose 10 gains are equal) onto
    // the convex set {P(p) >= floor}: ADMM on min |x - p|^2/2 subject to P(x) = Z, Z >= floor
    // (x from a 10 x 10 solve, Z by clipping eigenvalues), to a residual of 1e-12 relative; then a
    // clip of P(x) makes the result feasible to rounding.
    static const PseudoInertiaMap map;
    const Vec10 p0 = p;
    const Eigen::Matrix4d P0 = pseudo_inertia(p);
    Eigen::Matrix4d Z = clip(P0, floor);
    Vec16 U = Vec16::Zero(), Ax;
    Vec10 x = p0;
    const double tol = 1e-12 * std::max(1.0, first.eigenvalues().cwiseAbs().maxCoeff());
    for (int it = 0; it < 2000; ++it) {
        x = map.solve * (p0 + map.A.transpose() * (Eigen::Map<const Vec16>(Z.data()) - U));
        Ax = map.A * x;
        Eigen::Matrix4d W;
        Eigen::Map<Vec16>(W.data()) = Ax + U;
        Z = clip(W, floor);
        const Vec16 r = Ax - Eigen::Map<const Vec16>(Z.data());
        U += r;
        if (r.norm() <= tol) break;
    }
    p = x;
    clip_pseudo_inertia(p, floor);
    return true;
}

void arm_plant_derivative(const ArmLoopModel& L, ArmLoopData& d, double t, const VectorXd& X, const VectorXd& u, VectorXd& Xdot) {
    const int n = L.n;
    const auto q = X.segment(0, n), v = X.segment(n, n), th = X.segment(2 * n, n), thd = X.segment(3 * n, n);
    const double d_l = L.disturbed ? disturbance(L.disturbance.link, t) : 0.0;
    const double d_m = L.disturbed ? disturbance(L.disturbance.motor, t) : 0.0;
    for (int j = 0; j < n; ++j) {
        d.tau_s[j] = L.K[j] * (th[j] - q[j]);
        if (L.D[j] != 0.0) d.tau_s[j] += L.D[j] * (thd[j] - v[j]);
        d.link[j] = d.tau_s[j] - L.B_l[j] * v[j] + d_l;
    }
    forward_dynamics(L.arm, d.dyn, q, v, d.link, d.qdd);
    Xdot.segment(0, n) = v;
    Xdot.segment(n, n) = d.qdd;
    Xdot.segment(2 * n, n) = thd;
    for (int j = 0; j < n; ++j) Xdot[3 * n + j] = (u[j] - L.B_m[j] * thd[j] - d.tau_s[j] + d_m) / L.J_m[j];
}

double arm_energy(const ArmLoopModel& L, ArmLoopData& d, const VectorXd& X) {
    const int n = L.n;
    const VectorXd q = X.segment(0, n), v = X.segment(n, n), delta = X.segment(2 * n, n) - q, thd = X.segment(3 * n, n);
    return kinetic_energy(L.arm, d.dyn, q, v) + potential_energy(L.arm, d.dyn, q) + 0.5 * thd.dot(L.J_m.asDiagonal() * thd) +
           0.5 * delta.dot(L.K.asDiagonal() * delta);
}

namespace {

/// Slots of the loop's signals: per joint, grouped by signal (q_1 .. q_n, then q_ref_1 ..).
struct ArmSignals {
    SignalLayout layout;
    std::size_t t{0}, q{0}, q_ref{0}, theta{0}, error{0}, q_dot{0}, theta_dot{0}, filtered_error{0}, elastic_torque{0},
        desired_torque{0}, motor_torque{0}, applied{kNoSlot}, saturated{kNoSlot}, q_measured{kNoSlot}, q_dot_measured{kNoSlot},
        theta_measured{kNoSlot}, theta_dot_measured{kNoSlot}, d_link{kNoSlot}, d_motor{kNoSlot}, estimates{0};

    explicit ArmSignals(const ArmLoopModel& L) {
        const int n = L.n;
        auto block = [&](const char* name, const char* unit) {
            const std::size_t first = layout.size();
            for (int j = 1; j <= n; ++j) layout.add(std::string(name) + "_" + std::to_string(j), unit);
            return first;
        };
        t = layout.add("t", "s");
        q = block("q", "rad");
        q_ref = block("q_ref", "rad");
        theta = block("theta", "rad");
        error = block("error", "rad");
        q_dot = block("q_dot", "rad/s");
        theta_dot = block("theta_dot", "rad/s");
        filtered_error = block("filtered_error", "rad/s");
        elastic_torque = block("elastic_torque", "N·m");
        desired_torque = block("desired_torque", "N·m");
        motor_torque = block("motor_torque", "N·m");
        if (L.actuator.limited() || L.delay > 0) applied = block("applied_torque", "N·m");
        if (L.actuator.limited()) saturated = layout.add("saturated", "1");
        if (!L.sensor.exact) {
            q_measured = block("q_measured", "rad");
            q_dot_measured = block("q_dot_measured", "rad/s");
            theta_measured = block("theta_measured", "rad");
            theta_dot_measured = block("theta_dot_measured", "rad/s");
        }
        if (L.disturbed) {
            d_link = layout.add("d_link", "N·m");
            d_motor = layout.add("d_motor", "N·m");
        }
        estimates = layout.size();
        for (const auto& name : arm_estimate_names(n)) layout.add(name, "");
    }

    /// (t, q_d, X) => plant and reference slots.
    void write_plant(const ArmLoopModel& L, double time, const VectorXd& q_d, const VectorXd& X, const VectorXd& tau_s, double* sig) const {
        const int n = L.n;
        sig[t] = time;
        for (int j = 0; j < n; ++j) {
            sig[q + j] = X[j];
            sig[q_ref + j] = q_d[j];
            sig[error + j] = X[j] - q_d[j];
            sig[q_dot + j] = X[n + j];
            sig[theta + j] = X[2 * n + j];
            sig[theta_dot + j] = X[3 * n + j];
            sig[elastic_torque + j] = tau_s[j];
        }
    }
    /// (what the controller measured, [q, q', theta, theta', ...]) => the measured slots, with sensing on.
    void write_measured(const ArmLoopModel& L, const VectorXd& m, double* sig) const {
        if (q_measured == kNoSlot) return;
        const int n = L.n;
        for (int j = 0; j < n; ++j) {
            sig[q_measured + j] = m[j];
            sig[q_dot_measured + j] = m[n + j];
            sig[theta_measured + j] = m[2 * n + j];
            sig[theta_dot_measured + j] = m[3 * n + j];
        }
    }
    /// (controller signals, estimates in use, applied u) => controller slots.
    void write_control(const ArmLoopModel& L, const ArmControl& c, const Eigen::Ref<const VectorXd>& a_hat, const VectorXd& u_applied, bool sat,
                       double time, double* sig) const {
        for (int j = 0; j < L.n; ++j) {
            sig[filtered_error + j] = c.s[j];
            sig[desired_torque + j] = c.desired_torque[j];
            sig[motor_torque + j] = c.u[j];
            if (applied != kNoSlot) sig[applied + j] = u_applied[j];
        }
        if (saturated != kNoSlot) sig[saturated] = sat ? 1.0 : 0.0;
        if (L.disturbed) {
            sig[d_link] = disturbance(L.disturbance.link, time);
            sig[d_motor] = disturbance(L.disturbance.motor, time);
        }
        for (int i = 0; i < L.na; ++i) sig[estimates + i] = a_hat[i];
    }
};

/// (actuator, u) => applied u; returns whether any joint saturates.
bool actuate(const ArmLoopModel& L, const VectorXd& u, VectorXd& applied) {
    bool sat = false;
    for (int j = 0; j < L.n; ++j) {
        applied[j] = apply_actuator(L.actuator, u[j]);
        sat = sat || saturates(L.actuator, u[j]);
    }
    return sat;
}

bool saturates_any(const ArmLoopModel& L, const VectorXd& u) {
    for (int j = 0; j < L.n; ++j)
        if (saturates(L.actuator, u[j])) return true;
    return false;
}

/// The box clamp after a step, then (with arm.physical_consistency) each body's projection.
void clamp_estimates(const ArmLoopModel& L, Eigen::Ref<VectorXd> a) {
    for (int i = 0; i < L.na; ++i) a[i] = std::min(std::max(a[i], L.a_min[i]), L.a_max[i]);
    if (L.consistent)
        for (int j = 0; j < L.n; ++j) project_physically_consistent(a.segment(kBodyParameters * j, kBodyParameters));
}

void joint_reference(const ArmLoopModel& L, const ReferenceSample& r, VectorXd& q_d) { q_d = L.ref_offset + L.ref_scale * r.q; }

/// What the runner needs of both arm loops (sim/runner.hpp): the grid, the signals, the per-joint
/// stop outputs and the arm's own summary figure.
struct ArmLoopBase {
    const ArmLoopModel& L;
    const ArmSignals& S;
    ArmLoopData d;

    ArmLoopBase(const ArmLoopModel& model, const ArmSignals& signals) : L(model), S(signals), d(model) {}
    /// RK4 at dt, or dopri5 with dt the output grid (sim.integrator).
    Timing timing() const { return {L.dt, L.steps, L.record_every, L.steps_per_sample, L.limits, L.integrator}; }
    const SignalLayout& layout() const { return S.layout; }
    SummaryColumns summary_columns() const {
        const auto& names = S.layout.names();
        auto block = [&](std::size_t first) { return std::vector<std::string>(names.begin() + first, names.begin() + first + L.n); };
        SummaryColumns c{block(S.error), block(S.elastic_torque), block(S.q), block(S.q_dot), block(S.theta), block(S.theta_dot),
                         names[S.estimates + 9], names[S.estimates + kBodyParameters], ""};
        if (S.saturated != kNoSlot) c.saturated = names[S.saturated];
        return c;
    }
    int joints() const { return L.n; }
    void stop_outputs(const VectorXd& x, PlantOutputs* y) {
        const int n = L.n;
        arm_elastic_torque(L, x, d.tau_s);
        for (int j = 0; j < n; ++j) y[j] = {x[j], x[n + j], x[2 * n + j], x[3 * n + j], d.tau_s[j]};
    }
    void track(Recorder&) const {}
    void finish(Summary& sm, const Recorder&, const Trace&, long long) const { sm.arm_first_frequency = L.elastic_modes()[0]; }
};

/// The arm under continuous control: X = [q, q', theta, theta', a_hat], the law in every RK4 stage
/// (or dopri5 stage: the derivative holds no state between calls, so any t, stage = kAnyStage, is
/// evaluated as t_k is), the estimates clamped (and projected) after each (accepted) step.
struct ArmContinuousLoop : ArmLoopBase {
    using State = VectorXd;
    using ArmLoopBase::ArmLoopBase;
    State initial() const { return L.initial; }
    void begin_sample(long long) const {}
    void derivative(int stage, double t, const State& xs, State& xdot, double* sig) {
        xdot.resize(xs.size());
        const ReferenceSample r = reference(L.reference, t);
        const VectorXd& seen = arm_measure(L, d, xs, false);
        arm_control(L, d, r, seen);
        const bool sat = actuate(L, d.c.u, d.u_applied);
        if (sat && L.freeze_on_saturation) d.c.rate.setZero();
        arm_plant_derivative(L, d, t, xs, d.u_applied, xdot);
        xdot.tail(L.na) = d.c.rate;
        if (stage == 0) {
            S.write_control(L, d.c, xs.tail(L.na), d.u_applied, sat, t, sig);
            S.write_measured(L, seen, sig);
            S.write_plant(L, t, d.c.q_d, xs, d.tau_s, sig);
        }
    }
    void post_step(State& next) const { clamp_estimates(L, next.tail(L.na)); }
    void write_sample(double, const State&, double*) const {}  // derivative() wrote the sample at stage 0
};

/// The arm under sampled control: at each controller sample the sensors measure, the law commands u
/// and adapts once, the command is delayed by whole samples (a delay line of vectors), saturated and
/// held while the plant [q, q', theta, theta'] integrates at dt.
struct ArmSampledLoop : ArmLoopBase {
    using PlantState = VectorXd;
    VectorXd X;      ///< [plant, a_hat] as the controller saw it at the last controller sample
    VectorXd a_hat;  ///< the estimates
    VectorXd held, q_d;
    std::vector<VectorXd> queue;  ///< the command of sample j acts from sample j + delay on; zero before
    std::size_t head{0};
    const VectorXd* seen{nullptr};

    ArmSampledLoop(const ArmLoopModel& model, const ArmSignals& signals)
        : ArmLoopBase(model, signals), X(model.initial.size()), a_hat(model.initial.tail(model.na)), held(VectorXd::Zero(model.n)), q_d(model.n),
          queue(static_cast<std::size_t>(model.delay + 1), VectorXd::Zero(model.n)) {}
    int plant_size() const { return 4 * L.n; }
    PlantState plant_initial() const { return L.initial.head(plant_size()); }
    void measure(double, const PlantState& x, double* sig) {
        X.head(plant_size()) = x;
        X.tail(L.na) = a_hat;
        seen = &arm_measure(L, d, X, true);
        S.write_measured(L, *seen, sig);
    }
    /// The built-in law: u from the estimates now, the delayed command held, then the estimates' update (unless frozen).
    void control(double t, const PlantState&, double* sig) {
        arm_control(L, d, reference(L.reference, t), *seen);
        hold(t, a_hat, sig);
        if (!(L.freeze_on_saturation && saturates_any(L, d.c.u))) {  // the command now, as the one-joint loop
            a_hat += L.sample_period * d.c.rate;
            clamp_estimates(L, a_hat);
        }
    }
    /// The command d.c.u delayed and held, the controller's signals d.c and the estimates in use
    /// recorded (a law of the caller's comes in here too: ArmExternalRun).
    void hold(double t, const Eigen::Ref<const VectorXd>& a_used, double* sig) {
        queue[head] = d.c.u;
        head = (head + 1) % queue.size();
        const bool sat = actuate(L, queue[head], held);
        S.write_control(L, d.c, a_used, held, sat, t, sig);
    }
    /// The estimates the controller last used are finite (the runner checks the plant state).
    bool finite() const { return X.tail(L.na).allFinite(); }
    /// Any stage and t (rk4's or dopri5's, kAnyStage): the command is held, the plant has no other state.
    void plant_derivative(int, double t, const PlantState& xs, PlantState& xdot) {
        xdot.resize(plant_size());
        arm_plant_derivative(L, d, t, xs, held, xdot);
    }
    void write_sample(double t, const PlantState& x, double* sig) {
        joint_reference(L, reference(L.reference, t), q_d);
        X.head(plant_size()) = x;
        arm_elastic_torque(L, X, d.tau_s);
        S.write_plant(L, t, q_d, X, d.tau_s, sig);
        if (L.disturbed) {
            sig[S.d_link] = disturbance(L.disturbance.link, t);
            sig[S.d_motor] = disturbance(L.disturbance.motor, t);
        }
    }
};
/// The arm's sampled loop under a law of the caller's (ExternalRun, sim/simulate.hpp).
class ArmExternalRun final : public ExternalRun {
public:
    explicit ArmExternalRun(const Scenario& sc) : L_(sc), S_(L_), loop_(L_, S_), run_(loop_) {}
    int joints() const override { return L_.n; }
    std::vector<std::string> estimate_names() const override { return arm_estimate_names(L_.n); }
    bool done() const override { return run_.done(); }
    double time() const override { return run_.time(); }
    std::vector<double> measurement() const override {
        const VectorXd& m = *loop_.seen;
        return {m.data(), m.data() + 4 * L_.n};
    }
    std::vector<double> reference() const override {
        const ReferenceSample r = flexarm::reference(L_.reference, run_.time());
        const int n = L_.n;
        std::vector<double> out(static_cast<std::size_t>(3 * n));
        for (int j = 0; j < n; ++j) {  // as arm_control forms them
            out[static_cast<std::size_t>(j)] = L_.ref_offset[j] + L_.ref_scale[j] * r.q;
            out[static_cast<std::size_t>(n + j)] = L_.ref_scale[j] * r.q_dot;
            out[static_cast<std::size_t>(2 * n + j)] = L_.ref_scale[j] * r.q_ddot;
        }
        return out;
    }
    std::vector<std::pair<std::string, std::vector<double>>> parameters() const override {
        auto v = [](const VectorXd& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
        return {{"lambda", {L_.lambda}}, {"k_s", {L_.k_s}}, {"stiffness", v(L_.K)}, {"motor_inertia", v(L_.J_m)},
                {"motor_damping", v(L_.B_m)}, {"k_pm", v(L_.k_pm)}, {"k_dm", v(L_.k_dm)},
                {"feedforward", {L_.feedforward ? 1.0 : 0.0}}, {"gamma", v(L_.gamma)}, {"leakage", {L_.sigma}},
                {"nominal_estimates", v(L_.a_0)}, {"initial_estimates", v(L_.initial.tail(L_.na))},
                {"estimate_min", v(L_.a_min)}, {"estimate_max", v(L_.a_max)},
                {"physical_consistency", {L_.consistent ? 1.0 : 0.0}}};
    }
    void advance(const double* u, const double* filtered_error, const double* desired_torque, const double* estimates) override {
        ArmControl& c = loop_.d.c;
        const int n = L_.n;
        c.u = Eigen::Map<const VectorXd>(u, n);
        c.s = Eigen::Map<const VectorXd>(filtered_error, n);
        c.desired_torque = Eigen::Map<const VectorXd>(desired_torque, n);
        a_used_ = Eigen::Map<const VectorXd>(estimates, L_.na);
        loop_.hold(run_.time(), a_used_, run_.signals());
        run_.advance();
    }
    Result finish() override {
        Result res = run_.finish();
        res.warnings = arm_warnings(L_);
        return res;
    }

private:
    ArmLoopModel L_;
    ArmSignals S_;
    ArmSampledLoop loop_;
    SampledRunner<ArmSampledLoop> run_;
    VectorXd a_used_;
};

}  // namespace


namespace {

/// exp(Z) by scaling and squaring of a Taylor series (Z small after scaling: |Z|/2^s <= 1/2).
Eigen::MatrixXd expm(const Eigen::MatrixXd& Z) {
    const double norm = Z.cwiseAbs().rowwise().sum().maxCoeff();
    int squarings = 0;
    while (norm / std::ldexp(1.0, squarings) > 0.5) ++squarings;
    const Eigen::MatrixXd A = Z / std::ldexp(1.0, squarings);
    Eigen::MatrixXd E = Eigen::MatrixXd::Identity(Z.rows(), Z.cols()), term = E;
    for (int k = 1; k <= 18; ++k) {
        term = term * A / static_cast<double>(k);
        E += term;
    }
    for (int i = 0; i < squarings; ++i) E = E * E;
    return E;
}

}  // namespace

ArmMode arm_least_damped_mode(const ArmLoopModel& L, double T) {
    const int n = L.n, np = 4 * n;
    ArmLoopData d(L);
    const ReferenceSample r = reference(L.reference, 0.0);
    const VectorXd X0 = L.initial;
    VectorXd xdot(np);
    auto control = [&](const VectorXd& X) {
        arm_control(L, d, r, X);
        return VectorXd(d.c.u);
    };
    auto plant = [&](const VectorXd& X, const VectorXd& u) {
        arm_plant_derivative(L, d, 0.0, X, u, xdot);
        return VectorXd(xdot);
    };
    const VectorXd u0 = control(X0);
    Eigen::MatrixXd A(np, np), B(np, n), F(n, np);
    for (int i = 0; i < np; ++i) {  // central differences in the plant state, estimates frozen at a_0
        const double h = 1e-6 * std::max(1.0, std::fabs(X0[i]));
        VectorXd up = X0, dn = X0;
        up[i] += h;
        dn[i] -= h;
        A.col(i) = (plant(up, u0) - plant(dn, u0)) / (2.0 * h);
        F.col(i) = (control(up) - control(dn)) / (2.0 * h);
    }
    for (int j = 0; j < n; ++j) {
        const double h = 1e-6 * std::max(1.0, std::fabs(u0[j]));
        VectorXd up = u0, dn = u0;
        up[j] += h;
        dn[j] -= h;
        B.col(j) = (plant(X0, up) - plant(X0, dn)) / (2.0 * h);
    }
    Eigen::VectorXcd s;
    if (T <= 0.0) {
        s = Eigen::EigenSolver<Eigen::MatrixXd>(A + B * F, false).eigenvalues();
    } else {  // zero-order hold over T: x_(k+1) = (Phi + Gamma F) x_k, [Phi Gamma] from exp([[A, B], [0, 0]] T)
        Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(np + n, np + n);
        Z.topLeftCorner(np, np) = A * T;
        Z.topRightCorner(np, n) = B * T;
        const Eigen::MatrixXd E = expm(Z);
        const Eigen::VectorXcd z =
            Eigen::EigenSolver<Eigen::MatrixXd>(E.topLeftCorner(np, np) + E.topRightCorner(np, n) * F, false).eigenvalues();
        s = z.unaryExpr([T](const std::complex<double>& zi) { return std::log(zi) / T; });
    }
    ArmMode worst;
    for (const auto& si : s) {
        const double w = std::abs(si);
        if (w < 1e-9) continue;
        const double zeta = -si.real() / w;
        if (zeta < worst.damping) worst = {w, zeta};
    }
    return worst;
}

std::vector<std::pair<std::string, std::string>> arm_warnings(const ArmLoopModel& L) {
    std::vector<std::pair<std::string, std::string>> out;
    if (!L.sampled()) return out;
    const ArmMode held = arm_least_damped_mode(L, L.sample_period);
    if (held.damping >= kArmLightDamping) return out;
    const ArmMode cont = arm_least_damped_mode(L, 0.0);
    auto sig = [](double v) {  // 4 significant digits
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v);
        return std::string(buf);
    };
    out.emplace_back("controller.sample_period",
                     "the loop linearised at the start with the estimates frozen has a lightly damped mode: " + sig(held.frequency) +
                         " rad/s with damping ratio " + sig(held.damping) + " sampled every " + detail::show(L.sample_period) +
                         " s (" + sig(cont.frequency) + " rad/s, " + sig(cont.damping) +
                         " with continuous control); adaptation that raises the inertia estimates can lower it below 0 and the run diverges "
                         "(docs/arm.md)");
    return out;
}

Result simulate_arm(const ArmLoopModel& L) {
    const ArmSignals S(L);
    if (L.sampled()) {
        ArmSampledLoop loop(L, S);
        return run_sampled(loop);
    }
    ArmContinuousLoop loop(L, S);
    return run_continuous(loop);
}

Result simulate_arm(const Scenario& sc) {
    const ArmLoopModel L(sc);
    Result res = simulate_arm(L);
    res.warnings = arm_warnings(L);
    return res;
}

std::unique_ptr<ExternalRun> arm_external_run(const Scenario& sc) {
    if (sc.controller.sample_period <= 0.0)
        throw ValidationError("controller.sample_period", "must be > 0 for a controller of your own (it runs sampled)");
    return std::make_unique<ArmExternalRun>(sc);
}

}  // namespace flexarm
