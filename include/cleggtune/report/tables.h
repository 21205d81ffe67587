// Machine-readable tables of a reproduction (results/<study>/tables.json) and
// their comparison with tolerances, so that a committed result can be checked
// against a fresh run (the committed-results test, `reproduce --check`).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/report/reproduce.h"

namespace cleggtune {

// Everything computed: Table 1, claims, stability (per gain set and the
// maps), sweeps, Monte-Carlo with every draw, integrator check, the versions
// of what computed it. `compact` drops the per-draw Monte-Carlo rows and the
// map grids (what `reproduce --json` prints). `host_facts` adds what changes
// from run to run of the same tree and so stays out of the committed
// tables.json: a "run_info" object (wall time, threads, runs, versions with
// the OS) and each run's "wall_ms"; comparisons ignore both.
std::string ReproductionJson(const Reproduction& rep, bool compact = false, int indent = 1,
                             bool host_facts = true);

// run_info.json, written beside the committed files and not committed: the
// study, the command line, `utc_time`, the wall time, threads, runs, the OS,
// and the wall time of each Table 1 run.
std::string RunInfoJson(const Reproduction& rep, const std::string& command, const std::string& utc_time);

// "Linux 6.1.0 x86_64" (uname), "unknown" when it fails.
std::string HostOs();

struct TableTolerance {
  double rtol = 1e-3;   // numbers: |a - b| <= atol + rtol max(|a|, |b|)
  double atol = 1e-9;
  // Reset counts fire on sign changes of a filtered derivative that is often
  // numerically zero (an axis at rest), so they are compared loosely.
  double resets_rtol = 0.25;
  double resets_atol = 20;
};

// Differences between two tables documents, one line each ("table1[3].IAE:
// 0.1 vs 0.2"); empty when they agree. Keys ignored: run_info, versions,
// wall_ms, message, note, states (text derived from numbers compared elsewhere).
// Throws std::runtime_error when either text is not JSON.
std::vector<std::string> CompareTablesJson(const std::string& expected, const std::string& actual,
                                           const TableTolerance& tolerance = {});

// Table 1 and the claims as fixed-width text (what `reproduce` prints).
std::string Table1Text(const Reproduction& rep);

// Version strings of what produced a result: cleggtune, SUNDIALS, Eigen,
// nlohmann_json, compiler, gnuplot (if found). (The OS is a host fact:
// HostOs, in run_info.json.)
std::vector<std::pair<std::string, std::string>> Versions();

}  // namespace cleggtune
