// cleggtune reproduce [STUDY.yaml] [--json] [--out DIR] [--no-figures] [--threads N] [--check]
//
// Reproduces the paper (issue 5): Table 1 side by side for the three
// platform variants with a holds / does-not-hold per claim, Figs. 3-5
// redrawn, local stability and a stability map, the K_Cl / sample-time /
// noise / saturation sweeps and a Monte-Carlo over plant mismatch. Writes
// results/<study name>/ (report.md, report.html, tables.json, config.yaml,
// figures/). STUDY defaults to studies/paper.yaml.
#include <chrono>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/report/report.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"
#include "cli/command.h"

namespace {

struct ReproduceArgs {
  std::string study = "studies/paper.yaml";
  bool json = false;
  std::string out;
  bool no_figures = false;
  int threads = -1;  // -1: the study's reproduce.threads
  bool check = false;
  std::string check_file;
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int RunReproduce(const ReproduceArgs& args, const std::string& command) {
  using namespace cleggtune;
  const auto t0 = std::chrono::steady_clock::now();
  ReproduceStudy rs = LoadReproduceStudy(args.study);
  if (args.threads >= 0) rs.options.threads = args.threads;
  const std::string out = args.out.empty() ? "results/" + rs.study.scenario.name : args.out;
  std::string committed;
  if (args.check) {
    const std::string path = args.check_file.empty() ? out + "/tables.json" : args.check_file;
    committed = InputFile::Open(path, "tables file (--check)").ReadAll();
  }

  // The directory is locked before the work (a second writer fails now).
  std::optional<OutputDirectory> dir;
  if (!args.check) {
    dir.emplace(OutputDirectory::Open(out, "reproduce"));
    dir->CheckTargets({"tables.json", "config.yaml", "report.md", "report.html", "run_info.json"});
  }

  // Progress on stderr, at most ~5 lines a second.
  double last = -1.0;
  auto progress = [&](const std::string& phase, std::size_t done, std::size_t total) {
    const double s = Seconds(t0);
    if (done < total && s - last < 0.2) return;
    last = s;
    cli::PrintProgress("reproduce " + rs.study.scenario.name + ": " + std::to_string(done) + "/" +
                       std::to_string(total) + " (" + phase + ") " + Fixed(s, 1) + " s");
  };
  const Reproduction rep = RunReproduction(rs.study, rs.options, progress);

  if (args.check) {
    cli::EndProgress();
    const std::vector<std::string> diffs = CompareTablesJson(committed, ReproductionJson(rep));
    if (diffs.empty()) {
      std::cout << "reproduce --check: the tables agree within tolerance (" << Fixed(Seconds(t0), 1) << " s)\n";
      return 0;
    }
    std::cout << "reproduce --check: " << diffs.size() << " difference(s):\n";
    for (std::size_t i = 0; i < diffs.size() && i < 50; ++i) std::cout << "  " << diffs[i] << "\n";
    return 1;
  }

  ReportOptions ro;
  ro.figures = !args.no_figures;
  ro.threads = rs.options.threads;
  ro.command = command;
  ro.figure_progress = [&](std::size_t done, std::size_t total) {
    cli::PrintProgress("reproduce " + rs.study.scenario.name + ": figure " + std::to_string(done) + "/" +
                       std::to_string(total) + " " + Fixed(Seconds(t0), 1) + " s");
  };
  const ReportFiles files = WriteReproduction(rep, *dir, ro);
  cli::PrintProgress("reproduce " + rs.study.scenario.name + ": done in " + Fixed(Seconds(t0), 1) + " s (" +
                     std::to_string(rep.runs) + " runs, " + std::to_string(files.figures.size()) + " figures)");
  cli::EndProgress();

  if (args.json) {
    nlohmann::json j = nlohmann::json::parse(ReproductionJson(rep, /*compact=*/true));
    j["out"] = out;
    j["files"] = {{"report_md", files.markdown}, {"report_html", files.html}, {"tables", files.tables},
                  {"config", files.config}, {"figures", files.figures.size()}};
    j["wall_ms"] = Seconds(t0) * 1000.0;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "study " << rs.study.scenario.name << " (" << args.study << ")\n" << Table1Text(rep);
    std::cout << "wrote " << out << "/ (report.md, report.html, tables.json, config.yaml, "
              << files.figures.size() << " figures"
              << (files.figures_skipped.empty() ? "" : "; no figures: " + files.figures_skipped) << ")\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(reproduce, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* sub = app.add_subcommand(
      "reproduce",
      "Reproduce the paper: Table 1 per platform variant with the claims, Figs. 3-5, local stability, "
      "K_Cl / sample-time / noise / saturation sweeps and a Monte-Carlo over B; writes results/<study>/");
  sub->add_option("study", args->study, "Study config (YAML), default studies/paper.yaml");
  sub->add_flag("--json", args->json, "Print one JSON object {table1, claims, ...} on stdout instead of the table");
  sub->add_option("--out", args->out, "Output directory (default results/<study name>)")->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--no-figures", args->no_figures, "Write the tables and the report without figures");
  sub->add_option("--threads", args->threads, "Threads (default: reproduce.threads of the study; 0 = all cores)")
      ->check(CLI::Range(0, 256));
  sub->add_flag("--check", args->check,
                "Compare a fresh run with the committed tables (OUT/tables.json) within tolerance; write "
                "nothing; exit 1 on a difference");
  sub->add_option("--check-file", args->check_file, "Tables to compare with (default OUT/tables.json)")
      ->check(cleggtune::cli::NonEmptyPath());
  return [args] {
    std::string command = "cleggtune reproduce " + args->study;
    if (args->json) command += " --json";
    if (!args->out.empty()) command += " --out " + args->out;
    if (args->no_figures) command += " --no-figures";
    return RunReproduce(*args, command);
  };
});
