#include "manipcd/core/error.h"

namespace manipcd {

std::string formatError(const std::string& source, int line, const std::string& problem) {
  std::string out = source;
  if (line > 0) out.append(":").append(std::to_string(line));
  out += ": ";
  // Keep the message on one line whatever the caller passed in.
  for (char c : problem) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

void fail(const std::string& source, int line, const std::string& problem) {
  throw Error(formatError(source, line, problem));
}

}  // namespace manipcd
