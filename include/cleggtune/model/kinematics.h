// Forward kinematics and the end-effector Jacobian (paper eqs. 1-3 and 7-8,
// with the third row of eq. 8 corrected as in SPEC §1); the platform's
// eqs. 4-6 and 9 are in model/platform_rhs.h.
//
// Everything is templated on the scalar so that Ceres (ceres::Jet) and
// finite-difference tests can use the same code as the simulator.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"
#include "cleggtune/model/platform_rhs.h"

namespace cleggtune {

// Forward kinematics (eqs. 1-3) and, when J is not null, the end-effector
// Jacobian (eqs. 7-8; SPEC §1 gives the corrected third row
// [0, 0, 0, r, l3 C23]) with h_ee_dot = J [u, omega, dth1, dth2, dth3]^T.
// One function so the closed loop evaluates the trigonometry once per sample.
// q = [x, y, psi, u, omega, th1, th2, th3]; only x, y, psi and the joints are read.
template <typename T>
void EndEffectorKinematics(const ManipulatorParameters& p, const Eigen::Matrix<T, kStateSize, 1>& q,
                           Eigen::Matrix<T, 3, 1>* h, Eigen::Matrix<T, 3, 5>* J) {
  using std::cos;
  using std::sin;
  const T psi = q[kPsi];
  const T th1psi = q[kTheta1] + psi;
  const T th2 = q[kTheta2];
  const T th23 = q[kTheta2] + q[kTheta3];
  const T c_psi = cos(psi), s_psi = sin(psi);
  const T c_1psi = cos(th1psi), s_1psi = sin(th1psi);
  const T c_2 = cos(th2), s_2 = sin(th2);
  const T c_23 = cos(th23), s_23 = sin(th23);
  const T l2 = T(p.l2), l3 = T(p.l3);
  const T r = l2 * c_2 + l3 * c_23;   // horizontal reach of the arm
  const T rz = l2 * s_2 + l3 * s_23;  // vertical reach of the arm
  if (h) {
    (*h)[0] = q[kX] + T(p.b) * c_psi + c_1psi * r;
    (*h)[1] = q[kY] + T(p.b) * s_psi + s_1psi * r;
    (*h)[2] = T(p.l1 + p.lm) + rz;
  }
  if (J) {
    const T ab = T(p.a + p.b);
    Eigen::Matrix<T, 3, 5>& M = *J;
    M(0, 0) = c_psi;
    M(0, 1) = -ab * s_psi - s_1psi * r;
    M(0, 2) = -s_1psi * r;
    M(0, 3) = -c_1psi * rz;
    M(0, 4) = -l3 * c_1psi * s_23;
    M(1, 0) = s_psi;
    M(1, 1) = ab * c_psi + c_1psi * r;
    M(1, 2) = c_1psi * r;
    M(1, 3) = -s_1psi * rz;
    M(1, 4) = -l3 * s_1psi * s_23;
    M(2, 0) = T(0);
    M(2, 1) = T(0);
    M(2, 2) = T(0);
    M(2, 3) = r;
    M(2, 4) = l3 * c_23;
  }
}

// h_ee = [x_ee, y_ee, z_ee] (m), eqs. 1-3.
template <typename T>
Eigen::Matrix<T, 3, 1> ForwardKinematics(const ManipulatorParameters& p,
                                         const Eigen::Matrix<T, kStateSize, 1>& q) {
  Eigen::Matrix<T, 3, 1> h;
  EndEffectorKinematics<T>(p, q, &h, nullptr);
  return h;
}

// J (3x5), eqs. 7-8 corrected.
template <typename T>
Eigen::Matrix<T, 3, 5> EndEffectorJacobian(const ManipulatorParameters& p,
                                           const Eigen::Matrix<T, kStateSize, 1>& q) {
  Eigen::Matrix<T, 3, 5> J;
  EndEffectorKinematics<T>(p, q, nullptr, &J);
  return J;
}

// Platform dynamics (eq. 9, Martins et al. 2008) as a vector: the
// identification's form of PlatformAccelerations (model/platform_rhs.h, the
// one copy of the equation), templated on the parameters too so that
// identification can differentiate with respect to B.
template <typename T, typename TB>
Eigen::Matrix<T, 2, 1> PlatformDynamics(const TB* B, const T& u, const T& omega,
                                        const T& u_r, const T& omega_r) {
  Eigen::Matrix<T, 2, 1> d;
  PlatformAccelerations<T, TB>(B, u, omega, u_r, omega_r, &d[0], &d[1]);
  return d;
}

}  // namespace cleggtune
