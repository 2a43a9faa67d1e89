// flexarm-cpp: the command line of the C++ core, as spec/CLI.md says every flexarm tool behaves.
//   flexarm-cpp run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] [--no-plots]
//   flexarm-cpp scenario list | show [SCENARIO] | validate SCENARIO [SCENARIO ...]   [--set KEY=VALUE ...]
//   flexarm-cpp --help
// Exit status: 0 ok, 1 environment failure, 2 invalid input or usage, 3 run stopped,
// 130/143 interrupted by SIGINT/SIGTERM (output_folder.hpp says how nothing is left behind).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include <dirent.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexarm/flexarm.hpp"
#include "output_folder.hpp"
#include "scenario_input.hpp"
#include "scenario_json.hpp"
#include "scenario_toml.hpp"
#include "sha256.hpp"
#include "suggest.hpp"

#ifndef FLEXARM_SCENARIO_DIR
#define FLEXARM_SCENARIO_DIR ""
#endif
#ifndef FLEXARM_VERSION
#define FLEXARM_VERSION "unknown"
#endif
#ifndef FLEXARM_INSTALLED_SCENARIOS
#define FLEXARM_INSTALLED_SCENARIOS "../share/flexarm/scenarios"
#endif

namespace flexarm::cli {
const char* source_commit();  // written by the build (cmake/write_commit.cmake)
}

namespace {

using flexarm::ValidationError;
using flexarm::cli::IoError;
using nlohmann::json;

constexpr int kExitOk = 0, kExitFailure = 1, kExitInvalid = 2, kExitStopped = 3;

/// The commit this tool was built from (40 hex digits), null when the build did not know it.
json commit_or_null() {
    const std::string c = flexarm::cli::source_commit();
    const bool sha = c.size() == 40 && std::all_of(c.begin(), c.end(), [](char ch) {
        return (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f');
    });
    return sha ? json(c) : json(nullptr);
}

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct HelpRequested {};

const char* kUsage =
    "usage: flexarm-cpp run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] [--no-plots]\n"
    "       flexarm-cpp scenario list\n"
    "       flexarm-cpp scenario show [SCENARIO] [--set KEY=VALUE ...]\n"
    "       flexarm-cpp scenario validate SCENARIO [SCENARIO ...] [--set KEY=VALUE ...]\n"
    "       flexarm-cpp --help\n"
    "\n"
    "SCENARIO         a .toml or .json file, or a built-in scenario name (default: benchmark);\n"
    "                 validate takes several: one line each, 'SCENARIO: valid' or\n"
    "                 'SCENARIO: invalid: KEY: RULE', exit 2 if any is invalid\n"
    "--set KEY=VALUE  override one key (plant.stiffness=10, sim.t_final=1, name=my_run);\n"
    "                 VALUE is read as a TOML value, else taken as a string\n"
    "--out DIR        output folder for trace.csv, summary.json, scenario.toml and scenario.json\n"
    "                 (the resolved scenario) (default: out/<scenario name>,\n"
    "                 with --set out/<scenario name>-<first 8 hex digits of the SHA-256 of the\n"
    "                 --set texts joined by line feeds>); it is replaced as a whole, so it may hold\n"
    "                 only flexarm's outputs\n"
    "--no-plots       accepted; this tool draws no plots\n"
    "exit status: 0 ok, 1 environment failure (nothing published), 2 invalid input or usage,\n"
    "             3 run stopped (its trace and summary are published), 130/143 interrupted\n";

enum class Command { run, list, show, validate };

struct Args {
    Command command{Command::run};
    std::string scenario;  // empty: benchmark
    std::vector<std::string> more;  // validate: the scenarios after the first
    std::string out_dir;
    std::vector<std::string> sets;
    std::vector<std::string> argv;  // the command line after the program name (provenance.command)
};

std::string option_value(int argc, char** argv, int& i, const std::string& option, const char* what) {
    if (i + 1 >= argc) throw UsageError(option + " needs " + what);
    const std::string v = argv[++i];
    if (v.empty() || (v.size() > 1 && v[0] == '-')) throw UsageError(option + " needs " + what + " (got '" + v + "')");
    return v;
}

Args parse_args(int argc, char** argv) {
    Args a;
    a.argv.assign(argv + 1, argv + argc);
    std::vector<std::string> positional;
    bool options_end = false;
    std::vector<std::string> run_only;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (!options_end && arg.size() > 1 && arg[0] == '-') {
            if (arg == "--") {
                options_end = true;
            } else if (arg == "-h" || arg == "--help") {
                throw HelpRequested{};
            } else if (arg == "--set") {
                a.sets.push_back(option_value(argc, argv, i, "--set", "KEY=VALUE"));
            } else if (arg.rfind("--set=", 0) == 0) {
                if (arg.size() == 6) throw UsageError("--set needs KEY=VALUE");
                a.sets.push_back(arg.substr(6));
            } else if (arg == "--out") {
                a.out_dir = option_value(argc, argv, i, "--out", "a folder");
                run_only.push_back("--out");
            } else if (arg.rfind("--out=", 0) == 0) {
                if (arg.size() == 6) throw UsageError("--out needs a folder");
                a.out_dir = arg.substr(6);
                run_only.push_back("--out");
            } else if (arg == "--no-plots") {
                run_only.push_back(arg);
            } else {
                throw UsageError("unknown option '" + arg + "'");
            }
        } else {
            positional.push_back(arg);
        }
    }
    if (positional.empty()) throw UsageError("missing command (run or scenario)");
    using flexarm::cli::did_you_mean;
    std::size_t next = 1;
    if (positional[0] == "run") {
        a.command = Command::run;
    } else if (positional[0] == "scenario") {
        if (positional.size() < 2) throw UsageError("scenario needs list, show or validate");
        const std::string& sub = positional[1];
        if (sub == "list") a.command = Command::list;
        else if (sub == "show") a.command = Command::show;
        else if (sub == "validate") a.command = Command::validate;
        else throw UsageError("unknown scenario command '" + sub + "'" + did_you_mean(sub, {"list", "show", "validate"}) +
                              "; scenario commands: list, show, validate");
        next = 2;
    } else {
        throw UsageError("unknown command '" + positional[0] + "'" + did_you_mean(positional[0], {"run", "scenario"}) +
                         "; commands: run, scenario");
    }
    if (a.command != Command::run && !run_only.empty()) throw UsageError(run_only[0] + " is an option of run only");
    if (a.command == Command::list && (!a.sets.empty() || positional.size() > next))
        throw UsageError("scenario list takes no arguments");
    if (a.command == Command::validate && positional.size() > next + 1)
        a.more.assign(positional.begin() + static_cast<std::ptrdiff_t>(next) + 1, positional.end());
    else if (positional.size() > next + 1)
        throw UsageError("more than one scenario given ('" + positional[next] + "', '" + positional[next + 1] + "')");
    if (positional.size() >= next + 1) a.scenario = positional[next];
    if (a.command == Command::validate && a.scenario.empty()) throw UsageError("scenario validate needs SCENARIO");
    return a;
}

bool is_dir(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

/// The folder of the built-in scenarios: installed beside the executable
/// (<prefix>/share/flexarm/scenarios), else spec/scenarios of the source tree it was built from.
std::string builtin_dir() {
    static const std::string dir = [] {
        char exe[PATH_MAX];
        const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (n > 0) {
            std::string p(exe, static_cast<std::size_t>(n));
            const auto slash = p.rfind('/');
            const std::string installed = p.substr(0, slash) + "/" + FLEXARM_INSTALLED_SCENARIOS;
            if (is_dir(installed)) return installed;
        }
        const std::string source = FLEXARM_SCENARIO_DIR;
        if (!source.empty() && is_dir(source)) return source;
        return std::string();
    }();
    return dir;
}

std::vector<std::string> builtin_names() {
    std::vector<std::string> names;
    const std::string dir = builtin_dir();
    if (dir.empty()) return names;
    if (DIR* d = ::opendir(dir.c_str())) {
        while (const dirent* e = ::readdir(d)) {
            const std::string n = e->d_name;
            if (n.size() > 5 && n.compare(n.size() - 5, 5, ".toml") == 0 && n[0] != '.') names.push_back(n.substr(0, n.size() - 5));
        }
        ::closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
}

bool is_builtin(const std::string& name) {
    const auto names = builtin_names();
    return std::find(names.begin(), names.end(), name) != names.end();
}

json builtin_document(const std::string& name) {
    if (!is_builtin(name))
        throw std::runtime_error("the built-in scenarios are missing (looked beside the executable, in " FLEXARM_INSTALLED_SCENARIOS ")");
    return flexarm::cli::read_scenario_file(builtin_dir() + "/" + name + ".toml", name);
}

std::string joined(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
}

/// The document SCENARIO names: a file if one of that name exists (a folder of a built-in's name,
/// such as out/benchmark seen from out/, does not hide the built-in), else a built-in scenario.
json scenario_document(const std::string& arg, bool* from_file = nullptr) {
    if (arg.empty()) return builtin_document("benchmark");
    struct stat st {};
    const bool exists = ::lstat(arg.c_str(), &st) == 0;
    const bool builtin = arg.find('/') == std::string::npos && is_builtin(arg);
    if (from_file) *from_file = exists && !(builtin && is_dir(arg));
    if (exists && !(builtin && is_dir(arg))) return flexarm::cli::read_scenario_file(arg, arg);
    if (builtin) return builtin_document(arg);
    if (flexarm::cli::file_kind(arg)) return flexarm::cli::read_scenario_file(arg, arg);  // names the missing file
    throw ValidationError(arg, "is neither a scenario file (.toml or .json) nor a built-in scenario" + flexarm::cli::did_you_mean(arg, builtin_names()) +
                                   " (built-in: " + joined(builtin_names()) + ")");
}

/// A relative arm.urdf read from a scenario file names the file beside that scenario file when there
/// is one (spec/CLI.md "URDF files"): the document then holds its absolute path. Otherwise, and for a
/// value given by --set, the name is looked up as before (the working folder, $FLEXARM_URDF_PATH, ...).
void urdf_beside(json& doc, const std::string& file) {
    namespace fs = std::filesystem;
    if (!doc.is_object()) return;
    const auto arm = doc.find("arm");
    if (arm == doc.end() || !arm->is_object()) return;
    const auto urdf = arm->find("urdf");
    if (urdf == arm->end() || !urdf->is_string()) return;
    const std::string name = urdf->get<std::string>();
    if (name.empty() || name[0] == '/' || name.find('\0') != std::string::npos) return;
    const fs::path candidate = fs::path(file).parent_path() / name;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) != 0) return;
    std::error_code ec;
    const fs::path full = fs::absolute(candidate, ec);
    if (!ec) *urdf = full.lexically_normal().string();
}

/// The rule of an unknown key with the closest known key, as the Python tool words it: within a
/// known section the closest of its keys, else the closest of every key (and section, for a word
/// without a dot).
std::string unknown_key_rule(const std::string& key) {
    std::vector<std::string> sections, all, in_section;
    const auto dot = key.find('.');
    const std::string section = dot == std::string::npos ? "" : key.substr(0, dot);
    const flexarm::Scenario defaults;
    flexarm::describe(defaults, [&](const flexarm::Field& f, auto&&) {
        const std::string s = f.section;
        all.push_back(s.empty() ? std::string(f.key) : s + "." + f.key);
        if (!s.empty() && std::find(sections.begin(), sections.end(), s) == sections.end()) sections.push_back(s);
        if (!s.empty() && s == section) in_section.push_back(f.key);
    });
    if (!in_section.empty()) {
        const auto close = flexarm::cli::closest(key.substr(dot + 1), in_section);
        return "unknown key" + (close ? " (did you mean " + section + "." + *close + "?)" : std::string());
    }
    if (dot == std::string::npos) all.insert(all.end(), sections.begin(), sections.end());
    return "unknown key" + flexarm::cli::did_you_mean(key, all);
}

flexarm::Scenario load(const std::string& scenario, const std::vector<std::string>& sets) {
    try {
        bool from_file = false;
        json doc = scenario_document(scenario, &from_file);
        if (from_file) urdf_beside(doc, scenario);
        for (const auto& s : sets) flexarm::cli::apply_set(doc, s);
        return flexarm::cli::scenario_from(doc);
    } catch (const ValidationError& e) {
        if (e.rule() != "unknown key") throw;
        throw ValidationError(e.key(), unknown_key_rule(e.key()));
    }
}

/// What a run checks before it allocates, without running it (scenario validate checks a scenario as
/// run does): the model built from the scenario (an arm's URDF and per-joint lists, a link's rules),
/// with a run of one controller sample, and the trace size with the columns that run writes.
void check_as_run(const flexarm::Scenario& sc) {
    flexarm::Scenario one = sc;
    const long long per_sample = std::max<long long>(1, std::llround(sc.controller.sample_period / sc.sim.dt));
    one.sim.t_final = std::min(sc.sim.t_final, static_cast<double>(per_sample) * sc.sim.dt);
    one.sim.record_every = 1;
    const flexarm::Result first = flexarm::simulate(one);
    const long long n = sc.steps(), every = sc.sim.record_every;
    flexarm::check_trace_size(n / every + 1 + (n % every != 0 ? 1 : 0), static_cast<long long>(first.trace.names.size()), every);
}

flexarm::Scenario load(const Args& a) { return load(a.scenario, a.sets); }

/// A message as one line: a line break in it becomes a space.
std::string one_line(std::string line) {
    for (char& c : line)
        if (c == '\n' || c == '\r') c = ' ';
    return line;
}

int finish_stdout(int status) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        std::fprintf(stderr, "flexarm-cpp: cannot write to standard output\n");
        return kExitFailure;
    }
    return status;
}

/// The default DIR (spec/CLI.md, "Publishing output"): out/<name>, or out/<name>-<hash> with
/// --set, <hash> the first 8 hex digits of the SHA-256 of the --set texts as given, joined by "\n".
std::string default_out_dir(const std::string& name, const std::vector<std::string>& sets) {
    if (sets.empty()) return "out/" + name;
    std::string text;
    for (std::size_t i = 0; i < sets.size(); ++i) text += (i ? "\n" : "") + sets[i];
    return "out/" + name + "-" + flexarm::cli::sha256_hex(text).substr(0, 8);
}

int run(const Args& a) {
    if (a.command == Command::list) {
        const auto names = builtin_names();
        if (names.empty()) throw std::runtime_error("the built-in scenarios are missing");
        for (const auto& n : names) std::printf("%s\n", n.c_str());
        return finish_stdout(kExitOk);
    }
    if (a.command == Command::validate && !a.more.empty()) {
        // several scenarios (spec/CLI.md): one line each on stdout, exit 2 if any is invalid
        std::vector<std::string> all{a.scenario};
        all.insert(all.end(), a.more.begin(), a.more.end());
        int status = kExitOk;
        for (const auto& name : all) {
            try {
                check_as_run(load(name, a.sets));
                std::printf("%s\n", one_line(name + ": valid").c_str());
            } catch (const ValidationError& e) {
                std::printf("%s\n", one_line(name + ": invalid: " + e.what()).c_str());
                status = kExitInvalid;
            }
        }
        return finish_stdout(status);
    }
    const flexarm::Scenario sc = load(a);
    if (a.command == Command::show) {
        std::fputs(flexarm::cli::to_toml(sc).c_str(), stdout);
        return finish_stdout(kExitOk);
    }
    if (a.command == Command::validate) {
        check_as_run(sc);
        std::printf("%s: valid\n", a.scenario.c_str());
        return finish_stdout(kExitOk);
    }

    const flexarm::cli::Target target = flexarm::cli::target_of(a.out_dir.empty() ? default_out_dir(sc.name, a.sets) : a.out_dir);
    flexarm::cli::check_target(target);
    const flexarm::Result res = flexarm::simulate(sc);
    json sm = flexarm::cli::summary_json(res.summary);
    sm["scenario"] = sc.name;
    // A link's elastic frequency is its first mode, an arm's its lowest elastic mode; the joint's omega_e means nothing there.
    sm["elastic_frequency"] = res.summary.link                  ? res.summary.link->first_frequency
                              : res.summary.arm_first_frequency ? *res.summary.arm_first_frequency
                                                                : flexarm::elastic_frequency(sc.plant);
    sm["implementation"] = "cpp";
    // What ran (spec/CLI.md): the scenario and overrides as given, the tool, its version, the command.
    json command = json::array({"flexarm-cpp"});
    for (const auto& arg : a.argv) command.push_back(arg);
    sm["provenance"] = {{"scenario", a.scenario.empty() ? std::string("benchmark") : a.scenario},
                        {"overrides", a.sets},
                        {"tool", "flexarm-cpp"},
                        {"implementation", "cpp"},
                        {"version", FLEXARM_VERSION},
                        {"commit", commit_or_null()},
                        {"command", command}};
    std::vector<std::string> warnings;
    {
        flexarm::cli::OutputFolder folder(target);
        folder.write("trace.csv", [&](std::ostream& os) { flexarm::write_trace_csv(os, res.trace); });
        // nlohmann's dump prints the shortest form that reads back exactly.
        folder.write("summary.json", [&](std::ostream& os) { os << sm.dump(2) << '\n'; });
        // The resolved scenario, every key; each reads back as this very scenario.
        folder.write("scenario.toml", [&](std::ostream& os) { os << flexarm::cli::to_toml(sc); });
        folder.write("scenario.json", [&](std::ostream& os) { os << flexarm::cli::to_json(sc).dump(2) << '\n'; });
        warnings = folder.publish();
    }

    const auto& s = res.summary;
    std::printf("scenario            %s\n", sc.name.c_str());
    std::printf("status              %s%s%s\n", s.status.c_str(), s.reason.empty() ? "" : ": ", s.reason.c_str());
    std::printf("steps               %lld (t = %.6g s)\n", s.steps, s.stop_time);
    std::printf("RMS tracking error  %.6f rad\n", s.rms_error);
    if (s.link) {
        const flexarm::beam::LinkGeometry g{sc.plant.beam_length, sc.plant.beam_mass, sc.plant.beam_EI,
                                            sc.plant.tip_mass,    sc.plant.tip_inertia, sc.plant.hub_inertia};
        std::printf("final J_hat         %.6f kg.m^2 (rigid-body inertia about the hub %.6g)\n", s.J_hat_final, g.rigid_inertia());
        std::printf("final b_hat         %.6f N.m.s/rad (hub damping %.6g)\n", s.b_hat_final, sc.plant.hub_damping);
        std::printf("%s %.4f rad/s (%.4f Hz)\n", sc.plant.drive == "elastic" ? "first mode, drive  " : "first mode on hub  ", s.link->first_frequency,
                    s.link->first_frequency / (2.0 * 3.14159265358979323846));
        std::printf("peak tip deflection %.6g m\n", s.link->peak_tip_deflection);
        std::printf("composite index J_c %.6g (error %.4g, modal %.4g, modal rate %.4g, effort %.4g)\n", s.link->composite_index,
                    s.link->cost_error, s.link->cost_modal, s.link->cost_modal_rate, s.link->cost_effort);
        if (s.link->payload)
            std::printf("payload estimate    %.6g kg (true tip mass %.6g, error %+.4g)\n", s.link->tip_mass_hat_final, sc.plant.tip_mass,
                        s.link->tip_mass_error);
    } else {
        std::printf("final J_hat         %.6f kg.m^2 (true %.6g)\n", s.J_hat_final, sc.plant.link_inertia);
        std::printf("final b_hat         %.6f N.m.s/rad (true %.6g)\n", s.b_hat_final, sc.plant.link_damping);
    }
    const char* d = target.shown.c_str();
    std::printf("wrote               %s/trace.csv, %s/summary.json, %s/scenario.toml, %s/scenario.json\n", d, d, d, d);
    std::fflush(stdout);
    for (const auto& w : warnings) std::fprintf(stderr, "flexarm-cpp: warning: %s\n", w.c_str());
    for (const auto& [key, message] : res.warnings) std::fprintf(stderr, "flexarm-cpp: warning: %s: %s\n", key.c_str(), message.c_str());
    if (!s.ok()) {
        std::fprintf(stderr, "flexarm-cpp: run stopped at t = %.17g s: %s (%s)\n", s.stop_time, s.status.c_str(), s.reason.c_str());
        return kExitStopped;
    }
    return kExitOk;
}

/// Messages are one line on stderr (spec/CLI.md).
void say(const std::string& message) {
    std::fprintf(stderr, "%s\n", one_line("flexarm-cpp: " + message).c_str());
}

}  // namespace

int main(int argc, char** argv) {
    flexarm::cli::install_signal_handlers();
    try {
        return run(parse_args(argc, argv));
    } catch (const HelpRequested&) {
        std::fputs(kUsage, stdout);
        const std::string dir = builtin_dir();
        std::printf("built-in scenarios (%s): %s\n", dir.empty() ? "not found" : dir.c_str(), joined(builtin_names()).c_str());
        return finish_stdout(kExitOk);
    } catch (const UsageError& e) {
        say(std::string(e.what()) + " (see flexarm-cpp --help)");
        return kExitInvalid;
    } catch (const ValidationError& e) {
        say(e.what());
        return kExitInvalid;
    } catch (const IoError& e) {
        say(std::string("cannot write the outputs, nothing published: ") + e.what());
        return kExitFailure;
    } catch (const std::bad_alloc&) {
        say("out of memory; nothing published");
        return kExitFailure;
    } catch (const std::exception& e) {
        say(std::string("internal error: ") + e.what());
        return kExitFailure;
    } catch (...) {
        say("internal error");
        return kExitFailure;
    }
}
