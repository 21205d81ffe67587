// The platform's right-hand side and its Jacobian: d/dt [x, y, psi, u, omega]
// of the differential-drive platform (eqs. 4-6) with its velocity dynamics
// (eq. 9, Martins et al. 2008) behind the velocity references of the
// platform mode (`plant.platform`: the command itself, the `compensated`
// inner loop, or `kinematic`). The one copy of these equations: the
// single-plant and the batched integrators (sim/), the model
// (MobileManipulator::PlatformDerivative) and the identification
// (PlatformDynamics, through SimulatePlatform) all evaluate them from here.
#pragma once

#include <array>
#include <cmath>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

inline constexpr int kPlatformSize = 5;  // [x, y, psi, u, omega]

// What the right-hand side of one platform reads besides its state and the
// held command [u_c, omega_c].
struct PlatformCoefficients {
  PlatformMode mode = PlatformMode::kDynamic;
  double a = 0.0;   // m, point of interest ahead of the axle
  double kv = 0.0;  // 1/s, the `compensated` inner loop's gain
  std::array<double, 6> B{};  // eq. 9's B1..B6
  std::array<double, 6> N{};  // the `compensated` inner loop's B: nominal_B, or B
  bool nominal = false;       // N is nominal_B (not B itself)

  static PlatformCoefficients Of(const ManipulatorParameters& p);
};

// Eq. 9: [u', omega'] for the velocity references [u_r, omega_r]. Templated
// on the state's scalar (T) and the parameters' (TB) so that the
// identification differentiates it with ceres::Jet.
//   u'     =  (B3/B1) omega^2 - (B4/B1) u + u_r / B1
//   omega' = -(B5/B2) u omega - (B6/B2) omega + omega_r / B2
template <typename T, typename TB>
inline void PlatformAccelerations(const TB* B, const T& u, const T& omega, const T& u_r,
                                  const T& omega_r, T* du, T* domega) {
  *du = (B[2] * omega * omega - B[3] * u + u_r) / B[0];
  *domega = (-B[4] * u * omega - B[5] * omega + omega_r) / B[1];
}

// The `compensated` inner loop's velocity references: it cancels eq. 9's
// nonlinearity with N (the plant's own B by default, so that u' = kv (u_c -
// u) and omega' = kv (omega_c - omega); with another N the cancellation is
// imperfect).
inline void CompensatedVelocityReferences(const double* N, double kv, double u, double omega,
                                          double u_c, double omega_c, double* u_r,
                                          double* omega_r) {
  *u_r = N[0] * kv * (u_c - u) - N[2] * omega * omega + N[3] * u;
  *omega_r = N[1] * kv * (omega_c - omega) + N[4] * u * omega + N[5] * omega;
}

// d/dt [x, y, psi, u, omega] under the held command [u_c, omega_c], with c
// = cos psi and s = sin psi given (the batched integrator computes them its
// own way; PlatformDerivative below with libm). On the kinematic platform u
// and omega are the commands and their derivatives are zero.
template <PlatformMode kMode>
inline void PlatformRhs(const PlatformCoefficients& p, const double* z, double u_c,
                        double omega_c, double c, double s, double* dz) {
  const double u = kMode == PlatformMode::kKinematic ? u_c : z[3];
  const double w = kMode == PlatformMode::kKinematic ? omega_c : z[4];
  dz[0] = u * c - p.a * w * s;
  dz[1] = u * s + p.a * w * c;
  dz[2] = w;
  if constexpr (kMode == PlatformMode::kKinematic) {
    dz[3] = 0.0;
    dz[4] = 0.0;
  } else {
    double u_r = u_c, w_r = omega_c;
    if constexpr (kMode == PlatformMode::kCompensated) {
      CompensatedVelocityReferences(p.N.data(), p.kv, u, w, u_c, omega_c, &u_r, &w_r);
    }
    PlatformAccelerations<double, double>(p.B.data(), u, w, u_r, w_r, &dz[3], &dz[4]);
  }
}

// PlatformRhs for the coefficients' mode, with libm's cos psi and sin psi.
void PlatformDerivative(const PlatformCoefficients& p, const double* z, double u_c,
                        double omega_c, double* dz);

// d f / d z (5 x 5, column-major: J[5 col + row]) of PlatformRhs: the block
// of the batched BDF Jacobian.
void PlatformJacobian(const PlatformCoefficients& p, const double* z, double u_c, double omega_c,
                      double* J);

}  // namespace cleggtune
