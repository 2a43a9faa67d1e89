// Publishing output (spec/CLI.md), through the tool, where this CLI's own writer is what is tested:
// a foreign DIR, a file or "." as DIR, a run replacing the whole folder, planted links not followed,
// which folders of SIGKILLed runs the next run removes, SIGTERM and SIGINT while the files are written.
// The contract suite runs the cases every CLI shares, this one included
// (tests/cross_language/test_cli_contract.py): concurrent runs, signals during the run, a full disk
// and a write over the file size limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"

namespace fs = std::filesystem;
using flexarm::test::run_cli;
using flexarm::test::entries_starting;
using flexarm::test::lines_of;
using flexarm::test::Process;
using flexarm::test::slurp;
using flexarm::test::TempDir;
using flexarm::test::write_file;

namespace {

/// Checks that `dir` holds one whole run: a summary and the trace it describes.
void expect_whole_run(const fs::path& dir) {
    ASSERT_TRUE(fs::exists(dir / "summary.json")) << dir;
    const auto s = nlohmann::json::parse(slurp(dir / "summary.json"));
    const auto rows = lines_of(slurp(dir / "trace.csv"));
    ASSERT_EQ(static_cast<long>(rows.size()), s["steps"].get<long>() + 2) << dir;
    for (std::size_t i = 1; i < rows.size(); ++i)
        ASSERT_EQ(std::count(rows[i].begin(), rows[i].end(), ','), 12) << "row " << i;
    const std::string& last = rows.back();
    EXPECT_DOUBLE_EQ(std::stod(last.substr(0, last.find(','))), s["stop_time"].get<double>());
}

/// No temporary or moved-aside folder of DIR is left beside it.
void expect_no_leftovers(const fs::path& parent, const std::string& name) {
    EXPECT_TRUE(entries_starting(parent, "." + name + ".").empty()) << parent;
}

TEST(CliPublish, AFolderHoldingOtherFilesIsRefusedBeforeTheRun) {
    TempDir t("foreign");
    fs::create_directory(t / "o");
    write_file(t / "o" / "notes.txt", "mine");
    const auto o = run_cli({"run", "--out", (t / "o").string()});
    EXPECT_EQ(o.status, 2);
    EXPECT_NE(o.err.find((t / "o").string()), std::string::npos) << o.err;
    EXPECT_EQ(slurp(t / "o" / "notes.txt"), "mine");
    EXPECT_FALSE(fs::exists(t / "o" / "trace.csv"));
    write_file(t / "file", "x");
    EXPECT_EQ(run_cli({"run", "--out", (t / "file").string()}).status, 2);
    EXPECT_EQ(run_cli({"run", "--out", "."}, t.path()).status, 2);
    expect_no_leftovers(t.path(), "o");
}

TEST(CliPublish, ARunReplacesTheWholeFolder) {
    TempDir t("replace");
    ASSERT_EQ(run_cli({"run", "--set", "sim.t_final=0.5", "--out", (t / "o").string()}).status, 0);
    write_file(t / "o" / "plot.png", "old plot");
    ASSERT_EQ(run_cli({"run", "--set", "sim.t_final=0.25", "--out", (t / "o").string()}).status, 0);
    expect_whole_run(t / "o");
    EXPECT_EQ(nlohmann::json::parse(slurp(t / "o" / "summary.json"))["steps"], 500);
    EXPECT_FALSE(fs::exists(t / "o" / "plot.png"));  // the old run's outputs went with it
    expect_no_leftovers(t.path(), "o");
}

TEST(CliPublish, PlantedLinksAreNotFollowed) {
    TempDir t("links");
    write_file(t / "victim", "precious");
    // a link at the name the old tool used for its temporary file
    fs::create_directory(t / "o");
    fs::create_symlink(t / "victim", t / "o" / ".trace.csv.tmp");
    EXPECT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", (t / "o").string()}).status, 2);
    // a link as an output file
    fs::remove(t / "o" / ".trace.csv.tmp");
    fs::create_symlink(t / "victim", t / "o" / "trace.csv");
    EXPECT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", (t / "o").string()}).status, 2);
    // DIR itself a link
    fs::create_directory(t / "elsewhere");
    fs::create_symlink(t / "elsewhere", t / "l");
    EXPECT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", (t / "l").string()}).status, 2);
    EXPECT_TRUE(fs::is_empty(t / "elsewhere"));
    EXPECT_EQ(slurp(t / "victim"), "precious");
    // links at temporary-looking names beside DIR are skipped, never written through
    fs::remove_all(t / "o");
    for (const char* n : {".o.tmp-", ".o.tmp-000000000000", ".o.old-000000000000"}) fs::create_symlink(t / "victim", t / n);
    EXPECT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", (t / "o").string()}).status, 0);
    expect_whole_run(t / "o");
    EXPECT_EQ(slurp(t / "victim"), "precious");
}

/// The id of a process that has exited and been reaped.
pid_t dead_pid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

TEST(CliPublish, AFolderASigkilledRunLeftIsRemovedByTheNextRunAndNothingElse) {
    TempDir t("leftovers");
    const std::string dead = std::to_string(dead_pid()), live = std::to_string(::getpid());
    write_file(t / "victim", "precious");
    const std::vector<std::string> gone = {".o.tmp-" + dead + "-0a1b2c", ".o.old-" + dead + "-x_y-1"};
    const std::vector<std::string> kept = {".o.tmp-" + live + "-0a1b2c", ".o.tmp-" + dead, ".o.tmp-" + dead + "-notes",
                                           ".p.tmp-" + dead + "-0a1b2c"};
    for (const auto& n : gone) fs::create_directory(t / n), write_file(t / n / "trace.csv", "old");
    for (const auto& n : kept) fs::create_directory(t / n), write_file(t / n / "trace.csv", "old");
    write_file(t / (".o.tmp-" + dead + "-notes") / "notes.txt", "mine");
    fs::create_symlink(t / "victim", t / (".o.tmp-" + dead + "-link"));
    ASSERT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", (t / "o").string()}).status, 0);
    expect_whole_run(t / "o");
    for (const auto& n : gone) EXPECT_FALSE(fs::exists(fs::symlink_status(t / n))) << n;
    for (const auto& n : kept) EXPECT_TRUE(fs::is_directory(t / n)) << n;
    EXPECT_TRUE(fs::is_symlink(t / (".o.tmp-" + dead + "-link")));
    EXPECT_EQ(slurp(t / "victim"), "precious");
}

void signal_while_writing(int sig) {
    TempDir t("signal-write");
    const fs::path out = t / "o";
    ASSERT_EQ(run_cli({"run", "--set", "sim.t_final=0.1", "--out", out.string()}).status, 0);
    const std::string before = slurp(out / "trace.csv");
    // about 100 MB of trace: the temporary folder lives long enough to be seen
    Process p(FLEXARM_CLI, {"run", "--set", "sim.t_final=200", "--out", out.string()});
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    bool seen = false;
    while (!seen && p.running() && std::chrono::steady_clock::now() < deadline) {
        seen = !entries_starting(t.path(), ".o.tmp-").empty();
        if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    ASSERT_TRUE(seen) << "the temporary folder never appeared";
    p.signal(sig);
    const auto o = p.wait(30);
    if (o.status == 0) GTEST_SKIP() << "the run published before the signal arrived";
    EXPECT_EQ(o.status, 128 + sig) << o.err;
    EXPECT_EQ(slurp(out / "trace.csv"), before);
    expect_no_leftovers(t.path(), "o");
}

TEST(CliPublish, SigtermWhileWritingLeavesNoTemporaryFolder) { signal_while_writing(SIGTERM); }
TEST(CliPublish, SigintWhileWritingLeavesNoTemporaryFolder) { signal_while_writing(SIGINT); }

}  // namespace
