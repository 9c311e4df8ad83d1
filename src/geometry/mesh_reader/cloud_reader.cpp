#include "geometry/mesh_reader/cloud_reader.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace manipcd::mesh_reader {
namespace {

[[noreturn]] void bad(const std::string& problem) {
  throw std::runtime_error("cannot read point cloud: " + problem);
}

void checkCount(std::uint64_t n) {
  if (n > kMaxPoints)
    bad("the file declares " + std::to_string(n) + " points, above the limit of " +
        std::to_string(kMaxPoints));
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Whitespace-separated tokens of a text body, in order.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  bool next(std::string_view& token) {
    while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
    token = text_.substr(start, pos_ - start);
    return true;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

bool parseDouble(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars refuses a leading '+'
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && end == t.data() + t.size();
}

bool parseUnsigned(std::string_view t, std::uint64_t& v) {
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return !t.empty() && ec == std::errc() && end == t.data() + t.size();
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  Tokens t(line);
  std::string_view w;
  while (t.next(w)) out.push_back(w);
  return out;
}

// Header lines up to and including the one whose first word is `last`; `body` is what follows.
// Headers are short: 1 MiB or 100,000 lines without `last` means the file is not one.
std::vector<std::string_view> headerLines(std::string_view text, std::string_view last,
                                          std::string_view& body, const char* format) {
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  while (pos < text.size() && pos < (1u << 20) && lines.size() < 100000) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = std::min(end + 1, text.size());
    lines.push_back(line);
    const std::vector<std::string_view> w = words(line);
    if (!w.empty() && w[0] == last) {
      body = text.substr(pos);
      return lines;
    }
  }
  bad(std::string(format) + " header has no '" + std::string(last) + "' line");
}

// --- PLY -------------------------------------------------------------------------------------

enum class Scalar { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

bool scalarOf(std::string_view name, Scalar& s) {
  static const std::pair<std::string_view, Scalar> kNames[] = {
      {"char", Scalar::kI8},    {"int8", Scalar::kI8},     {"uchar", Scalar::kU8},
      {"uint8", Scalar::kU8},   {"short", Scalar::kI16},   {"int16", Scalar::kI16},
      {"ushort", Scalar::kU16}, {"uint16", Scalar::kU16},  {"int", Scalar::kI32},
      {"int32", Scalar::kI32},  {"uint", Scalar::kU32},    {"uint32", Scalar::kU32},
      {"float", Scalar::kF32},  {"float32", Scalar::kF32}, {"double", Scalar::kF64},
      {"float64", Scalar::kF64}};
  for (const auto& [n, v] : kNames)
    if (n == name) {
      s = v;
      return true;
    }
  return false;
}

std::size_t sizeOf(Scalar s) {
  switch (s) {
    case Scalar::kI8: case Scalar::kU8: return 1;
    case Scalar::kI16: case Scalar::kU16: return 2;
    case Scalar::kI32: case Scalar::kU32: case Scalar::kF32: return 4;
    case Scalar::kF64: return 8;
  }
  return 1;
}

template <typename T>
T load(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double loadScalar(const char* p, Scalar s, bool swap) {
  switch (s) {
    case Scalar::kI8: return load<std::int8_t>(p, swap);
    case Scalar::kU8: return load<std::uint8_t>(p, swap);
    case Scalar::kI16: return load<std::int16_t>(p, swap);
    case Scalar::kU16: return load<std::uint16_t>(p, swap);
    case Scalar::kI32: return load<std::int32_t>(p, swap);
    case Scalar::kU32: return load<std::uint32_t>(p, swap);
    case Scalar::kF32: return load<float>(p, swap);
    case Scalar::kF64: return load<double>(p, swap);
  }
  return 0.0;
}

struct PlyProperty {
  bool list = false;
  Scalar count{}, item{};
  std::string_view name;
};
struct PlyElement {
  std::string_view name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

RawPoints readPly(std::string_view text) {
  std::string_view body;
  const std::vector<std::string_view> lines = headerLines(text, "end_header", body, "PLY");
  if (words(lines[0]) != std::vector<std::string_view>{"ply"}) bad("PLY file does not start with 'ply'");
  enum class Format { kNone, kAscii, kLittle, kBig } format = Format::kNone;
  std::vector<PlyElement> elements;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
    const std::vector<std::string_view> w = words(lines[i]);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    const std::string line = "PLY header line " + std::to_string(i + 1);
    if (w[0] == "format") {
      if (w.size() != 3) bad(line + ": expected 'format <type> 1.0'");
      if (w[1] == "ascii") format = Format::kAscii;
      else if (w[1] == "binary_little_endian") format = Format::kLittle;
      else if (w[1] == "binary_big_endian") format = Format::kBig;
      else bad(line + ": unknown format '" + std::string(w[1]) + "'");
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !parseUnsigned(w[2], e.count)) bad(line + ": expected 'element <name> <count>'");
      e.name = w[1];
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) bad(line + ": property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        if (!scalarOf(w[2], p.count) || !scalarOf(w[3], p.item)) bad(line + ": unknown property type");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!scalarOf(w[1], p.item)) bad(line + ": unknown property type '" + std::string(w[1]) + "'");
        p.name = w[2];
      } else {
        bad(line + ": expected 'property <type> <name>'");
      }
      elements.back().props.push_back(p);
    } else {
      bad(line + ": unknown keyword '" + std::string(w[0]) + "'");
    }
  }
  if (format == Format::kNone) bad("PLY header has no format line");
  std::size_t vertex = elements.size();
  for (std::size_t e = 0; e < elements.size(); ++e)
    if (elements[e].name == "vertex") vertex = e;
  if (vertex == elements.size()) bad("PLY file has no vertex element");
  const PlyElement& v = elements[vertex];
  checkCount(v.count);
  int xyz[3] = {-1, -1, -1};
  for (std::size_t p = 0; p < v.props.size(); ++p)
    for (int k = 0; k < 3; ++k)
      if (v.props[p].name == std::string_view(&"xyz"[k], 1)) {
        if (v.props[p].list) bad("PLY vertex property '" + std::string(v.props[p].name) + "' is a list");
        xyz[k] = static_cast<int>(p);
      }
  for (int k = 0; k < 3; ++k)
    if (xyz[k] < 0) bad(std::string("PLY vertex element has no property '") + "xyz"[k] + "'");

  const auto truncated = [&](std::uint64_t at) {
    bad("truncated: the header declares " + std::to_string(v.count) + " vertices, the data ends at vertex " +
        std::to_string(at));
  };
  // A binary header that declares more vertices than the data can hold fails before anything is
  // allocated for them (the loop below would find it too, later): at least the scalar
  // properties' bytes (and the list counts') per vertex, when the vertices come first.
  if (format != Format::kAscii && vertex == 0) {
    std::uint64_t min_bytes = 0;
    for (const PlyProperty& pr : v.props) min_bytes += pr.list ? sizeOf(pr.count) : sizeOf(pr.item);
    if (min_bytes > 0 && body.size() / min_bytes < v.count) truncated(body.size() / min_bytes);
  }
  RawPoints out;
  out.xyz.resize(3 * v.count);
  if (format == Format::kAscii) {
    Tokens t(body);
    std::string_view tok;
    double value = 0.0;
    for (std::size_t e = 0; e <= vertex; ++e) {
      const PlyElement& el = elements[e];
      if (el.props.empty()) continue;
      for (std::uint64_t i = 0; i < el.count; ++i)
        for (std::size_t p = 0; p < el.props.size(); ++p) {
          std::uint64_t items = 1;
          if (el.props[p].list) {
            if (!t.next(tok)) truncated(e == vertex ? i : 0);
            if (!parseUnsigned(tok, items)) bad("PLY list count '" + std::string(tok) + "' is not a count");
          }
          for (std::uint64_t k = 0; k < items; ++k) {
            if (!t.next(tok)) truncated(e == vertex ? i : 0);
            if (!parseDouble(tok, value))
              bad("PLY value '" + std::string(tok.substr(0, 40)) + "' is not a number");
            if (e == vertex)
              for (int c = 0; c < 3; ++c)
                if (static_cast<int>(p) == xyz[c]) out.xyz[3 * i + c] = value;
          }
        }
    }
    return out;
  }
  const bool swap = (format == Format::kBig) != (std::endian::native == std::endian::big);
  std::size_t pos = 0;
  for (std::size_t e = 0; e <= vertex; ++e) {
    const PlyElement& el = elements[e];
    if (el.props.empty()) continue;
    for (std::uint64_t i = 0; i < el.count; ++i)
      for (std::size_t p = 0; p < el.props.size(); ++p) {
        const PlyProperty& pr = el.props[p];
        std::uint64_t items = 1;
        if (pr.list) {
          if (body.size() - pos < sizeOf(pr.count)) truncated(e == vertex ? i : 0);
          const double c = loadScalar(body.data() + pos, pr.count, swap);
          if (!(c >= 0)) bad("PLY list count is negative");
          items = static_cast<std::uint64_t>(c);
          pos += sizeOf(pr.count);
        }
        const std::size_t size = sizeOf(pr.item);
        if (items > (body.size() - pos) / size) truncated(e == vertex ? i : 0);
        if (e == vertex)
          for (int c = 0; c < 3; ++c)
            if (static_cast<int>(p) == xyz[c]) out.xyz[3 * i + c] = loadScalar(body.data() + pos, pr.item, swap);
        pos += items * size;
      }
  }
  return out;
}

// --- PCD -------------------------------------------------------------------------------------

RawPoints readPcd(std::string_view text) {
  std::string_view body;
  const std::vector<std::string_view> lines = headerLines(text, "DATA", body, "PCD");
  std::vector<std::string_view> fields, types;
  std::vector<std::uint64_t> sizes, counts;
  std::uint64_t width = 0, height = 0, points = 0;
  bool have_points = false, have_width = false, have_height = false;
  std::string_view data;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string_view> w = words(lines[i]);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string line = "PCD header line " + std::to_string(i + 1);
    const std::vector<std::string_view> rest(w.begin() + 1, w.end());
    auto numbers = [&](std::vector<std::uint64_t>& out) {
      for (std::string_view r : rest) {
        std::uint64_t n = 0;
        if (!parseUnsigned(r, n)) bad(line + ": '" + std::string(r) + "' is not a whole number");
        out.push_back(n);
      }
    };
    auto one = [&](std::uint64_t& out) {
      if (rest.size() != 1 || !parseUnsigned(rest[0], out)) bad(line + ": expected one whole number");
    };
    if (w[0] == "VERSION" || w[0] == "VIEWPOINT") continue;
    if (w[0] == "FIELDS") fields = rest;
    else if (w[0] == "SIZE") numbers(sizes);
    else if (w[0] == "TYPE") types = rest;
    else if (w[0] == "COUNT") numbers(counts);
    else if (w[0] == "WIDTH") { one(width); have_width = true; }
    else if (w[0] == "HEIGHT") { one(height); have_height = true; }
    else if (w[0] == "POINTS") { one(points); have_points = true; }
    else if (w[0] == "DATA") {
      if (rest.size() != 1) bad(line + ": expected 'DATA ascii' or 'DATA binary'");
      data = rest[0];
    } else {
      bad(line + ": unknown keyword '" + std::string(w[0]) + "'");
    }
  }
  if (fields.empty()) bad("PCD header has no FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    bad("PCD header: FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  if (!have_width || !have_height) bad("PCD header has no WIDTH or HEIGHT");
  if (width > kMaxPoints || height > kMaxPoints) checkCount(std::max(width, height));
  if (!have_points) points = width * height;
  checkCount(points);
  if (points != width * height)
    bad("PCD header: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT = " +
        std::to_string(width * height));
  // Field layout: each field's offset (bytes, binary) and first value (ascii) within a point.
  std::uint64_t stride = 0, values = 0;
  int xyz[3] = {-1, -1, -1};
  std::vector<std::uint64_t> offset, first;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const std::uint64_t s = sizes[f];
    if (s != 1 && s != 2 && s != 4 && s != 8) bad("PCD header: field size " + std::to_string(s) + " is not 1, 2, 4 or 8");
    if (types[f] != "F" && types[f] != "I" && types[f] != "U") bad("PCD header: unknown TYPE '" + std::string(types[f]) + "'");
    if (counts[f] == 0 || counts[f] > 1024) bad("PCD header: COUNT must be in [1, 1024]");
    offset.push_back(stride);
    first.push_back(values);
    stride += s * counts[f];
    values += counts[f];
    for (int k = 0; k < 3; ++k)
      if (fields[f] == std::string_view(&"xyz"[k], 1)) {
        if (types[f] != "F" || (s != 4 && s != 8) || counts[f] != 1)
          bad(std::string("PCD field '") + "xyz"[k] + "' must be one float (TYPE F, SIZE 4 or 8, COUNT 1)");
        xyz[k] = static_cast<int>(f);
      }
  }
  for (int k = 0; k < 3; ++k)
    if (xyz[k] < 0) bad(std::string("PCD file has no field '") + "xyz"[k] + "'");
  RawPoints out;
  const auto truncated = [&](std::uint64_t at) {
    bad("truncated: the header declares " + std::to_string(points) + " points, the data ends at point " +
        std::to_string(at));
  };
  if (data == "binary" && (stride == 0 || body.size() / stride < points))
    truncated(stride == 0 ? 0 : body.size() / stride);
  out.xyz.resize(3 * points);
  if (data == "ascii") {
    Tokens t(body);
    std::string_view tok;
    for (std::uint64_t i = 0; i < points; ++i)
      for (std::uint64_t k = 0; k < values; ++k) {
        if (!t.next(tok)) truncated(i);
        for (int c = 0; c < 3; ++c)
          if (k == first[static_cast<std::size_t>(xyz[c])] &&
              !parseDouble(tok, out.xyz[3 * i + c]))
            bad("PCD value '" + std::string(tok.substr(0, 40)) + "' is not a number");
      }
    return out;
  }
  if (data == "binary") {
    for (std::uint64_t i = 0; i < points; ++i)
      for (int c = 0; c < 3; ++c) {
        const std::size_t f = static_cast<std::size_t>(xyz[c]);
        const char* p = body.data() + i * stride + offset[f];
        out.xyz[3 * i + c] = sizes[f] == 4 ? static_cast<double>(load<float>(p, false)) : load<double>(p, false);
      }
    return out;
  }
  if (data == "binary_compressed")
    bad("PCD 'DATA binary_compressed' is not supported; save the cloud as binary or ascii");
  bad("PCD header: unknown DATA '" + std::string(data) + "' (expected ascii or binary)");
}

// --- XYZ -------------------------------------------------------------------------------------

// One point a line: x y z and any further columns (normals, colours), separated by white space or
// commas; empty lines and lines starting with '#' or '//' are skipped.
RawPoints readXyz(std::string_view text) {
  RawPoints out;
  std::size_t pos = 0, line = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    std::size_t a = 0;
    while (a < l.size() && isSpace(l[a])) ++a;
    if (a == l.size() || l[a] == '#' || l.substr(a, 2) == "//") continue;
    double v[3];
    int got = 0;
    std::size_t i = a;
    while (got < 3) {
      while (i < l.size() && (isSpace(l[i]) || l[i] == ',')) ++i;
      std::size_t j = i;
      while (j < l.size() && !isSpace(l[j]) && l[j] != ',') ++j;
      if (j == i || !parseDouble(l.substr(i, j - i), v[got])) break;
      ++got;
      i = j;
    }
    if (got < 3) bad("line " + std::to_string(line) + ": expected three numbers x y z");
    if (out.xyz.size() / 3 >= kMaxPoints)
      bad("the file holds more than " + std::to_string(kMaxPoints) + " points, the limit");
    out.xyz.insert(out.xyz.end(), v, v + 3);
  }
  return out;
}

}  // namespace

RawPoints readPointCloud(const std::string& file) {
  std::string ext = file.substr(std::min(file.size(), file.find_last_of('.')));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::ifstream in(file, std::ios::binary);
  if (!in) bad("cannot open the file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  RawPoints out;
  if (ext == ".ply") out = readPly(text);
  else if (ext == ".pcd") out = readPcd(text);
  else if (ext == ".xyz") out = readXyz(text);
  else bad("unknown point cloud format '" + ext + "' (expected .ply, .pcd or .xyz)");
  for (std::size_t i = 0; i < out.xyz.size(); ++i)
    if (!std::isfinite(out.xyz[i])) bad("point " + std::to_string(i / 3) + " is not finite (NaN or infinite)");
  return out;
}

}  // namespace manipcd::mesh_reader
