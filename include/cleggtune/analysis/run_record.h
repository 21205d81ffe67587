// One closed-loop run as the analyses report it: its ending and metrics,
// without the log (a sweep or a Monte-Carlo keeps hundreds of them).
#pragma once

#include <string>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

struct RunRecord {
  std::string platform;    // dynamic | kinematic | compensated
  std::string controller;  // the controller's name
  RunStatus status = RunStatus::kOk;
  std::string message;
  double stop_time = 0.0;  // s
  Metrics metrics;
  long damped_samples = 0;
  double wall_ms = 0.0;
};

RunRecord ToRecord(const std::string& platform, const RunResult& result);

}  // namespace cleggtune
