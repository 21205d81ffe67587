#include "cleggtune/model/mobile_manipulator.h"

#include <stdexcept>
#include <string>

namespace cleggtune {
namespace {

const ManipulatorParameters& Validated(const ManipulatorParameters& params) {
  std::string error;
  if (!CheckManipulatorParameters(params, &error)) throw std::invalid_argument("invalid plant: " + error);
  return params;
}

}  // namespace

MobileManipulator::MobileManipulator(const ManipulatorParameters& params)
    : params_(Validated(params)), platform_(PlatformCoefficients::Of(params_)) {}

Eigen::Matrix<double, 5, 1> MobileManipulator::PlatformDerivative(const double* z,
                                                                  const Input& U) const {
  Eigen::Matrix<double, 5, 1> d;
  cleggtune::PlatformDerivative(platform_, z, U[0], U[1], d.data());
  return d;
}

State MobileManipulator::Derivative(const State& q, const Input& U) const {
  State d;
  d.head<5>() = PlatformDerivative(q.data(), U);
  d.tail<3>() = U.tail<3>();
  return d;
}

}  // namespace cleggtune
