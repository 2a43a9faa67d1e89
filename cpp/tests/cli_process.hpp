// Process-level helpers for the command-line tests: start flexarm-cpp (no shell), wait with a
// time limit, capture stdout and stderr; fresh folders; reading files.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace flexarm::test {

namespace fs = std::filesystem;

/// A fresh, empty folder under the system's temporary folder, removed by the destructor.
class TempDir {
public:
    explicit TempDir(const std::string& tag) {
        std::string tmpl = (fs::temp_directory_path() / ("flexarm-cli-" + tag + "-XXXXXX")).string();
        if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        path_ = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }
    fs::path operator/(const std::string& s) const { return path_ / s; }

private:
    fs::path path_;
};

inline std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_file(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

struct Outcome {
    int status{-1};  ///< exit status, or 128 + signal when killed by one
    bool timed_out{false};
    std::string out, err;
};

/// A started process whose stdout and stderr go to files in a private folder.
class Process {
public:
    Process(const std::string& exe, const std::vector<std::string>& args, const fs::path& cwd = {}) : io_("io") {
        std::vector<std::string> all{exe};
        all.insert(all.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& a : all) argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
        posix_spawn_file_actions_addopen(&fa, 1, (io_ / "out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&fa, 2, (io_ / "err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
        // The child starts with SIGINT and SIGTERM at their defaults, unblocked.
        posix_spawnattr_t attr;
        posix_spawnattr_init(&attr);
        sigset_t none, both;
        sigemptyset(&none);
        sigemptyset(&both);
        sigaddset(&both, SIGINT);
        sigaddset(&both, SIGTERM);
        posix_spawnattr_setsigmask(&attr, &none);
        posix_spawnattr_setsigdefault(&attr, &both);
        posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
        const int rc = posix_spawn(&pid_, exe.c_str(), &fa, &attr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&fa);
        posix_spawnattr_destroy(&attr);
        if (rc != 0) throw std::runtime_error("cannot start " + exe);
    }
    ~Process() {
        if (pid_ > 0 && !reaped_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    pid_t pid() const { return pid_; }
    void signal(int sig) { ::kill(pid_, sig); }
    /// Whether the process is still running.
    bool running() {
        if (reaped_) return false;
        int st = 0;
        const pid_t r = ::waitpid(pid_, &st, WNOHANG);
        if (r == pid_) {
            reaped_ = true;
            raw_ = st;
            return false;
        }
        return true;
    }
    /// Waits at most `seconds`; a process still running then is killed and reported timed out.
    Outcome wait(double seconds = 120) {
        Outcome o;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (running()) {
            if (std::chrono::steady_clock::now() > deadline) {
                ::kill(pid_, SIGKILL);
                ::waitpid(pid_, &raw_, 0);
                reaped_ = true;
                o.timed_out = true;
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        o.status = WIFEXITED(raw_) ? WEXITSTATUS(raw_) : (WIFSIGNALED(raw_) ? 128 + WTERMSIG(raw_) : -1);
        o.out = slurp(io_ / "out");
        o.err = slurp(io_ / "err");
        return o;
    }

private:
    TempDir io_;
    pid_t pid_{-1};
    bool reaped_{false};
    int raw_{0};
};

/// Runs flexarm-cpp to its end (at most `seconds`).
inline Outcome run_cli(const std::vector<std::string>& args, const fs::path& cwd = {}, double seconds = 120) {
    return Process(FLEXARM_CLI, args, cwd).wait(seconds);
}

/// The entries of `dir` whose names start with `prefix`.
inline std::vector<std::string> entries_starting(const fs::path& dir, const std::string& prefix) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind(prefix, 0) == 0) out.push_back(n);
    }
    return out;
}

/// Lines of a text (without the line ends).
inline std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < text.size()) {
        auto end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        out.push_back(text.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

}  // namespace flexarm::test
