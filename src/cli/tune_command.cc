// cleggtune tune STUDY.yaml [--json] [--resume] [--out DIR] [--threads N]
//                           [--evaluations N] [--seconds S] [--stop-after N] [--no-figure]
#include <algorithm>
#include <atomic>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/tuning/study_time_left.h"
#include "cleggtune/report/tuning_report.h"
#include "cleggtune/app/tune_workflow.h"
#include "cleggtune/common/progress.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"
#include "cli/progress_printer.h"

namespace {

struct TuneArgs {
  std::string study;
  bool json = false;
  bool resume = false;
  bool overwrite = false;
  std::string out;
  int threads = -1;
  long evaluations = -1;
  double seconds = -1;
  long stop_after = -1;
  bool no_figure = false;
};

int RunTune(const TuneArgs& args) {
  using namespace cleggtune;
  using namespace cleggtune::tuning;
  // All of the input is checked before anything is written or run.
  const TuningStudy study = LoadTuningStudy(args.study);

  TuneOptions options;
  options.out_dir = args.out;
  options.resume = args.resume;
  options.overwrite = args.overwrite;
  options.on_note = [](const std::string& note) {
    cli::EndProgress();
    std::cerr << "note: " << note << "\n";
  };
  options.threads = args.threads;
  options.max_evaluations = args.evaluations;
  options.max_seconds = args.seconds;
  options.stop_after = args.stop_after;
  options.draw_figure = !args.no_figure;
  // Ctrl-C (main's handler sets the flag) ends the study cleanly: what was
  // evaluated is kept, and --resume continues from it.
  options.stop = &CancellationFlag();
  // Progress per controller and step; the time left of the whole study
  // (tuning/study_time_left.h: the controllers still to come, a robust
  // study's nominal comparison and its sampling, the surrogate's growing
  // model time, budget.seconds per controller).
  const int controllers = static_cast<int>(study.tune.empty() ? study.study.controllers.size() : study.tune.size());
  StudyShape shape;
  shape.controllers = controllers;
  shape.evaluations = args.evaluations > 0 ? args.evaluations : study.recipe.evaluations;
  shape.seconds = args.seconds > 0 ? args.seconds : study.recipe.seconds;
  shape.samples = study.recipe.robust ? study.recipe.robust->Members() : 0;
  shape.comparison = study.recipe.robust && study.recipe.robust->nominal_front;
  cli::ProgressPrinter printer;
  StudyTimeLeft time_left(shape, printer.Now());
  ProgressMeter evaluations("evaluations", 0, 0.0);  // the rate of the current search
  std::string current, last_phase;
  int index = -1;
  options.on_progress = [&](const std::string& controller, const SearchProgress& p) {
    const double t = printer.Now();
    const bool first_of_controller = controller != current;
    if (first_of_controller) {
      printer.Flush();  // the previous controller's last state
      ++index;
      current = controller;
    }
    const bool comparison = p.phase.rfind("nominal comparison", 0) == 0;
    const bool sampling = comparison && p.budget == 0;
    const StudyStep step = sampling ? StudyStep::kSampling : comparison ? StudyStep::kComparison : StudyStep::kSearch;
    time_left.Update(t, index, step, p.queries, p.front_size, p.model_seconds);
    const bool new_step = first_of_controller || (comparison && p.phase != last_phase);
    if (p.queries == 0 && !sampling) evaluations = ProgressMeter("evaluations", static_cast<double>(p.budget), t);
    else evaluations.Update(t, static_cast<double>(p.queries));
    std::ostringstream line;
    line << controller << " (" << index + 1 << "/" << std::max(controllers, index + 1) << "): " << p.phase;
    if (p.budget > 0) {
      line << ", " << p.queries << "/" << p.budget << " evaluations";
      if (!comparison) line << " (" << p.simulations << " simulated)";
    }
    line << ", front " << p.front_size << " points";
    if (!sampling) {
      if (const auto rate = evaluations.Rate()) line << ", " << FormatRate(*rate, "evaluations");
    }
    if (const std::optional<double> left = time_left.SecondsLeft()) line << ", " << FormatDuration(*left) << " left";
    if (comparison && p.phase != last_phase) printer.Flush();
    printer.Print(line.str(), new_step);  // each step's first line is always shown
    last_phase = p.phase;
  };

  cli::NoteOverwrite(args.overwrite, args.out.empty() ? "results/" + study.study.scenario.name : args.out, "tune");
  const std::string resume_hint =
      "cleggtune tune " + args.study + " --resume" + (args.out.empty() ? "" : " --out " + args.out);
  TuningStudyResult result;
  try {
    result = RunTuningStudy(study, options);
  } catch (const Cancelled&) {
    // Stopped while the results were written: the previous set is whole,
    // and evaluations.csv holds every evaluation made.
    printer.Flush();
    cli::EndProgress();
    std::cerr << "note: every evaluation made is in evaluations.csv: continue with `" << resume_hint << "`\n";
    throw;
  } catch (...) {
    cli::EndProgress();
    throw;
  }
  printer.Flush();
  cli::EndProgress();
  if (result.resume_rejected > 0)
    std::cerr << "note: " << result.resume_rejected
              << " row(s) of evaluations.csv failed the resume checks (sample count, finite and "
                 "non-negative metrics) and were evaluated again\n";

  // What the study could not do as asked (also in summary.json's "warnings").
  for (const std::string& w : result.warnings) std::cerr << "warning: " << w << "\n";
  if (args.json) {
    std::cout << TuningJson(result) << "\n";
  } else {
    std::cout << "study " << study.study.scenario.name << " (" << args.study << "): "
              << ToString(result.status) << ", " << result.wall_ms / 1000.0 << " s, " << result.threads
              << " threads\n"
              << TuningTable(result) << "wrote " << result.out_dir << "/ (evaluations.csv, front_*.csv, "
              << "summary.json, report.md, report.html, knee.yaml; figure: " << result.figure << ")\n";
  }
  if (result.status == SearchStatus::kInterrupted) {
    std::cerr << "interrupted: continue with `" << resume_hint << "`\n";
    if (CancellationRequested()) return 130;
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(tune, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* sub = app.add_subcommand(
      "tune", "Search the Pareto fronts (IAE against TVu by default) of a tuning study's controllers");
  sub->add_option("study", args->study, "Tuning study (YAML)")->required();
  sub->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  sub->add_flag("--resume", args->resume,
                "Continue from the evaluations.csv of an earlier (interrupted) run without repeating evaluations");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite,
                                   "; over an earlier tune's evaluations, discard them and start afresh");
  sub->add_option("--out", args->out, "Results directory (default results/<study name>)")->check(cleggtune::cli::NonEmptyPath());
  sub->add_option("--threads", args->threads, "Threads (overrides the recipe; 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  sub->add_option("--evaluations", args->evaluations,
                  "Evaluation budget per controller (overrides the recipe)")
      ->check(CLI::Range(1L, 1000000000L));
  sub->add_option("--seconds", args->seconds, "Time budget per controller in s (overrides the recipe)")
      ->check(cleggtune::cli::FinitePositive());
  sub->add_option("--stop-after", args->stop_after,
                  "Stop as if interrupted after this many new evaluations (for testing --resume)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-figure", args->no_figure, "Do not draw pareto.svg/png");
  return [args] { return RunTune(*args); };
});
