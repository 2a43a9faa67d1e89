// flexarm-cpp end to end (spec/CLI.md): commands, built-in scenarios (from the source tree and
// once installed), exit codes, one-line messages. The cases of spec/invalid/cli_cases.json are the contract suite's.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "cli_process.hpp"
#include "common.hpp"
#include "scenario_input.hpp"

namespace fs = std::filesystem;
using flexarm::test::run_cli;
using flexarm::test::lines_of;
using flexarm::test::slurp;
using flexarm::test::TempDir;
using flexarm::test::write_file;

namespace {

std::vector<std::string> spec_scenario_names() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(flexarm::test::spec_path("scenarios")))
        if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

long count_lines(const fs::path& p) { return static_cast<long>(lines_of(slurp(p)).size()); }

TEST(Cli, RunsTheBenchmark) {
    TempDir t("ok");
    const auto o = run_cli({"run", flexarm::test::spec_path("scenarios/json/soft_joint.json"), "--set", "sim.t_final=1", "--out", (t / "o").string()});
    ASSERT_EQ(o.status, 0) << o.err;
    EXPECT_EQ(lines_of(slurp(t / "o" / "trace.csv"))[0],
              "t,q,q_ref,theta,J_hat,b_hat,error,q_dot,theta_dot,filtered_error,elastic_torque,desired_torque,motor_torque");
    const auto s = nlohmann::json::parse(slurp(t / "o" / "summary.json"));
    EXPECT_EQ(s["status"], "ok");
    EXPECT_EQ(s["steps"], 2000);
    EXPECT_EQ(s["scenario"], "soft_joint");
    EXPECT_EQ(count_lines(t / "o" / "trace.csv"), 2002);
}

TEST(Cli, ReadsTomlLikeJson) {
    TempDir t("toml");
    ASSERT_EQ(run_cli({"run", flexarm::test::spec_path("scenarios/heavy_motor.toml"), "--set", "sim.t_final=0.5", "--out", (t / "a").string()}).status, 0);
    ASSERT_EQ(run_cli({"run", flexarm::test::spec_path("scenarios/json/heavy_motor.json"), "--set", "sim.t_final=0.5", "--out", (t / "b").string()}).status, 0);
    const std::string a = slurp(t / "a" / "trace.csv"), b = slurp(t / "b" / "trace.csv");
    EXPECT_EQ(a, b);
    EXPECT_GT(a.size(), 1000u);
}

TEST(Cli, NoScenarioIsTheBenchmarkAndTheDefaultFolderIsOutNameHash) {
    TempDir t("default");
    const auto o = run_cli({"run", "--set", "sim.t_final=0.1", "--no-plots"}, t.path());
    ASSERT_EQ(o.status, 0) << o.err;
    // With --set: out/<name>-<first 8 hex digits of the SHA-256 of "sim.t_final=0.1">.
    const auto s = nlohmann::json::parse(slurp(t / "out/benchmark-f900840f/summary.json"));
    EXPECT_EQ(s["scenario"], "benchmark");
    EXPECT_EQ(s["steps"], 200);
}

TEST(Cli, HelpIsUsageOnStdout) {
    for (const char* flag : {"--help", "-h"}) {
        const auto o = run_cli({flag});
        EXPECT_EQ(o.status, 0);
        EXPECT_EQ(o.out.rfind("usage: flexarm-cpp run [SCENARIO]", 0), 0u) << o.out;
        EXPECT_TRUE(o.err.empty());
    }
    EXPECT_EQ(run_cli({"run", "--help"}).status, 0);
}

TEST(Cli, ScenarioListNamesTheSpecScenarios) {
    const auto o = run_cli({"scenario", "list"});
    ASSERT_EQ(o.status, 0);
    EXPECT_EQ(lines_of(o.out), spec_scenario_names());
}

TEST(Cli, BuiltInNamesResolveToTheSpecFiles) {
    TempDir t("builtin");
    for (const auto& name : spec_scenario_names()) {
        const auto o = run_cli({"scenario", "validate", name});
        EXPECT_EQ(o.status, 0) << name << ": " << o.err;
        EXPECT_EQ(o.out, name + ": valid\n");
        // show prints TOML that reads back as the same scenario as the spec's JSON twin
        const auto shown = run_cli({"scenario", "show", name});
        ASSERT_EQ(shown.status, 0) << shown.err;
        const fs::path p = t / (name + ".toml");
        write_file(p, shown.out);
        const auto again = run_cli({"scenario", "show", p.string()});
        EXPECT_EQ(again.out, shown.out) << name;
        const auto doc = flexarm::cli::parse_toml(shown.out, name);
        flexarm::Scenario from_show, from_json = flexarm::test::load_scenario(name);
        flexarm::cli::apply_document(doc, from_show);
        for (auto* sc : {&from_show, &from_json})  // [] means all phases zero
            if (sc->reference.phases.empty()) sc->reference.phases.assign(sc->reference.amplitudes.size(), 0.0);
        EXPECT_EQ(flexarm::cli::to_json(from_show), flexarm::cli::to_json(from_json)) << name;
    }
}

TEST(Cli, AFolderOfABuiltInNameDoesNotHideItButAFileWins) {
    TempDir t("hide");
    fs::create_directory(t / "soft_joint");
    auto o = run_cli({"scenario", "validate", "soft_joint"}, t.path());
    EXPECT_EQ(o.status, 0) << o.err;
    write_file(t / "benchmark", "not a scenario");
    o = run_cli({"scenario", "validate", "benchmark"}, t.path());
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find("benchmark: must be a .toml or .json file"), std::string::npos) << o.err;
    o = run_cli({"run", "no_such_scenario"}, t.path());
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find("no_such_scenario: is neither a scenario file"), std::string::npos) << o.err;
}

TEST(Cli, UsageErrorsExitTwoWithOneLineNamingTheOption) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{}, "missing command"},
        {{"frobnicate"}, "frobnicate"},
        {{"run", "--set"}, "--set"},
        {{"run", "--out"}, "--out"},
        {{"run", "--out", "--no-plots"}, "--out"},
        {{"run", "--bogus"}, "--bogus"},
        {{"run", "a.json", "b.json"}, "b.json"},
        {{"scenario"}, "scenario"},
        {{"scenario", "frob"}, "frob"},
        {{"scenario", "validate"}, "SCENARIO"},
        {{"scenario", "list", "extra"}, "list"},
        {{"scenario", "show", "--out", "x"}, "--out"},
        {{"run", "--set", "novalue"}, "novalue"},
    };
    for (const auto& [args, named] : cases) {
        const auto o = run_cli(args);
        EXPECT_EQ(o.status, 2) << args.size();
        EXPECT_EQ(lines_of(o.err).size(), 1u) << o.err;
        EXPECT_NE(o.err.find(named), std::string::npos) << o.err;
    }
}

TEST(Cli, InvalidInputWritesNothing) {
    TempDir t("bad");
    const std::string out = (t / "deep/o").string();
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"run", "--set", "plant.stiffness=-1", "--out", out},
             {"run", "--set", "plant.stifness=1", "--out", out},
             {"run", "/nonexistent.json", "--out", out},
             {"run", "--set", "sim.t_final=6000", "--out", out}}) {
        const auto o = run_cli(args);
        EXPECT_EQ(o.status, 2) << o.err;
        EXPECT_EQ(lines_of(o.err).size(), 1u) << o.err;
    }
    write_file(t / "bad.toml", "[plant]\nstiffness = nan\n");
    EXPECT_EQ(run_cli({"run", (t / "bad.toml").string(), "--out", out}).status, 2);
    write_file(t / "bad.toml", "[plant]\nstiffness = = 3\n");
    const auto o = run_cli({"run", (t / "bad.toml").string(), "--out", out});
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find("bad.toml: is not valid TOML"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("line 2"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(t / "deep"));
}

TEST(Cli, MessagesAreNeverARawLibraryException) {
    TempDir t("raw");
    write_file(t / "s.json", "{\"plant\": {\"stiffness\": 30}} xyz");
    const auto o = run_cli({"run", (t / "s.json").string(), "--out", (t / "o").string()});
    EXPECT_EQ(o.status, 2);
    EXPECT_EQ(o.err.find("[json.exception"), std::string::npos) << o.err;
    EXPECT_EQ(o.err.rfind("flexarm-cpp: " + (t / "s.json").string() + ": is not valid JSON: ", 0), 0u) << o.err;
}

TEST(Cli, SafetyLimitStopsAndKeepsTheTrace) {
    TempDir t("stop");
    const auto o = run_cli({"run", "--set", "limits.max_deflection=0.005", "--out", (t / "o").string()});
    EXPECT_EQ(o.status, 3);
    const auto s = nlohmann::json::parse(slurp(t / "o" / "summary.json"));
    EXPECT_EQ(s["status"], "deflection_limit");
    EXPECT_GT(s["steps"].get<long>(), 0);
    EXPECT_LT(s["steps"].get<long>(), 24000);
    EXPECT_EQ(count_lines(t / "o" / "trace.csv"), s["steps"].get<long>() + 2);  // header + samples 0..steps
}

// The installed tool finds its scenarios under <prefix>/share/flexarm/scenarios.
TEST(Cli, InstalledToolFindsItsScenarios) {
    TempDir t("install");
    const fs::path prefix = t / "prefix";
    const auto inst = flexarm::test::Process(FLEXARM_CMAKE, {"--install", FLEXARM_BINARY_DIR, "--prefix", prefix.string()}).wait(300);
    ASSERT_EQ(inst.status, 0) << inst.out << inst.err;
    const std::string exe = (prefix / "bin/flexarm-cpp").string();
    ASSERT_TRUE(fs::exists(exe));
    EXPECT_TRUE(fs::exists(prefix / "share/flexarm/scenarios/benchmark.toml"));
    EXPECT_FALSE(fs::exists(prefix / "share/flexarm/scenarios/json"));
    auto help = flexarm::test::Process(exe, {"--help"}).wait();
    EXPECT_NE(help.out.find((prefix / "bin/../share/flexarm/scenarios").string()), std::string::npos) << help.out;
    auto list = flexarm::test::Process(exe, {"scenario", "list"}).wait();
    EXPECT_EQ(lines_of(list.out), spec_scenario_names());
    auto run = flexarm::test::Process(exe, {"run", "soft_joint", "--set", "sim.t_final=0.1", "--out", (t / "o").string()}).wait();
    EXPECT_EQ(run.status, 0) << run.err;
    EXPECT_TRUE(fs::exists(t / "o" / "summary.json"));
}

// spec/invalid/cli_cases.json, the cases every tool treats alike, are the contract suite's for every
// CLI, this one included (tests/cross_language/test_cli_contract.py::test_cli_case).

}  // namespace
