// Reference trajectories hd(t), hd_dot(t) for the end effector.
#pragma once

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct ReferenceSample {
  TaskVector position;  // hd (m)
  TaskVector velocity;  // hd_dot (m/s), the current edge's constant velocity
};

class InclinedSquareReference {
 public:
  InclinedSquareReference(const ReferenceOptions& options, const TaskVector& start);
  // At a corner instant the new edge applies; after the last edge it holds still.
  ReferenceSample At(double t) const;
  const TaskVector& start() const { return start_; }

 private:
  ReferenceOptions options_;
  TaskVector start_;
  TaskVector edge_velocity_[4];
};

}  // namespace cleggtune
