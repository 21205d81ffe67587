// cleggtune validate STUDY.yaml [--out DIR] [--json] [--require-within-band]
//
// Compares closed-loop recordings of the robot with the prediction of the
// same runs (docs/validate.md) and writes results/<name>/ (report.md,
// report.html, summary.json, config.yaml, figures/). Exit 0 with the
// verdict; with --require-within-band a verdict outside the band exits 1.
#include <iostream>
#include <memory>
#include <string>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/validate/validate.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"

namespace {

struct ValidateArgs {
  std::string study;
  std::string out;
  bool json = false;
  bool require_within_band = false;
  bool overwrite = false;
};

int RunValidateCommand(const ValidateArgs& args) {
  using namespace cleggtune;
  const ValidateStudy study = LoadValidateStudy(args.study);
  const std::string dir = args.out.empty() ? "results/" + study.study.scenario.name : args.out;
  cli::NoteOverwrite(args.overwrite, dir, "validate");
  OutputDirectory out = OutputDirectory::Open(dir, "validate", {.overwrite = args.overwrite});
  out.CheckTargets(ValidateOutputFiles());
  const ValidateResult result = RunValidate(study);
  for (const std::string& note : WriteValidate(out, result)) std::cerr << "note: " << note << "\n";
  if (args.json) {
    std::cout << ValidateSummaryJson(result);
  } else {
    std::cout << "validate " << study.study.scenario.name << " (" << args.study << "): "
              << (result.inside ? "inside" : "outside") << " the band\n";
    for (std::size_t i = 0; i < result.logs.size(); ++i) {
      const LogValidation& l = result.logs[i];
      std::cout << "  " << l.source << ": " << (l.inside ? "inside" : "outside");
      for (const MetricVerdict& m : l.metrics) {
        if (m.recorded && m.verdict != Verdict::kInside) std::cout << "; " << m.name << " " << VerdictName(m.verdict);
      }
      std::cout << "\n";
    }
    const Diagnosis& d = result.diagnosis;
    std::cout << "  diagnosis: " << (d.ran ? d.summary + " Next step: " + d.next_step : "not made (" + d.why_not + ")")
              << "\n";
    std::cout << "wrote " << dir << "/\n";
  }
  return args.require_within_band && !result.inside ? 1 : 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(validate, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* sub = app.add_subcommand(
      "validate", "Compare closed-loop recordings of the robot with the model's prediction (docs/validate.md)");
  sub->add_option("study", args->study, "Validate study (YAML)")->required();
  sub->add_option("--out", args->out, "Output directory (default results/<name>)")
      ->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--json", args->json, "Print summary.json on stdout");
  sub->add_flag("--require-within-band", args->require_within_band,
                "Exit 1 when any metric of any recording is outside its band (for a test bench in CI)");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite);
  return [args] { return RunValidateCommand(*args); };
});
