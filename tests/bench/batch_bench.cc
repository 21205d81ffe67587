// Batched lockstep runs against standalone runs and against a hand-written
// fixed-step RK4 yardstick, on the default 40-s scenario (SMC+Clegg, SPEC §4's
// check gains, which settle).
//
// The plant samples are B_i (1 + 0.1 N(0, 1)), seed 1: what a robust tuner
// with 10 % uncertainty draws. Every benchmark reports `per_member`, the wall
// time per plant sample (per 40-s run):
//   BM_Batched/method/S       one BatchedClosedLoop::Run of S members;
//   BM_Standalone/method/S    the same S members as S ClosedLoop::Run calls;
//   BM_Rk4Yardstick           the single run's loop with the platform
//                             integrated by classical RK4, 4 substeps per
//                             sample (a yardstick only, not shipped);
//   BM_StandaloneVsRk4        one warm standalone ClosedLoop::Run (erk) and
//                             one yardstick run alternately, each timed by
//                             the thread's CPU clock: `ratio` is the
//                             standalone's CPU time over the yardstick's,
//                             measured in ONE benchmark run (the load hits
//                             both alike). Issue target: ratio <= 1.5.
// Issue targets: BM_Batched at S = 16 costs at most 4 single runs (its total
// time <= 4 x BM_Standalone's per_member) and its per_member is at most
// BM_Rk4Yardstick's.
//
// And the robust tuner's unit of work, on the shipped studies' integrator
// (erk, rtol 1e-8, atol 1e-10) with the max_error <= 0.2 bound watched:
//   BM_RobustCandidate/S      one RobustClosedLoopProblem evaluation (S samples
//                             in one batched run, the statistic watched per sample);
//   BM_NominalCandidates/S    the same S plants as S ClosedLoopProblem evaluations.
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/tuning/robust.h"

namespace cleggtune {
namespace {

ControllerConfig CheckGainsClegg() {
  ControllerConfig c;
  c.name = "SMC+Clegg";
  c.type = "smc_clegg";
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = 0.5;
  return c;
}

Scenario MakeScenario(IntegratorMethod method, double rtol) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = rtol;
  sc.simulation.integrator.atol = rtol * 1e-2;
  return sc;
}

std::vector<PlatformB> PlantSamples(const Scenario& sc, int S) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<PlatformB> out;
  for (int m = 0; m < S; ++m) {
    PlatformB B = sc.plant.B;
    for (double& b : B) b *= 1.0 + 0.1 * normal(rng);
    out.push_back(B);
  }
  return out;
}

void SetPerMember(benchmark::State& state, int members) {
  state.counters["per_member"] = benchmark::Counter(
      members, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Batched(benchmark::State& state) {
  const auto method = static_cast<IntegratorMethod>(state.range(0));
  const int S = static_cast<int>(state.range(1));
  const Scenario sc = MakeScenario(method, 1e-6);
  const BatchedClosedLoop batch(sc, PlantSamples(sc, S));
  const ControllerConfig c = CheckGainsClegg();
  BatchRunResult r;
  for (auto _ : state) {
    r = batch.Run(c);
    const double iae = r.members[0].metrics[Metric::kIAE];
    benchmark::DoNotOptimize(iae);
  }
  int ok = 0;
  for (const RunResult& m : r.members) ok += m.status == RunStatus::kOk ? 1 : 0;
  SetPerMember(state, S);
  state.counters["ok"] = ok;
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.SetLabel(ToString(method));
}

void BM_Standalone(benchmark::State& state) {
  const auto method = static_cast<IntegratorMethod>(state.range(0));
  const int S = static_cast<int>(state.range(1));
  const Scenario sc = MakeScenario(method, 1e-6);
  const BatchedClosedLoop batch(sc, PlantSamples(sc, S));
  std::vector<ClosedLoop> loops;
  for (int m = 0; m < S; ++m) loops.emplace_back(batch.MemberScenario(m));
  const ControllerConfig c = CheckGainsClegg();
  long steps = 0;
  for (auto _ : state) {
    steps = 0;
    for (const ClosedLoop& loop : loops) {
      const RunResult r = loop.Run(c);
      const double iae = r.metrics[Metric::kIAE];
      benchmark::DoNotOptimize(iae);
      steps += r.integrator.steps;
    }
  }
  SetPerMember(state, S);
  state.counters["steps_per_member"] = static_cast<double>(steps) / S;
  state.SetLabel(ToString(method));
}

// The single run's loop (ClosedLoopRun::Step) with the plant integrator replaced by
// classical RK4 on the platform states, h = Ts / 4, and the arm exact.
double Rk4Run(const ClosedLoop& loop, const ControllerConfig& config) {
  const Scenario& sc = loop.scenario();
  const double Ts = sc.simulation.sample_time;
  const long n = sc.simulation.NumSamples();
  const std::unique_ptr<Controller> law = MakeController(config, Ts);
  const Controller& controller = *law;
  ControllerState cs = controller.MakeState();
  MetricsAccumulator metrics(Ts);
  State q = sc.initial_state;
  const MobileManipulator& model = loop.model();
  constexpr int kSubsteps = 4;
  const double h = Ts / kSubsteps;
  using Platform = Eigen::Matrix<double, 5, 1>;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const ReferenceSample ref = loop.reference().At(t);
    TaskVector hpos;
    TaskJacobian J;
    EndEffectorKinematics<double>(sc.plant, q, &hpos, &J);
    const TaskVector e = ref.position - hpos;
    const ControlOutput out = controller.Step(cs, e, ref.velocity, J);
    metrics.Add(e, out.U, out.U_D, out.resets);
    if (!(e.norm() <= sc.simulation.divergence_error)) break;
    Input U = out.U;
    for (const Disturbance& d : sc.disturbances) {
      if (t >= d.start - 1e-9 * Ts && t < d.end - 1e-9 * Ts) U += d.input;
    }
    Platform z = q.head<5>();
    for (int s = 0; s < kSubsteps; ++s) {
      const Platform k1 = model.PlatformDerivative(z.data(), U);
      const Platform z2 = z + 0.5 * h * k1;
      const Platform k2 = model.PlatformDerivative(z2.data(), U);
      const Platform z3 = z + 0.5 * h * k2;
      const Platform k3 = model.PlatformDerivative(z3.data(), U);
      const Platform z4 = z + h * k3;
      const Platform k4 = model.PlatformDerivative(z4.data(), U);
      z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    q.head<5>() = z;
    for (int i = 0; i < 3; ++i) q[kTheta1 + i] += U[2 + i] * Ts;
  }
  return metrics.metrics()[Metric::kIAE];
}

void BM_Rk4Yardstick(benchmark::State& state) {
  const ClosedLoop loop(MakeScenario(IntegratorMethod::kErk, 1e-6));
  const ControllerConfig c = CheckGainsClegg();
  double iae = 0;
  for (auto _ : state) {
    iae = Rk4Run(loop, c);
    benchmark::DoNotOptimize(iae);
  }
  // Its accuracy against the adaptive run at rtol 1e-10.
  const ClosedLoop ref(MakeScenario(IntegratorMethod::kErk, 1e-10));
  const double iae_ref = ref.Run(c).metrics[Metric::kIAE];
  state.counters["relerr_IAE"] = std::abs(iae - iae_ref) / iae_ref;
  SetPerMember(state, 1);
}

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

void BM_StandaloneVsRk4(benchmark::State& state) {
  const ClosedLoop loop(MakeScenario(IntegratorMethod::kErk, 1e-6));
  const ControllerConfig c = CheckGainsClegg();
  double standalone_ms = 0, rk4_ms = 0;
  // Warm: the first runs fill the caches and the allocator.
  benchmark::DoNotOptimize(loop.Run(c).metrics[Metric::kIAE]);
  benchmark::DoNotOptimize(Rk4Run(loop, c));
  for (auto _ : state) {
    const double t0 = ThreadCpuMs();
    const RunResult r = loop.Run(c);
    const double t1 = ThreadCpuMs();
    const double iae = Rk4Run(loop, c);
    const double t2 = ThreadCpuMs();
    benchmark::DoNotOptimize(r.metrics[Metric::kIAE]);
    benchmark::DoNotOptimize(iae);
    standalone_ms += t1 - t0;
    rk4_ms += t2 - t1;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["standalone_ms"] = standalone_ms / n;
  state.counters["rk4_ms"] = rk4_ms / n;
  state.counters["ratio"] = standalone_ms / rk4_ms;
}

// The candidate at the check gains (they settle: no early stop), under the
// study's bound on max_error.
tuning::EvaluationLimits StudyLimits() {
  tuning::EvaluationLimits limits;
  limits.max_bounds = {tuning::MaxBound{4, 0.2}};  // max_error <= 0.2
  limits.early_stop = true;
  return limits;
}

tuning::SearchSpace Lambda1Space() {
  tuning::SearchSpace space;
  space.gains = {tuning::GainRange{"lambda1", 1, 40, tuning::GainScale::kLog}};
  return space;
}

void BM_RobustCandidate(benchmark::State& state) {
  const int S = static_cast<int>(state.range(0));
  const Scenario sc = MakeScenario(IntegratorMethod::kErk, 1e-8);
  const ClosedLoop loop(sc);
  const BatchedClosedLoop batch(sc, PlantSamples(sc, S));
  const ControllerConfig c = CheckGainsClegg();
  const tuning::RobustClosedLoopProblem problem(loop, batch, tuning::RobustStatistic::kMax, 0.25, c, Lambda1Space());
  const std::vector<double> x = problem.ScaledOf(c);
  const tuning::EvaluationLimits limits = StudyLimits();
  tuning::Evaluation e;
  for (auto _ : state) {
    e = problem.EvaluateWithin(x, limits);
    benchmark::DoNotOptimize(e.metrics[0]);
  }
  SetPerMember(state, S);
  state.counters["completed"] = e.completed ? 1 : 0;
}

void BM_NominalCandidates(benchmark::State& state) {
  const int S = static_cast<int>(state.range(0));
  const Scenario sc = MakeScenario(IntegratorMethod::kErk, 1e-8);
  const BatchedClosedLoop batch(sc, PlantSamples(sc, S));
  std::vector<ClosedLoop> loops;
  for (int m = 0; m < S; ++m) loops.emplace_back(batch.MemberScenario(m));
  const ControllerConfig c = CheckGainsClegg();
  std::vector<tuning::ClosedLoopProblem> problems;
  for (const ClosedLoop& loop : loops) problems.emplace_back(loop, c, Lambda1Space());
  const std::vector<double> x = problems.front().ScaledOf(c);
  const tuning::EvaluationLimits limits = StudyLimits();
  for (auto _ : state) {
    for (const tuning::ClosedLoopProblem& p : problems) {
      const tuning::Evaluation e = p.EvaluateWithin(x, limits);
      benchmark::DoNotOptimize(e.metrics[0]);
    }
  }
  SetPerMember(state, S);
}

constexpr int kErk = static_cast<int>(IntegratorMethod::kErk);
constexpr int kAdams = static_cast<int>(IntegratorMethod::kAdams);
constexpr int kBdf = static_cast<int>(IntegratorMethod::kBdf);

BENCHMARK(BM_Batched)
    ->ArgsProduct({{kErk}, {1, 4, 16, 64}})
    ->ArgsProduct({{kAdams, kBdf}, {16}})
    ->ArgNames({"method", "S"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK(BM_Standalone)
    ->ArgsProduct({{kErk}, {1}})
    ->ArgsProduct({{kErk, kAdams, kBdf}, {16}})
    ->ArgNames({"method", "S"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK(BM_Rk4Yardstick)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StandaloneVsRk4)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RobustCandidate)->Arg(16)->ArgNames({"S"})->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_NominalCandidates)->Arg(16)->ArgNames({"S"})->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace cleggtune
