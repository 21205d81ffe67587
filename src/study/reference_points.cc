#include "study/reference_points.h"

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"

namespace cleggtune {
namespace {

long ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<long>(i);
  }
  return -1;
}

double Number(const CsvTable& csv, std::size_t row, long column) {
  const std::vector<std::string>& cells = csv.rows[row];
  const std::string& key = csv.header[static_cast<std::size_t>(column)];
  if (static_cast<std::size_t>(column) >= cells.size())
    throw ConfigError(csv.path, csv.lines[row], key,
                      "missing: the row has " + std::to_string(cells.size()) + " fields, the header " +
                          std::to_string(csv.header.size()));
  const std::string& cell = cells[static_cast<std::size_t>(column)];
  double x = 0;
  const char* begin = cell.data() + (!cell.empty() && cell[0] == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, cell.data() + cell.size(), x);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size())
    throw ConfigError(csv.path, csv.lines[row], key, "not a number: " + QuoteExcerpt(cell));
  if (!std::isfinite(x)) throw ConfigError(csv.path, csv.lines[row], key, "not a finite number: " + QuoteExcerpt(cell));
  return x;
}

// The CSV's [t, x, y, z] rows: columns t,x,y,z, or for a log (from_log) the
// reference of a `simulate --out` log, t,hd_x,hd_y,hd_z. Other columns are
// ignored; times must increase strictly.
std::vector<Waypoint> ReadPoints(const std::string& path, bool from_log) {
  InputFile file = InputFile::Open(path, from_log ? "reference log" : "waypoints file", kMaxResultsCsvBytes);
  const CsvTable csv = ReadCsvTable(file);
  std::vector<std::string> names = {"t", "x", "y", "z"};
  if (from_log && ColumnOf(csv.header, "hd_x") >= 0) names = {"t", "hd_x", "hd_y", "hd_z"};
  long columns[4];
  for (int i = 0; i < 4; ++i) {
    columns[i] = ColumnOf(csv.header, names[static_cast<std::size_t>(i)]);
    if (columns[i] < 0)
      throw ConfigError(path, 1, "",
                        "no column '" + names[static_cast<std::size_t>(i)] + "': expected a header with t,x,y,z" +
                            std::string(from_log ? " (or a simulate --out log: t,hd_x,hd_y,hd_z)" : ""));
  }
  // The resolved config carries the points inline and is read back under
  // the 16 MiB config cap: 200 000 rows of ~45 bytes stay well within it.
  constexpr std::size_t kMaxPoints = 200000;
  if (csv.rows.size() > kMaxPoints)
    throw ConfigError(path, csv.lines[kMaxPoints], "",
                      "more than " + std::to_string(kMaxPoints) + " rows (" + std::to_string(csv.rows.size()) +
                          "); thin the path (every n-th row) before using it as a reference");
  std::vector<Waypoint> points;
  points.reserve(csv.rows.size());
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    Waypoint p{};
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = Number(csv, r, columns[i]);
    if (!points.empty() && !(p[0] > points.back()[0]))
      throw ConfigError(path, csv.lines[r], names[0],
                        "t = " + QuoteExcerpt(csv.rows[r][static_cast<std::size_t>(columns[0])]) +
                            " is not after the previous row's (times must increase strictly)");
    points.push_back(p);
  }
  if (points.size() < 2)
    throw ConfigError(path, 0, "", "needs at least 2 rows of t,x,y,z, got " + std::to_string(points.size()));
  return points;
}

}  // namespace

void ResolveReferencePoints(const yaml::ConfigNode& root, Scenario* scenario) {
  ReferenceOptions& ref = scenario->reference;
  if (ref.type == "inclined_square") return;
  // The paper's disturbance pulse (t = 15 s, on the square's edge 2) means
  // nothing on a user's path: an absent `disturbances:` is none here.
  if (!root["disturbances"].IsPresent()) scenario->disturbances.clear();
  if (ref.file.empty()) return;
  const yaml::ConfigNode node = root["reference"]["file"];
  ref.points = ReadPoints(node.ResolvePath(ref.file), ref.type == "from_log");
  ref.file.clear();
}

}  // namespace cleggtune
