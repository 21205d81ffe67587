// Cost of the control laws alone, per 40-s run (4000 samples at Ts = 0.01 s,
// fresh per-run state each iteration, so the state's allocation is counted):
// the Clegg integral against the reset element (pole 0 and the FORE / partial
// reset cases) and the super-twisting term, beside SMC+Clegg's whole Step
// (pseudoinverse included) for scale. items_per_second counts samples.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/reset_element.h"
#include "cleggtune/control/reset_integral.h"
#include "cleggtune/control/sliding_surface.h"
#include "cleggtune/control/super_twisting.h"

namespace cleggtune {
namespace {

constexpr int kSamples = 4000;
constexpr double kTs = 0.01;

// A millimetre-scale random walk: the filter changes sign often, as in the
// closed loop (SPEC §4's check gains give ~250 resets per run).
const std::vector<TaskVector>& Errors() {
  static const std::vector<TaskVector> e = [] {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal(0.0, 1e-4);
    std::vector<TaskVector> out(kSamples);
    TaskVector walk = TaskVector::Zero();
    for (auto& ek : out) {
      for (int i = 0; i < kTaskSize; ++i) walk[i] += normal(rng);
      ek = walk;
    }
    return out;
  }();
  return e;
}

void BM_ResetIntegral(benchmark::State& state) {
  const auto& e = Errors();
  for (auto _ : state) {
    ResetIntegral ri(5, kTs);
    for (const TaskVector& ek : e) benchmark::DoNotOptimize(ri.Step(ek));
    benchmark::DoNotOptimize(ri.value().data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_ResetIntegral);

// Args: pole x 1000 (1/s), gamma x 1000.
void BM_ResetElement(benchmark::State& state) {
  const ResetElement law(
      ResetElementParams{.pole = state.range(0) / 1000.0, .gamma = state.range(1) / 1000.0, .window = 5},
      kTs);
  const auto& e = Errors();
  for (auto _ : state) {
    ResetElementState st = law.MakeState();
    for (const TaskVector& ek : e) benchmark::DoNotOptimize(law.Step(st, ek));
    benchmark::DoNotOptimize(st.value.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_ResetElement)->Args({0, 0})->Args({2000, 0})->Args({2000, 500})->Args({0, -1000});

void BM_SuperTwisting(benchmark::State& state) {
  const SuperTwisting sta(SuperTwistingParams{.k1 = 1.0, .k2 = 0.5, .delta = 0.5}, kTs);
  const auto& e = Errors();
  for (auto _ : state) {
    SuperTwistingState st = sta.MakeState();
    for (const TaskVector& ek : e) {
      const TaskVector w = sta.Step(st, 100.0 * ek);  // s at the scale of lambda1 e
      benchmark::DoNotOptimize(w.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_SuperTwisting);

// SMC's discontinuous term, for comparison with super-twisting's.
void BM_BoundaryLayer(benchmark::State& state) {
  const auto& e = Errors();
  for (auto _ : state) {
    for (const TaskVector& ek : e) {
      const TaskVector u = BoundaryLayer(100.0 * ek, 1.0, 0.2);
      benchmark::DoNotOptimize(u.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_BoundaryLayer);

// Reset element + surface + super-twisting: the law-specific work of one
// sta_reset sample, without the pseudoinverse shared by every type.
void BM_ResetElementPlusSuperTwisting(benchmark::State& state) {
  const ResetElement law(ResetElementParams{.pole = 0.0, .gamma = 0.0, .window = 5}, kTs);
  const SuperTwisting sta(SuperTwistingParams{.k1 = 1.0, .k2 = 0.5, .delta = 0.5}, kTs);
  const auto& e = Errors();
  for (auto _ : state) {
    ResetElementState rs = law.MakeState();
    SuperTwistingState ss = sta.MakeState();
    TaskVector integral_all = TaskVector::Zero();
    for (const TaskVector& ek : e) {
      benchmark::DoNotOptimize(law.Step(rs, ek));
      const TaskVector w = sta.Step(ss, SlidingSurface(ek, integral_all, rs.value, 10.0, 0.5));
      benchmark::DoNotOptimize(w.data());
      integral_all += kTs * ek;
    }
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_ResetElementPlusSuperTwisting);

// SMC+Clegg's whole sample (reset integral, surface, pseudoinverse, U).
void BM_SmcCleggControllerStep(benchmark::State& state) {
  ControllerConfig cfg;
  cfg.type = "smc_clegg";
  cfg.lambda1 = 10;
  cfg.k_d = 1;
  cfg.delta = 0.2;
  const auto ctrl_ptr = MakeController(cfg, kTs);
  const Controller& ctrl = *ctrl_ptr;
  TaskJacobian J = TaskJacobian::Zero();
  J.leftCols<3>().setIdentity();
  J(0, 3) = 0.2;
  J(2, 4) = 0.25;
  const TaskVector hd_dot(0.1, 0.0, 0.0);
  const auto& e = Errors();
  for (auto _ : state) {
    ControllerState st = ctrl.MakeState();
    for (const TaskVector& ek : e) {
      const ControlOutput out = ctrl.Step(st, ek, hd_dot, J);
      benchmark::DoNotOptimize(out.U.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_SmcCleggControllerStep);

}  // namespace
}  // namespace cleggtune
