// Running the built manipcd tool from a test as a user would: through the shell, with stdout and
// stderr captured in files. The tool's path comes from the caller (each test target defines its
// own MANIPCD_CLI), so this library does not depend on the CLI target.
#pragma once

#include <filesystem>
#include <string>

namespace manipcd::test {

/// One finished run of the tool.
struct CliRun {
  int code = -1;         ///< exit code; -signal when killed by a signal; -1 when no shell ran
  std::string out, err;  ///< everything it wrote to stdout and stderr
};

/// <temp>/manipcd_<tag>_<pid>, created if missing and kept as it is otherwise: one directory per
/// test process, so parallel ctest runs of the same binary do not share files.
std::filesystem::path scratchDir(const std::string& tag);

/// scratchDir(tag) emptied first.
std::filesystem::path freshDir(const std::string& tag);

/// The file's bytes unchanged; empty when it cannot be read.
std::string slurp(const std::filesystem::path& p);

/// Runs `exe args` through the shell with stdout and stderr redirected to dir/stdout.txt and
/// dir/stderr.txt (replaced; dir must exist). `args` is pasted in unquoted, as a user types it.
CliRun runCli(const std::string& exe, const std::string& args, const std::filesystem::path& dir);

}  // namespace manipcd::test
