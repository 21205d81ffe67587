#include "cleggtune/analysis/run_record.h"

namespace cleggtune {

RunRecord ToRecord(const std::string& platform, const RunResult& r) {
  RunRecord rec;
  rec.platform = platform;
  rec.controller = r.controller;
  rec.status = r.status;
  rec.message = r.message;
  rec.stop_time = r.stop_time;
  rec.metrics = r.metrics;
  rec.damped_samples = r.damped_samples;
  rec.wall_ms = r.wall_ms;
  return rec;
}

}  // namespace cleggtune
