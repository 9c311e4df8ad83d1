// Shared by the libFuzzer targets: a private scratch directory, writing the input to a file, and
// the rule that manipcd::Error is the only acceptable way for a loader to reject an input.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "manipcd/core/error.h"

namespace manipcd::fuzz {

/// A directory of this process only (removed at exit), holding the files of one input.
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("manipcd_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

inline std::filesystem::path writeInput(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = scratchDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

inline void copyInto(const std::filesystem::path& from, const std::filesystem::path& relative) {
  const std::filesystem::path to = scratchDir() / relative;
  std::filesystem::create_directories(to.parent_path());
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
}

/// Runs `load`; manipcd::Error is a clean rejection. Any other exception is a bug: it is printed
/// and the process aborts so that libFuzzer records the input as a crash.
template <class F>
void expectOnlyManipcdErrors(F&& load) {
  try {
    load();
  } catch (const manipcd::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: exception other than manipcd::Error escaped: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: non-std exception escaped\n");
    std::abort();
  }
}

}  // namespace manipcd::fuzz
