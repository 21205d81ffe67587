// Identification of the platform parameters B1..B6 (eq. 9) from one or more
// logs: equation-error start, output-error refinement (Ceres), uncertainty,
// identifiability and validation (SPEC §6).
//
// The output-error fit minimises, over B and (by default) each log's initial
// velocities x0 = [u(t_0), omega(t_0)],
//
//   1/2 sum_logs sum_k sum_{y in u, omega} w_y^2 rho_y( (yhat_k - y_k)^2 )
//
// over the estimation part of each log, where yhat is the RK4 simulation of
// eq. 9 from the logged inputs (platform_simulation.h), rho the robust loss
// (identity, Huber or Cauchy with scale c_y, in the output's units) and w_y a
// per-output weight. With automatic weights (default), a first pass weighs
// by 1/std(y); later passes weigh by 1/sigma_y, sigma_y the robust (MAD)
// scale of the previous pass's residuals, until sigma_y settles (5 %, at
// most 4 passes), so that the covariance holds for outputs with different
// noise levels. An automatic loss scale is c_y = k sigma_y likewise.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/ident/equation_error.h"
#include "cleggtune/ident/platform_log.h"
#include "cleggtune/ident/residual_analysis.h"

namespace cleggtune {

inline constexpr const char* kParameterNames[6] = {"B1", "B2", "B3", "B4", "B5", "B6"};
// Index 0..5 of "B1".."B6", or -1.
int ParameterIndex(const std::string& name);

enum class LossType { kNone, kHuber, kCauchy };

template <>
struct EnumTable<LossType> {
  static constexpr EnumEntry<LossType> kEntries[] = {
      {LossType::kNone, "none", "least squares"},
      {LossType::kHuber, "huber", "Huber: quadratic up to the loss scale, linear beyond"},
      {LossType::kCauchy, "cauchy", "Cauchy: c^2 log(1 + r^2 / c^2), outliers weigh ever less"},
  };
};

struct IdentificationOptions {
  // Start: the equation-error estimate, or given values.
  bool initial_from_equation_error = true;
  std::array<double, 6> initial{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  SavitzkyGolayOptions derivative;

  LossType loss = LossType::kNone;
  // Loss scale c (m/s and rad/s). Absent: auto, c_y = k sigma_y with the
  // classic 95 %-efficiency constants k = 1.345 (Huber), 2.385 (Cauchy).
  std::optional<double> loss_scale;
  // Per-output residual weights [w_u, w_omega]; absent: auto (see above).
  std::optional<std::array<double, 2>> weights;

  double validation_fraction = 0.3;  // the last part (in time) of each log
  InputHold input_hold = InputHold::kZeroOrderHold;
  bool estimate_initial_state = true;  // false: x0 = the first measured sample
  double max_step = 0.0025;            // s, RK4 step bound of the simulation

  // Bounds (default: B1, B2, B4, B6 >= 1e-6, i.e. > 0; B3, B5 free) and fixed
  // parameters (held at fixed_value, in the equation-error start too).
  std::array<double, 6> lower{1e-6, 1e-6, -1e300, 1e-6, -1e300, 1e-6};
  std::array<double, 6> upper{1e300, 1e300, 1e300, 1e300, 1e300, 1e300};
  std::array<bool, 6> fixed{};
  std::array<double, 6> fixed_value{};  // used where fixed[i]

  int max_iterations = 100;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  // Identifiability: with the Jacobian's columns scaled to unit norm, a
  // singular value below max(sv) / max_condition marks a direction the data
  // do not determine; parameters that take part in it are not identifiable.
  double max_condition = 1e8;

  // Acceptance: a fit below this (validation fit %, each output), or one
  // where more than half of the free B are not identifiable, is reported
  // as not usable (the model must not be used as a plant).
  double min_fit_percent = 50.0;
  // Lags of the residual analysis (MATLAB resid's default: 25).
  int residual_max_lag = 25;
  // Acceptance: residuals correlated with the inputs (the residual
  // analysis' cross-correlation test fails) make the model not usable
  // unless this is set (then the model is usable with a note).
  bool accept_correlated_residuals = false;

  // Input delay d (s): the command stamped t_c acts on the platform from
  // t_c + d. Estimated jointly with B (default) within the bounds, or held
  // at `input_delay`. Estimation: a profile of the cost over a grid of d
  // (B and x0 refitted at each point, warm-started), then Brent's method on
  // the profile in the two grid intervals around the best point (each
  // evaluation a refit of B), see docs/identification.md.
  bool estimate_input_delay = true;
  double input_delay = 0.0;                            // s, used when not estimated
  std::array<double, 2> input_delay_bounds{0.0, 0.5};  // s, [min, max] of the estimate
  // Grid step of the profile (s); 0: auto, the median measurement interval,
  // widened so that the grid has at most 101 points.
  double input_delay_step = 0.0;

  bool IsValid(std::string* error) const;
};

// One line per solver iteration and stage, for a progress display.
struct IdentificationProgress {
  std::string stage;  // "output error (pass 1/2)" ...
  int iteration = 0;
  double cost = 0.0;
};
using IdentificationCallback = std::function<void(const IdentificationProgress&)>;

struct LogFit {
  std::string source;
  std::size_t samples = 0, estimation_samples = 0;
  double split_time = 0.0;  // validation starts here
  std::array<double, 2> x0{};  // initial [u, omega] used
  // Free-run simulation over the whole log with the estimate.
  std::vector<double> u_sim, omega_sim;
  double fit_u = 0.0, fit_omega = 0.0;  // % on this log's validation part
};

struct IdentificationResult {
  std::array<double, 6> B{};
  std::array<double, 6> std_error{};                 // NaN where not identifiable
  std::array<std::array<double, 2>, 6> ci95{};        // NaN where not identifiable
  std::array<bool, 6> identifiable{};
  std::array<bool, 6> fixed{};
  std::array<bool, 6> at_bound{};
  std::array<std::array<double, 6>, 6> correlation{};  // NaN rows/cols where unknown
  // The covariance of B (SI units squared): residual_variance times the
  // fit's (Gauss-Newton) covariance, for the estimated parameters; the rows
  // and columns of fixed parameters (known exactly) and of parameters that
  // are not identifiable (no information: their values are arbitrary) are
  // zero. Meaningful only when covariance_ok.
  std::array<std::array<double, 6>, 6> covariance{};
  bool covariance_ok = false;
  std::string covariance_message;
  std::vector<std::string> not_identifiable;  // names, e.g. {"B3", "B5"}
  std::vector<double> singular_values;        // of the column-scaled Jacobian
  double condition_number = 0.0;

  std::array<double, 6> start{};  // where the output-error fit started
  bool start_from_equation_error = true;
  EquationErrorResult equation_error;  // always computed (reported as the start)

  double initial_cost = 0.0, final_cost = 0.0;  // Ceres cost of the last pass
  int iterations = 0;                           // all passes together
  int passes = 0;
  std::string termination;  // Ceres: CONVERGENCE, NO_CONVERGENCE, ...
  std::string message;      // Ceres' message
  bool converged = false;
  std::array<double, 2> weights{};      // w_u, w_omega of the last pass
  std::array<double, 2> noise_sigma{};  // estimated noise std of u, omega (robust)
  std::array<double, 2> loss_scale{};   // c_u, c_omega used (0 without a loss)
  double residual_variance = 0.0;       // sigma^2 factor of the covariance
  std::size_t residuals = 0, free_parameters = 0;

  double fit_u = 0.0, fit_omega = 0.0;  // % on the validation data of all logs
  bool fit_on_validation = true;        // false when validation_fraction = 0
  std::vector<LogFit> logs;
  double wall_ms = 0.0;
  std::vector<std::string> notes;  // warnings for the report and stderr

  // Whiteness of the residuals and their independence of the inputs, on
  // the data the fit is measured on.
  ResidualAnalysis residual_analysis;
  // The input delay d (s) the model was fitted with: estimated (with its
  // standard error, 95 % interval and correlations with B1..B6) or fixed.
  struct InputDelay {
    bool estimated = false;
    double value = 0.0;
    double std_error = 0.0;           // NaN when not determined; 0 when fixed
    std::array<double, 2> ci95{};     // estimate +- 1.96 std (NaN when not determined)
    bool at_bound = false;            // the estimate is on a bound of input_delay_bounds
    std::array<double, 6> correlation{};  // with B1..B6 (NaN where unknown)
    // cov(d, Bi) and var(d), SI units: the 7th row / column of the joint
    // covariance of (B1..B6, d); zero where unknown.
    std::array<double, 6> covariance_B{};
    double variance = 0.0;
    bool covariance_ok = false;
    // The profile: grid points (s) and the cost at each (B refitted, first
    // pass weights), and what the refinement did.
    std::vector<double> grid, grid_cost;
    double grid_step = 0.0;
    int fits = 0;  // output-error fits of B the search took
    double search_ms = 0.0;
  } input_delay;
  // Measurement noise: the std of the u and omega residuals of the final fit
  // on the estimation data (plain, not robust; noise_sigma is the robust
  // MAD scale), m/s and rad/s.
  std::array<double, 2> residual_std{};

  // The acceptance rule (min_fit_percent, identifiability); when false,
  // `unusable_reasons` gives the figures.
  bool usable = true;
  std::vector<std::string> unusable_reasons;

  // Whether std_error, ci95, the covariance and the input delay's interval
  // mean anything: only for a usable fit. The covariance of a fit that
  // misses the data (a wrong model, a log without excitation) is scaled by
  // its residuals and centred on wrong values: its intervals can be
  // absurdly tight around numbers that are not the plant's. Every writer
  // (report.md, summary.json, identified.yaml, the CLI) says "not
  // determined" instead when this is false.
  bool IntervalsDetermined() const { return usable; }
};

// What the writers print instead of an interval that IntervalsDetermined()
// says is meaningless.
inline constexpr const char* kIntervalsNotDetermined = "not determined: the fit is not usable";

// Fit percentage 100 (1 - ||y - yhat|| / ||y - mean(y)||).
double FitPercent(const std::vector<double>& y, const std::vector<double>& yhat);

// Runs the whole identification. Throws std::invalid_argument for bad input
// (options, fewer estimation samples than free parameters, an empty log),
// IdentificationError when Ceres fails (its message is kept) and Cancelled
// when the cancellation flag is raised (polled at every solver iteration).
IdentificationResult IdentifyPlatform(const std::vector<PlatformLog>& logs,
                                      const IdentificationOptions& options,
                                      const IdentificationCallback& progress = {});

class IdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cleggtune
