// SMC (paper eq. 26) and SMC+Clegg (eqs. 27-28) as one sampled-data law
// (SPEC §2). The controller is const; everything that changes during a run
// lives in ControllerState, so one controller serves many concurrent runs.
#pragma once

#include <string>

#include <Eigen/Core>

#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/control/reset_integral.h"
#include "cleggtune/model/parameters.h"

namespace cleggtune {

enum class ControllerType { kSmc, kSmcClegg };
const char* ToString(ControllerType type);
bool ParseControllerType(const std::string& name, ControllerType* type);

struct ControllerConfig {
  std::string name = "SMC";
  ControllerType type = ControllerType::kSmc;
  double lambda1 = 28.0;  // sliding-surface slope (1/s), eq. 13
  double k_d = 11.5;      // switching gain (m/s), eq. 22
  double delta = 0.8;     // boundary-layer smoothing (m), eq. 22
  double k_cl = 0.5;      // reset proportion in [0, 1] (SMC+Clegg only), eq. 27
  int reset_filter_window = 5;  // moving-average window W on the error derivative
  double sigma_min = 1e-3;      // below this singular value of J: damped least squares
  double damping = 1e-2;        // mu of the damped pseudoinverse (m)

  // The reset proportion actually used: 0 for plain SMC.
  double EffectiveKcl() const { return type == ControllerType::kSmc ? 0.0 : k_cl; }
  bool IsValid(std::string* error) const;
};

struct ControllerState {
  explicit ControllerState(int window, double sample_time)
      : reset_integral(window, sample_time) {}
  TaskVector integral_all = TaskVector::Zero();  // I_all_k = Ts sum_{j<k} e_j
  ResetIntegral reset_integral;                  // I_reset_k, filter, reset rule
  long damped_samples = 0;
};

struct ControlOutput {
  Input U;    // U_C + U_D (eq. 26 / 28)
  Input U_C;  // J+ (hd_dot + lambda1 e)
  Input U_D;  // J+ kD s / (||s|| + delta)
  TaskVector s;  // sliding surface (s or s_Cl)
  int resets = 0;  // axis resets fired at this sample
  bool damped = false;
  double sigma_min = 0.0;
};

class SlidingModeController {
 public:
  // Throws std::invalid_argument when the config is invalid or Ts <= 0.
  SlidingModeController(const ControllerConfig& config, double sample_time);

  const ControllerConfig& config() const { return config_; }
  ControllerState MakeState() const;

  // One sample k: e_k = hd(t_k) - h_ee (measured), hd_dot at t_k and J at q(t_k).
  // Forms the integrals over e_0..e_{k-1}, applies the reset rule, computes U_k
  // and then accumulates e_k for the next sample.
  ControlOutput Step(ControllerState& state, const TaskVector& e, const TaskVector& hd_dot,
                     const TaskJacobian& J) const;

 private:
  ControllerConfig config_;
  double sample_time_;
  double k_cl_;
};

}  // namespace cleggtune
