#include "util/cli.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace manipcd::test {

namespace fs = std::filesystem;

fs::path scratchDir(const std::string& tag) {
  const fs::path dir =
      fs::temp_directory_path() / ("manipcd_" + tag + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

fs::path freshDir(const std::string& tag) {
  fs::remove_all(scratchDir(tag));
  return scratchDir(tag);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun runCli(const std::string& exe, const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = exe + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  if (status == -1)
    r.code = -1;
  else
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace manipcd::test
