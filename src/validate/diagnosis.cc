// The diagnosis of validate/diagnosis.h: refit the platform from the
// closed-loop recording, compare each parameter with the model (z > 3).
#include "cleggtune/validate/diagnosis.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/number_format.h"

namespace cleggtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Num(double v) { return Significant(v, 4); }

// z of the rule (header): NaN when a std is NaN.
double ZScore(double refit, double refit_std, double model, double model_std) {
  const double diff = std::abs(refit - model);
  const double s = std::sqrt(model_std * model_std + refit_std * refit_std);
  if (std::isnan(s)) return kNaN;
  if (s == 0.0) return diff == 0.0 ? 0.0 : kInf;
  return diff / s;
}

void Finish(ParameterCheck* c, bool one_sided_up) {
  if (!c->tested) {
    c->z = kNaN;
    c->moved = false;
    return;
  }
  c->z = ZScore(c->refit, c->refit_std, c->model, c->model_std);
  if (std::isnan(c->z)) {
    c->tested = false;
    if (c->note.empty()) c->note = "not determined by the recording";
    c->moved = false;
    return;
  }
  c->moved = c->z > kMovedZ && (!one_sided_up || c->refit > c->model);
}

void CheckModel(const ValidatedModel& m) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(m.B[static_cast<std::size_t>(i)]))
      throw std::invalid_argument(std::string("DiagnoseModel: the model's ") + kParameterNames[i] +
                                  " is not finite");
    if (m.has_covariance) {
      const double v = m.covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)];
      if (!std::isfinite(v) || v < 0.0)
        throw std::invalid_argument(std::string("DiagnoseModel: the model's variance of ") + kParameterNames[i] +
                                    " must be finite and >= 0, got " + ShortestRoundTrip(v));
    }
  }
  if (!std::isfinite(m.input_delay) || m.input_delay < 0.0)
    throw std::invalid_argument("DiagnoseModel: the model's input_delay must be finite and >= 0, got " +
                                ShortestRoundTrip(m.input_delay));
  if (!std::isfinite(m.input_delay_std) || m.input_delay_std < 0.0)
    throw std::invalid_argument("DiagnoseModel: the model's input_delay_std must be finite and >= 0, got " +
                                ShortestRoundTrip(m.input_delay_std));
  for (double s : m.residual_std)
    if (!std::isnan(s) && (!std::isfinite(s) || s < 0.0))
      throw std::invalid_argument("DiagnoseModel: the model's residual_std must be >= 0 or NaN (absent), got " +
                                  ShortestRoundTrip(s));
}

// Why the recording cannot be diagnosed ("" when it can).
std::string TooShort(const std::vector<PlatformLog>& logs, const IdentificationOptions& options) {
  std::size_t estimation = 0;
  for (const PlatformLog& log : logs) {
    if (log.command.size() == 0)
      return "the recording " + log.source + " has no commands (the commands the controller sent are needed)";
    if (log.size() == 0) return "the recording " + log.source + " has no velocity measurements";
    estimation += static_cast<std::size_t>(
        std::floor(static_cast<double>(log.size()) * (1.0 - options.validation_fraction)));
  }
  if (estimation < kMinDiagnosisSamples) {
    double seconds = 0.0;
    for (const PlatformLog& log : logs) seconds += log.t.empty() ? 0.0 : log.t.back() - log.t.front();
    return "the recording is too short: " + std::to_string(estimation) +
           " measurements to fit on (" + Fixed(seconds, 2) + " s, " +
           std::to_string(static_cast<int>(std::lround(100.0 * (1.0 - options.validation_fraction)))) +
           " % of them; the rest validates), at least " + std::to_string(kMinDiagnosisSamples) + " needed";
  }
  return "";
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " and " : ", ";
    out += names[i];
  }
  return out;
}

std::string Describe(const ParameterCheck& c) {
  const std::string unit = c.name == "input_delay" ? " s"
                           : c.name == "noise_u"   ? " m/s"
                           : c.name == "noise_omega" ? " rad/s"
                                                     : "";
  return c.name + " " + Num(c.refit) + unit + " (model " + Num(c.model) + unit + ", z = " +
         (std::isinf(c.z) ? std::string("inf") : Fixed(c.z, 1)) + ")";
}

}  // namespace

Diagnosis DiagnoseModel(const std::vector<PlatformLog>& logs, const ValidatedModel& model,
                        const IdentificationOptions& options, MetricsOutcome metrics) {
  if (logs.empty()) throw std::invalid_argument("DiagnoseModel: no recording");
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("DiagnoseModel: " + error);
  CheckModel(model);

  Diagnosis d;
  d.next_step = "none";
  d.why_not = TooShort(logs, options);
  if (!d.why_not.empty()) {
    d.summary = "No diagnosis: " + d.why_not + ".";
    return d;
  }
  try {
    d.refit = IdentifyPlatform(logs, options);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::invalid_argument& e) {
    d.why_not = std::string("the re-identification cannot run on this recording: ") + e.what();
  } catch (const IdentificationError& e) {
    d.why_not = std::string("the re-identification failed: ") + e.what();
  }
  if (!d.why_not.empty()) {
    d.summary = "No diagnosis: " + d.why_not + ".";
    return d;
  }
  d.ran = true;
  const IdentificationResult& r = d.refit;

  for (std::size_t i = 0; i < 6; ++i) {
    ParameterCheck c;
    c.name = kParameterNames[i];
    c.model = model.B[i];
    c.model_std = model.has_covariance ? std::sqrt(model.covariance[i][i]) : 0.0;
    c.refit = r.B[i];
    c.refit_std = r.std_error[i];
    c.refit_ci95 = r.ci95[i];
    if (r.fixed[i]) {
      c.tested = false;
      c.note = "held fixed by the identification options";
    } else if (!r.identifiable[i]) {
      c.tested = false;
      c.note = "not identifiable from the recording";
    }
    Finish(&c, false);
    d.checks.push_back(std::move(c));
  }
  {
    ParameterCheck c;
    c.name = "input_delay";
    c.model = model.input_delay;
    c.model_std = model.input_delay_std;
    c.refit = r.input_delay.value;
    c.refit_std = r.input_delay.std_error;
    c.refit_ci95 = r.input_delay.ci95;
    if (!r.input_delay.estimated) {
      c.tested = false;
      c.note = "held fixed by the identification options (estimate it to test it)";
    }
    Finish(&c, false);
    d.checks.push_back(std::move(c));
  }
  std::size_t residuals = 0;
  for (const LogFit& log : r.logs) residuals += log.estimation_samples;
  const double dof = static_cast<double>(residuals) - static_cast<double>(r.free_parameters);
  for (std::size_t j = 0; j < 2; ++j) {
    ParameterCheck c;
    c.name = j == 0 ? "noise_u" : "noise_omega";
    c.model = model.residual_std[j];
    c.model_std = 0.0;
    c.refit = r.residual_std[j];
    c.refit_std = dof > 0.0 ? c.refit / std::sqrt(2.0 * dof) : kNaN;
    c.refit_ci95 = {c.refit - 1.96 * c.refit_std, c.refit + 1.96 * c.refit_std};
    if (std::isnan(c.model)) {
      c.tested = false;
      c.note = "the model reports no measurement noise";
    }
    Finish(&c, true);
    d.checks.push_back(std::move(c));
  }

  std::vector<std::string> model_moved, noise_moved, descriptions, untested;
  for (const ParameterCheck& c : d.checks) {
    if (!c.tested) untested.push_back(c.name + " (" + c.note + ")");
    if (!c.moved) continue;
    d.moved.push_back(c.name);
    (c.name.rfind("noise", 0) == 0 ? noise_moved : model_moved).push_back(c.name);
    descriptions.push_back(Describe(c));
  }

  std::string s;
  if (!model_moved.empty()) {
    d.next_step = "re-identify";
    s = "The recording contradicts the model: " + Join(descriptions) + " moved beyond z > 3; re-identify the " +
        "platform (the model's " + Join(model_moved) + " no longer describe it) and retune on the new model.";
  } else if (!noise_moved.empty()) {
    d.next_step = "widen the robust spread";
    s = "B and the input delay hold, but the recording is noisier than the model says: " + Join(descriptions) +
        "; widen the robust spread (the noise the band is drawn with).";
  } else {
    switch (metrics) {
      case MetricsOutcome::kOutsideWorse:
        d.next_step = "retune";
        s = "Nothing moved (every z <= 3): the model holds, the metrics are worse than its band; retune.";
        break;
      case MetricsOutcome::kOutsideBetter:
        d.next_step = "widen the robust spread";
        s = "Nothing moved (every z <= 3): the model holds within its intervals, but the metrics leave the band; "
            "widen the robust spread.";
        break;
      case MetricsOutcome::kInsideBand:
      case MetricsOutcome::kUnknown:
        d.next_step = "none";
        s = "Nothing moved: the recording agrees with the model's B, input delay and noise (every z <= 3).";
        break;
    }
  }
  if (!untested.empty()) s += " Not tested: " + Join(untested) + ".";
  if (r.residual_analysis.computed && (!r.residual_analysis.white || !r.residual_analysis.independent_joint))
    s += " The refit's residuals are not white or not independent of the commands, so its stds are "
         "optimistic (a coloured noise or a disturbance the controller reacted to).";
  if (!r.usable && !r.unusable_reasons.empty())
    s += " The refit itself fails identify's acceptance (" + r.unusable_reasons.front() + ").";
  d.summary = s;
  return d;
}

}  // namespace cleggtune
