// Publishing a run's outputs as spec/CLI.md "Publishing output" says.
//
// - DIR belongs to flexarm: check_target() refuses (exit 2) a DIR that is a link, not a folder, or
//   holds anything but flexarm's outputs (is_output_name: the files this tool writes and those
//   flexarm's other tools and commands may add). It runs before the simulation.
// - OutputFolder creates `.DIRNAME.tmp-<pid>-<random>` beside DIR with mkdir (which fails on any
//   name that exists, a link included; a taken name is skipped) and writes every file in it with
//   openat(O_CREAT | O_EXCL | O_NOFOLLOW); every write, fsync and close is checked. First it
//   removes what runs killed by SIGKILL left beside DIR (remove_leftovers).
// - publish() swaps it in: renameat2(RENAME_NOREPLACE) when DIR is absent, else
//   renameat2(RENAME_EXCHANGE), which puts the old run at the temporary name in one step, so a
//   reader sees the old outputs or the new ones and concurrent runs leave one whole run. The old
//   run's files are then removed. Where the file system has no renameat2, DIR is renamed aside
//   (`.DIRNAME.old-<pid>-<random>`) and the new folder renamed to DIR.
// - Signals (SIGINT, SIGTERM): the simulation runs inside the core, which has no place to poll a
//   flag, so the handler itself cleans up and exits 128 + signal. While the temporary folder
//   exists its path and an open descriptor of it sit in static storage; the handler unlinks the
//   output names a run writes in it (unlinkat), removes it (rmdir) and calls _exit, all async-signal-safe.
//   The folder's creation and the swap run with both signals blocked, so the handler never sees a
//   half-made state: a signal pending before the swap cleans up and publishes nothing; one that
//   arrives after the swap has committed stays blocked and is discarded, and the run's own exit
//   status stands (its outputs are whole).
#pragma once

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexarm/core/error.hpp"

namespace flexarm::cli {

/// A failure of the environment while writing (exit status 1): disk full, permission, ...
struct IoError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// flexarm's outputs (spec/CLI.md): every tool treats them as its own, whether or not it writes them,
/// so a run replaces a folder that `flexarm report` or `flexarm analyze --out` wrote into.
inline bool is_output_name(const std::string& n) {
    static const char* const names[] = {"trace.csv",   "trace.parquet", "summary.json",  "scenario.toml",
                                        "scenario.json", "report.html", "analysis.json", "analysis.txt"};
    for (const char* name : names)
        if (n == name) return true;
    return n.size() > 4 && n.compare(n.size() - 4, 4, ".png") == 0;
}

/// DIR split into its parent folder and its own name ("out/x/" -> "out", "x").
struct Target {
    std::string shown, parent, name;
    std::string path() const { return parent + "/" + name; }
};

inline Target target_of(const std::string& dir) {
    Target t{dir, "", ""};
    std::string d = dir;
    while (d.size() > 1 && d.back() == '/') d.pop_back();
    const auto slash = d.rfind('/');
    t.name = slash == std::string::npos ? d : d.substr(slash + 1);
    t.parent = slash == std::string::npos ? "." : (slash == 0 ? "/" : d.substr(0, slash));
    if (t.name.empty() || t.name == "." || t.name == ".." || t.name == "/")
        throw ValidationError(dir, "output folder must name a folder flexarm can replace (not '.', '..' or '/')");
    return t;
}

/// Refuses a DIR flexarm may not replace (ValidationError naming DIR: exit 2).
inline void check_target(const Target& t) {
    struct stat st {};
    if (::lstat(t.path().c_str(), &st) != 0) {
        if (errno == ENOENT) return;
        throw ValidationError(t.shown, std::string("output folder cannot be read: ") + std::strerror(errno));
    }
    if (S_ISLNK(st.st_mode))
        throw ValidationError(t.shown, "output folder is a symbolic link; flexarm replaces the folder, so give the folder itself");
    if (!S_ISDIR(st.st_mode)) throw ValidationError(t.shown, "output folder exists and is not a folder");
    DIR* d = ::opendir(t.path().c_str());
    if (!d) throw ValidationError(t.shown, std::string("output folder cannot be read: ") + std::strerror(errno));
    std::string bad;
    while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n == "." || n == "..") continue;
        struct stat es {};
        if (!is_output_name(n) || ::fstatat(dirfd(d), e->d_name, &es, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(es.st_mode)) {
            bad = n;
            break;
        }
    }
    ::closedir(d);
    if (!bad.empty())
        throw ValidationError(t.shown, "output folder holds '" + bad +
                                           "', which is not a flexarm output; flexarm replaces the whole folder, so give an empty or new one");
}

namespace out_detail {

/// The files a run writes into its temporary folder: removed from it on failure or a signal.
inline const char* const kWritten[] = {"trace.csv", "summary.json", "scenario.toml", "scenario.json"};

// The state the signal handler reads. Written only with SIGINT and SIGTERM blocked.
inline volatile sig_atomic_t g_have_temp = 0;
inline int g_temp_fd = -1;
inline char g_temp_path[4096];

inline void on_signal(int sig) {
    if (g_have_temp) {
        for (const char* name : kWritten) ::unlinkat(g_temp_fd, name, 0);
        ::rmdir(g_temp_path);
    }
    ::_exit(128 + sig);
}

inline sigset_t signal_set() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    return s;
}

/// Blocks SIGINT and SIGTERM for its lifetime (or for good, with keep()).
class Blocked {
public:
    Blocked() {
        const sigset_t s = signal_set();
        ::sigprocmask(SIG_BLOCK, &s, &old_);
    }
    ~Blocked() {
        if (!keep_) ::sigprocmask(SIG_SETMASK, &old_, nullptr);
    }
    void keep() { keep_ = true; }

private:
    sigset_t old_;
    bool keep_{false};
};

inline std::string random_suffix() {
    unsigned char b[6];
    std::size_t got = 0;
    while (got < sizeof b) {
        const ssize_t r = ::getrandom(b + got, sizeof b - got, 0);
        if (r < 0) {
            if (errno == EINTR) continue;
            throw IoError(std::string("cannot draw a random name: ") + std::strerror(errno));
        }
        got += static_cast<std::size_t>(r);
    }
    char hex[13];
    for (int i = 0; i < 6; ++i) std::snprintf(hex + 2 * i, 3, "%02x", b[i]);
    return hex;
}

inline std::string errtext(const std::string& what, int e) { return what + ": " + std::strerror(e); }

/// "tmp-<pid>-" or "old-<pid>-" with this process's id: the start of its folders' names after ".DIRNAME.".
inline std::string own_tag(const char* kind) { return std::string(kind) + "-" + std::to_string(::getpid()) + "-"; }

/// Removes flexarm's outputs from the folder `dir` (regular files only, never through a link) and
/// `dir` itself; false, leaving the rest as it is, if anything else is in it (or `dir` is not a
/// real folder, or it is not the folder `expect` describes when given).
inline bool remove_outputs(const std::string& dir, const struct stat* expect = nullptr) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return false;
    struct stat now {};
    if (expect && (::fstat(fd, &now) != 0 || now.st_ino != expect->st_ino || now.st_dev != expect->st_dev)) {
        ::close(fd);
        return false;
    }
    DIR* d = ::fdopendir(fd);
    if (!d) {
        ::close(fd);
        return false;
    }
    std::vector<std::string> names;
    bool only_outputs = true;
    while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n == "." || n == "..") continue;
        struct stat st {};
        if (is_output_name(n) && ::fstatat(fd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode)) names.push_back(n);
        else only_outputs = false;
    }
    if (expect && !only_outputs) {
        ::closedir(d);
        return false;
    }
    for (const auto& n : names) ::unlinkat(fd, n.c_str(), 0);
    ::closedir(d);
    return ::rmdir(dir.c_str()) == 0;
}

/// Whether `digits` (a process id written in the name of a folder) names a running process:
/// kill(pid, 0) does not fail with ESRCH. Anything that is no usable process id counts as running.
inline bool process_exists(const std::string& digits) {
    if (digits.empty() || digits.size() > 9) return true;
    const long pid = std::stol(digits);
    if (pid <= 0) return true;
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

/// The process id in `rest` = "tmp-PID-RANDOM" or "old-PID-RANDOM" (RANDOM: letters, digits,
/// '-' and '_'), or "" if `rest` is not such a name.
inline std::string leftover_pid(const std::string& rest) {
    if (rest.compare(0, 4, "tmp-") != 0 && rest.compare(0, 4, "old-") != 0) return "";
    std::size_t i = 4;
    while (i < rest.size() && rest[i] >= '0' && rest[i] <= '9') ++i;
    if (i == 4 || i + 1 >= rest.size() || rest[i] != '-') return "";
    for (std::size_t j = i + 1; j < rest.size(); ++j) {
        const char c = rest[j];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_')) return "";
    }
    return rest.substr(4, i - 4);
}

/// A streambuf over a file descriptor that remembers the first failed write.
class FdBuf : public std::streambuf {
public:
    explicit FdBuf(int fd) : fd_(fd), buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
    int error() const { return error_; }
    bool drain() {
        const char* p = pbase();
        std::size_t left = static_cast<std::size_t>(pptr() - pbase());
        while (left > 0 && !error_) {
            const ssize_t w = ::write(fd_, p, left);
            if (w < 0) {
                if (errno == EINTR) continue;
                error_ = errno;
                break;
            }
            p += w;
            left -= static_cast<std::size_t>(w);
        }
        setp(buf_.data(), buf_.data() + buf_.size());
        return !error_;
    }

protected:
    int_type overflow(int_type c) override {
        if (!drain()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }

private:
    int fd_;
    std::vector<char> buf_;
    int error_{0};
};

}  // namespace out_detail

/// Installs the SIGINT/SIGTERM handler (see the top of this file).
inline void install_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = out_detail::on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
    // A write beyond the file size limit (ulimit -f) then fails with EFBIG and is reported like a
    // full disk (exit 1, nothing published) instead of SIGXFSZ ending the process mid-write.
    ::signal(SIGXFSZ, SIG_IGN);
}

/// Removes the folders runs killed by SIGKILL left beside DIR (spec/CLI.md, "Publishing output"):
/// each entry named exactly `.DIRNAME.tmp-PID-RANDOM` or `.DIRNAME.old-PID-RANDOM` that is a
/// folder (not a link), owned by this user, holding only flexarm's outputs, and whose PID is no
/// running process. Never follows a link; anything else is left alone; failures are ignored.
/// Returns the names removed.
inline std::vector<std::string> remove_leftovers(const Target& t) {
    std::vector<std::string> candidates, removed;
    const std::string prefix = "." + t.name + ".";
    if (DIR* d = ::opendir(t.parent.c_str())) {
        while (const dirent* e = ::readdir(d)) {
            const std::string n = e->d_name;
            if (n.size() > prefix.size() && n.compare(0, prefix.size(), prefix) == 0) candidates.push_back(n);
        }
        ::closedir(d);
    }
    for (const auto& n : candidates) {
        const std::string pid = out_detail::leftover_pid(n.substr(prefix.size()));
        if (pid.empty() || out_detail::process_exists(pid)) continue;
        const std::string full = t.parent + "/" + n;
        struct stat st {};
        if (::lstat(full.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != ::geteuid()) continue;
        out_detail::Blocked blocked;
        if (out_detail::remove_outputs(full, &st)) removed.push_back(n);
    }
    return removed;
}

/// The temporary folder of one run and its swap into DIR.
class OutputFolder {
public:
    explicit OutputFolder(Target t) : t_(std::move(t)) {
        make_parents(t_.parent);
        remove_leftovers(t_);
        for (int attempt = 0; attempt < 100 && temp_.empty(); ++attempt) {
            const std::string candidate = t_.parent + "/." + t_.name + "." + out_detail::own_tag("tmp") + out_detail::random_suffix();
            if (candidate.size() >= sizeof out_detail::g_temp_path) throw IoError("output folder path too long: " + t_.shown);
            out_detail::Blocked blocked;
            if (::mkdir(candidate.c_str(), 0777) != 0) {
                if (errno == EEXIST) continue;  // taken (perhaps a planted link): draw another name
                throw IoError(out_detail::errtext("cannot create a temporary folder beside " + t_.shown, errno));
            }
            const int fd = ::open(candidate.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (fd < 0) {
                const int e = errno;
                ::rmdir(candidate.c_str());
                throw IoError(out_detail::errtext("cannot open the temporary folder " + candidate, e));
            }
            temp_ = candidate;
            fd_ = fd;
            std::memcpy(out_detail::g_temp_path, candidate.c_str(), candidate.size() + 1);
            out_detail::g_temp_fd = fd;
            out_detail::g_have_temp = 1;
        }
        if (temp_.empty()) throw IoError("cannot create a temporary folder beside " + t_.shown + ": every name tried is taken");
    }
    OutputFolder(const OutputFolder&) = delete;
    OutputFolder& operator=(const OutputFolder&) = delete;

    /// Removes the temporary folder unless it was published.
    ~OutputFolder() { discard(); }

    const std::string& temporary() const { return temp_; }

    /// Writes `name` (one of out_detail::kWritten) in the temporary folder through `fill(std::ostream&)`.
    template <typename Fill>
    void write(const std::string& name, Fill&& fill) {
        const int fd = ::openat(fd_, name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0) throw IoError(out_detail::errtext("cannot create " + t_.shown + "/" + name, errno));
        int error = 0;
        {
            out_detail::FdBuf buf(fd);
            std::ostream os(&buf);
            fill(os);
            os.flush();
            error = buf.error();
            if (!error && !os) error = EIO;
        }
        if (!error && ::fsync(fd) != 0) error = errno;
        if (::close(fd) != 0 && !error) error = errno;
        if (error) throw IoError(out_detail::errtext("cannot write " + t_.shown + "/" + name, error));
    }

    /// Swaps the temporary folder into DIR; returns warnings about the old run's clean-up.
    std::vector<std::string> publish() {
        if (::fsync(fd_) != 0) throw IoError(out_detail::errtext("cannot write " + t_.shown, errno));
        out_detail::Blocked blocked;
        sigset_t pending;
        sigemptyset(&pending);
        ::sigpending(&pending);
        if (sigismember(&pending, SIGINT) || sigismember(&pending, SIGTERM)) {
            const sigset_t s = out_detail::signal_set();
            ::sigprocmask(SIG_UNBLOCK, &s, nullptr);  // the handler removes the folder and exits here
            throw IoError("interrupted by a signal; nothing published");
        }
        std::string old;  // where the previous run's folder ended up, if anywhere
        bool done = false;
        int last = 0;
        for (int attempt = 0; attempt < 1000 && !done; ++attempt) {
            struct stat st {};
            const bool exists = ::lstat(t_.path().c_str(), &st) == 0;
            if (exists && (S_ISLNK(st.st_mode) || !S_ISDIR(st.st_mode)))
                throw IoError(t_.shown + " is no longer a folder; nothing published");
            if (!exists) {
                if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, t_.path().c_str(), RENAME_NOREPLACE) == 0) {
                    done = true;
                    break;
                }
            } else if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, t_.path().c_str(), RENAME_EXCHANGE) == 0) {
                done = true;
                old = temp_;
                break;
            }
            last = errno;
            if (last == EEXIST || last == ENOENT) continue;  // a concurrent run came or went: look again
            if (last == EINVAL || last == ENOSYS) {          // no renameat2 here: rename aside, then in
                if (exists) {
                    const std::string aside = t_.parent + "/." + t_.name + "." + out_detail::own_tag("old") + out_detail::random_suffix();
                    if (::rename(t_.path().c_str(), aside.c_str()) == 0) old = aside;
                    else if (errno != ENOENT) throw IoError(out_detail::errtext("cannot move " + t_.shown + " aside", errno));
                }
                if (::rename(temp_.c_str(), t_.path().c_str()) == 0) {
                    done = true;
                    break;
                }
                last = errno;
                if (last == EEXIST || last == ENOTEMPTY) continue;
            }
            throw IoError(out_detail::errtext("cannot publish " + t_.shown, last));
        }
        if (!done) throw IoError(out_detail::errtext("cannot publish " + t_.shown, last));
        // Committed: the new run is DIR. From here no signal interrupts this process.
        blocked.keep();
        published_ = true;
        out_detail::g_have_temp = 0;
        ::close(fd_);
        fd_ = -1;
        std::vector<std::string> warnings;
        const int pfd = ::open(t_.parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (pfd < 0 || ::fsync(pfd) != 0) warnings.push_back(out_detail::errtext("cannot sync the folder holding " + t_.shown, errno));
        if (pfd >= 0) ::close(pfd);
        if (!old.empty() && !out_detail::remove_outputs(old)) warnings.push_back("kept " + old + " (the previous contents of " + t_.shown + ")");
        return warnings;
    }

private:
    static void make_parents(const std::string& dir) {
        struct stat st {};
        if (::stat(dir.c_str(), &st) == 0) {
            if (!S_ISDIR(st.st_mode)) throw IoError("cannot create the output folder: " + dir + " is not a folder");
            return;
        }
        const auto slash = dir.rfind('/');
        if (slash != std::string::npos && slash > 0) make_parents(dir.substr(0, slash));
        if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST) throw IoError(out_detail::errtext("cannot create " + dir, errno));
    }

    void discard() {
        if (published_ || temp_.empty()) return;
        out_detail::Blocked blocked;
        for (const char* name : out_detail::kWritten) ::unlinkat(fd_, name, 0);
        ::rmdir(temp_.c_str());
        ::close(fd_);
        fd_ = -1;
        out_detail::g_have_temp = 0;
        temp_.clear();
    }

    Target t_;
    std::string temp_;
    int fd_{-1};
    bool published_{false};
};

}  // namespace flexarm::cli
