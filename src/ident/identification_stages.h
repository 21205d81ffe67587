// Private: the stages of IdentifyPlatform (cleggtune/ident/identification.h),
// each a function of the logs, the options and the earlier stages' typed
// results, so that each can be tested on its own:
//
//   PrepareData          options and logs checked; each log's estimation /
//                        validation split; the count of free parameters
//   EquationErrorStart   the equation-error estimate (always: it is the
//                        report's baseline) and the start of the fit
//   FitOutputError       the output-error passes with their weights and loss
//                        scales (Ceres: ident/output_error_fit.cc)
//   AnalyseUncertainty   identifiability (SVD of the column-scaled Jacobian),
//                        standard errors, 95 % intervals, correlations
//   ValidateFit          free-run simulation of every whole log; fit %
//   AnalyseFitResiduals  whiteness of the residuals and their independence of
//                        the inputs, on the samples the fit is measured on
//   Accept               the acceptance rule (min_fit_percent, identifiability)
//
// Each stage's `notes` are the warnings it adds to the result, in order.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/ident/identification.h"
#include "ident/output_error_fit.h"

namespace cleggtune::internal {

struct IdentificationData {
  // Per log: source, samples, split_time and estimation_samples (the prefix
  // before the split) filled in; the rest is ValidateFit's.
  std::vector<LogFit> logs;
  std::size_t estimation_samples = 0;  // all logs together
  int free_b = 0;                      // B1..B6 that are not fixed
  std::size_t free_parameters = 0;     // free_b + 2 per log when the initial state is estimated
};

// Throws std::invalid_argument for invalid options, no logs, a bad log
// (lengths, non-finite values, time not increasing), a split that leaves a
// log fewer than 2 estimation samples, nothing to estimate, or fewer
// estimation samples than free parameters.
IdentificationData PrepareData(const std::vector<PlatformLog>& logs, const IdentificationOptions& options);

struct StartingPoint {
  EquationErrorResult equation_error;
  // The fit's start: the equation-error estimate (or options.initial), with
  // fixed parameters at their values, a non-finite entry replaced by
  // options.initial and entries outside the bounds clamped to them.
  std::array<double, 6> B{};
  bool from_equation_error = true;
  std::vector<std::string> notes;
};

StartingPoint EquationErrorStart(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                                 const IdentificationOptions& options);

struct OutputErrorFit {
  OutputErrorSolution solution;  // of the last pass
  int passes = 0;
  int iterations = 0;                   // all passes together
  std::array<double, 2> weights{};      // w_u, w_omega of the last pass
  std::array<double, 2> loss_scale{};   // c_u, c_omega of the last pass (0 without a loss)
  std::array<double, 2> noise_sigma{};  // robust (MAD) std of the final estimation residuals
  std::array<double, 2> residual_std{};  // plain std of the final estimation residuals
  // The last pass's problem (weights, loss, scales; its `logs` point into
  // the vector the fit was given).
  OutputErrorSetup setup;
  std::vector<std::string> notes;
};

// Throws IdentificationError when Ceres fails and Cancelled when the
// cancellation flag is raised.
OutputErrorFit FitOutputError(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                              const std::array<double, 6>& start, const IdentificationOptions& options,
                              const IdentificationCallback& progress = {});

// The logs with every command stamp moved by `delay` (s): command c acts
// from t_c + delay, and (delay > 0) a zero command holds from the first
// command's stamp until it arrives. `shifted` gets a copy of the logs on
// the first call; later calls rewrite only the commands.
void ShiftCommands(const std::vector<PlatformLog>& logs, double delay, std::vector<PlatformLog>* shifted);

// The profile of the input delay: at every grid point d of
// [input_delay_bounds] (step input_delay_step, or auto), B and x0 are fitted
// with the first pass's weights (warm-started from the previous point, at
// most 10 iterations: the profile locates the basin, the refinement the minimum) and the cost recorded.
struct DelayProfile {
  std::vector<double> grid, cost;
  double step = 0.0;
  std::size_t best = 0;        // index of the least cost
  std::array<double, 6> B{};   // the fit at the best grid point
  int fits = 0, iterations = 0;
};
DelayProfile ProfileInputDelay(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                               const std::array<double, 6>& start, const IdentificationOptions& options,
                               const IdentificationCallback& progress = {});

// The joint refinement of (B, d) from the best grid point: Brent's method
// on the profile cost (B and x0 refitted with the final pass's weights and
// loss at each d) over the grid intervals on either side of it, the bounds
// themselves compared when they close the bracket; then the fit at the
// chosen d with its covariance, and the Jacobian column of d (central
// difference).
struct DelayRefinement {
  double delay = 0.0;
  OutputErrorSolution solution;  // at `delay`, with the covariance of B (without d)
  Eigen::VectorXd delay_column;  // d residuals / d delay at the solution
  int fits = 0, iterations = 0;
};
DelayRefinement RefineInputDelay(const std::vector<PlatformLog>& logs, const OutputErrorFit& fit, double d0,
                                 double step, const IdentificationOptions& options,
                                 const IdentificationCallback& progress = {});

struct Uncertainty {
  std::array<bool, 6> identifiable{};
  std::array<double, 6> std_error{};
  std::array<std::array<double, 2>, 6> ci95{};
  std::array<bool, 6> at_bound{};
  std::array<std::array<double, 6>, 6> correlation{};
  // residual_variance x the fit's covariance, zero outside the estimated
  // (free and identifiable) parameters (IdentificationResult::covariance).
  std::array<std::array<double, 6>, 6> covariance{};
  std::vector<std::string> not_identifiable;
  std::vector<double> singular_values;
  double condition_number = 0.0;
  std::size_t residuals = 0, free_parameters = 0;
  bool covariance_ok = false;
  std::string covariance_message;
  double residual_variance = 0.0;
  IdentificationResult::InputDelay input_delay;  // std, interval, covariance with B (when estimated)
  std::vector<std::string> notes;
};

// With `delay_column` (the Jacobian column of an estimated input delay at
// `delay`), the covariance is that of (B, x0, d) jointly and `input_delay`
// is filled in.
Uncertainty AnalyseUncertainty(const OutputErrorFit& fit, const IdentificationOptions& options,
                               const Eigen::VectorXd* delay_column = nullptr, double delay = 0.0);

struct ValidationFit {
  std::vector<LogFit> logs;  // IdentificationData::logs with x0, the simulation and fit % added
  double fit_u = 0.0, fit_omega = 0.0;
  bool fit_on_validation = true;
  std::vector<std::string> notes;
};

// The fit % of each output over the validation parts of all logs (the whole
// logs when validation_fraction is 0), simulating from `x0[l]` with `B`.
ValidationFit ValidateFit(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                          const std::array<double, 6>& B, const std::vector<std::array<double, 2>>& x0,
                          const IdentificationOptions& options);

// e = measured - simulated on the samples of `fits` the fit is measured on.
ResidualAnalysis AnalyseFitResiduals(const std::vector<PlatformLog>& logs, const std::vector<LogFit>& fits,
                                     const IdentificationOptions& options);

struct Acceptance {
  bool usable = true;
  std::vector<std::string> reasons;  // why not, with the figures
  std::vector<std::string> notes;    // accepted with an override
};

// Not usable when a fit % is below min_fit_percent (or undefined), when
// more than half of the `free_b` free parameters are not identifiable, or
// when the residuals are correlated with the inputs (unless
// accept_correlated_residuals, which adds a note instead).
Acceptance Accept(double fit_u, double fit_omega, bool fit_on_validation, std::size_t not_identifiable, int free_b,
                  const IdentificationOptions& options, const ResidualAnalysis& residuals = {});

}  // namespace cleggtune::internal
