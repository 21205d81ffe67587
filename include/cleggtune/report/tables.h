// Machine-readable tables of a reproduction (results/<study>/tables.json) and
// their comparison with tolerances, so that a committed result can be checked
// against a fresh run (the committed-results test, `reproduce --check`).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/report/reproduce.h"

namespace cleggtune {

// Everything computed: Table 1, claims, stability (per gain set and the
// maps), sweeps, Monte-Carlo with every draw, integrator check, plus a
// "run_info" object (wall times, threads, versions) that comparisons ignore.
// `compact` drops the per-draw Monte-Carlo rows and the map grids (what
// `reproduce --json` prints).
std::string ReproductionJson(const Reproduction& rep, bool compact = false, int indent = 1);

struct TableTolerance {
  double rtol = 1e-3;   // numbers: |a - b| <= atol + rtol max(|a|, |b|)
  double atol = 1e-9;
  // Reset counts fire on sign changes of a filtered derivative that is often
  // numerically zero (an axis at rest), so they are compared loosely.
  double resets_rtol = 0.25;
  double resets_atol = 20;
};

// Differences between two tables documents, one line each ("table1[3].IAE:
// 0.1 vs 0.2"); empty when they agree. Keys ignored: run_info, wall_ms,
// message, note, states (text derived from numbers compared elsewhere).
// Throws std::runtime_error when either text is not JSON.
std::vector<std::string> CompareTablesJson(const std::string& expected, const std::string& actual,
                                           const TableTolerance& tolerance = {});

// Table 1 and the claims as fixed-width text (what `reproduce` prints).
std::string Table1Text(const Reproduction& rep);

// Version strings of what produced a result: cleggtune, SUNDIALS, Eigen,
// compiler, gnuplot (if found), OS.
std::vector<std::pair<std::string, std::string>> Versions();

}  // namespace cleggtune
