#include "cleggtune/control/controller.h"

#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cleggtune {

const char* ToString(ControllerType type) {
  return type == ControllerType::kSmc ? "smc" : "smc_clegg";
}

bool ParseControllerType(const std::string& name, ControllerType* type) {
  if (name == "smc") *type = ControllerType::kSmc;
  else if (name == "smc_clegg") *type = ControllerType::kSmcClegg;
  else return false;
  return true;
}

bool ControllerConfig::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(lambda1 > 0) || !std::isfinite(lambda1)) why << "lambda1 = " << lambda1 << " must be > 0; ";
  if (!(k_d >= 0) || !std::isfinite(k_d)) why << "kD = " << k_d << " must be >= 0; ";
  if (!(delta > 0) || !std::isfinite(delta)) why << "delta = " << delta << " must be > 0; ";
  if (!(k_cl >= 0 && k_cl <= 1)) why << "K_Cl = " << k_cl << " must be in [0, 1]; ";
  if (reset_filter_window < 1) why << "reset_filter_window = " << reset_filter_window << " must be >= 1; ";
  if (!(sigma_min >= 0)) why << "sigma_min = " << sigma_min << " must be >= 0; ";
  if (!(damping > 0)) why << "damping = " << damping << " must be > 0; ";
  const std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = "controller '" + name + "': " + s.substr(0, s.size() - 2);
  return false;
}

SlidingModeController::SlidingModeController(const ControllerConfig& config, double sample_time)
    : config_(config), sample_time_(sample_time), k_cl_(config.EffectiveKcl()) {
  std::string error;
  if (!config_.IsValid(&error)) throw std::invalid_argument(error);
  if (!(sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
}

ControllerState SlidingModeController::MakeState() const {
  return ControllerState(config_.reset_filter_window, sample_time_);
}

ControlOutput SlidingModeController::Step(ControllerState& st, const TaskVector& e,
                                          const TaskVector& hd_dot, const TaskJacobian& J) const {
  ControlOutput out;
  // The reset integral advances for both laws (its resets are reported only
  // for SMC+Clegg); with K_Cl = 0 its weight is exactly zero, so SMC+Clegg
  // with K_Cl = 0 reproduces SMC bit for bit.
  const unsigned fired = st.reset_integral.Step(e);
  if (config_.type == ControllerType::kSmcClegg) out.resets = std::popcount(fired);

  // eq. 27 (weights as in the paper's text, SPEC §2):
  //   s_Cl = e + lambda1 ((1 - K_Cl) I_all + K_Cl I_reset);  K_Cl = 0 gives eq. 13.
  const double l1 = config_.lambda1;
  out.s = e + l1 * ((1.0 - k_cl_) * st.integral_all + k_cl_ * st.reset_integral.value());

  const Pseudoinverse pinv = ComputePseudoinverse(J, config_.sigma_min, config_.damping);
  out.damped = pinv.damped;
  out.sigma_min = pinv.sigma_min;
  if (pinv.damped) ++st.damped_samples;

  // eq. 18 (typo fixed: hd_dot) and eq. 22.
  out.U_C = pinv.matrix * (hd_dot + l1 * e);
  out.U_D = pinv.matrix * (config_.k_d * out.s / (out.s.norm() + config_.delta));
  out.U = out.U_C + out.U_D;

  // I_all_{k+1} = I_all_k + Ts e_k.
  st.integral_all += sample_time_ * e;
  return out;
}

}  // namespace cleggtune
