#include "manipcd/robot/trajectory.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "manipcd/core/error.h"

namespace manipcd {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// Parses a whole cell as a double; "nan"/"inf" parse and are rejected later by the limit check.
std::optional<double> parseNumber(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  const char* begin = cell.data();
  const char* end = cell.data() + cell.size();
  if (*begin == '+') ++begin;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

// What the header line says of each column: the joint (configuration entry) it holds, or the
// time, and whether its values are degrees.
struct CsvColumns {
  std::vector<int> dof;       // per column, -1 for time
  std::vector<bool> degrees;  // per column
  int time = -1;              // the time column, if any
};

CsvColumns readHeader(const std::vector<std::string>& cells, const RobotModel& robot,
                      bool file_in_degrees, const std::string& src, int line_no) {
  CsvColumns columns;
  std::vector<bool> seen(robot.numDof(), false);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    std::string name = cells[c];
    bool deg = file_in_degrees;
    for (const std::string suffix : {"[deg]", "_deg", "(deg)"}) {
      if (name.size() > suffix.size() && name.ends_with(suffix)) {
        name = trim(name.substr(0, name.size() - suffix.size()));
        deg = true;
      }
    }
    if (name == "time" || name == "t") {
      // A second time column would leave the first one read as a joint with no dof index
      // (found by fuzz/fuzz_trajectory: q[-1] written, a heap overflow).
      if (columns.time >= 0)
        fail(src, line_no, "column '" + cells[c] + "' is a second time column");
      columns.time = static_cast<int>(c);
      columns.dof.push_back(-1);
      columns.degrees.push_back(false);
      continue;
    }
    const int j = robot.jointIndex(name);
    const int dof = j < 0 ? -1 : robot.joints()[j].dof;
    if (dof < 0)
      fail(src, line_no, "column '" + cells[c] + "' is not an actuated joint of " + robot.name());
    if (seen[dof]) fail(src, line_no, "joint '" + name + "' appears twice in the header");
    seen[dof] = true;
    columns.dof.push_back(dof);
    columns.degrees.push_back(deg);
  }
  for (int d = 0; d < robot.numDof(); ++d)
    if (!seen[d])
      fail(src, line_no, "header lacks joint '" + robot.joints()[robot.dofJoints()[d]].name + "'");
  return columns;
}

// One row: its time (when there is a time column) and its configuration, checked against the
// joint limits (clamped into them with `clamp`), appended to `traj`.
void readRow(const std::vector<std::string>& cells, const CsvColumns& columns,
             const RobotModel& robot, bool clamp, const std::string& src, int line_no,
             Trajectory& traj) {
  if (cells.size() != columns.dof.size())
    fail(src, line_no,
         "row has " + std::to_string(cells.size()) + " values, header has " +
             std::to_string(columns.dof.size()));
  std::vector<double> q(robot.numDof(), 0.0);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::optional<double> v = parseNumber(cells[c]);
    if (!v)
      fail(src, line_no,
           "'" + cells[c] + "' in column " + std::to_string(c + 1) + " is not a number");
    if (static_cast<int>(c) == columns.time) {
      if (!std::isfinite(*v)) fail(src, line_no, "time is not finite");
      traj.time.push_back(*v);
      continue;
    }
    q[columns.dof[c]] = columns.degrees[c] ? *v * std::numbers::pi / 180.0 : *v;
  }
  robot.checkConfiguration(q, src, line_no, clamp);
  traj.q.push_back(std::move(q));
  traj.line.push_back(line_no);
}

}  // namespace

Trajectory loadTrajectoryCsv(const std::filesystem::path& csv, const RobotModel& robot,
                             bool clamp) {
  const std::string src = csv.string();
  std::ifstream in(csv);
  if (!in) fail(src, "cannot open trajectory file");

  Trajectory traj;
  traj.source = csv;
  bool file_in_degrees = false;
  std::optional<CsvColumns> columns;  // once the header is read
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      // A comment before the header such as "# units: deg" makes every column degrees.
      if (!columns && t.find("units") != std::string::npos && t.find("deg") != std::string::npos)
        file_in_degrees = true;
      continue;
    }
    const std::vector<std::string> cells = splitCsv(t);
    if (!columns)
      columns = readHeader(cells, robot, file_in_degrees, src, line_no);
    else
      readRow(cells, *columns, robot, clamp, src, line_no, traj);
  }
  if (!columns) fail(src, "empty file: expected a header naming the joints");
  if (traj.q.empty()) fail(src, "no configurations after the header");
  for (std::size_t i = 1; i < traj.time.size(); ++i)
    if (!(traj.time[i] > traj.time[i - 1]))
      fail(src, traj.line[i], "time must increase from row to row");
  return traj;
}

}  // namespace manipcd
