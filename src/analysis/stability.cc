#include "cleggtune/analysis/stability.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "cleggtune/common/number_format.h"
#include "cleggtune/sim/closed_loop.h"
#include "analysis/surface_equivalent.h"

namespace cleggtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The scenario of the linearisation: at rest (no disturbance, no noise), the
// tight integrator, and a few samples so that one Step integrates an interval.
Scenario RestScenario(const Scenario& scenario, const IntegratorOptions& integrator) {
  Scenario rest = scenario;
  rest.disturbances.clear();
  rest.noise.position_std = 0.0;
  // The map's state has no commands in flight: it is the loop without
  // latency (the latency's effect is the delay margin's lifted map,
  // analysis/delay_margin.h).
  rest.plant.input_delay = 0.0;
  rest.simulation.integrator = integrator;
  rest.simulation.duration = 4.0 * rest.simulation.sample_time;
  return rest;
}

MapVector Step(const ClosedLoop& loop, const ControllerConfig& smc_law, double k_cl,
               ResetMode mode, const MapVector& x) {
  RunOptions options;
  options.hold_reference = true;
  ClosedLoopRun run(loop, smc_law, options);
  const State q = x.head<kStateSize>();
  const TaskVector I_all = x.segment<kTaskSize>(kStateSize);
  const TaskVector I_reset = x.segment<kTaskSize>(kStateSize + kTaskSize);
  run.state() = q;
  TaskVector* integral = run.controller().SurfaceIntegral(run.controller_state());
  if (!integral) throw std::invalid_argument("one-step map: controller type " + smc_law.type + " has no surface integral");
  *integral = (1.0 - k_cl) * I_all + k_cl * I_reset;
  const TaskVector e = loop.reference().start() - loop.model().EndEffector(q);
  run.Step();
  if (run.finished()) {
    const RunResult r = run.Result();
    throw std::runtime_error("one-step map: the loop step failed: " +
                             (r.message.empty() ? std::string("no interval integrated") : r.message));
  }
  const double Ts = loop.scenario().simulation.sample_time;
  MapVector y;
  y.head<kStateSize>() = run.state();
  y.segment<kTaskSize>(kStateSize) = I_all + Ts * e;
  if (mode == ResetMode::kFlow) {
    y.segment<kTaskSize>(kStateSize + kTaskSize) = I_reset + Ts * e;
  } else {
    y.segment<kTaskSize>(kStateSize + kTaskSize).setZero();
  }
  return y;
}

MapVector RestPoint(const Scenario& scenario) {
  MapVector x = MapVector::Zero();
  x.head<kStateSize>() = scenario.initial_state;
  return x;
}

int NumericalRank(const Eigen::MatrixXd& M, double tolerance) {
  if (M.size() == 0) return 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i) {
    if (svd.singularValues()[i] > tolerance) ++rank;
  }
  return rank;
}

}  // namespace

const std::array<std::string, kMapSize>& MapStateNames() {
  static const std::array<std::string, kMapSize> names = {
      "x",       "y",       "psi",     "u",         "omega",     "theta1",    "theta2",
      "theta3",  "I_all_x", "I_all_y", "I_all_z",   "I_reset_x", "I_reset_y", "I_reset_z"};
  return names;
}

const char* ToString(ResetMode mode) {
  return mode == ResetMode::kFlow ? "flow" : "reset_every_sample";
}

const char* ToString(StabilityVerdict verdict) {
  switch (verdict) {
    case StabilityVerdict::kStable: return "stable";
    case StabilityVerdict::kMarginal: return "marginal";
    case StabilityVerdict::kUnstable: return "unstable";
  }
  return "?";
}

bool StabilityOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(epsilon > 0 && epsilon < 1e-2)) why += "stability.epsilon must be in (0, 0.01); ";
  if (!(neutral_tolerance > 0 && neutral_tolerance < 0.1))
    why += "stability.neutral_tolerance must be in (0, 0.1); ";
  std::string sub;
  if (!integrator.IsValid(&sub)) why += sub + "; ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

MapVector OneStepMap(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                     const MapVector& x, const IntegratorOptions& integrator) {
  const ClosedLoop loop(RestScenario(scenario, integrator));
  return Step(loop, SurfaceEquivalent(controller), controller.EffectiveKcl(), mode, x);
}

MapMatrix LineariseOneStepMap(const Scenario& scenario, const ControllerConfig& controller,
                              ResetMode mode, const StabilityOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const ClosedLoop loop(RestScenario(scenario, options.integrator));
  const ControllerConfig law = SurfaceEquivalent(controller);
  const double k_cl = controller.EffectiveKcl();
  const MapVector x0 = RestPoint(scenario);
  MapMatrix A;
  for (int j = 0; j < kMapSize; ++j) {
    // The boundary layer kD s / (||s|| + delta) is odd in s with an odd
    // second-order term (-kD s ||s|| / delta^2): a central difference keeps an
    // O(h) bias, which one Richardson step (2 D(h/2) - D(h)) removes.
    const double h = options.epsilon * std::max(1.0, std::abs(x0[j]));
    auto central = [&](double step) -> MapVector {
      MapVector xp = x0, xm = x0;
      xp[j] += step;
      xm[j] -= step;
      return (Step(loop, law, k_cl, mode, xp) - Step(loop, law, k_cl, mode, xm)) / (2.0 * step);
    };
    A.col(j) = 2.0 * central(0.5 * h) - central(h);
  }
  return A;
}

std::string StabilityMode::Describe() const {
  std::ostringstream os;
  os << "z = " << Fixed(eigenvalue.real(), 4);
  if (std::abs(eigenvalue.imag()) > 0) {
    os << (eigenvalue.imag() < 0 ? " - " : " + ") << Fixed(std::abs(eigenvalue.imag()), 4) << "i";
  }
  os << " (|z| = " << Fixed(modulus, 4) << ", " << Fixed(frequency_hz, 2) << " Hz, "
     << Fixed(growth_per_s, 2) << " 1/s)";
  if (!states.empty()) {
    os << " in ";
    for (std::size_t i = 0; i < states.size(); ++i) os << (i ? ", " : "") << states[i].first;
  }
  return os.str();
}

StabilityResult AnalyseOneStepMap(const MapMatrix& A, double sample_time, ResetMode mode,
                                  const StabilityOptions& options) {
  StabilityResult r;
  r.mode = mode;
  r.sample_time = sample_time;
  r.A = A;
  const double tol = options.neutral_tolerance;

  const Eigen::MatrixXd M = A;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(M, true);
  if (solver.info() != Eigen::Success) throw std::runtime_error("eigen-decomposition failed");
  const Eigen::VectorXcd lambda = solver.eigenvalues();
  const Eigen::MatrixXcd vectors = solver.eigenvectors();
  std::vector<int> order(static_cast<std::size_t>(lambda.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (std::abs(lambda[a]) != std::abs(lambda[b])) return std::abs(lambda[a]) > std::abs(lambda[b]);
    return lambda[a].imag() > lambda[b].imag();
  });

  int dominant = -1;
  bool outside = false, on_circle = false;
  for (int idx : order) {
    const std::complex<double> z = lambda[idx];
    r.eigenvalues.push_back(z);
    const double m = std::abs(z);
    r.spectral_radius = std::max(r.spectral_radius, m);
    if (std::abs(z - 1.0) < tol) {
      ++r.neutral_count;
      continue;
    }
    if (dominant < 0) dominant = idx;
    r.radius_excluding_neutral = std::max(r.radius_excluding_neutral, m);
    if (m > 1.0 + tol) outside = true;
    else if (m >= 1.0 - tol) on_circle = true;
  }
  if (dominant < 0) dominant = order.front();

  // The neutral eigenspace null(A - I): semisimple when it has as many
  // dimensions as there are eigenvalues at 1; split into plant directions and
  // integral-only directions.
  if (r.neutral_count > 0) {
    const Eigen::MatrixXd shifted = M - Eigen::MatrixXd::Identity(kMapSize, kMapSize);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(shifted, Eigen::ComputeFullV);
    // Finite-difference noise is ~1e-10 here; genuine singular values of
    // A - I away from the neutral space are >= ~1e-3 Ts-scaled gains.
    const double rank_tol = 1e-8 * std::max(1.0, M.norm());
    std::vector<int> null_columns;
    for (int i = 0; i < kMapSize; ++i) {
      if (svd.singularValues()[i] <= rank_tol) null_columns.push_back(i);
    }
    const int geometric = static_cast<int>(null_columns.size());
    r.neutral_semisimple = geometric >= r.neutral_count;
    Eigen::MatrixXd basis(kMapSize, geometric);
    for (int c = 0; c < geometric; ++c) basis.col(c) = svd.matrixV().col(null_columns[static_cast<std::size_t>(c)]);
    r.neutral_plant_directions = NumericalRank(basis.topRows(kStateSize), 1e-6);
    r.neutral_integral_directions = geometric - r.neutral_plant_directions;
  }

  if (outside || !r.neutral_semisimple) {
    r.verdict = StabilityVerdict::kUnstable;
  } else if (on_circle || r.neutral_count > 0) {
    r.verdict = StabilityVerdict::kMarginal;
  } else {
    r.verdict = StabilityVerdict::kStable;
  }
  r.decays_except_neutral = r.radius_excluding_neutral < 1.0 - tol;

  StabilityMode& d = r.dominant;
  d.eigenvalue = lambda[dominant];
  d.modulus = std::abs(d.eigenvalue);
  d.frequency_hz = std::abs(std::arg(d.eigenvalue)) / (2.0 * kPi * sample_time);
  d.growth_per_s = d.modulus > 0 ? std::log(d.modulus) / sample_time : -INFINITY;
  const Eigen::VectorXcd v = vectors.col(dominant);
  const double vmax = v.cwiseAbs().maxCoeff();
  std::vector<std::pair<std::string, double>> states;
  for (int i = 0; i < kMapSize; ++i) {
    const double w = vmax > 0 ? std::abs(v[i]) / vmax : 0.0;
    if (w >= 0.25) states.emplace_back(MapStateNames()[static_cast<std::size_t>(i)], w);
  }
  std::stable_sort(states.begin(), states.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  d.states = states;
  return r;
}

StabilityResult AnalyseLocalStability(const Scenario& scenario, const ControllerConfig& controller,
                                      ResetMode mode, const StabilityOptions& options) {
  return AnalyseOneStepMap(LineariseOneStepMap(scenario, controller, mode, options),
                           scenario.simulation.sample_time, mode, options);
}

std::vector<double> GridAxis::Values() const {
  std::vector<double> v;
  if (points <= 1) {
    v.push_back(min);
    return v;
  }
  for (int i = 0; i < points; ++i) {
    const double f = static_cast<double>(i) / (points - 1);
    v.push_back(log ? min * std::pow(max / min, f) : min + (max - min) * f);
  }
  return v;
}

bool GridAxis::IsValid(std::string* error) const {
  std::string why;
  if (!(points >= 1 && points <= 1000)) why = "points must be in [1, 1000]";
  else if (!(max >= min)) why = "max must be >= min";
  else if (log && !(min > 0)) why = "min must be > 0 on a log axis";
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

double StabilityMap::StableShare() const {
  std::size_t stable = 0;
  for (double r : radius.values()) stable += r < 1.0;
  return radius.empty() ? 0.0 : static_cast<double>(stable) / radius.size();
}

void AddStabilityMap(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                     const GridAxis& lambda1, const GridAxis& k_d, const StabilityOptions& options,
                     StabilityMap* map, TaskList* tasks) {
  map->mode = mode;
  map->delta = controller.delta;
  map->k_cl = controller.EffectiveKcl();
  map->radius = Grid2D<double>(lambda1.Values(), k_d.Values(), 0.0);
  map->verdict = Grid2D<StabilityVerdict>(lambda1.Values(), k_d.Values(), StabilityVerdict::kStable);
  for (std::size_t i = 0; i < map->radius.rows(); ++i)
    for (std::size_t j = 0; j < map->radius.cols(); ++j) {
      ControllerConfig c = controller;
      c.lambda1 = map->radius.row_values()[i];
      c.k_d = map->radius.col_values()[j];
      tasks->Add(
          "stability map",
          [map, i, j, scenario, c, mode, options] {
            const StabilityResult r = AnalyseLocalStability(scenario, c, mode, options);
            map->radius.At(i, j) = r.radius_excluding_neutral;
            map->verdict.At(i, j) = r.verdict;
          },
          [map, i, j](ByteCodec& codec) { CodeAll(codec, map->radius.At(i, j), map->verdict.At(i, j)); });
    }
}

StabilityMap ComputeStabilityMap(const Scenario& scenario, const ControllerConfig& controller,
                                 ResetMode mode, const GridAxis& lambda1, const GridAxis& k_d,
                                 const StabilityOptions& options, int threads,
                                 const std::function<void(std::size_t)>& done) {
  StabilityMap map;
  TaskList tasks;
  AddStabilityMap(scenario, controller, mode, lambda1, k_d, options, &map, &tasks);
  tasks.Run(threads, [&](const std::string&, std::size_t finished, std::size_t) {
    if (done) done(finished);
  });
  return map;
}

}  // namespace cleggtune
