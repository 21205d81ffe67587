// cleggtune identify STUDY.yaml [--out DIR] [--json]
//
// Fits the platform parameters B1..B6 (eq. 9) to the study's logs and writes
// results/<name>/ (identified.yaml, summary.json, report.md, config.yaml,
// fit.svg, fit.png). Everything that can be wrong with the input is found
// before anything is written.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/common/progress.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"
#include "cli/progress_printer.h"

namespace {

struct IdentifyArgs {
  std::string study;
  std::string out;
  bool json = false;
  bool overwrite = false;
};

int RunIdentifyCommand(const IdentifyArgs& args) {
  using namespace cleggtune;
  const IdentifyStudy study = LoadIdentifyStudy(args.study);
  const auto read_start = std::chrono::steady_clock::now();
  bool progressed = false;
  cli::ProgressPrinter printer;
  std::optional<ProgressMeter> bytes;  // MiB of the log being read
  std::size_t reading = 0;
  std::vector<PlatformLog> logs =
      ReadStudyLogs(study, [&](std::size_t l, const LogReadProgress& p) {
        if (p.bytes_total < (16u << 20)) return;  // long reads only
        constexpr double kMiB = 1024.0 * 1024.0;
        if (!bytes || l != reading) bytes.emplace("MiB", p.bytes_total / kMiB, printer.Now(), 10.0, 1);
        reading = l;
        bytes->Update(printer.Now(), p.bytes_done / kMiB);
        std::ostringstream line;
        line << "reading " << study.logs[l].path << ": " << bytes->Line() << " (" << p.rows
             << " " << study.logs[l].type->records << ")";
        printer.Print(line.str(), p.bytes_done == p.bytes_total);
        progressed = true;
      });
  if (progressed) cli::EndProgress();
  const double read_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - read_start).count();
  std::size_t samples = 0, commands = 0;
  for (const auto& log : logs) {
    samples += log.size();
    commands += log.command.size();
  }
  std::cerr << "identify " << study.name << ": " << logs.size() << " log(s), " << commands << " commands, "
            << samples << " measurements, read in " << std::setprecision(4) << read_ms << " ms\n";
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const LogTimeBase& tb = logs[l].time;
    std::cerr << "  " << study.logs[l].path << ": time unit " << ToString(tb.unit)
              << (tb.detected ? " (auto: " + tb.reason + ")" : "") << ", median measurement interval "
              << std::setprecision(4) << tb.median_interval << " s";
    if (!tb.stamps.empty()) std::cerr << "; " << tb.stamps;
    std::cerr << "\n";
    for (const auto& note : logs[l].notes) std::cerr << "  note: " << note << "\n";
  }
  const std::string dir = args.out.empty() ? "results/" + study.name : args.out;
  // Locked once the input is known good and before the fit: a second writer
  // fails now, not after the work.
  cli::NoteOverwrite(args.overwrite, dir, "identify");
  OutputDirectory out = OutputDirectory::Open(dir, "identify", {.overwrite = args.overwrite});
  out.CheckTargets(IdentifyOutputFiles());
  // Ceres stops at convergence, at the latest after max_iterations per
  // stage: the time left is an upper bound.
  std::optional<ProgressMeter> iterations;
  std::string stage;
  const IdentifyResult identify = RunIdentify(study, std::move(logs), [&](const IdentificationProgress& p) {
    const bool new_stage = !iterations || p.stage != stage;
    if (new_stage) {
      printer.Flush();  // the previous stage's last iteration
      iterations.emplace("iterations", study.options.max_iterations, printer.Now());
    }
    stage = p.stage;
    iterations->Update(printer.Now(), p.iteration);
    std::ostringstream line;
    line << p.stage << ": iteration " << p.iteration << " of at most " << study.options.max_iterations << ", cost "
         << std::setprecision(6) << p.cost;
    if (const auto rate = iterations->Rate()) line << ", " << FormatRate(*rate, "iterations");
    if (const auto left = iterations->SecondsLeft()) line << ", at most " << FormatDuration(*left) << " left";
    printer.Print(line.str(), new_stage);
  });
  printer.Flush();
  cli::EndProgress();
  const IdentificationResult& result = identify.identification;
  for (const auto& note : result.notes) std::cerr << "note: " << note << "\n";

  for (const auto& note : WriteIdentify(out, identify)) std::cerr << "note: " << note << "\n";

  if (args.json) {
    std::cout << IdentifySummaryJson(study, result, 2, identify.logs);
  } else {
    std::cout << "study " << study.name << " (" << args.study << "): " << result.termination << " after "
              << result.iterations << " iterations, " << std::setprecision(4) << result.wall_ms << " ms\n";
    std::cout << std::setw(4) << "" << std::setw(15) << "estimate" << std::setw(13) << "std" << "  95 % interval\n";
    for (int i = 0; i < 6; ++i) {
      std::cout << std::setw(4) << kParameterNames[i] << std::setw(15) << std::setprecision(7) << result.B[i];
      if (result.fixed[i]) std::cout << std::setw(13) << "fixed";
      else if (!result.IntervalsDetermined()) std::cout << std::setw(13) << "-" << "  " << kIntervalsNotDetermined;
      else if (!result.identifiable[i]) std::cout << std::setw(13) << "-" << "  not identifiable";
      else std::cout << std::setw(13) << std::setprecision(3) << result.std_error[i] << "  [" << std::setprecision(6)
                     << result.ci95[i][0] << ", " << result.ci95[i][1] << "]";
      std::cout << "\n";
    }
    const IdentificationResult::InputDelay& d = result.input_delay;
    std::cout << std::setw(4) << "d" << std::setw(15) << std::setprecision(7) << d.value;
    if (!d.estimated) std::cout << std::setw(13) << "fixed";
    else if (!result.IntervalsDetermined()) std::cout << std::setw(13) << "-" << "  " << kIntervalsNotDetermined;
    else if (!std::isfinite(d.std_error)) std::cout << std::setw(13) << "-" << "  not determined";
    else std::cout << std::setw(13) << std::setprecision(3) << d.std_error << "  [" << std::setprecision(6) << d.ci95[0]
                   << ", " << d.ci95[1] << "]" << (d.at_bound ? " (at a bound)" : "");
    std::cout << "  input delay, s\n"
              << "measurement noise (std of the residuals): u " << std::setprecision(3) << result.residual_std[0]
              << " m/s, omega " << result.residual_std[1] << " rad/s\n";
    std::cout << "fit on " << (result.fit_on_validation ? "validation" : "estimation") << " data: u "
              << std::setprecision(4) << result.fit_u << " %, omega " << result.fit_omega << " %\n"
              << "wrote " << dir << "/\n";
  }
  std::cerr << "residuals: " << result.residual_analysis.verdict << "\n";
  if (!result.usable) {
    // A numerical outcome, not bad input: exit 1, and identified.yaml says
    // `usable: false` so that no study takes it as a plant.
    std::cerr << "error: the identified model is not usable:";
    for (const auto& why : result.unusable_reasons) std::cerr << "\n  - " << why;
    std::cerr << "\n  " << dir << "/identified.yaml is marked `usable: false`\n";
    return 1;
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(identify, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand(
      "identify", "Fit the platform parameters B1..B6 to logs (equation error, then output error in Ceres)");
  sub->add_option("study", args->study, "Identification study (YAML)")->required();
  sub->add_option("--out", args->out, "Results directory (default: results/<name>)")->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--json", args->json, "Print the summary as one JSON object on stdout (see docs/json.md)");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite);
  return [args] { return RunIdentifyCommand(*args); };
});
