// Private: integrates the platform states [x, y, psi, u, omega] over one
// sample interval with a held input. The only place SUNDIALS is called
// (src/sim/plant_integrator.cc); no SUNDIALS type leaks out of it.
#pragma once

#include <memory>
#include <string>

#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

class PlantIntegrator {
 public:
  static constexpr int kSize = 5;

  // Throws std::runtime_error naming the SUNDIALS call if set-up fails.
  PlantIntegrator(const MobileManipulator& model, const IntegratorOptions& options, double t0,
                  const double* z0);
  ~PlantIntegrator();
  PlantIntegrator(const PlantIntegrator&) = delete;
  PlantIntegrator& operator=(const PlantIntegrator&) = delete;

  // Integrates z from t0 to t1 (the input is held at U) as a fresh initial-value
  // problem: the input jumps at every sample, so each interval restarts the
  // method. Returns false with a message (naming the SUNDIALS call and its
  // flag) on failure; z is then unspecified.
  bool Advance(double t0, double t1, const Input& U, double* z, std::string* error);

  IntegratorStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cleggtune
