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
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/report/report.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"
#include "cleggtune/common/progress.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"
#include "cli/progress_printer.h"

namespace {

struct ReproduceArgs {
  std::string study = "studies/paper.yaml";
  bool json = false;
  std::string out;
  bool no_figures = false;
  int threads = -1;  // -1: the study's reproduce.threads
  bool check = false;
  bool overwrite = false;
  std::string check_file;
  std::vector<std::string> controllers;  // --controllers SMC,SMC+Clegg
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int RunReproduce(const ReproduceArgs& args, const std::string& command) {
  using namespace cleggtune;
  const auto t0 = std::chrono::steady_clock::now();
  ReproduceStudy rs = LoadReproduceStudy(args.study);
  // --threads changes how the work is run, not what it computes: the files
  // written (config.yaml, the reports) keep the study's reproduce.threads, so
  // that a rerun with any --threads rewrites them byte for byte (the count
  // used goes to run_info.json, which is not committed).
  const int study_threads = rs.options.threads;
  if (args.threads >= 0) rs.options.threads = args.threads;
  if (!args.controllers.empty()) {
    if (const std::string why = ControllerPairError(rs.study, args.controllers); !why.empty())
      throw std::invalid_argument("--controllers: " + why);
    rs.options.controllers = args.controllers;
  }
  const std::string out = args.out.empty() ? "results/" + rs.study.scenario.name : args.out;
  std::string committed;
  if (args.check) {
    const std::string path = args.check_file.empty() ? out + "/tables.json" : args.check_file;
    committed = InputFile::Open(path, "tables file (--check)").ReadAll();
  }

  // Under MPI every rank runs the reproduction's jobs (exec/task_list.h);
  // rank 0 alone writes (the others' output goes nowhere).
  const bool root = ProcessExecutor().is_root();

  // The directory is locked before the work (a second writer fails now).
  std::optional<OutputDirectory> dir;
  if (!args.check && root) {
    cli::NoteOverwrite(args.overwrite, out, "reproduce");
    dir.emplace(OutputDirectory::Open(out, "reproduce", {.overwrite = args.overwrite}));
    dir->CheckTargets({"tables.json", "config.yaml", "report.md", "report.html", "run_info.json"});
  }

  // Progress on stderr: runs and linearisations each in their own unit,
  // each meter paused while the other's phase runs.
  cli::ProgressPrinter printer;
  ProgressMeter runs("runs", 0, 0.0), linearisations("linearisations", 0, 0.0);
  linearisations.Pause(0.0);
  auto progress = [&](const ReproduceProgressReport& p) {
    const double t = printer.Now();
    runs.SetTotal(static_cast<double>(p.runs_total));
    linearisations.SetTotal(static_cast<double>(p.linearisations_total));
    if (IsLinearisationPhase(p.phase)) {
      runs.Pause(t);
      linearisations.Update(t, static_cast<double>(p.linearisations_done));
    } else {
      linearisations.Pause(t);
      runs.Update(t, static_cast<double>(p.runs_done));
    }
    std::string line = "reproduce " + rs.study.scenario.name + " (" + p.phase + "): " + runs.CountAndRate();
    if (p.linearisations_total > 0) line += "; " + linearisations.CountAndRate();
    if (const std::string left = TimeLeftText({&runs, &linearisations}); !left.empty()) line += "; " + left;
    printer.Print(line, p.runs_done == p.runs_total && p.linearisations_done == p.linearisations_total);
  };
  Reproduction rep = RunReproduction(rs.study, rs.options, progress);
  rep.options.threads = study_threads;  // rep.threads keeps the count used (run_info.json)
  if (!root) return 0;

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
  std::optional<ProgressMeter> figures;
  ro.figure_progress = [&](std::size_t done, std::size_t total) {
    if (!figures) figures.emplace("figures", static_cast<double>(total), printer.Now());
    figures->Update(printer.Now(), static_cast<double>(done));
    printer.Print("reproduce " + rs.study.scenario.name + ": " + figures->Line(), done == total);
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
  sub->add_option("--controllers", args->controllers,
                  "The pair compared, by name: SMC_NAME,CLEGG_NAME (an smc and an smc_clegg controller of the "
                  "study; default: reproduce.controllers, else the first of each type)")
      ->delimiter(',')
      ->expected(2)
      ->type_name("NAME,NAME");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite);
  return [args] {
    std::string command = "cleggtune reproduce " + args->study;
    if (args->json) command += " --json";
    if (!args->out.empty()) command += " --out " + args->out;
    if (args->no_figures) command += " --no-figures";
    if (!args->controllers.empty())
      command += " --controllers " + args->controllers[0] + "," + args->controllers[1];
    return RunReproduce(*args, command);
  };
});
