// manipcd-mesh-reader FILE CPU_SECONDS ADDRESS_SPACE_BYTES [points]
// Reads one mesh file with assimp (or, with "points", one point-cloud file with cloud_reader) and
// writes the reply of protocol.h to standard output. Started
// by the library (client.cpp) for every mesh file, so that a file on which assimp crashes, hangs
// or runs out of memory ends this process and not the caller's. It sets its own resource limits
// first: posix_spawn has no way to set them in the child.
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "geometry/mesh_reader/assimp_reader.h"
#include "geometry/mesh_reader/cloud_reader.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MANIPCD_READER_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MANIPCD_READER_SANITIZED 1
#endif
#endif

#ifdef MANIPCD_READER_SANITIZED
// A crash inside (uninstrumented) assimp must end this process by its signal, as in a normal
// build, not as a sanitizer report: the parent tells the two apart by the exit status (a report
// exits with status 1, which the parent treats as a bug of ours). RLIMIT_AS cannot be used with
// ASan (it reserves terabytes of shadow memory), so memory is bounded by ASan's allocator instead:
// an allocation past the limit fails (std::bad_alloc) as it would under RLIMIT_AS.
extern "C" const char* __asan_default_options() {
  return "handle_segv=0:handle_sigbus=0:handle_sigfpe=0:handle_abort=0:handle_sigill=0:"
         "allocator_may_return_null=1:malloc_limit_mb=4096";
}
#endif

namespace {

bool writeAll(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

[[noreturn]] void reply(const std::string& bytes) {
  // _exit: no destructors (assimp's scene is freed by the kernel, faster) and no leak check.
  ::_exit(writeAll(bytes) ? 0 : 3);
}

void limit(int resource, rlim_t value) {
  const rlimit r{value, value};
  if (::setrlimit(resource, &r) != 0)
    reply(manipcd::mesh_reader::encodeError("cannot read mesh: mesh reader cannot set its limits"));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace manipcd::mesh_reader;
  const bool points = argc == 5 && std::string(argv[4]) == "points";
  if (argc != 4 && !points)
    reply(encodeError(
        "cannot read mesh: usage: manipcd-mesh-reader FILE CPU_SECONDS AS_BYTES [points]"));
  char* end = nullptr;
  const unsigned long long cpu = std::strtoull(argv[2], &end, 10);
  const bool cpu_ok = *argv[2] != '\0' && *end == '\0';
  const unsigned long long address_space = std::strtoull(argv[3], &end, 10);
  if (!cpu_ok || *argv[3] == '\0' || *end != '\0' || cpu == 0 || address_space == 0)
    reply(encodeError("cannot read mesh: mesh reader given bad limits"));
  limit(RLIMIT_CPU, cpu);
  limit(RLIMIT_CORE, 0);  // a crash on a malformed file is expected here; leave no core behind
#ifndef MANIPCD_READER_SANITIZED
  limit(RLIMIT_AS, address_space);
#endif
#ifdef MANIPCD_READER_SANITIZED
  const std::string out_of_memory =
      std::string(points ? "cannot read point cloud" : "cannot read mesh") +
      ": out of memory (limit 4096 MiB)";
#else
  const std::string out_of_memory =
      std::string(points ? "cannot read point cloud" : "cannot read mesh") +
      ": out of memory (limit " + std::to_string(address_space >> 20) + " MiB)";
#endif
  try {
    if (points) reply(encodePoints(readPointCloud(argv[1])));
    reply(encodeMesh(readWithAssimp(argv[1])));
  } catch (const std::bad_alloc&) {
    reply(encodeError(out_of_memory));
  } catch (const std::exception& e) {
    // assimp catches std::bad_alloc itself and reports its name.
    const std::string what = e.what();
    reply(encodeError(what.find("bad_alloc") != std::string::npos ? out_of_memory : what));
  } catch (...) {
    reply(encodeError(points ? "cannot read point cloud: unknown error"
                             : "cannot read mesh: unknown error"));
  }
}
