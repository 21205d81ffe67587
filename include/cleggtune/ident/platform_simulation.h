// Open-loop simulation of the platform's velocity states [u, omega] (eq. 9)
// driven by logged inputs. One routine serves the excitation generator
// (double), the output-error fit (ceres::Jet, differentiated with respect to
// B and the initial state) and the validation; it is templated on the scalar
// of the states (T) and of the parameters (TB), like PlatformDynamics.
//
// Integration: classic RK4 between consecutive breakpoints, which are the
// measurement stamps and every command stamp between them (the commands
// arrive at their own rate, so a switch can fall anywhere inside a
// measurement interval). A segment [a, b] gets n = ceil((b - a) / max_step)
// equal substeps. With the zero-order hold the input is constant on each
// segment, so the ODE is smooth there and RK4 keeps its 4th order across the
// switch instants exactly; resampling the commands onto the measurement grid
// instead would shift every switch by up to a measurement interval and bias
// B (tested). With the linear hold the input is evaluated at the stage
// times. The platform's time constants are B1/B4 ~ 0.26 s and B2/B6 ~ 0.23 s
// (paper values), so a step of a few ms gives a global relative error
// around 1e-10 (tested against the closed-form solution of the linear case
// and by step halving).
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

// Simulates measurements k = 0 .. count-1 of `log` from [u(t_0), omega(t_0)]
// = [u0, omega0] (t_0 = the first measurement) with parameters B (B[0..5] =
// B1..B6) and calls visit(k, u_k, omega_k) at every measurement stamp,
// including k = 0. The inputs are the log's commands, held from their own
// stamps (the last command at or before a time; the first one before it).
// Returns false (and stops) as soon as a state is not finite.
template <typename T, typename TB, typename Visit>
bool SimulatePlatform(const TB* B, const T& u0, const T& omega0, const PlatformLog& log,
                      std::size_t count, InputHold hold, double max_step, Visit&& visit) {
  using std::isfinite;
  if (count == 0) return true;
  const CommandSeries& cmd = log.command;
  const std::size_t nc = cmd.size();
  T u = u0;
  T omega = omega0;
  visit(std::size_t{0}, u, omega);
  // c: the command holding at the current time.
  std::size_t c = HeldCommandIndex(cmd, log.t[0]);
  // One RK4 segment [a, b] with the input of command c (and its slope).
  auto segment = [&](double a, double b) {
    const double dt = b - a;
    const int n = RungeKuttaSubsteps(dt, max_step);
    const double h = dt / n;
    double ur0 = cmd.u_ref[c], wr0 = cmd.omega_ref[c], dur = 0.0, dwr = 0.0;
    if (hold == InputHold::kLinear && c + 1 < nc && a >= cmd.t[c]) {
      const double span = cmd.t[c + 1] - cmd.t[c];
      dur = (cmd.u_ref[c + 1] - cmd.u_ref[c]) / span;
      dwr = (cmd.omega_ref[c + 1] - cmd.omega_ref[c]) / span;
      // Input at the segment start (a == t_c for a single-rate log, so this
      // is exactly u_ref[c] there).
      ur0 += dur * (a - cmd.t[c]);
      wr0 += dwr * (a - cmd.t[c]);
    }
    for (int i = 0; i < n; ++i) {
      const double s0 = i * h;  // time since a at the substep's start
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
  };
  for (std::size_t k = 0; k + 1 < count; ++k) {
    double a = log.t[k];
    const double b = log.t[k + 1];
    // Every command switch strictly inside (a, b) ends a segment.
    while (c + 1 < nc && cmd.t[c + 1] < b) {
      if (cmd.t[c + 1] > a) {
        segment(a, cmd.t[c + 1]);
        a = cmd.t[c + 1];
      }
      ++c;
    }
    segment(a, b);
    if (c + 1 < nc && cmd.t[c + 1] <= b) ++c;  // a switch exactly at b holds from b on
    if (!isfinite(u) || !isfinite(omega)) return false;
    visit(k + 1, u, omega);
  }
  return true;
}

}  // namespace cleggtune
