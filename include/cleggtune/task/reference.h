// Reference trajectories hd(t), hd_dot(t) for the end effector: the task
// the controller tracks. Eigen and the standard library only: this folder
// is part of the controller runtime a robot links.
#pragma once

#include <string>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

// The paper's inclined square (docs/model.md): starts at the initial end-effector
// position; edge 1 along +x, edge 2 along (0, cos tilt, sin tilt), then back.
struct ReferenceOptions {
  std::string type = "inclined_square";
  double side = 1.0;       // m
  double tilt_deg = 20.0;  // deg
  double edge_time = 10.0; // s per edge
  bool IsValid(std::string* error) const;
  template <typename Archive>
  void Serialize(Archive* a);
};

// The runtime's own check of `options` (no schema reader): a known type,
// side and edge_time > 0, every number finite; false with
// "reference.<key> = <value> must be ..." otherwise.
bool CheckReferenceOptions(const ReferenceOptions& options, std::string* error);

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
