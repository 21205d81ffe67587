// Writes a reproduction to its directory (results/<study>/ by default):
//   tables.json   every number (report/tables.h), compared by the tests
//   config.yaml   the resolved study and `reproduce:` block (reads back)
//   report.md     tables and figures (figures/*.svg)
//   report.html   the same, self-contained (the SVGs embedded as data: URIs)
//   figures/      <id>.svg, and <id>.png as a local preview
//   run_info.json wall time, threads, date, command, OS
// Everything but run_info.json and the PNGs is the same, byte for byte,
// when an unchanged tree runs the same study again: those two are what the
// repository's .gitignore keeps out of git. The set is written atomically
// (common/output_directory.h).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/report/figures.h"
#include "cleggtune/report/reproduce.h"

namespace cleggtune {

struct ReportOptions {
  bool figures = true;   // draw the figures (needs gnuplot)
  int threads = 0;       // gnuplot processes at once; 0 = all cores
  std::string command;   // the command line, for the report
  // Called after each figure with (done, total).
  std::function<void(std::size_t, std::size_t)> figure_progress;
};

// The host facts of a run (report/tables.h RunInfoJson), not committed.
inline constexpr const char* kRunInfoFile = "run_info.json";

struct ReportFiles {
  std::string dir;
  std::string tables, config, markdown, html, run_info;
  std::vector<std::string> figures;  // stems drawn (stem.svg, stem.png)
  std::string figures_skipped;       // why no figures were drawn ("" when drawn)
};

// Writes report.md, report.html, tables.json, config.yaml and figures/ as one
// set (a transaction of `out`: the previous report stays whole until the new
// one is complete). Throws std::runtime_error when a file cannot be written
// or gnuplot fails, Cancelled on Ctrl-C.
ReportFiles WriteReproduction(const Reproduction& rep, OutputDirectory& out,
                              const ReportOptions& options = {});

// The report's text; `figures` are those drawn (each with its PNG at
// `<dir>/figures/<id>.png` for the HTML). Exposed for tests.
std::string ReportMarkdown(const Reproduction& rep, const std::vector<ReportFigure>& figures,
                           const ReportOptions& options);
std::string ReportHtml(const Reproduction& rep, const std::vector<ReportFigure>& figures,
                       const ReportOptions& options);

// The resolved study (io/study_config.h's ToYaml) plus the `reproduce:` block.
std::string ResolvedConfigYaml(const Reproduction& rep);

// "2026-12-16 18:17:00 UTC".
std::string UtcNow();

}  // namespace cleggtune
