#include "robot/xml_input.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "manipcd/core/error.h"

namespace manipcd::robot {
namespace fs = std::filesystem;
namespace {

/// TinyXML (and urdfdom after it) parses and frees elements recursively, one stack frame per level
/// of nesting: a file of nothing but nested elements (200,000 levels in 1.4 MB) overflowed the
/// stack and crashed the process. Real URDF and SRDF files nest a handful of levels, so deeper
/// files are refused before TinyXML sees them. The scan skips what cannot nest (comments, CDATA,
/// processing instructions, declarations, quoted attribute values); where it is unsure it counts a
/// level too many, never one too few.
void checkXmlDepth(const std::string& text, const fs::path& file) {
  constexpr int kMaxDepth = 256;
  const auto skipPast = [&](std::size_t from, const char* end) {
    const std::size_t at = text.find(end, from);
    return at == std::string::npos ? text.size() : at + std::strlen(end);
  };
  int depth = 0;
  for (std::size_t i = text.find('<'); i < text.size(); i = text.find('<', i)) {
    if (text.compare(i, 4, "<!--") == 0) {
      i = skipPast(i + 4, "-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast(i + 9, "]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      i = skipPast(i + 2, "?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      i = skipPast(i + 2, ">");
    } else if (text.compare(i, 2, "</") == 0) {
      depth = std::max(0, depth - 1);
      i = skipPast(i + 2, ">");
    } else {
      const std::size_t start = i;
      char quote = 0;
      for (++i; i < text.size() && (quote != 0 || text[i] != '>'); ++i) {
        if (quote == 0 && (text[i] == '"' || text[i] == '\'')) {
          quote = text[i];
        } else if (text[i] == quote) {
          quote = 0;
        }
      }
      const bool self_closing = i < text.size() && text[i - 1] == '/';
      if (!self_closing && ++depth > kMaxDepth) {
        const int row = 1 + static_cast<int>(std::count(text.begin(), text.begin() + start, '\n'));
        fail(file.string(), row,
             "malformed XML: elements nested deeper than " + std::to_string(kMaxDepth) + " levels");
      }
    }
  }
}

/// TinyXML (UTF-8 mode) skips the continuation bytes a lead byte announces without looking at
/// them, so a multi-byte sequence cut short at the end of the text made it read past the buffer
/// (found by fuzz/fuzz_srdf, ASan). Text that is not well-formed UTF-8 is refused first.
void checkUtf8(const std::string& text, const fs::path& file) {
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    const std::size_t n = b < 0x80 ? 1 : b >= 0xC2 && b <= 0xDF ? 2 : b >= 0xE0 && b <= 0xEF ? 3
                          : b >= 0xF0 && b <= 0xF4                ? 4
                                                                  : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k)
      ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!ok) {
      const int row = 1 + static_cast<int>(std::count(text.begin(), text.begin() + i, '\n'));
      fail(file.string(), row, "malformed XML: not valid UTF-8");
    }
    i += n;
  }
}

}  // namespace

std::string readText(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file.string(), std::string(what) + " file not found");
  if (!fs::is_regular_file(file, ec)) fail(file.string(), std::string(what) + " is not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), std::string("cannot open ") + what + " file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void parseXml(TiXmlDocument& doc, const std::string& text, const fs::path& file) {
  checkUtf8(text, file);
  checkXmlDepth(text, file);
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    fail(file.string(), doc.ErrorRow(), std::string("malformed XML: ") + doc.ErrorDesc());
  }
  if (doc.RootElement() == nullptr) fail(file.string(), "malformed XML: no root element");
}

}  // namespace manipcd::robot
