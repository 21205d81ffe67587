// Private: the one place where Ceres is called (output_error_fit.cc). The
// public interface is IdentifyPlatform (cleggtune/ident/identification.h).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune::internal {

struct OutputErrorSetup {
  std::vector<const PlatformLog*> logs;
  std::vector<std::size_t> counts;  // estimation samples (a prefix) per log
  InputHold hold = InputHold::kZeroOrderHold;
  double max_step = 0.0025;

  std::array<double, 6> B{};                  // start (fixed entries are kept)
  std::vector<std::array<double, 2>> x0;      // start of [u(t_0), omega(t_0)] per log
  bool estimate_x0 = true;
  std::array<bool, 6> fixed{};
  std::array<double, 6> lower{}, upper{};

  std::array<double, 2> weights{1.0, 1.0};     // w_u, w_omega
  LossType loss = LossType::kNone;
  std::array<double, 2> loss_scale{1.0, 1.0};  // c_u, c_omega (output units)

  int max_iterations = 100;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  std::function<void(int iteration, double cost)> progress;
};

struct OutputErrorSolution {
  std::array<double, 6> B{};
  std::vector<std::array<double, 2>> x0;
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  std::string termination;  // ceres::TerminationTypeToString
  std::string message;
  bool failed = false;      // ceres FAILURE / USER_FAILURE or an invalid problem
  bool converged = false;

  // At the solution: the Jacobian of the (weighted, robustified) residuals
  // with respect to the free parameters, column order `free_B` then the
  // free initial states (log by log, [u0, omega0]).
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residuals;
  std::vector<int> free_B;

  // Scale factor of the covariance, s^2 = sum psi(r)^2 / (sum psi'(r) - p),
  // over the weighted residuals r with psi(r) = rho'(r^2) r (Huber 1981,
  // §7.6): sum r^2 / (m - p) without a loss. Outliers then do not inflate
  // the intervals of a robust fit.
  double residual_variance = 0.0;

  // ceres::Covariance of the free B (unscaled (J^T J)^-1, or its
  // pseudo-inverse when `covariance_pseudo_inverse`), 6x6 with zeros for
  // fixed entries.
  bool covariance_ok = false;
  bool covariance_pseudo_inverse = false;
  std::string covariance_message;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

// Solves the output-error problem of identification.h for fixed weights and
// loss scales; never throws for numerical outcomes (see `failed`).
OutputErrorSolution SolveOutputError(const OutputErrorSetup& setup, bool compute_covariance);

// The weighted, robustified residuals of `setup` at (B, x0), in the order
// of SolveOutputError's residuals and Jacobian rows (log by log, u then
// omega at each estimation sample); NaN after a blow-up of the simulation.
Eigen::VectorXd OutputErrorResiduals(const OutputErrorSetup& setup, const std::array<double, 6>& B,
                                     const std::vector<std::array<double, 2>>& x0);

}  // namespace cleggtune::internal
