// flexarm-cpp end to end: exit codes, files written or not, the trace of a stopped run.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "common.hpp"

namespace fs = std::filesystem;

namespace {

int run_cli(const std::string& args) {
    const std::string cmd = std::string(FLEXARM_CLI) + " " + args + " >/dev/null 2>&1";
    const int raw = std::system(cmd.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("flexarm-cli-test-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(d);
    return d;
}

std::string first_line(const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    return line;
}

TEST(Cli, RunsTheBenchmark) {
    const auto dir = fresh_dir("ok");
    ASSERT_EQ(run_cli("run " + flexarm::test::spec_path("scenarios/json/soft_joint.json") + " --set sim.t_final=1 --out " + dir.string()), 0);
    EXPECT_EQ(first_line(dir / "trace.csv").rfind("t,q,q_ref,theta,J_hat,b_hat,error", 0), 0u);
    std::ifstream in(dir / "summary.json");
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(s["status"], "ok");
    EXPECT_EQ(s["steps"], 2000);
    EXPECT_EQ(s["scenario"], "soft_joint");
    fs::remove_all(dir);
}

TEST(Cli, ReadsTomlLikeJson) {
    const auto a = fresh_dir("toml"), b = fresh_dir("json");
    ASSERT_EQ(run_cli("run " + flexarm::test::spec_path("scenarios/heavy_motor.toml") + " --set sim.t_final=0.5 --out " + a.string()), 0);
    ASSERT_EQ(run_cli("run " + flexarm::test::spec_path("scenarios/json/heavy_motor.json") + " --set sim.t_final=0.5 --out " + b.string()), 0);
    std::ifstream ta(a / "trace.csv"), tb(b / "trace.csv");
    const std::string sa((std::istreambuf_iterator<char>(ta)), {}), sb((std::istreambuf_iterator<char>(tb)), {});
    EXPECT_EQ(sa, sb);
    EXPECT_GT(sa.size(), 1000u);
    fs::remove_all(a);
    fs::remove_all(b);
}

TEST(Cli, InvalidInputWritesNothing) {
    const auto dir = fresh_dir("bad");
    EXPECT_EQ(run_cli("run --set plant.stiffness=-1 --out " + dir.string()), 2);
    EXPECT_EQ(run_cli("run --set plant.stifness=1 --out " + dir.string()), 2);
    EXPECT_EQ(run_cli("run /nonexistent.json --out " + dir.string()), 2);
    EXPECT_EQ(run_cli("frobnicate"), 2);
    const fs::path bad = fs::temp_directory_path() / ("flexarm-bad-" + std::to_string(::getpid()) + ".toml");
    std::ofstream(bad) << "[plant]\nstiffness = nan\n";
    EXPECT_EQ(run_cli("run " + bad.string() + " --out " + dir.string()), 2);
    std::ofstream(bad) << "[plant]\nstiffness = = 3\n";
    EXPECT_EQ(run_cli("run " + bad.string() + " --out " + dir.string()), 2);
    fs::remove(bad);
    EXPECT_FALSE(fs::exists(dir));
}

TEST(Cli, SafetyLimitStopsAndKeepsTheTrace) {
    const auto dir = fresh_dir("stop");
    EXPECT_EQ(run_cli("run --set limits.max_deflection=0.005 --out " + dir.string()), 3);
    std::ifstream in(dir / "summary.json");
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(s["status"], "deflection_limit");
    EXPECT_GT(s["steps"].get<long>(), 0);
    EXPECT_LT(s["steps"].get<long>(), 24000);
    std::ifstream csv(dir / "trace.csv");
    long lines = 0;
    for (std::string l; std::getline(csv, l);) ++lines;
    EXPECT_EQ(lines, s["steps"].get<long>() + 2);  // header + samples 0..steps
    fs::remove_all(dir);
}

}  // namespace
