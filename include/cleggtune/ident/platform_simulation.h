// Open-loop simulation of the platform's velocity states [u, omega] (eq. 9)
// driven by logged inputs. One routine serves the excitation generator
// (double), the output-error fit (ceres::Jet, differentiated with respect to
// B and the initial state) and the validation; it is templated on the scalar
// of the states (T) and of the parameters (TB), like PlatformDynamics.
//
// Integration: classic RK4 on every interval [t_k, t_{k+1}] with
// n_k = ceil((t_{k+1} - t_k) / max_step) equal substeps. The inputs are
// reconstructed as the log says (zero-order hold: constant on the interval,
// so the ODE is smooth inside it and RK4 keeps its 4th order; linear:
// evaluated at the stage times). The platform's time constants are
// B1/B4 ~ 0.26 s and B2/B6 ~ 0.23 s (paper values), so a step of a few ms
// gives a global relative error around 1e-10 (tested against the closed-form
// solution of the linear case and by step halving).
#pragma once

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "cleggtune/ident/platform_log.h"
#include "cleggtune/model/kinematics.h"

namespace cleggtune {

// Substeps for an interval of length dt (at least 1).
inline int RungeKuttaSubsteps(double dt, double max_step) {
  const double n = std::ceil(dt / max_step - 1e-9);
  return n < 1.0 ? 1 : static_cast<int>(n);
}

// Simulates samples k = 0 .. count-1 of `log` from [u(t_0), omega(t_0)] =
// [u0, omega0] with parameters B (B[0..5] = B1..B6) and calls
// visit(k, u_k, omega_k) at every sample time, including k = 0. Only the
// log's t, u_ref and omega_ref are read. Returns false (and stops) as soon
// as a state is not finite.
template <typename T, typename TB, typename Visit>
bool SimulatePlatform(const TB* B, const T& u0, const T& omega0, const PlatformLog& log,
                      std::size_t count, InputHold hold, double max_step, Visit&& visit) {
  using std::isfinite;
  if (count == 0) return true;
  T u = u0;
  T omega = omega0;
  visit(std::size_t{0}, u, omega);
  for (std::size_t k = 0; k + 1 < count; ++k) {
    const double t0 = log.t[k];
    const double dt = log.t[k + 1] - t0;
    const int n = RungeKuttaSubsteps(dt, max_step);
    const double h = dt / n;
    const double ur0 = log.u_ref[k], wr0 = log.omega_ref[k];
    // Input slope on the interval (zero for the zero-order hold).
    const double dur = hold == InputHold::kLinear ? (log.u_ref[k + 1] - ur0) / dt : 0.0;
    const double dwr = hold == InputHold::kLinear ? (log.omega_ref[k + 1] - wr0) / dt : 0.0;
    for (int i = 0; i < n; ++i) {
      const double s0 = i * h;  // time since t_k at the substep's start
      const T ur_a(ur0 + dur * s0), wr_a(wr0 + dwr * s0);
      const T ur_m(ur0 + dur * (s0 + 0.5 * h)), wr_m(wr0 + dwr * (s0 + 0.5 * h));
      const T ur_b(ur0 + dur * (s0 + h)), wr_b(wr0 + dwr * (s0 + h));
      const T half_h(0.5 * h), full_h(h), sixth_h(h / 6.0);
      const Eigen::Matrix<T, 2, 1> k1 = PlatformDynamics<T, TB>(B, u, omega, ur_a, wr_a);
      const Eigen::Matrix<T, 2, 1> k2 = PlatformDynamics<T, TB>(
          B, T(u + half_h * k1[0]), T(omega + half_h * k1[1]), ur_m, wr_m);
      const Eigen::Matrix<T, 2, 1> k3 = PlatformDynamics<T, TB>(
          B, T(u + half_h * k2[0]), T(omega + half_h * k2[1]), ur_m, wr_m);
      const Eigen::Matrix<T, 2, 1> k4 = PlatformDynamics<T, TB>(
          B, T(u + full_h * k3[0]), T(omega + full_h * k3[1]), ur_b, wr_b);
      u = u + sixth_h * (k1[0] + T(2.0) * k2[0] + T(2.0) * k3[0] + k4[0]);
      omega = omega + sixth_h * (k1[1] + T(2.0) * k2[1] + T(2.0) * k3[1] + k4[1]);
    }
    if (!isfinite(u) || !isfinite(omega)) return false;
    visit(k + 1, u, omega);
  }
  return true;
}

}  // namespace cleggtune
