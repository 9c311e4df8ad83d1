// The one way the library and its tools write an output file (JSON, CSV, PNG bytes): whole or
// not at all, so that a reader, a rerun or an interrupted run never sees a truncated file.
#pragma once

#include <filesystem>
#include <string_view>

namespace manipcd {

/// Writes `content` to a temporary file beside `path` (same directory, so the rename below
/// cannot cross file systems), flushes it to disk and renames it over `path`. On any failure the
/// temporary is removed, a previous `path` is left as it was, and Error is thrown with one line
/// naming `path`: "output directory does not exist" (or "is not a directory"), "cannot write:
/// <reason>", "write failed: <reason>" or "cannot rename into place: <reason>".
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace manipcd
