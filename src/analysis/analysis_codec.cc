#include "analysis/analysis_codec.h"

namespace cleggtune {

// Every catalogue entry travels: a metric added to the catalogue reaches the other ranks.
void Code(ByteCodec& c, Metrics& m) {
  for (double& v : m.values) CodeAll(c, v);
  CodeAll(c, m.samples);
}

void Code(ByteCodec& c, IntegratorStats& s) { CodeAll(c, s.steps, s.rhs_evals, s.error_test_failures); }

void Code(ByteCodec& c, RunLog& log) {
  CodeAll(c, log.t, log.hd, log.hd_dot, log.h, log.e, log.e_measured, log.s, log.dbar, log.U, log.U_D,
          log.U_applied, log.q, log.resets, log.damped);
}

void Code(ByteCodec& c, RunTail& tail) { CodeAll(c, tail.t, tail.e); }

void Code(ByteCodec& c, RunResult& r) {
  CodeAll(c, r.controller, r.status, r.message, r.stop_time, r.samples, r.metrics, r.damped_samples, r.integrator,
          r.wall_ms, r.log, r.tail);
}

void Code(ByteCodec& c, RunRecord& r) {
  CodeAll(c, r.platform, r.controller, r.status, r.message, r.stop_time, r.metrics, r.damped_samples, r.wall_ms);
}

void Code(ByteCodec& c, StabilityMode& m) {
  CodeAll(c, m.eigenvalue, m.modulus, m.frequency_hz, m.growth_per_s, m.states);
}

void Code(ByteCodec& c, StabilityResult& r) {
  CodeAll(c, r.mode, r.sample_time, r.eigenvalues, r.spectral_radius, r.radius_excluding_neutral, r.neutral_count,
          r.neutral_plant_directions, r.neutral_integral_directions, r.neutral_semisimple, r.verdict,
          r.decays_except_neutral, r.dominant, r.A);
}

}  // namespace cleggtune
