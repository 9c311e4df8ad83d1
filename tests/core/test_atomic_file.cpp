// writeFileAtomic: whole files or none, the previous one kept on failure, errors naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("manipcd_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

std::string errorOf(const fs::path& p, std::string_view content) {
  try {
    writeFileAtomic(p, content);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AtomicFile, ReplacesWholeAndLeavesNoTemporary) {
  const fs::path dir = freshDir("replace");
  const fs::path p = dir / "out.csv";
  std::ofstream(p) << std::string(4096, 'x');  // longer than what replaces it
  writeFileAtomic(p, std::string("a,b\n1,2\n"));
  EXPECT_EQ(slurp(p), "a,b\n1,2\n");
  writeFileAtomic(p, std::string_view("\0binary\xff", 8));  // bytes, not text (PNG)
  EXPECT_EQ(slurp(p), std::string("\0binary\xff", 8));
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"out.csv"}) << "a temporary left behind";
  fs::remove_all(dir);
}

TEST(AtomicFile, FailuresNameTheFileAndKeepWhatWasThere) {
  const fs::path dir = freshDir("fail");
  const std::string missing = (dir / "no" / "out.json").string();
  EXPECT_EQ(errorOf(missing, "{}"), missing + ": output directory does not exist");
  // A directory in the way: the temporary is written, the rename fails, both are cleaned up and
  // the directory (with what it holds) is left as it was.
  const fs::path in_the_way = dir / "out.json";
  fs::create_directories(in_the_way / "inside");
  const std::string err = errorOf(in_the_way, "{}");
  EXPECT_EQ(err.rfind(in_the_way.string() + ": cannot rename into place: ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos);
  EXPECT_TRUE(fs::is_directory(in_the_way / "inside"));
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"out.json"}) << "a temporary left behind";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace manipcd
