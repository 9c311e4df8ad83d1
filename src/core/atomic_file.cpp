#include "manipcd/core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "manipcd/core/error.h"

namespace manipcd {

void writeFileAtomic(const std::filesystem::path& path, std::string_view content) {
  const std::string target = path.string();
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    fail(target, "output directory is not a directory");
  if (!std::filesystem::is_directory(dir, ec)) fail(target, "output directory does not exist");
  const std::string tmp = target + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) fail(target, std::string("cannot write: ") + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    fail(target, std::string("write failed: ") + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int rename_err = errno;
    std::remove(tmp.c_str());
    fail(target, std::string("cannot rename into place: ") + std::strerror(rename_err));
  }
}

}  // namespace manipcd
