// cleggtune compare RESULTS_DIR... --out DIR [--pair VARIANT:BASE]... [--tie X] [--no-figure] [--json]
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/report/comparison_html.h"
#include "cleggtune/tuning/compare_results.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"

namespace {

struct CompareArgs {
  std::vector<std::string> dirs;
  std::string out;
  std::vector<std::string> pairs;
  double tie = 0.01;
  bool no_figure = false;
  bool json = false;
  bool overwrite = false;
};

int RunCompare(const CompareArgs& args) {
  using namespace cleggtune;
  using namespace cleggtune::tuning;
  CompareOptions options;
  options.out_dir = args.out;
  options.draw_figure = !args.no_figure;
  options.overwrite = args.overwrite;
  options.front.tie = args.tie;
  options.html = [](const ComparisonResult& r) { return ComparisonHtml(r); };
  for (const std::string& p : args.pairs) {
    const std::size_t colon = p.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == p.size())
      throw ConfigError("--pair", 0, "", "expected VARIANT:BASE (two controller names), got '" + p + "'");
    options.pairs.emplace_back(p.substr(0, colon), p.substr(colon + 1));
  }
  // Every input is read and checked before anything is written.
  std::vector<TunedResults> results;
  for (const std::string& dir : args.dirs) results.push_back(LoadTunedResults(dir));
  ComparisonResult result = CompareResults(results, options);
  cli::NoteOverwrite(args.overwrite, args.out, "compare");
  WriteComparison(result, options);
  if (args.json) {
    std::cout << ComparisonJson(result) << "\n";
  } else {
    for (const ComparisonGroup& g : result.groups) {
      std::cout << g.title << "\n";
      for (const PairVerdict& v : g.comparison.pairs) {
        std::string text = v.text;
        for (std::size_t k; (k = text.find("**")) != std::string::npos;) text.erase(k, 2);
        std::cout << "  " << text << "\n";
      }
    }
    std::cout << "wrote " << args.out << "/ (report.md, report.html, comparison.json; figure: " << result.figure << ")\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(compare, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare",
      "Compare the Pareto fronts of finished tuning studies: hypervolumes, dominated shares, verdicts (front rows "
      "whose objectives or gains are not finite are skipped and reported)");
  sub->add_option("results", args->dirs, "Results directories written by `cleggtune tune`")->required();
  sub->add_option("--out", args->out, "Where to write report.md, report.html, comparison.json and fronts.svg/png")
      ->required()
      ->check(cleggtune::cli::NonEmptyPath());
  sub->add_option("--pair", args->pairs,
                  "VARIANT:BASE controller names to judge (repeatable; default: each reset element against its base "
                  "law, and STA against SMC)");
  sub->add_option("--tie", args->tie, "Relative difference below which two fronts count as equal in a region")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_flag("--no-figure", args->no_figure, "Do not draw fronts.svg/png");
  sub->add_flag("--json", args->json, "Print comparison.json on stdout");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite);
  return [args] { return RunCompare(*args); };
});
