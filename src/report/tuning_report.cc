// The writer of the set: which files a tuning study writes, and writing them
// (each artefact is made in its own tuning_*.cc, declared in
// tuning_report_parts.h).
#include "cleggtune/report/tuning_report.h"

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/render/gnuplot.h"
#include "report/tuning_report_parts.h"

namespace cleggtune::tuning {

using tuning_report::FrontCsv;
using tuning_report::KneeStudyYaml;
using tuning_report::NominalEvaluationsCsv;
using tuning_report::NominalFrontCsv;
using tuning_report::ParetoFigure;
using tuning_report::ReportMarkdown;
using tuning_report::RobustFigure;
using tuning_report::TuningHtml;

std::vector<std::string> TuningResultFiles(const TuningStudy& t) {
  std::vector<std::string> names = {"evaluations.csv", "study.yaml", "recipe.yaml", "knee.yaml",
                                    "report.md",       "report.html",  "summary.json", "pareto.svg", "pareto.png"};
  for (const std::string& name : t.tune) names.push_back("front_" + SafeFileName(name) + ".csv");
  if (t.recipe.robust) {
    for (const char* n : {"plant_samples.csv", "evaluations_nominal.csv", "robust.svg", "robust.png"}) names.push_back(n);
    for (const std::string& name : t.tune) names.push_back("front_" + SafeFileName(name) + "_nominal.csv");
  }
  return names;
}

void WriteTuningResults(TuningStudyResult& res, bool draw_figure, OutputDirectory::Transaction& files) {
  for (const ControllerTuning& c : res.controllers)
    files.Write("front_" + SafeFileName(c.configured.name) + ".csv",
                FrontCsv(c, res.parameter_names, res.metric_names, res.peak_names));
  files.Write("knee.yaml", KneeStudyYaml(res));
  bool any_nominal = false;
  for (const ControllerTuning& c : res.controllers) {
    if (!c.robust) continue;
    any_nominal = true;
    files.Write("front_" + SafeFileName(c.configured.name) + "_nominal.csv",
                NominalFrontCsv(c, res.parameter_names, res.metric_names));
  }
  if (any_nominal) files.Write("evaluations_nominal.csv", NominalEvaluationsCsv(res));
  if (!draw_figure) {
    res.figure = "not drawn (disabled)";
  } else if (res.status == SearchStatus::kInterrupted && CancellationRequested()) {
    // The set of a study stopped by Ctrl-C is committed at once, without
    // running gnuplot (which would see the flag and end the workflow).
    res.figure = "not drawn (interrupted: --resume draws it)";
  } else if (!GnuplotAvailable()) {
    res.figure = "not drawn: gnuplot not found on PATH";
  } else {
    try {
      DrawFigure(ParetoFigure(res, files.StagedPath("pareto")));
      res.figure = "pareto.svg, pareto.png";
      if (any_nominal) {
        DrawFigure(RobustFigure(res, files.StagedPath("robust")));
        res.figure += ", robust.svg, robust.png";
      }
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      res.figure = std::string("not drawn: ") + e.what();
    }
  }
  files.Write("report.md", ReportMarkdown(res));
  files.Write("report.html", TuningHtml(res));
}
}  // namespace cleggtune::tuning
