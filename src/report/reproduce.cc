#include "cleggtune/report/reproduce.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>

#include "cleggtune/common/number_format.h"
#include "cleggtune/common/rng.h"
#include "cleggtune/common/thread_pool.h"

namespace cleggtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

bool SameIntegrator(const IntegratorOptions& a, const IntegratorOptions& b) {
  return a.method == b.method && a.rtol == b.rtol && a.atol == b.atol;
}

double RelDiff(double a, double b) {
  const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
  return std::abs(a - b) / scale;
}

double MaxRelDiff(const Metrics& a, const Metrics& b) {
  return std::max({RelDiff(a.IAE, b.IAE), RelDiff(a.ISE, b.ISE), RelDiff(a.TVu, b.TVu),
                   RelDiff(a.TVu_D, b.TVu_D), RelDiff(a.max_error, b.max_error)});
}

double MetricValue(const Metrics& m, const std::string& name) {
  double v = 0.0;
  MetricByName(m, name, &v);
  return v;
}

const char* const kClaimMetrics[] = {"IAE", "ISE", "TVu", "TVu_D"};

// A unit of work of the reproduction, run on the pool.
struct Task {
  std::string phase;
  std::function<void()> run;
};

}  // namespace

const std::vector<PaperTable1Row>& PaperTable1() {
  static const std::vector<PaperTable1Row> rows = {
      {"IAE", 0.21846, 0.12332, 43.55},
      {"ISE", 0.01685, 0.01377, 18.30},
      {"TVu", 7.51519, 6.52225, 13.21},
      {"TVu_D", 2.39366, 1.40371, 41.36},
  };
  return rows;
}

bool MonteCarloOptions::IsValid(std::string* error) const {
  std::string why;
  if (runs < 0 || runs > 100000) why += "monte_carlo.runs must be in [0, 100000]; ";
  if (!(band >= 0 && band < 1)) why += "monte_carlo.band must be in [0, 1); ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

bool ReproduceOptions::IsValid(std::string* error) const {
  std::string why, sub;
  if (platforms.empty()) why += "platforms must not be empty; ";
  if (integrator && !integrator->IsValid(&sub)) why += sub + "; ";
  if (!(tail_window > 0)) why += "tail_window must be > 0; ";
  if (!(tracking_bound > 0)) why += "tracking_bound must be > 0; ";
  if (!stability.IsValid(&sub)) why += sub + "; ";
  if (!map_lambda1.IsValid(&sub)) why += "stability_map.lambda1: " + sub + "; ";
  if (!map_k_d.IsValid(&sub)) why += "stability_map.kD: " + sub + "; ";
  if (map_delta && !(*map_delta > 0)) why += "stability_map.delta must be > 0; ";
  for (double k : k_cl)
    if (!(k >= 0 && k <= 1)) why += "k_cl values must be in [0, 1]; ";
  for (double t : sample_times)
    if (!(t > 0)) why += "sample_times must be > 0; ";
  for (double n : noise_levels)
    if (!(n >= 0)) why += "noise_levels must be >= 0; ";
  for (double s : saturation_levels)
    if (!(s >= 0)) why += "saturation levels must be >= 0; ";
  for (double b : saturation_base)
    if (!(b > 0)) why += "saturation base must be > 0; ";
  if (!monte_carlo.IsValid(&sub)) why += sub + "; ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

void SelectControllerPair(const StudyConfig& study, ControllerConfig* smc,
                          ControllerConfig* smc_clegg) {
  const ControllerConfig* a = nullptr;
  const ControllerConfig* b = nullptr;
  for (const ControllerConfig& c : study.controllers) {
    if (c.type == "smc" && !a) a = &c;
    if (c.type == "smc_clegg" && !b) b = &c;
  }
  if (!a || !b) {
    throw std::invalid_argument(
        "reproduce compares an smc and an smc_clegg controller; the study '" + study.scenario.name +
        "' has " + (a ? "no smc_clegg" : b ? "no smc" : "neither an smc nor an smc_clegg") +
        " controller");
  }
  *smc = *a;
  *smc_clegg = *b;
}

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

RunEvidence ComputeEvidence(const RunResult& result, double tail_window, double tracking_bound) {
  RunEvidence ev;
  if (!result.log || result.log->t.empty()) return ev;
  const RunLog& log = *result.log;
  const std::size_t n_all = log.t.size();
  const double t_end = log.t.back();
  ev.tail_start = std::max(0.0, t_end - tail_window);
  std::size_t first = 0;
  while (first < n_all && log.t[first] < ev.tail_start - 1e-12) ++first;
  const std::size_t n = n_all - first;
  double sum_sq = 0.0;
  for (std::size_t k = first; k < n_all; ++k) {
    const double err = log.e[k].norm();
    ev.tail_max_error = std::max(ev.tail_max_error, err);
    sum_sq += err * err;
  }
  ev.tail_rms_error = n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;

  // Strongest oscillation of e over the tail: a direct DFT of each axis
  // (mean removed) at the bins m / (n Ts), m = 1 .. n/2.
  if (n >= 8) {
    const double Ts = n_all > 1 ? log.t[1] - log.t[0] : 1.0;
    double best = 0.0, best_hz = 0.0;
    for (int axis = 0; axis < kTaskSize; ++axis) {
      double mean = 0.0;
      for (std::size_t k = first; k < n_all; ++k) mean += log.e[k][axis];
      mean /= static_cast<double>(n);
      for (std::size_t m = 1; m <= n / 2; ++m) {
        double re = 0.0, im = 0.0;
        const double w = 2.0 * kPi * static_cast<double>(m) / static_cast<double>(n);
        for (std::size_t k = 0; k < n; ++k) {
          const double v = log.e[first + k][axis] - mean;
          re += v * std::cos(w * static_cast<double>(k));
          im -= v * std::sin(w * static_cast<double>(k));
        }
        const double amplitude = 2.0 * std::sqrt(re * re + im * im) / static_cast<double>(n);
        if (amplitude > best) {
          best = amplitude;
          best_hz = static_cast<double>(m) / (static_cast<double>(n) * Ts);
        }
      }
    }
    ev.dominant_amplitude = best;
    ev.dominant_hz = best > 0 ? best_hz : 0.0;
  }
  ev.tracks = result.status == RunStatus::kOk && ev.tail_max_error < tracking_bound;
  return ev;
}

Distribution Summarise(std::vector<double> v) {
  Distribution d;
  d.count = static_cast<int>(v.size());
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  d.mean = sum / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - d.mean) * (x - d.mean);
  d.std = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  // Quantiles by linear interpolation between order statistics (type 7).
  auto quantile = [&](double p) {
    const double h = p * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  d.min = v.front();
  d.max = v.back();
  d.p05 = quantile(0.05);
  d.median = quantile(0.5);
  d.p95 = quantile(0.95);
  return d;
}

std::array<double, 6> DrawB(const std::array<double, 6>& nominal, double band, std::uint64_t seed,
                            int index) {
  std::mt19937_64 rng(SplitMix64Hash(seed ^ SplitMix64Hash(static_cast<std::uint64_t>(index) + 1)));
  std::array<double, 6> B;
  for (int i = 0; i < 6; ++i) {
    const double u = UniformFromBits(rng());
    B[static_cast<std::size_t>(i)] = nominal[static_cast<std::size_t>(i)] * (1.0 + band * (2.0 * u - 1.0));
  }
  return B;
}

namespace {

void FinishMonteCarlo(MonteCarloResult* mc) {
  std::vector<double> a_iae, b_iae, a_tvu, b_tvu;
  int both = 0, better_iae = 0, better_tvu = 0, better_both = 0;
  for (const MonteCarloDraw& d : mc->draws) {
    const bool a_ok = d.smc.status == RunStatus::kOk;
    const bool b_ok = d.smc_clegg.status == RunStatus::kOk;
    if (a_ok) {
      a_iae.push_back(d.smc.metrics.IAE);
      a_tvu.push_back(d.smc.metrics.TVu);
    } else {
      ++mc->diverged_smc;
    }
    if (b_ok) {
      b_iae.push_back(d.smc_clegg.metrics.IAE);
      b_tvu.push_back(d.smc_clegg.metrics.TVu);
    } else {
      ++mc->diverged_clegg;
    }
    if (a_ok && b_ok) {
      ++both;
      const bool i = d.smc_clegg.metrics.IAE < d.smc.metrics.IAE;
      const bool t = d.smc_clegg.metrics.TVu < d.smc.metrics.TVu;
      better_iae += i;
      better_tvu += t;
      better_both += i && t;
    }
  }
  mc->smc_IAE = Summarise(a_iae);
  mc->clegg_IAE = Summarise(b_iae);
  mc->smc_TVu = Summarise(a_tvu);
  mc->clegg_TVu = Summarise(b_tvu);
  if (both > 0) {
    mc->share_clegg_better_IAE = static_cast<double>(better_iae) / both;
    mc->share_clegg_better_TVu = static_cast<double>(better_tvu) / both;
    mc->share_clegg_better_both = static_cast<double>(better_both) / both;
  }
}

// Appends the Monte-Carlo's 2 N runs to `tasks`; FinishMonteCarlo afterwards.
void AddMonteCarloTasks(const Scenario& scenario, const ControllerConfig& smc,
                        const ControllerConfig& smc_clegg, const MonteCarloOptions& options,
                        MonteCarloResult* mc, std::vector<Task>* tasks) {
  mc->platform = ToString(scenario.plant.platform);
  mc->draws.assign(static_cast<std::size_t>(options.runs), MonteCarloDraw{});
  for (int n = 0; n < options.runs; ++n) {
    MonteCarloDraw& draw = mc->draws[static_cast<std::size_t>(n)];
    draw.index = n;
    draw.B = DrawB(scenario.plant.B, options.band, options.seed, n);
    for (int c = 0; c < 2; ++c) {
      tasks->push_back({"monte carlo " + mc->platform, [&draw, c, scenario, smc, smc_clegg] {
                          Scenario s = scenario;
                          s.plant.B = draw.B;
                          const ClosedLoop loop(s);
                          const ControllerConfig& cc = c == 0 ? smc : smc_clegg;
                          (c == 0 ? draw.smc : draw.smc_clegg) =
                              ToRecord(ToString(s.plant.platform), loop.Run(cc));
                        }});
    }
  }
}

void RunTasks(std::vector<Task>& tasks, int threads, const ReproduceProgress& progress,
              std::size_t offset, std::size_t total) {
  ParallelFor(
      tasks.size(), threads, [&](std::size_t i) { tasks[i].run(); },
      [&](std::size_t done) {
        if (progress) progress(tasks[std::min(done, tasks.size()) - 1].phase, offset + done, total);
      });
}

}  // namespace

MonteCarloResult RunMonteCarlo(const Scenario& scenario, const ControllerConfig& smc,
                               const ControllerConfig& smc_clegg, const MonteCarloOptions& options,
                               int threads, const std::function<void(std::size_t)>& done) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  MonteCarloResult mc;
  std::vector<Task> tasks;
  AddMonteCarloTasks(scenario, smc, smc_clegg, options, &mc, &tasks);
  ParallelFor(tasks.size(), threads, [&](std::size_t i) { tasks[i].run(); }, done);
  FinishMonteCarlo(&mc);
  return mc;
}

Sweep RunKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg,
                  const std::vector<double>& values, int threads) {
  Sweep sweep;
  sweep.name = "k_cl";
  sweep.parameter = "K_Cl";
  sweep.points.resize(values.size());
  const ClosedLoop loop(scenario);
  ParallelFor(values.size(), threads, [&](std::size_t i) {
    ControllerConfig c = smc_clegg;
    c.k_cl = values[i];
    sweep.points[i].value = values[i];
    sweep.points[i].run = ToRecord(ToString(scenario.plant.platform), loop.Run(c));
  });
  return sweep;
}

Reproduction RunReproduction(const StudyConfig& study, const ReproduceOptions& options,
                             const ReproduceProgress& progress) {
  const double t0 = NowMs();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("reproduce: " + error);
  Reproduction rep;
  rep.study = study;
  rep.options = options;
  SelectControllerPair(study, &rep.smc, &rep.smc_clegg);
  rep.integrator = options.integrator ? *options.integrator : study.scenario.simulation.integrator;
  rep.threads = ResolveThreadCount(options.threads);
  const ControllerConfig smc = rep.smc, clegg = rep.smc_clegg;

  auto scenario_for = [&](PlatformMode mode) {
    Scenario s = study.scenario;
    s.plant.platform = mode;
    s.simulation.integrator = rep.integrator;
    return s;
  };
  const std::size_t np = options.platforms.size();
  std::vector<Task> tasks;

  // Sample-time sweep first: its Ts = 0.002 runs are the longest, and the
  // pool balances better when they start early.
  auto add_sweep = [&](Sweep* sweep, const std::string& name, const std::string& parameter,
                       const std::vector<double>& values,
                       std::function<void(Scenario&, ControllerConfig&, double)> apply) {
    sweep->name = name;
    sweep->parameter = parameter;
    sweep->points.assign(np * 2 * values.size(), SweepPoint{});
    for (std::size_t p = 0; p < np; ++p)
      for (int c = 0; c < 2; ++c)
        for (std::size_t v = 0; v < values.size(); ++v) {
          SweepPoint* point = &sweep->points[(p * 2 + static_cast<std::size_t>(c)) * values.size() + v];
          point->value = values[v];
          Scenario s = scenario_for(options.platforms[p]);
          ControllerConfig cc = c == 0 ? smc : clegg;
          apply(s, cc, values[v]);
          tasks.push_back({name + " sweep", [point, s, cc] {
                             const ClosedLoop loop(s);
                             point->run = ToRecord(ToString(s.plant.platform), loop.Run(cc));
                           }});
        }
  };
  add_sweep(&rep.sample_time, "sample_time", "Ts (s)", options.sample_times,
            [](Scenario& s, ControllerConfig&, double v) { s.simulation.sample_time = v; });

  // Table 1 (with logs for the figures and the evidence).
  rep.table1.assign(np * 2, Table1Row{});
  rep.logs.assign(np * 2, RunResult{});
  for (std::size_t p = 0; p < np; ++p)
    for (int c = 0; c < 2; ++c) {
      const std::size_t i = p * 2 + static_cast<std::size_t>(c);
      const Scenario s = scenario_for(options.platforms[p]);
      const ControllerConfig cc = c == 0 ? smc : clegg;
      tasks.push_back({"table 1", [&rep, &options, i, s, cc] {
                         const ClosedLoop loop(s);
                         RunOptions ro;
                         ro.record_log = true;
                         rep.logs[i] = loop.Run(cc, ro);
                         rep.table1[i].run = ToRecord(ToString(s.plant.platform), rep.logs[i]);
                         rep.table1[i].evidence =
                             ComputeEvidence(rep.logs[i], options.tail_window, options.tracking_bound);
                       }});
    }

  // The same runs with the study's own integrator.
  IntegratorCheck& check = rep.integrator_check;
  check.used = rep.integrator;
  check.study = study.scenario.simulation.integrator;
  check.ran = options.integrator_check && !SameIntegrator(check.used, check.study);
  if (check.ran) {
    check.rows.assign(np * 2, IntegratorCheckRow{});
    for (std::size_t p = 0; p < np; ++p)
      for (int c = 0; c < 2; ++c) {
        IntegratorCheckRow* row = &check.rows[p * 2 + static_cast<std::size_t>(c)];
        Scenario s = scenario_for(options.platforms[p]);
        s.simulation.integrator = check.study;
        const ControllerConfig cc = c == 0 ? smc : clegg;
        row->platform = ToString(s.plant.platform);
        row->controller = cc.name;
        tasks.push_back({"integrator check", [row, s, cc] {
                           const RunResult r = ClosedLoop(s).Run(cc);
                           row->metrics = r.metrics;
                           row->status = r.status;
                         }});
      }
  }

  // Local stability per gain set.
  rep.stability.assign(np * 3, StabilityRow{});
  for (std::size_t p = 0; p < np; ++p)
    for (int g = 0; g < 3; ++g) {
      StabilityRow* row = &rep.stability[p * 3 + static_cast<std::size_t>(g)];
      const Scenario s = scenario_for(options.platforms[p]);
      const ControllerConfig cc = g == 0 ? smc : clegg;
      const ResetMode mode = g == 2 ? ResetMode::kResetEverySample : ResetMode::kFlow;
      row->platform = ToString(s.plant.platform);
      row->controller = cc.name;
      tasks.push_back({"stability", [row, s, cc, mode, &options] {
                         row->result = AnalyseLocalStability(s, cc, mode, options.stability);
                       }});
    }

  // Stability maps: flow (the SMC law; SMC+Clegg between resets has the
  // same map) and reset-every-sample at the Clegg controller's K_Cl.
  const double map_delta = options.map_delta ? *options.map_delta : smc.delta;
  const std::vector<double> grid_l = options.map_lambda1.Values();
  const std::vector<double> grid_k = options.map_k_d.Values();
  rep.maps_flow.assign(np, StabilityMapRow{});
  rep.maps_reset.assign(np, StabilityMapRow{});
  for (std::size_t p = 0; p < np; ++p)
    for (int m = 0; m < 2; ++m) {
      StabilityMapRow& row = m == 0 ? rep.maps_flow[p] : rep.maps_reset[p];
      const Scenario s = scenario_for(options.platforms[p]);
      ControllerConfig base = m == 0 ? smc : clegg;
      base.delta = map_delta;
      const ResetMode mode = m == 0 ? ResetMode::kFlow : ResetMode::kResetEverySample;
      row.platform = ToString(s.plant.platform);
      row.paper_lambda1 = smc.lambda1;
      row.paper_k_d = smc.k_d;
      StabilityMap& map = row.map;
      map.mode = mode;
      map.delta = map_delta;
      map.k_cl = base.EffectiveKcl();
      map.lambda1 = grid_l;
      map.k_d = grid_k;
      map.radius.assign(grid_l.size() * grid_k.size(), 0.0);
      map.verdict.assign(grid_l.size() * grid_k.size(), StabilityVerdict::kStable);
      for (std::size_t idx = 0; idx < map.radius.size(); ++idx) {
        tasks.push_back({"stability map", [&map, idx, s, base, mode, &options] {
                           ControllerConfig c = base;
                           c.lambda1 = map.lambda1[idx / map.k_d.size()];
                           c.k_d = map.k_d[idx % map.k_d.size()];
                           const StabilityResult r = AnalyseLocalStability(s, c, mode, options.stability);
                           map.radius[idx] = r.radius_excluding_neutral;
                           map.verdict[idx] = r.verdict;
                         }});
      }
    }

  // K_Cl sweep (SMC+Clegg only; K_Cl = 0 is SMC).
  rep.k_cl.name = "k_cl";
  rep.k_cl.parameter = "K_Cl";
  rep.k_cl.points.assign(np * options.k_cl.size(), SweepPoint{});
  for (std::size_t p = 0; p < np; ++p)
    for (std::size_t v = 0; v < options.k_cl.size(); ++v) {
      SweepPoint* point = &rep.k_cl.points[p * options.k_cl.size() + v];
      point->value = options.k_cl[v];
      const Scenario s = scenario_for(options.platforms[p]);
      ControllerConfig cc = clegg;
      cc.k_cl = options.k_cl[v];
      tasks.push_back({"K_Cl sweep", [point, s, cc] {
                         point->run = ToRecord(ToString(s.plant.platform), ClosedLoop(s).Run(cc));
                       }});
    }

  add_sweep(&rep.noise, "noise", "position noise std (m)", options.noise_levels,
            [](Scenario& s, ControllerConfig&, double v) { s.noise.position_std = v; });
  const std::array<double, kInputSize> base = options.saturation_base;
  add_sweep(&rep.saturation, "saturation", "saturation level", options.saturation_levels,
            [base](Scenario& s, ControllerConfig&, double v) {
              if (v > 0) {
                Input lim;
                for (int i = 0; i < kInputSize; ++i) lim[i] = v * base[static_cast<std::size_t>(i)];
                s.limits = lim;
              } else {
                s.limits.reset();
              }
            });

  // Monte-Carlo over B.
  rep.monte_carlo.assign(options.monte_carlo.platforms.size(), MonteCarloResult{});
  for (std::size_t m = 0; m < options.monte_carlo.platforms.size(); ++m) {
    AddMonteCarloTasks(scenario_for(options.monte_carlo.platforms[m]), smc, clegg,
                       options.monte_carlo, &rep.monte_carlo[m], &tasks);
  }
  // Evidence for leaving the other variants out: B at the band's edge.
  std::vector<std::pair<std::size_t, std::array<RunResult, 2>>> invariance;
  for (std::size_t p = 0; p < np; ++p) {
    const PlatformMode mode = options.platforms[p];
    const auto& mc_list = options.monte_carlo.platforms;
    if (std::find(mc_list.begin(), mc_list.end(), mode) != mc_list.end()) continue;
    invariance.push_back({p, {}});
  }
  for (auto& [p, results] : invariance) {
    for (int c = 0; c < 2; ++c) {
      Scenario s = scenario_for(options.platforms[p]);
      for (double& b : s.plant.B) b *= 1.0 + options.monte_carlo.band;
      const ControllerConfig cc = c == 0 ? smc : clegg;
      RunResult* out = &results[static_cast<std::size_t>(c)];
      tasks.push_back({"B invariance", [out, s, cc] { *out = ClosedLoop(s).Run(cc); }});
    }
  }

  std::size_t runs = 0;
  for (const Task& t : tasks) runs += t.phase != "stability" && t.phase != "stability map";
  RunTasks(tasks, rep.threads, progress, 0, tasks.size());
  rep.runs = static_cast<long>(runs);

  // Claims.
  for (std::size_t p = 0; p < np; ++p) {
    const Table1Row& a = rep.table1[p * 2];
    const Table1Row& b = rep.table1[p * 2 + 1];
    for (std::size_t m = 0; m < 4; ++m) {
      Claim claim;
      claim.platform = a.run.platform;
      claim.metric = kClaimMetrics[m];
      claim.smc = MetricValue(a.run.metrics, claim.metric);
      claim.smc_clegg = MetricValue(b.run.metrics, claim.metric);
      claim.delta_percent = claim.smc != 0 ? 100.0 * (claim.smc - claim.smc_clegg) / claim.smc : 0.0;
      claim.paper_delta_percent = PaperTable1()[m].delta_percent;
      const bool ok = a.run.status == RunStatus::kOk && b.run.status == RunStatus::kOk;
      claim.holds = ok && claim.smc_clegg < claim.smc;
      claim.both_track = a.evidence.tracks && b.evidence.tracks;
      if (!ok) {
        claim.note = std::string(a.run.status != RunStatus::kOk ? "SMC" : "SMC+Clegg") +
                     " diverged: " + (a.run.status != RunStatus::kOk ? a.run.message : b.run.message);
      } else if (!claim.both_track) {
        std::string who = !a.evidence.tracks && !b.evidence.tracks ? "neither controller settles"
                          : !a.evidence.tracks                     ? "SMC does not settle"
                                                                   : "SMC+Clegg does not settle";
        claim.note = who + ": max ||e|| over the last " + Significant(options.tail_window, 3) +
                     " s is " + Significant(a.evidence.tail_max_error, 3) + " m (SMC) and " +
                     Significant(b.evidence.tail_max_error, 3) + " m (SMC+Clegg), oscillating at " +
                     Significant(a.evidence.dominant_hz, 3) + " / " + Significant(b.evidence.dominant_hz, 3) +
                     " Hz; the comparison is between loops that do not track";
      }
      rep.claims.push_back(claim);
    }
  }

  // Integrator check: differences and changed verdicts.
  if (check.ran) {
    for (std::size_t i = 0; i < check.rows.size(); ++i) {
      check.rows[i].max_rel_diff = MaxRelDiff(check.rows[i].metrics, rep.table1[i].run.metrics);
    }
    for (std::size_t p = 0; p < np; ++p)
      for (std::size_t m = 0; m < 4; ++m) {
        const IntegratorCheckRow& a = check.rows[p * 2];
        const IntegratorCheckRow& b = check.rows[p * 2 + 1];
        const bool holds = a.status == RunStatus::kOk && b.status == RunStatus::kOk &&
                           MetricValue(b.metrics, kClaimMetrics[m]) <
                               MetricValue(a.metrics, kClaimMetrics[m]);
        if (holds != rep.claims[p * 4 + m].holds) ++check.claims_changed;
      }
  }

  for (MonteCarloResult& mc : rep.monte_carlo) FinishMonteCarlo(&mc);
  for (const auto& [p, results] : invariance) {
    BInvariance inv;
    inv.platform = ToString(options.platforms[p]);
    for (int c = 0; c < 2; ++c) {
      inv.max_rel_diff = std::max(
          inv.max_rel_diff, MaxRelDiff(results[static_cast<std::size_t>(c)].metrics,
                                       rep.table1[p * 2 + static_cast<std::size_t>(c)].run.metrics));
    }
    rep.b_invariance.push_back(inv);
  }
  rep.wall_ms = NowMs() - t0;
  return rep;
}

}  // namespace cleggtune
