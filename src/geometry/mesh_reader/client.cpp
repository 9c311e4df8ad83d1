#include "geometry/mesh_reader/client.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "manipcd/core/error.h"

extern char** environ;

// Programs built against the installed package get this defined by manipcdConfig.cmake (a weak
// one-line source it adds to whatever links manipcd::geometry): the helper of the package as
// find_package found it, so that a package moved to another prefix still finds its own helper.
// Undefined (null) in the build tree.
extern "C" __attribute__((weak)) const char* manipcd_package_mesh_reader();

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MANIPCD_CLIENT_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MANIPCD_CLIENT_SANITIZED 1
#endif
#endif

namespace manipcd::mesh_reader {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelperName = "manipcd-mesh-reader";

bool isExecutable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::string signalName(int sig) {
  const char* d = ::sigdescr_np(sig);
  return "signal " + std::to_string(sig) + (d != nullptr ? std::string(", ") + d : std::string());
}

/// A started helper; the destructor kills and reaps it if it is still running, so that no path
/// out of readIsolated (an exception included) leaves a child or a zombie behind.
class Child {
 public:
  Child(const fs::path& helper, const fs::path& file, const Limits& limits, const std::string& what,
        bool points, const std::string& cannot) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) fail(what, cannot + ": cannot create a pipe");
    read_fd_ = fds[0];
    // A 1 MiB pipe (the unprivileged maximum by default) instead of 64 KiB: a typical reply then
    // passes in one or two hand-overs instead of dozens, each a context switch on a loaded
    // machine. Best effort: the default size works too.
    (void)::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    ::posix_spawn_file_actions_init(&actions);
    ::posix_spawnattr_init(&attr);
    ::posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    ::posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
#ifndef MANIPCD_CLIENT_SANITIZED
    // assimp and the C library may print on a malformed file (glibc's heap checks do): that is
    // not the caller's output. Sanitizer builds keep it, so that a report in our helper is seen.
    ::posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
#endif
    // Descriptors the host opened without O_CLOEXEC (other threads, Python) stay out of the child.
    ::posix_spawn_file_actions_addclosefrom_np(&actions, STDERR_FILENO + 1);
    // The host may block or ignore signals (Python ignores SIGPIPE); the helper starts clean.
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    for (int sig : {SIGPIPE, SIGXCPU, SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL, SIGTERM, SIGINT,
                    SIGHUP, SIGCHLD})
      sigaddset(&defaults, sig);
    ::posix_spawnattr_setsigmask(&attr, &none);
    ::posix_spawnattr_setsigdefault(&attr, &defaults);
    ::posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

    std::string cpu = std::to_string(limits.cpu_seconds);
    std::string address_space = std::to_string(limits.address_space_bytes);
    std::string helper_arg = helper.string(), file_arg = file.string(), mode = "points";
    char* argv[] = {helper_arg.data(), file_arg.data(), cpu.data(), address_space.data(),
                    points ? mode.data() : nullptr, nullptr};
    // The helper is a fresh process whose heap starts empty: on the 66,000-triangle STL of
    // docs/reliability.md two thirds of its CPU time went to page faults. glibc's malloc with
    // transparent huge pages and a 64 MiB top pad faults a twentieth as often (253 -> 84 ms CPU).
    // A GLIBC_TUNABLES of the caller's is left as it is.
    std::vector<char*> env;
    bool has_tunables = false;
    for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
      env.push_back(*e);
      has_tunables = has_tunables || std::strncmp(*e, "GLIBC_TUNABLES=", 15) == 0;
    }
    std::string tunables = "GLIBC_TUNABLES=glibc.malloc.hugetlb=1:glibc.malloc.top_pad=67108864";
    if (!has_tunables) env.push_back(tunables.data());
    env.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, helper.c_str(), &actions, &attr, argv, env.data());
    ::posix_spawn_file_actions_destroy(&actions);
    ::posix_spawnattr_destroy(&attr);
    ::close(fds[1]);
    if (rc != 0) {
      pid_ = -1;
      ::close(read_fd_);
      fail(what, cannot + ": cannot start " + helper.string() + ": " + std::strerror(rc));
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (read_fd_ >= 0) ::close(read_fd_);
    if (pid_ > 0) killAndReap();
  }

  int readFd() const { return read_fd_; }
  void closeRead() {
    ::close(read_fd_);
    read_fd_ = -1;
  }

  /// Waits for the exit until `deadline`; nullopt when it is still running then.
  std::optional<int> waitUntil(std::chrono::steady_clock::time_point deadline) {
    if (pid_ <= 0) return std::nullopt;
    for (auto pause = std::chrono::microseconds(50);; pause = std::min(pause * 2, kMaxPause)) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return status;
      }
      if (r < 0 && errno != EINTR) {
        pid_ = -1;  // ECHILD: the host reaps children itself (SIGCHLD ignored); no status left
        return std::nullopt;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(pause);
    }
  }

  bool running() const { return pid_ > 0; }

  void killAndReap() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }

 private:
  static constexpr std::chrono::microseconds kMaxPause{20000};
  pid_t pid_ = -1;
  int read_fd_ = -1;
};

}  // namespace

Limits limitsFor(std::uintmax_t file_bytes) {
  const double mib = static_cast<double>(file_bytes) / (1 << 20);
  Limits limits;
  limits.wall_seconds = 10.0 + mib;
  limits.cpu_seconds = static_cast<std::uint64_t>(std::ceil(limits.wall_seconds));
  limits.address_space_bytes =
      (std::uint64_t{2} << 30) + 32 * static_cast<std::uint64_t>(file_bytes);
  return limits;
}

fs::path findHelper(const std::string& what) {
  if (const char* env = std::getenv("MANIPCD_MESH_READER"); env != nullptr && *env != '\0') {
    if (!isExecutable(env)) {
      fail(what, std::string("cannot read mesh: MANIPCD_MESH_READER=") + env +
                     " is not an executable file");
    }
    return env;
  }
  std::vector<fs::path> dirs;
  // The library's own file when it is a shared library (a Python module, say); the program's
  // otherwise. Installed: <prefix>/lib or <prefix>/bin, with the helper in <prefix>/libexec.
  Dl_info info;
  if (::dladdr(reinterpret_cast<void*>(&limitsFor), &info) != 0 && info.dli_fname != nullptr &&
      *info.dli_fname != '\0')
    dirs.push_back(fs::path(info.dli_fname).parent_path());
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path());
  std::vector<fs::path> candidates;
  for (const fs::path& dir : dirs) {
    candidates.push_back(dir / kHelperName);
    candidates.push_back(dir / ".." / "libexec" / "manipcd" / kHelperName);
  }
  if (manipcd_package_mesh_reader != nullptr) {
    if (const char* p = manipcd_package_mesh_reader(); p != nullptr && *p != '\0')
      candidates.push_back(p);
  }
  candidates.push_back(MANIPCD_MESH_READER_BUILD_PATH);
  candidates.push_back(MANIPCD_MESH_READER_INSTALL_PATH);
  for (const fs::path& c : candidates) {
    if (isExecutable(c)) return c;
  }
  fail(what, std::string("cannot read mesh: the helper ") + kHelperName +
                 " is not installed (looked beside the program and in " +
                 MANIPCD_MESH_READER_INSTALL_PATH + "; set MANIPCD_MESH_READER to its path)");
}

namespace {

// How the helper ended, when that was not a clean exit: a one-line error naming the file (a
// signal: CPU time, memory or a crash on a malformed file; a non-zero exit status).
void failOnExitStatus(int status, const std::string& what, const std::string& cannot, const Limits& limits) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGXCPU) {
      fail(what, cannot + ": the mesh reader ran out of CPU time (" +
                     std::to_string(limits.cpu_seconds) +
                     " s; the file is malformed or too large)");
    }
    if (sig == SIGKILL) fail(what, cannot + ": the mesh reader was killed (out of memory?)");
    fail(what, cannot + ": the mesh reader crashed on this file (" + signalName(sig) +
                   "; the file is malformed)");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
#ifdef MANIPCD_CLIENT_SANITIZED
    // Exit status 1 is the sanitizers' (the helper itself exits 0 with an error reply): a report
    // in our own helper code is a bug, to be seen as one (a fuzzer records it), not a bad file.
    if (WEXITSTATUS(status) == 1) {
      std::fprintf(stderr, "manipcd: the mesh reader reported a sanitizer error on %s\n",
                   what.c_str());
      std::abort();
    }
#endif
    fail(what, cannot + ": the mesh reader failed (exit status " +
                   std::to_string(WEXITSTATUS(status)) + ")");
  }
}

// One run of the helper on one file: its decoded reply (a mesh, or a cloud when `points`), or
// Error "<what>: <cannot>: <problem>".
Reply runHelper(const fs::path& file, const std::string& what, const fs::path& helper,
                const Limits& limits, bool points) {
  const std::string cannot = points ? "cannot read point cloud" : "cannot read mesh";
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(limits.wall_seconds));
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", limits.wall_seconds);
  const std::string timed_out =
      std::string(cannot + ": the mesh reader did not finish in ") + seconds +
      " s (the file is malformed or too large)";

  Child child(helper, file, limits, what, points, cannot);
  // Read everything before waiting for the exit: a helper blocked on a full pipe never exits.
  std::string reply;
  bool cut_off = false;
  constexpr std::size_t kChunk = 1 << 20;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) fail(what, timed_out);
    pollfd p{child.readFd(), POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count() + 1, 1000)));
    if (ready < 0 && errno != EINTR) fail(what, cannot + ": poll failed on the mesh reader");
    if (ready <= 0) continue;
    const std::size_t old = reply.size();
    reply.resize(old + kChunk);
    const ssize_t n = ::read(child.readFd(), reply.data() + old, kChunk);
    reply.resize(old + (n > 0 ? static_cast<std::size_t>(n) : 0));
    if (n == 0) break;
    if (n < 0 && errno != EINTR && errno != EAGAIN) {
      fail(what, cannot + ": reading from the mesh reader failed");
    }
    if (reply.size() > replyLengthBound(reply)) {
      cut_off = true;
      break;
    }
  }
  child.closeRead();
  std::string why;
  if (cut_off) {
    // More than the header allows, or no header at all: the helper need not finish, and what is
    // wrong is decode's to say.
    child.killAndReap();
    if (!decode(reply, why)) fail(what, cannot + ": " + why);
    fail(what, cannot + ": the mesh reader's reply is longer than its header says");
  }
  const std::optional<int> status = child.waitUntil(deadline);
  if (!status && child.running()) fail(what, timed_out);
  if (status) failOnExitStatus(*status, what, cannot, limits);
  std::optional<Reply> decoded = decode(reply, why);
  if (!decoded) fail(what, cannot + ": " + why);
  if (decoded->error) fail(what, *decoded->error);
  if (decoded->is_points != points)
    fail(what, cannot + ": the mesh reader replied with a " +
                   (decoded->is_points ? "point cloud" : "mesh"));
  return std::move(*decoded);
}

}  // namespace

RawMesh readIsolated(const fs::path& file, const std::string& what) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  return readIsolated(file, what, findHelper(what), limitsFor(ec ? 0 : size));
}

RawMesh readIsolated(const fs::path& file, const std::string& what, const fs::path& helper,
                     const Limits& limits) {
  return std::move(runHelper(file, what, helper, limits, false).mesh);
}

RawPoints readPointsIsolated(const fs::path& file, const std::string& what) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  return readPointsIsolated(file, what, findHelper(what), limitsFor(ec ? 0 : size));
}

RawPoints readPointsIsolated(const fs::path& file, const std::string& what,
                             const fs::path& helper, const Limits& limits) {
  return std::move(runHelper(file, what, helper, limits, true).points);
}

}  // namespace manipcd::mesh_reader
