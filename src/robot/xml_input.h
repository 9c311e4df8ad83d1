// Reading the robot's XML inputs (URDF, SRDF) as text, and parsing it with TinyXML after the
// checks that keep hostile files from crashing it. Shared by the URDF loader and the SRDF reader.
#pragma once

#include <tinyxml.h>

#include <filesystem>
#include <string>

namespace manipcd::robot {

/// The whole file; `what` ("URDF", "SRDF") names it in the errors (not found, not a file, cannot
/// open).
std::string readText(const std::filesystem::path& file, const char* what);

/// Parses XML with line numbers; syntax errors are reported as "file:row: malformed XML: ...".
void parseXml(TiXmlDocument& doc, const std::string& text, const std::filesystem::path& file);

}  // namespace manipcd::robot
