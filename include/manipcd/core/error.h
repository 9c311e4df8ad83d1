// The one exception type of the library.
#pragma once

#include <stdexcept>
#include <string>

namespace manipcd {

/// Every failure caused by input (files, values, geometry) or by the environment (missing device,
/// unwritable output). what() is a single line that names the source and the problem, e.g.
/// "assets/scenes/s1.yaml:12: obstacle 'table': box size must be positive". The CLI prints it and
/// exits with code 2.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Builds "<source>: <problem>" or "<source>:<line>: <problem>" when line > 0.
std::string formatError(const std::string& source, int line, const std::string& problem);

/// Throws Error(formatError(source, line, problem)).
[[noreturn]] void fail(const std::string& source, int line, const std::string& problem);
[[noreturn]] inline void fail(const std::string& source, const std::string& problem) {
  fail(source, 0, problem);
}

}  // namespace manipcd
