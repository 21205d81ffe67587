#include "cleggtune/model/platform_rhs.h"

#include <algorithm>

namespace cleggtune {

PlatformCoefficients PlatformCoefficients::Of(const ManipulatorParameters& p) {
  PlatformCoefficients c;
  c.mode = p.platform;
  c.a = p.a;
  c.kv = p.velocity_loop_gain;
  c.B = p.B;
  c.N = p.CompensationB();
  c.nominal = p.nominal_B.has_value();
  return c;
}

void PlatformDerivative(const PlatformCoefficients& p, const double* z, double u_c,
                        double omega_c, double* dz) {
  const double c = std::cos(z[2]), s = std::sin(z[2]);
  switch (p.mode) {
    case PlatformMode::kDynamic:
      PlatformRhs<PlatformMode::kDynamic>(p, z, u_c, omega_c, c, s, dz);
      return;
    case PlatformMode::kKinematic:
      PlatformRhs<PlatformMode::kKinematic>(p, z, u_c, omega_c, c, s, dz);
      return;
    case PlatformMode::kCompensated:
      PlatformRhs<PlatformMode::kCompensated>(p, z, u_c, omega_c, c, s, dz);
      return;
  }
}

void PlatformJacobian(const PlatformCoefficients& p, const double* z, double u_c, double omega_c,
                      double* J) {
  // f = [u c - a w s, u s + a w c, w, f_u, f_w] (eqs. 4-6, 9), c = cos psi,
  // s = sin psi; on the kinematic platform u, w are the held commands.
  std::fill(J, J + 25, 0.0);
  auto at = [J](int row, int col) -> double& { return J[5 * col + row]; };
  const double a = p.a, kv = p.kv;
  const double* B = p.B.data();
  const double* N = p.N.data();
  const double c = std::cos(z[2]), s = std::sin(z[2]);
  const bool kinematic = p.mode == PlatformMode::kKinematic;
  const double u = kinematic ? u_c : z[3];
  const double w = kinematic ? omega_c : z[4];
  at(0, 2) = -u * s - a * w * c;
  at(1, 2) = u * c - a * w * s;
  if (kinematic) return;
  at(0, 3) = c;
  at(0, 4) = -a * s;
  at(1, 3) = s;
  at(1, 4) = a * c;
  at(2, 4) = 1.0;
  if (p.mode == PlatformMode::kCompensated && !p.nominal) {
    // The inner loop cancels eq. 9 with the plant's own B: u' = kv (u_c - u),
    // w' = kv (w_c - w).
    at(3, 3) = -kv;
    at(4, 4) = -kv;
  } else if (p.mode == PlatformMode::kCompensated) {
    // With the inner loop's B = N: u' = ((B3 - N3) w^2 - (B4 - N4) u + N1 kv (u_c - u)) / B1,
    // w' = (-(B5 - N5) u w - (B6 - N6) w + N2 kv (w_c - w)) / B2.
    at(3, 3) = (-(B[3] - N[3]) - N[0] * kv) / B[0];
    at(3, 4) = 2.0 * (B[2] - N[2]) * w / B[0];
    at(4, 3) = -(B[4] - N[4]) * w / B[1];
    at(4, 4) = (-(B[4] - N[4]) * u - (B[5] - N[5]) - N[1] * kv) / B[1];
  } else {
    // u' = (B3 w^2 - B4 u + u_r) / B1,  w' = (-B5 u w - B6 w + w_r) / B2.
    at(3, 3) = -B[3] / B[0];
    at(3, 4) = 2.0 * B[2] * w / B[0];
    at(4, 3) = -B[4] * w / B[1];
    at(4, 4) = (-B[4] * u - B[5]) / B[1];
  }
}

}  // namespace cleggtune
