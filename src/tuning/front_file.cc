#include "cleggtune/tuning/front_file.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metric_catalogue.h"

namespace cleggtune::tuning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kSampled = "sampled_";

bool ParseNumber(const std::string& s, double* out) {
  if (s.empty()) return false;
  const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool IsMetric(const std::string& name) { return FindMetric(name) != nullptr; }
bool IsSampled(const std::string& name) { return name.rfind(kSampled, 0) == 0; }

std::string Field(const std::string& text) { return CsvField(text); }

}  // namespace

double FrontTable::Metric(const FrontRow& row, const std::string& name) const {
  for (std::size_t i = 0; i < metric_names.size() && i < row.metrics.size(); ++i)
    if (metric_names[i] == name) return row.metrics[i];
  return kNaN;
}

FrontTable ReadFrontTable(const std::string& path) {
  InputFile file = InputFile::Open(path, "front", kMaxResultsCsvBytes);
  return ReadFrontTable(file);
}

FrontTable ReadFrontTable(InputFile& file) {
  const CsvTable csv = ReadCsvTable(file);
  const std::string& path = csv.path;
  const std::vector<std::string>& header = csv.header;
  if (header.empty() || header[0] != "rank")
    throw ConfigError(path, 1, "", "expected a front CSV (rank, gains, metrics)");
  FrontTable t;
  t.path = path;
  // Gains: from column 1 to the first metric; metrics: the catalogue's
  // columns after them (and sampled_IAE.. of a nominal front).
  std::size_t c = 1;
  for (; c < header.size() && !IsMetric(header[c]); ++c) t.gain_names.push_back(header[c]);
  std::vector<std::size_t> metric_cols;
  std::size_t bounds_col = 0, knee_col = 0, subproblem_col = 0, status_col = 0, feasible_col = 0;
  for (; c < header.size(); ++c) {
    const std::string& h = header[c];
    if (h == "bounds") bounds_col = c;
    else if (h == "knee") knee_col = c;
    else if (h == "subproblem") subproblem_col = c;
    else if (h == "sampled_status") status_col = c;
    else if (h == "sampled_feasible") feasible_col = c;
    else if (IsMetric(h) || (IsSampled(h) && IsMetric(h.substr(8)))) {
      t.metric_names.push_back(h);
      metric_cols.push_back(c);
    }
  }
  if (t.metric_names.empty() || !bounds_col || !knee_col)
    throw ConfigError(path, 1, "", "expected metric, bounds and knee columns");
  t.nominal = status_col != 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::vector<std::string>& f = csv.rows[r];
    const int line = csv.lines[r];
    if (f.size() != header.size())
      throw ConfigError(path, line, "",
                        "expected " + std::to_string(header.size()) + " fields, got " + std::to_string(f.size()));
    FrontRow row;
    row.line = line;
    const auto [ptr, ec] = std::from_chars(f[0].data(), f[0].data() + f[0].size(), row.rank);
    if (ec != std::errc() || ptr != f[0].data() + f[0].size() || row.rank < 1)
      throw ConfigError(path, line, "rank", "expected a whole number >= 1, got " + QuoteExcerpt(f[0]));
    for (std::size_t g = 0; g < t.gain_names.size(); ++g) {
      double v = kNaN;  // an empty cell: a gain the row's type does not have
      if (!f[1 + g].empty() && !ParseNumber(f[1 + g], &v))
        throw ConfigError(path, line, t.gain_names[g], "expected a number, got " + QuoteExcerpt(f[1 + g]));
      row.gains.push_back(v);
    }
    for (std::size_t m = 0; m < metric_cols.size(); ++m) {
      double v = kNaN;
      const std::string& cell = f[metric_cols[m]];
      if (!ParseNumber(cell, &v))
        throw ConfigError(path, line, t.metric_names[m], "expected a number, got " + QuoteExcerpt(cell));
      // The sampled_ metrics of a nominal point whose sampled runs failed are nan.
      if (!std::isfinite(v) && row.unusable.empty() && !IsSampled(t.metric_names[m]))
        row.unusable = t.metric_names[m] + " is " + cell;
      row.metrics.push_back(v);
    }
    std::stringstream bs(f[bounds_col]);
    for (std::string b; bs >> b;) row.on_bound.push_back(b);
    row.knee = f[knee_col] == "1";
    if (subproblem_col) row.subproblem = f[subproblem_col];
    if (status_col) row.sampled_status = f[status_col];
    if (feasible_col) row.sampled_feasible = f[feasible_col] == "1";
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string FrontTableCsv(const FrontTable& t) {
  std::vector<std::size_t> plain, sampled;  // indices into metric_names
  for (std::size_t m = 0; m < t.metric_names.size(); ++m) (IsSampled(t.metric_names[m]) ? sampled : plain).push_back(m);
  std::ostringstream out;
  out << "rank";
  for (const std::string& g : t.gain_names) out << ',' << g;
  for (std::size_t m : plain) out << ',' << t.metric_names[m];
  if (t.nominal) {
    out << ",sampled_status,sampled_feasible";
    for (std::size_t m : sampled) out << ',' << t.metric_names[m];
  }
  out << (t.nominal ? ",on_bound,bounds,knee\n" : ",on_bound,bounds,knee,subproblem\n");
  for (const FrontRow& row : t.rows) {
    out << row.rank;
    for (double g : row.gains) out << ',' << (std::isnan(g) ? std::string() : ShortestRoundTrip(g));
    for (std::size_t m : plain) out << ',' << ShortestRoundTrip(row.metrics[m]);
    if (t.nominal) {
      out << ',' << row.sampled_status << ',' << (row.sampled_feasible ? 1 : 0);
      for (std::size_t m : sampled) out << ',' << ShortestRoundTrip(row.metrics[m]);
    }
    std::string bounds;
    for (const std::string& b : row.on_bound) {
      if (!bounds.empty()) bounds.push_back(' ');
      bounds.append(b);
    }
    out << ',' << (row.on_bound.empty() ? 0 : 1) << ',' << Field(bounds) << ',' << (row.knee ? 1 : 0);
    if (!t.nominal) out << ',' << Field(row.subproblem);
    out << '\n';
  }
  return out.str();
}

void ClearAbsentGains(const std::string& type, FrontTable* table) {
  const ControllerTypeInfo* info = FindControllerType(type);
  if (!info) return;
  for (std::size_t g = 0; g < table->gain_names.size(); ++g) {
    if (info->FindKey(table->gain_names[g])) continue;
    for (FrontRow& row : table->rows)
      if (g < row.gains.size()) row.gains[g] = kNaN;
  }
}

}  // namespace cleggtune::tuning
