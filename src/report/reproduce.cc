#include "cleggtune/report/reproduce.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "analysis/analysis_codec.h"
#include "cleggtune/common/clock.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "schema/yaml_reader.h"

namespace cleggtune {

// A job's result, for a distributed reproduction (exec/task_list.h); in
// this namespace so that the codec templates find them by argument lookup.
void Code(ByteCodec& c, RunEvidence& e) {
  CodeAll(c, e.available, e.tail_start, e.tail_max_error, e.tail_rms_error, e.dominant_hz, e.dominant_amplitude,
          e.tracks);
}
void Code(ByteCodec& c, Table1Row& row) { CodeAll(c, row.run, row.evidence, row.result); }

namespace {

bool SameIntegrator(const IntegratorOptions& a, const IntegratorOptions& b) {
  return a.method == b.method && a.rtol == b.rtol && a.atol == b.atol;
}

double RelDiff(double a, double b) {
  const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
  return std::abs(a - b) / scale;
}

double MaxRelDiff(const Metrics& a, const Metrics& b) {
  // The paper's Table 1 metrics but the reset count (whose integrator
  // check has its own tolerance).
  double d = 0.0;
  for (Metric m : {Metric::kIAE, Metric::kISE, Metric::kTVu, Metric::kTVuD, Metric::kMaxError})
    d = std::max(d, RelDiff(a[m], b[m]));
  return d;
}

double MetricValue(const Metrics& m, const std::string& name) {
  double v = 0.0;
  MetricByName(m, name, &v);
  return v;
}

using Pair = ControllerPair<ControllerConfig>;

// Every run of the reproduction on one variant: the study's scenario with
// that plant.platform and the reproduction's integrator.
Scenario ScenarioFor(const StudyConfig& study, PlatformMode mode, const IntegratorOptions& integrator) {
  Scenario s = study.scenario;
  s.plant.platform = mode;
  s.simulation.integrator = integrator;
  return s;
}

// ---- the phases: each puts its jobs on `tasks`, results into *pl --------

void AddTable1(const Scenario& s, const Pair& pair, const ReproduceOptions& options, PlatformReproduction* pl,
               TaskList* tasks) {
  auto add = [&](Table1Row* row, const ControllerConfig& c) {
    tasks->Add(
        "table 1",
        [row, s, c, tail = options.tail_window, bound = options.tracking_bound] {
          *row = RunTable1Row(s, c, tail, bound);
        },
        [row](ByteCodec& codec) { Code(codec, *row); });
  };
  add(&pl->table1.smc, pair.smc);
  add(&pl->table1.smc_clegg, pair.smc_clegg);
}

// The Table 1 runs again with `study_integrator`.
void AddIntegratorCheck(Scenario s, const IntegratorOptions& study_integrator, const Pair& pair,
                        PlatformReproduction* pl, TaskList* tasks) {
  s.simulation.integrator = study_integrator;
  pl->integrator_check.emplace();
  auto add = [&](IntegratorCheckRow* row, const ControllerConfig& c) {
    row->platform = ToString(s.plant.platform);
    row->controller = c.name;
    tasks->Add(
        "integrator check",
        [row, s, c] {
          const RunResult r = ClosedLoop(s).Run(c);
          row->metrics = r.metrics;
          row->status = r.status;
        },
        [row](ByteCodec& codec) { CodeAll(codec, row->metrics, row->status); });
  };
  add(&pl->integrator_check->smc, pair.smc);
  add(&pl->integrator_check->smc_clegg, pair.smc_clegg);
}

void AddGainSetStability(const Scenario& s, const Pair& pair, const StabilityOptions& options,
                         PlatformReproduction* pl, TaskList* tasks) {
  auto add = [&](StabilityRow* row, const ControllerConfig& c, ResetMode mode) {
    row->platform = ToString(s.plant.platform);
    row->controller = c.name;
    tasks->Add(
        "stability", [row, s, c, mode, options] { row->result = AnalyseLocalStability(s, c, mode, options); },
        [row](ByteCodec& codec) { Code(codec, row->result); });
  };
  add(&pl->stability.smc_flow, pair.smc, ResetMode::kFlow);
  add(&pl->stability.smc_clegg_flow, pair.smc_clegg, ResetMode::kFlow);
  add(&pl->stability.smc_clegg_reset, pair.smc_clegg, ResetMode::kResetEverySample);
}

// Flow: the SMC law; reset every sample: the SMC+Clegg law at its K_Cl;
// both at the map's delta.
void AddStabilityMaps(const Scenario& s, const Pair& pair, const ReproduceOptions& options,
                      PlatformReproduction* pl, TaskList* tasks) {
  const double delta = options.map_delta ? *options.map_delta : pair.smc.delta;
  auto add = [&](StabilityMapRow* row, const ControllerConfig& law, ResetMode mode) {
    ControllerConfig base = law;
    base.delta = delta;
    row->platform = ToString(s.plant.platform);
    row->paper_lambda1 = pair.smc.lambda1;
    row->paper_k_d = pair.smc.k_d;
    AddStabilityMap(s, base, mode, options.map_lambda1, options.map_k_d, options.stability, &row->map, tasks);
  };
  add(&pl->map_flow, pair.smc, ResetMode::kFlow);
  add(&pl->map_reset, pair.smc_clegg, ResetMode::kResetEverySample);
}

// Evidence for leaving a variant out of the Monte-Carlo: both controllers
// with every B_i at the band's edge (1 + band), compared with Table 1 once
// the list has run.
void AddBInvariance(const Scenario& scenario, const Pair& pair, double band, const PlatformReproduction* pl,
                    BInvariance* out, TaskList* tasks) {
  Scenario s = scenario;
  for (double& b : s.plant.B) b *= 1.0 + band;
  out->platform = ToString(pl->platform);
  const auto runs = std::make_shared<ControllerPair<RunResult>>();
  tasks->Add(
      "B invariance", [runs, s, c = pair.smc] { runs->smc = ClosedLoop(s).Run(c); },
      [runs](ByteCodec& codec) { Code(codec, runs->smc); });
  tasks->Add(
      "B invariance", [runs, s, c = pair.smc_clegg] { runs->smc_clegg = ClosedLoop(s).Run(c); },
      [runs](ByteCodec& codec) { Code(codec, runs->smc_clegg); });
  tasks->Then([runs, pl, out] {
    out->max_rel_diff = std::max(std::max(0.0, MaxRelDiff(runs->smc.metrics, pl->table1.smc.run.metrics)),
                                 MaxRelDiff(runs->smc_clegg.metrics, pl->table1.smc_clegg.run.metrics));
  });
}

// The integrator check's differences to Table 1 and the claims whose verdict
// it changes.
int FinishIntegratorCheck(PlatformReproduction* pl) {
  ControllerPair<IntegratorCheckRow>& check = *pl->integrator_check;
  check.smc.max_rel_diff = MaxRelDiff(check.smc.metrics, pl->table1.smc.run.metrics);
  check.smc_clegg.max_rel_diff = MaxRelDiff(check.smc_clegg.metrics, pl->table1.smc_clegg.run.metrics);
  int changed = 0;
  for (std::size_t m = 0; m < kClaimMetrics.size(); ++m) {
    const bool holds = check.smc.status == RunStatus::kOk && check.smc_clegg.status == RunStatus::kOk &&
                       MetricValue(check.smc_clegg.metrics, kClaimMetrics[m]) <
                           MetricValue(check.smc.metrics, kClaimMetrics[m]);
    if (holds != pl->claims[m].holds) ++changed;
  }
  return changed;
}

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

bool IsLinearisationPhase(const std::string& phase) { return phase == "stability" || phase == "stability map"; }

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

std::string ControllerPairError(const StudyConfig& study, const std::vector<std::string>& names) {
  if (names.empty()) return "";
  if (names.size() != 2)
    return "expected two controller names [smc, smc_clegg], got " + std::to_string(names.size());
  std::vector<std::string> known;
  for (const ControllerConfig& c : study.controllers) known.push_back(c.name);
  const char* types[2] = {"smc", "smc_clegg"};
  for (int i = 0; i < 2; ++i) {
    const auto it = std::find_if(study.controllers.begin(), study.controllers.end(),
                                 [&](const ControllerConfig& c) { return c.name == names[i]; });
    if (it == study.controllers.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      return "no controller named '" + names[i] + "' in the study" + yaml::DidYouMean(names[i], known) +
             "; it has: " + list;
    }
    if (it->type != types[i])
      return std::string(i == 0 ? "the first" : "the second") + " controller of the pair must be of type " +
             types[i] + "; '" + names[i] + "' is " + it->type;
  }
  return "";
}

void SelectControllerPair(const StudyConfig& study, const std::vector<std::string>& names, ControllerConfig* smc,
                          ControllerConfig* smc_clegg, std::string* reason) {
  if (names.empty()) {
    SelectControllerPair(study, smc, smc_clegg);
    if (reason) *reason = "the first smc and the first smc_clegg controller of the study";
    return;
  }
  if (const std::string why = ControllerPairError(study, names); !why.empty())
    throw std::invalid_argument("reproduce controllers: " + why);
  for (const ControllerConfig& c : study.controllers) {
    if (c.name == names[0]) *smc = c;
    if (c.name == names[1]) *smc_clegg = c;
  }
  if (reason) *reason = "chosen by reproduce.controllers (or --controllers)";
}

Table1Row RunTable1Row(const Scenario& scenario, const ControllerConfig& controller, double tail_window,
                       double tracking_bound) {
  RunOptions options;
  options.record_log = true;
  Table1Row row;
  row.result = ClosedLoop(scenario).Run(controller, options);
  row.run = ToRecord(ToString(scenario.plant.platform), row.result);
  row.evidence = ComputeEvidence(row.result, tail_window, tracking_bound);
  return row;
}

Claims CompareClaims(const ControllerPair<Table1Row>& table1, double tail_window) {
  const Table1Row& a = table1.smc;
  const Table1Row& b = table1.smc_clegg;
  Claims claims;
  for (std::size_t m = 0; m < kClaimMetrics.size(); ++m) {
    Claim& claim = claims[m];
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
      claim.note = who + ": max ||e|| over the last " + Significant(tail_window, 3) + " s is " +
                   Significant(a.evidence.tail_max_error, 3) + " m (SMC) and " +
                   Significant(b.evidence.tail_max_error, 3) + " m (SMC+Clegg), oscillating at " +
                   Significant(a.evidence.dominant_hz, 3) + " / " + Significant(b.evidence.dominant_hz, 3) +
                   " Hz; the comparison is between loops that do not track";
    }
  }
  return claims;
}

Reproduction RunReproduction(const StudyConfig& study, const ReproduceOptions& options,
                             const ReproduceProgress& progress, TaskExecutor* executor) {
  TaskExecutor& runner = executor ? *executor : ProcessExecutor();
  const double t0 = NowMs();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("reproduce: " + error);
  Reproduction rep;
  rep.study = study;
  rep.options = options;
  SelectControllerPair(study, options.controllers, &rep.smc, &rep.smc_clegg, &rep.pair_reason);
  rep.integrator = options.integrator ? *options.integrator : study.scenario.simulation.integrator;
  rep.threads = ResolveThreadCount(options.threads);
  rep.ranks = runner.ranks();
  const Pair pair{rep.smc, rep.smc_clegg};
  IntegratorCheck& check = rep.integrator_check;
  check.used = rep.integrator;
  check.study = study.scenario.simulation.integrator;
  check.ran = options.integrator_check && !SameIntegrator(check.used, check.study);

  // Every job points into these: they are sized once, before any is added.
  rep.platforms.assign(options.platforms.size(), PlatformReproduction{});
  rep.monte_carlo.assign(options.monte_carlo.platforms.size(), MonteCarloResult{});
  for (std::size_t p = 0; p < rep.platforms.size(); ++p) rep.platforms[p].platform = options.platforms[p];
  // The variants left out of the Monte-Carlo show their invariance to B instead.
  std::vector<const PlatformReproduction*> without_mc;
  for (const PlatformReproduction& pl : rep.platforms) {
    const auto& mc = options.monte_carlo.platforms;
    if (std::find(mc.begin(), mc.end(), pl.platform) == mc.end()) without_mc.push_back(&pl);
  }
  rep.b_invariance.assign(without_mc.size(), BInvariance{});
  auto scenario = [&](PlatformMode mode) { return ScenarioFor(study, mode, rep.integrator); };

  // One list for every study, so that the pool never waits for the slowest
  // run of one study before starting the next. The sample-time sweep goes
  // first: its Ts = 0.002 runs are the longest, and the pool balances
  // better when they start early.
  TaskList tasks;
  for (PlatformReproduction& pl : rep.platforms) {
    AddSampleTimeSweep(scenario(pl.platform), pair.smc, options.sample_times, &pl.sample_time.smc, &tasks);
    AddSampleTimeSweep(scenario(pl.platform), pair.smc_clegg, options.sample_times, &pl.sample_time.smc_clegg,
                       &tasks);
  }
  for (PlatformReproduction& pl : rep.platforms) AddTable1(scenario(pl.platform), pair, options, &pl, &tasks);
  if (check.ran) {
    for (PlatformReproduction& pl : rep.platforms)
      AddIntegratorCheck(scenario(pl.platform), check.study, pair, &pl, &tasks);
  }
  for (PlatformReproduction& pl : rep.platforms)
    AddGainSetStability(scenario(pl.platform), pair, options.stability, &pl, &tasks);
  for (PlatformReproduction& pl : rep.platforms) AddStabilityMaps(scenario(pl.platform), pair, options, &pl, &tasks);
  for (PlatformReproduction& pl : rep.platforms)
    AddKclSweep(scenario(pl.platform), pair.smc_clegg, options.k_cl, &pl.k_cl, &tasks);
  for (PlatformReproduction& pl : rep.platforms) {
    AddNoiseSweep(scenario(pl.platform), pair.smc, options.noise_levels, &pl.noise.smc, &tasks);
    AddNoiseSweep(scenario(pl.platform), pair.smc_clegg, options.noise_levels, &pl.noise.smc_clegg, &tasks);
  }
  for (PlatformReproduction& pl : rep.platforms) {
    AddSaturationSweep(scenario(pl.platform), pair.smc, options.saturation_levels, options.saturation_base,
                       &pl.saturation.smc, &tasks);
    AddSaturationSweep(scenario(pl.platform), pair.smc_clegg, options.saturation_levels, options.saturation_base,
                       &pl.saturation.smc_clegg, &tasks);
  }
  for (std::size_t m = 0; m < rep.monte_carlo.size(); ++m) {
    AddMonteCarlo(scenario(options.monte_carlo.platforms[m]), pair.smc, pair.smc_clegg, options.monte_carlo,
                  &rep.monte_carlo[m], &tasks);
  }
  for (std::size_t i = 0; i < without_mc.size(); ++i) {
    AddBInvariance(scenario(without_mc[i]->platform), pair, options.monte_carlo.band, without_mc[i],
                   &rep.b_invariance[i], &tasks);
  }

  // Linearisations among the first i jobs, for progress in separate units.
  std::vector<std::size_t> linearisations_before(tasks.size() + 1, 0);
  for (std::size_t i = 0; i < tasks.size(); ++i)
    linearisations_before[i + 1] = linearisations_before[i] + (IsLinearisationPhase(tasks.PhaseOf(i)) ? 1 : 0);
  const std::size_t linearisations = linearisations_before.back();
  rep.runs = static_cast<long>(tasks.size() - linearisations);
  TaskList::Progress job_progress;
  if (progress) {
    job_progress = [&](const std::string& phase, std::size_t done, std::size_t total) {
      ReproduceProgressReport report;
      report.phase = phase;
      report.linearisations_done = linearisations_before[done];
      report.runs_done = done - report.linearisations_done;
      report.linearisations_total = linearisations;
      report.runs_total = total - linearisations;
      progress(report);
    };
  }
  tasks.Run(runner, rep.threads, job_progress);

  // The delay margins (about ten runs and a few dozen linearisations per
  // controller: seconds for the six), after the pool on this process.
  for (PlatformReproduction& pl : rep.platforms) {
    pl.delay_margin.smc = ComputeDelayMargin(scenario(pl.platform), pair.smc);
    pl.delay_margin.smc_clegg = ComputeDelayMargin(scenario(pl.platform), pair.smc_clegg);
  }
  for (PlatformReproduction& pl : rep.platforms) {
    pl.claims = CompareClaims(pl.table1, options.tail_window);
    if (check.ran) check.claims_changed += FinishIntegratorCheck(&pl);
  }
  rep.wall_ms = NowMs() - t0;
  return rep;
}

}  // namespace cleggtune
