// Outputs are written to a temporary file beside the target and renamed, so a reader (or an
// interrupted run) never sees a truncated file.
#pragma once

#include <filesystem>
#include <string_view>

namespace manipcd::sim {

/// Writes `content` to `path` atomically. Throws Error naming the path if it cannot.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace manipcd::sim
