// front_<controller>.csv and front_<controller>_nominal.csv: the one reader
// and writer of a tuned front's file (`tune` writes it; `pick`, `compare`
// and the report's figures read it).
//
//   rank,<gains...>,<metrics...>,on_bound,bounds,knee,subproblem
//   rank,<gains...>,<metrics...>,sampled_status,sampled_feasible,
//        sampled_<metrics...>,on_bound,bounds,knee                 (nominal)
//
// The metric columns are the catalogue's (metrics/metric_catalogue.h) in its
// order; a file written before a metric existed lacks its column and reads
// back without it. A gain the row's controller type lacks is an empty cell
// (files written before this convention hold 0 for K_Cl of a type without a
// reset: ClearAbsentGains reads both as absent).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/common/input_file.h"

namespace cleggtune::tuning {

// One row of a front file.
struct FrontRow {
  int rank = 0;
  int line = 0;  // its line in the file
  // Why the row cannot be picked ("" when it can): a metric (or, once the
  // controller is known, a gain of its type) that is not a finite number.
  std::string unusable;
  std::vector<double> gains;    // FrontTable::gain_names order (NaN where empty)
  std::vector<double> metrics;  // FrontTable::metric_names order
  std::vector<std::string> on_bound;  // "lambda1=min", ...
  bool knee = false;
  std::string subproblem;       // a front file's last column
  std::string sampled_status;   // a nominal file's: the point's runs on the samples
  bool sampled_feasible = false;
};

struct FrontTable {
  std::string path;
  bool nominal = false;  // the sampled_ columns, no subproblem
  std::vector<std::string> gain_names;
  // The catalogue's metrics the file has, then (nominal) "sampled_<metric>".
  std::vector<std::string> metric_names;
  std::vector<FrontRow> rows;
  double Metric(const FrontRow& row, const std::string& name) const;  // NaN when absent
};

// Reads a front file with the CSV line and cell caps and the results-file
// size cap (common/csv.h). Throws ConfigError naming the file, line and
// column. A row whose metrics (not the sampled_ columns of a nominal front)
// are not all finite is kept, marked unusable.
FrontTable ReadFrontTable(const std::string& path);
FrontTable ReadFrontTable(InputFile& file);

// The file's text: the columns above, numbers in their shortest round-trip
// form, absent gains (NaN) as empty cells.
std::string FrontTableCsv(const FrontTable& table);

// Sets to NaN every gain of `table` that the controller type `type` ("smc")
// does not have,
// whatever the cell held (0 for K_Cl in older files).
void ClearAbsentGains(const std::string& type, FrontTable* table);

}  // namespace cleggtune::tuning
