// What `identify` writes into its results directory: report.md (here),
// summary.json and identified.yaml (ident/identify_summary.cc), config.yaml
// (ident/identify_study_keys.cc) and the figures (ident/identify_figures.cc),
// as one set.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/ident/ident_study.h"
#include "ident/ident_text.h"
#include "ident/identify_figures.h"

namespace cleggtune {
namespace {

using internal::FitFigure;
using internal::ResidualFigure;
using internal::Sig;

}  // namespace

std::string IdentifyReport(const IdentifyStudy& study, const IdentificationResult& r,
                           const std::string& figure_note, const std::vector<PlatformLog>& read_logs) {
  std::ostringstream m;
  m << "# Platform identification: " << study.name << "\n\n"
    << "Parameters B1..B6 of the platform dynamics (eq. 9, docs/model.md), fitted by output error "
       "(simulated minus measured u and omega, Ceres) from an equation-error start.\n\n";
  m << "## Data\n\n| log | samples | estimation samples | validation from t = | fit u % | fit omega % |\n"
       "|---|---|---|---|---|---|\n";
  for (std::size_t l = 0; l < r.logs.size(); ++l) {
    const LogFit& f = r.logs[l];
    m << "| " << (l < study.logs.size() ? study.logs[l].path : f.source) << " | " << f.samples << " | "
      << f.estimation_samples << " | " << Sig(f.split_time) << " s | " << Sig(f.fit_u, 5) << " | "
      << Sig(f.fit_omega, 5) << " |\n";
  }
  m << "\nFit on the " << (r.fit_on_validation ? "validation" : "estimation")
    << " data, 100 (1 - ||y - yhat|| / ||y - mean(y)||): **u " << Sig(r.fit_u, 5) << " %, omega "
    << Sig(r.fit_omega, 5) << " %**.\n\n";
  if (!read_logs.empty()) {
    m << "Time stamps (all times below are seconds from each log's first command):\n\n";
    for (std::size_t l = 0; l < read_logs.size(); ++l) {
      const PlatformLog& log = read_logs[l];
      m << "- " << (l < study.logs.size() ? study.logs[l].path : log.source) << ": " << log.command.size()
        << " commands, " << log.size() << " measurements; unit " << ToString(log.time.unit)
        << (log.time.detected ? " (detected: " + log.time.reason + ")" : "") << "; first command at "
        << Sig(log.time.origin_seconds, 13) << " s" << (log.time.epoch ? " since the epoch" : "")
        << "; median measurement interval " << Sig(log.time.median_interval, 4) << " s";
      if (!log.time.stamps.empty()) m << "; " << log.time.stamps;
      for (const std::string& n : log.notes) m << "; " << n;
      m << "\n";
    }
    m << "\n";
  }
  m << "## Acceptance\n\n";
  if (r.usable) {
    m << "**Usable**: the validation fit of both outputs is at least min_fit_percent = "
      << Sig(study.options.min_fit_percent) << " %, most parameters are identifiable and the residuals are "
      << (!r.residual_analysis.computed ? "not tested (too few samples)"
          : !r.residual_analysis.independent_joint
              ? "correlated with the inputs, accepted by identification.accept_correlated_residuals"
              : "independent of the inputs (joint test)")
      << ".\n\n";
  } else {
    m << "**NOT USABLE** (identified.yaml says `usable: false`, and studies refuse it as a plant):\n\n";
    for (const std::string& why : r.unusable_reasons) m << "- " << why << "\n";
    m << "\n";
  }
  m << "## Estimates\n\n| parameter | equation error (start) | estimate | std | 95 % interval |";
  if (study.reference_B) m << " reference | error % |";
  m << " identifiable |\n|---|---|---|---|---|";
  if (study.reference_B) m << "---|---|";
  m << "---|\n";
  for (int i = 0; i < 6; ++i) {
    m << "| " << kParameterNames[i] << " | " << Sig(r.equation_error.B[i]) << " | " << Sig(r.B[i], 8) << " | ";
    if (r.fixed[i]) m << "fixed | fixed |";
    else if (!r.IntervalsDetermined()) m << "— | — (not determined: fit not usable) |";
    else if (!r.identifiable[i]) m << "— | — (not identifiable) |";
    else if (!std::isfinite(r.ci95[i][0])) m << Sig(r.std_error[i], 3) << " | — (at a bound) |";
    else m << Sig(r.std_error[i], 3) << " | [" << Sig(r.ci95[i][0], 7) << ", " << Sig(r.ci95[i][1], 7) << "] |";
    if (study.reference_B) {
      const double ref = (*study.reference_B)[i];
      m << " " << Sig(ref) << " | " << Sig(100.0 * (r.B[i] - ref) / std::abs(ref), 3) << " |";
    }
    m << " " << (r.identifiable[i] ? "yes" : "**no**") << " |\n";
  }
  if (!r.IntervalsDetermined()) {
    m << "\nIntervals: " << kIntervalsNotDetermined
      << " (see Acceptance): the covariance of a fit that misses the data is scaled by its residuals around "
         "values that are not the plant's, so its intervals would look tight and mean nothing. Fix what "
         "Acceptance says and identify again.\n";
  } else {
    m << "\nIntervals: estimate ± 1.96 std; std from ceres::Covariance of the free parameters "
         "(B and the initial velocities of each log), scaled by the residual variance "
      << Sig(r.residual_variance, 4) << ".\n";
  }
  if (!r.not_identifiable.empty()) {
    m << "\n**Not identifiable from these logs:** ";
    for (std::size_t i = 0; i < r.not_identifiable.size(); ++i) m << (i ? ", " : "") << r.not_identifiable[i];
    m << ". Their values are arbitrary and have no interval.\n";
  }
  const IdentificationResult::InputDelay& d = r.input_delay;
  m << "\n## Input delay\n\n";
  if (!d.estimated) {
    m << "Fixed at " << Sig(d.value) << " s (`identification.input_delay`): each command acts from its stamp + "
      << Sig(d.value) << " s.\n";
  } else {
    m << "Estimated jointly with B: **d = " << Sig(1e3 * d.value, 5) << " ms**, ";
    if (r.IntervalsDetermined())
      m << "std " << Sig(1e3 * d.std_error, 3) << " ms, 95 % interval [" << Sig(1e3 * d.ci95[0], 5) << ", "
        << Sig(1e3 * d.ci95[1], 5) << "] ms" << (d.at_bound ? " (on a bound of input_delay_bounds: one-sided)" : "");
    else
      m << "interval " << kIntervalsNotDetermined;
    m << "; bounds ["
      << Sig(study.options.input_delay_bounds[0]) << ", " << Sig(study.options.input_delay_bounds[1]) << "] s.\n\n"
      << "Correlation of d with B1..B6: ";
    for (int i = 0; i < 6; ++i) m << (i ? ", " : "") << Sig(d.correlation[i], 3);
    std::size_t best = 0;
    for (std::size_t k = 0; k < d.grid_cost.size(); ++k) {
      if (d.grid_cost[k] < d.grid_cost[best]) best = k;
    }
    m << ".\n\nSearch: a profile of the cost on " << d.grid.size() << " grid points (step " << Sig(1e3 * d.grid_step, 4)
      << " ms; B refitted at each), least at " << (d.grid.empty() ? std::string("—") : Sig(1e3 * d.grid[best], 5))
      << " ms, then Brent's method on the profile around it; " << d.fits << " fits of B, " << Sig(d.search_ms, 4)
      << " ms.\n";
  }
  m << "\n## Correlation\n\n|   |";
  for (int i = 0; i < 6; ++i) m << " " << kParameterNames[i] << " |";
  m << "\n|---|---|---|---|---|---|---|\n";
  for (int i = 0; i < 6; ++i) {
    m << "| " << kParameterNames[i] << " |";
    for (int k = 0; k < 6; ++k) m << " " << Sig(r.correlation[i][k], 3) << " |";
    m << "\n";
  }
  m << "\n## Solver\n\n"
    << "- loss: " << ToString(study.options.loss);
  if (study.options.loss != LossType::kNone)
    m << ", scale u " << Sig(r.loss_scale[0], 3) << " m/s, omega " << Sig(r.loss_scale[1], 3) << " rad/s";
  m << "\n- weights: u " << Sig(r.weights[0], 4) << ", omega " << Sig(r.weights[1], 4)
    << " (" << (study.options.weights ? "given" : "auto: 1 / robust noise scale") << ")\n"
    << "- noise std (robust, from the residuals): u " << Sig(r.noise_sigma[0], 3) << " m/s, omega "
    << Sig(r.noise_sigma[1], 3) << " rad/s; measurement noise (std of the residuals): u "
    << Sig(r.residual_std[0], 3) << " m/s, omega " << Sig(r.residual_std[1], 3) << " rad/s\n"
    << "- Ceres: " << r.termination << " after " << r.iterations << " iterations (" << r.passes
    << " pass" << (r.passes > 1 ? "es" : "") << "), cost " << Sig(r.initial_cost, 4) << " -> "
    << Sig(r.final_cost, 6) << "; " << r.message << "\n"
    << "- identifiability: condition number of the column-scaled Jacobian " << Sig(r.condition_number, 4)
    << " (limit " << Sig(study.options.max_condition, 3) << ")\n"
    << "- residuals " << r.residuals << ", free parameters " << r.free_parameters << ", input hold "
    << ToString(study.options.input_hold) << ", RK4 step <= " << Sig(study.options.max_step) << " s\n"
    << "- wall time " << Sig(r.wall_ms, 4) << " ms\n";
  if (!r.notes.empty()) {
    m << "\n## Notes\n\n";
    for (const auto& n : r.notes) m << "- " << n << "\n";
  }
  m << "\n## Fit\n\n";
  if (figure_note.empty()) {
    m << "Measured (grey) and simulated (colour) velocities on the "
      << (r.fit_on_validation ? "validation" : "estimation")
      << " data, and the residuals, against the time from each log's first command:\n\n![fit](fit.svg)\n";
  } else {
    m << figure_note << "\n";
  }
  const ResidualAnalysis& a = r.residual_analysis;
  m << "\n## Residual analysis\n\n";
  if (!a.computed) {
    m << a.verdict << ".\n";
  } else {
    m << "Residuals e = measured - simulated on the " << (r.fit_on_validation ? "validation" : "estimation")
      << " data (" << a.samples << " samples, lags up to " << a.max_lag << " samples = "
      << Sig(a.max_lag * a.sample_interval, 3) << " s), as MATLAB's `resid` shows them: a right model leaves "
         "white residuals that are independent of the inputs. Bounds are 99 %.\n\n"
      << "**Verdict: " << a.verdict << ".**\n\n"
      << "| correlation | test | value | 99 % limit | lags beyond the bound | result |\n|---|---|---|---|---|---|\n";
    for (const CorrelationCurve& c : a.autocorrelation) {
      m << "| autocorrelation of " << c.name << " | Q = N sum r(k)^2, k = 1.." << a.max_lag << " | " << Sig(c.statistic, 4)
        << " | " << Sig(c.limit, 4) << " (chi^2) | " << c.outside << " | " << (c.pass ? "white" : "**not white**")
        << " |\n";
    }
    for (const auto& row : a.cross) {
      for (const CorrelationCurve& c : row) {
        m << "| " << c.name << " | lags beyond +-" << Sig(c.bound, 3) << " | " << c.outside << " | "
          << Sig(c.limit, 2) << " | " << c.outside << " | " << (c.pass ? "independent" : "**correlated**") << " |\n";
        m << "| " << c.name << " | joint: S = N r^T T^+ r, " << c.joint_dof << " dof | " << Sig(c.joint_statistic, 4)
          << " | " << Sig(c.joint_limit, 4) << " (chi^2, 1 % over the 4 pairs) | — | " << (c.joint_pass ? "independent" : "**correlated**")
          << " |\n";
      }
    }
    if (figure_note.empty()) m << "\n![residual correlations](resid.svg)\n";
  }
  return m.str();
}

std::vector<std::string> IdentifyOutputFiles() {
  return {"config.yaml", "identified.yaml", "report.md", "summary.json",
          "fit.svg",     "fit.png",         "resid.svg", "resid.png"};
}

std::vector<std::string> WriteIdentify(OutputDirectory& out, const IdentifyResult& identify) {
  const IdentifyStudy& study = identify.study;
  const std::vector<PlatformLog>& logs = identify.logs;
  const IdentificationResult& result = identify.identification;
  std::vector<std::string> notes;
  const std::string& directory = out.path();
  // One set: written into the staging area, moved into place together.
  OutputDirectory::Transaction run = out.Begin();
  std::string figure_note;
  if (!study.plots) {
    figure_note = "(figure disabled: `plots: false`)";
  } else if (!GnuplotAvailable()) {
    figure_note = "(figure skipped: gnuplot was not found on PATH)";
    notes.push_back("gnuplot not found: fit.svg / fit.png not written");
  } else {
    try {
      DrawFigure(FitFigure(run.StagedPath("fit"), logs, result));
      if (result.residual_analysis.computed) {
        DrawFigure(ResidualFigure(run.StagedPath("resid"), result.residual_analysis));
      }
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      figure_note = "(figure failed: gnuplot reported an error)";
      notes.push_back(std::string("fit figure not written: ") + e.what());
    }
  }
  // Log paths in config.yaml are relative to the final directory.
  run.Write("config.yaml", IdentifyStudyYaml(study, directory));
  run.Write("identified.yaml", IdentifiedYaml(study, result));
  run.Write("report.md", IdentifyReport(study, result, figure_note, logs));
  run.Write("summary.json", IdentifySummaryJson(study, result, 2, logs));
  ThrowIfCancelled();
  run.Commit();
  return notes;
}

}  // namespace cleggtune
