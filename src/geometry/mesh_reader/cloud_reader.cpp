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

// --- What the PLY and PCD readers share ------------------------------------------------------
// Both are a text header that declares records (PLY vertices, PCD points) and the fields of one,
// then a body of those records, ascii or binary. The header stage finds where x, y and z lie in
// a record; the body stage reads them and fails the same way when the body ends early.

// Calls visit(words, label) for each non-blank header line in [begin, end), label naming the
// line for messages ("PLY header line 3").
template <typename Visit>
void forHeaderLines(const std::vector<std::string_view>& lines, std::size_t begin, std::size_t end,
                    const char* format, Visit&& visit) {
  for (std::size_t i = begin; i < end; ++i) {
    const std::vector<std::string_view> w = words(lines[i]);
    if (w.empty()) continue;
    visit(w, std::string(format) + " header line " + std::to_string(i + 1));
  }
}

// The coordinate (0, 1, 2) a field named x, y or z holds, or -1.
int axisOf(std::string_view name) {
  if (name == "x") return 0;
  if (name == "y") return 1;
  return name == "z" ? 2 : -1;
}

// Fails for the first of x, y, z that no field holds: `missing` + "x'".
void requireXyz(const int xyz[3], const std::string& missing) {
  for (int k = 0; k < 3; ++k)
    if (xyz[k] < 0) bad(missing + "xyz"[k] + "'");
}

// The body holds fewer records than the header declares.
struct Truncation {
  std::uint64_t declared = 0;
  const char* records = "";  // plural, as the header counts them
  const char* record = "";

  [[noreturn]] void at(std::uint64_t i) const {
    bad("truncated: the header declares " + std::to_string(declared) + " " + records +
        ", the data ends at " + record + " " + std::to_string(i));
  }
  // A binary body that cannot hold the declared records at `min_bytes` each fails before
  // anything is allocated for them.
  void requireFits(std::size_t body_bytes, std::uint64_t min_bytes) const {
    if (min_bytes > 0 && body_bytes / min_bytes < declared) at(body_bytes / min_bytes);
  }
};

// An ascii body's values, one token each.
class AsciiValues {
 public:
  AsciiValues(std::string_view body, const Truncation& truncation, const char* format)
      : tokens_(body), truncation_(truncation), format_(format) {}
  // The next token; the body ending there is a truncation at `record`.
  std::string_view next(std::uint64_t record) {
    std::string_view token;
    if (!tokens_.next(token)) truncation_.at(record);
    return token;
  }
  double number(std::string_view token) const {
    double value = 0.0;
    if (!parseDouble(token, value))
      bad(std::string(format_) + " value '" + std::string(token.substr(0, 40)) +
          "' is not a number");
    return value;
  }

 private:
  Tokens tokens_;
  const Truncation& truncation_;
  const char* format_;
};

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

struct PlyHeader {
  enum class Format { kNone, kAscii, kLittle, kBig } format = Format::kNone;
  std::vector<PlyElement> elements;
  std::size_t vertex = 0;     // the vertex element
  int xyz[3] = {-1, -1, -1};  // its x, y, z properties
};

void readPlyProperty(const std::vector<std::string_view>& w, const std::string& line,
                     PlyHeader& h) {
  if (h.elements.empty()) bad(line + ": property before any element");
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
  h.elements.back().props.push_back(p);
}

// The header's lines between "ply" and "end_header": the format, the elements and their
// properties, and where the vertices' x, y and z are.
PlyHeader readPlyHeader(const std::vector<std::string_view>& lines) {
  if (words(lines[0]) != std::vector<std::string_view>{"ply"})
    bad("PLY file does not start with 'ply'");
  PlyHeader h;
  forHeaderLines(lines, 1, lines.size() - 1, "PLY", [&](const auto& w, const std::string& line) {
    if (w[0] == "comment" || w[0] == "obj_info") return;
    if (w[0] == "format") {
      if (w.size() != 3) bad(line + ": expected 'format <type> 1.0'");
      if (w[1] == "ascii")
        h.format = PlyHeader::Format::kAscii;
      else if (w[1] == "binary_little_endian")
        h.format = PlyHeader::Format::kLittle;
      else if (w[1] == "binary_big_endian")
        h.format = PlyHeader::Format::kBig;
      else
        bad(line + ": unknown format '" + std::string(w[1]) + "'");
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !parseUnsigned(w[2], e.count))
        bad(line + ": expected 'element <name> <count>'");
      e.name = w[1];
      h.elements.push_back(e);
    } else if (w[0] == "property") {
      readPlyProperty(w, line, h);
    } else {
      bad(line + ": unknown keyword '" + std::string(w[0]) + "'");
    }
  });
  if (h.format == PlyHeader::Format::kNone) bad("PLY header has no format line");
  h.vertex = h.elements.size();
  for (std::size_t e = 0; e < h.elements.size(); ++e)
    if (h.elements[e].name == "vertex") h.vertex = e;
  if (h.vertex == h.elements.size()) bad("PLY file has no vertex element");
  const PlyElement& v = h.elements[h.vertex];
  checkCount(v.count);
  for (std::size_t p = 0; p < v.props.size(); ++p)
    if (const int k = axisOf(v.props[p].name); k >= 0) {
      if (v.props[p].list)
        bad("PLY vertex property '" + std::string(v.props[p].name) + "' is a list");
      h.xyz[k] = static_cast<int>(p);
    }
  requireXyz(h.xyz, "PLY vertex element has no property '");
  return h;
}

// The elements up to the vertices are read in order (those after them are not needed); a short
// body is a truncation at the vertex it ends in, or at 0 before the vertices.
void readPlyAscii(std::string_view body, const PlyHeader& h, const Truncation& truncation,
                  RawPoints& out) {
  AsciiValues values(body, truncation, "PLY");
  for (std::size_t e = 0; e <= h.vertex; ++e) {
    const PlyElement& el = h.elements[e];
    if (el.props.empty()) continue;
    for (std::uint64_t i = 0; i < el.count; ++i)
      for (std::size_t p = 0; p < el.props.size(); ++p) {
        const std::uint64_t at = e == h.vertex ? i : 0;
        std::uint64_t items = 1;
        if (el.props[p].list) {
          const std::string_view tok = values.next(at);
          if (!parseUnsigned(tok, items))
            bad("PLY list count '" + std::string(tok) + "' is not a count");
        }
        for (std::uint64_t k = 0; k < items; ++k) {
          const double value = values.number(values.next(at));
          if (e == h.vertex)
            for (int c = 0; c < 3; ++c)
              if (static_cast<int>(p) == h.xyz[c]) out.xyz[3 * i + c] = value;
        }
      }
  }
}

void readPlyBinary(std::string_view body, const PlyHeader& h, const Truncation& truncation,
                   RawPoints& out) {
  const bool swap =
      (h.format == PlyHeader::Format::kBig) != (std::endian::native == std::endian::big);
  std::size_t pos = 0;
  for (std::size_t e = 0; e <= h.vertex; ++e) {
    const PlyElement& el = h.elements[e];
    if (el.props.empty()) continue;
    for (std::uint64_t i = 0; i < el.count; ++i)
      for (std::size_t p = 0; p < el.props.size(); ++p) {
        const PlyProperty& pr = el.props[p];
        const std::uint64_t at = e == h.vertex ? i : 0;
        std::uint64_t items = 1;
        if (pr.list) {
          if (body.size() - pos < sizeOf(pr.count)) truncation.at(at);
          const double c = loadScalar(body.data() + pos, pr.count, swap);
          if (!(c >= 0)) bad("PLY list count is negative");
          items = static_cast<std::uint64_t>(c);
          pos += sizeOf(pr.count);
        }
        const std::size_t size = sizeOf(pr.item);
        if (items > (body.size() - pos) / size) truncation.at(at);
        if (e == h.vertex)
          for (int c = 0; c < 3; ++c)
            if (static_cast<int>(p) == h.xyz[c])
              out.xyz[3 * i + c] = loadScalar(body.data() + pos, pr.item, swap);
        pos += items * size;
      }
  }
}

RawPoints readPly(std::string_view text) {
  std::string_view body;
  const PlyHeader h = readPlyHeader(headerLines(text, "end_header", body, "PLY"));
  const PlyElement& v = h.elements[h.vertex];
  const Truncation truncation{v.count, "vertices", "vertex"};
  // The loop would find a short binary body too, later: at least the scalar properties' bytes
  // (and the list counts') per vertex, when the vertices come first.
  if (h.format != PlyHeader::Format::kAscii && h.vertex == 0) {
    std::uint64_t min_bytes = 0;
    for (const PlyProperty& pr : v.props) min_bytes += pr.list ? sizeOf(pr.count) : sizeOf(pr.item);
    truncation.requireFits(body.size(), min_bytes);
  }
  RawPoints out;
  out.xyz.resize(3 * v.count);
  if (h.format == PlyHeader::Format::kAscii)
    readPlyAscii(body, h, truncation, out);
  else
    readPlyBinary(body, h, truncation, out);
  return out;
}

// --- PCD -------------------------------------------------------------------------------------

struct PcdHeader {
  std::vector<std::string_view> fields, types;
  std::vector<std::uint64_t> sizes, counts;
  std::uint64_t width = 0, height = 0, points = 0;
  bool have_points = false, have_width = false, have_height = false;
  std::string_view data;
};

void wholeNumbers(const std::vector<std::string_view>& rest, const std::string& line,
                  std::vector<std::uint64_t>& out) {
  for (std::string_view r : rest) {
    std::uint64_t n = 0;
    if (!parseUnsigned(r, n)) bad(line + ": '" + std::string(r) + "' is not a whole number");
    out.push_back(n);
  }
}

void oneWholeNumber(const std::vector<std::string_view>& rest, const std::string& line,
                    std::uint64_t& out) {
  if (rest.size() != 1 || !parseUnsigned(rest[0], out)) bad(line + ": expected one whole number");
}

// The header's keyword lines, as they stand (checkPcdHeader relates them).
PcdHeader readPcdHeaderLines(const std::vector<std::string_view>& lines) {
  PcdHeader h;
  forHeaderLines(lines, 0, lines.size(), "PCD", [&](const auto& w, const std::string& line) {
    if (w[0].front() == '#') return;
    const std::vector<std::string_view> rest(w.begin() + 1, w.end());
    if (w[0] == "VERSION" || w[0] == "VIEWPOINT") return;
    if (w[0] == "FIELDS")
      h.fields = rest;
    else if (w[0] == "SIZE")
      wholeNumbers(rest, line, h.sizes);
    else if (w[0] == "TYPE")
      h.types = rest;
    else if (w[0] == "COUNT")
      wholeNumbers(rest, line, h.counts);
    else if (w[0] == "WIDTH") {
      oneWholeNumber(rest, line, h.width);
      h.have_width = true;
    } else if (w[0] == "HEIGHT") {
      oneWholeNumber(rest, line, h.height);
      h.have_height = true;
    } else if (w[0] == "POINTS") {
      oneWholeNumber(rest, line, h.points);
      h.have_points = true;
    } else if (w[0] == "DATA") {
      if (rest.size() != 1) bad(line + ": expected 'DATA ascii' or 'DATA binary'");
      h.data = rest[0];
    } else {
      bad(line + ": unknown keyword '" + std::string(w[0]) + "'");
    }
  });
  return h;
}

// One entry per field in each list (COUNT defaults to 1s), and POINTS (WIDTH x HEIGHT by
// default) within the limit and equal to WIDTH x HEIGHT.
void checkPcdHeader(PcdHeader& h) {
  if (h.fields.empty()) bad("PCD header has no FIELDS");
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
      h.counts.size() != h.fields.size())
    bad("PCD header: FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  if (!h.have_width || !h.have_height) bad("PCD header has no WIDTH or HEIGHT");
  if (h.width > kMaxPoints || h.height > kMaxPoints) checkCount(std::max(h.width, h.height));
  if (!h.have_points) h.points = h.width * h.height;
  checkCount(h.points);
  if (h.points != h.width * h.height)
    bad("PCD header: POINTS " + std::to_string(h.points) +
        " is not WIDTH x HEIGHT = " + std::to_string(h.width * h.height));
}

// Field layout within a point: each field's offset (bytes, binary) and first value (ascii).
struct PcdLayout {
  std::uint64_t stride = 0, values = 0;
  int xyz[3] = {-1, -1, -1};
  std::vector<std::uint64_t> offset, first;
};

PcdLayout pcdLayout(const PcdHeader& h) {
  PcdLayout l;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    const std::uint64_t s = h.sizes[f];
    if (s != 1 && s != 2 && s != 4 && s != 8) bad("PCD header: field size " + std::to_string(s) + " is not 1, 2, 4 or 8");
    if (h.types[f] != "F" && h.types[f] != "I" && h.types[f] != "U")
      bad("PCD header: unknown TYPE '" + std::string(h.types[f]) + "'");
    if (h.counts[f] == 0 || h.counts[f] > 1024) bad("PCD header: COUNT must be in [1, 1024]");
    l.offset.push_back(l.stride);
    l.first.push_back(l.values);
    l.stride += s * h.counts[f];
    l.values += h.counts[f];
    if (const int k = axisOf(h.fields[f]); k >= 0) {
      if (h.types[f] != "F" || (s != 4 && s != 8) || h.counts[f] != 1)
        bad(std::string("PCD field '") + "xyz"[k] +
            "' must be one float (TYPE F, SIZE 4 or 8, COUNT 1)");
      l.xyz[k] = static_cast<int>(f);
    }
  }
  requireXyz(l.xyz, "PCD file has no field '");
  return l;
}

// Only the x, y and z values are parsed; the others need only be there.
void readPcdAscii(std::string_view body, const PcdHeader& h, const PcdLayout& l,
                  const Truncation& truncation, RawPoints& out) {
  AsciiValues values(body, truncation, "PCD");
  for (std::uint64_t i = 0; i < h.points; ++i)
    for (std::uint64_t k = 0; k < l.values; ++k) {
      const std::string_view tok = values.next(i);
      for (int c = 0; c < 3; ++c)
        if (k == l.first[static_cast<std::size_t>(l.xyz[c])])
          out.xyz[3 * i + c] = values.number(tok);
    }
}

void readPcdBinary(std::string_view body, const PcdHeader& h, const PcdLayout& l, RawPoints& out) {
  for (std::uint64_t i = 0; i < h.points; ++i)
    for (int c = 0; c < 3; ++c) {
      const std::size_t f = static_cast<std::size_t>(l.xyz[c]);
      const char* p = body.data() + i * l.stride + l.offset[f];
      out.xyz[3 * i + c] =
          h.sizes[f] == 4 ? static_cast<double>(load<float>(p, false)) : load<double>(p, false);
    }
}

RawPoints readPcd(std::string_view text) {
  std::string_view body;
  PcdHeader h = readPcdHeaderLines(headerLines(text, "DATA", body, "PCD"));
  checkPcdHeader(h);
  const PcdLayout layout = pcdLayout(h);
  const Truncation truncation{h.points, "points", "point"};
  if (h.data == "binary") truncation.requireFits(body.size(), layout.stride);
  RawPoints out;
  out.xyz.resize(3 * h.points);
  if (h.data == "ascii") {
    readPcdAscii(body, h, layout, truncation, out);
    return out;
  }
  if (h.data == "binary") {
    readPcdBinary(body, h, layout, out);
    return out;
  }
  if (h.data == "binary_compressed")
    bad("PCD 'DATA binary_compressed' is not supported; save the cloud as binary or ascii");
  bad("PCD header: unknown DATA '" + std::string(h.data) + "' (expected ascii or binary)");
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
