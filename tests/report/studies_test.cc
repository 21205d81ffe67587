// The reproduction's studies: K_Cl sweep, Monte-Carlo, evidence, claims,
// tables comparison and the `reproduce:` config block.
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/report/reproduce.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"
#include "report_test_util.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ExpectSameMetrics;
using testing_util::ShortController;
using testing_util::ShortScenario;

// A Table 1 row with the given metrics and evidence, as CompareClaims sees it.
Table1Row Row(const std::string& controller, double iae, double ise, double tvu, double tvu_d, bool tracks,
              double tail_max_error = 0.01, double hz = 0.0) {
  Table1Row r;
  r.run.platform = "dynamic";
  r.run.controller = controller;
  r.run.metrics[Metric::kIAE] = iae;
  r.run.metrics[Metric::kISE] = ise;
  r.run.metrics[Metric::kTVu] = tvu;
  r.run.metrics[Metric::kTVuD] = tvu_d;
  r.evidence.tracks = tracks;
  r.evidence.tail_max_error = tail_max_error;
  r.evidence.dominant_hz = hz;
  return r;
}

TEST(Claims, DeltaPercentAndVerdictPerMetric) {
  const ControllerPair<Table1Row> t{Row("SMC", 0.2, 0.01, 8.0, 2.0, true), Row("SMC+Clegg", 0.15, 0.011, 6.0, 2.0, true)};
  const Claims c = CompareClaims(t, 10.0);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].metric, "IAE");
  EXPECT_EQ(c[1].metric, "ISE");
  EXPECT_EQ(c[2].metric, "TVu");
  EXPECT_EQ(c[3].metric, "TVu_D");
  EXPECT_NEAR(c[0].delta_percent, 25.0, 1e-12);   // 100 (0.2 - 0.15) / 0.2
  EXPECT_NEAR(c[1].delta_percent, -10.0, 1e-12);  // SMC+Clegg higher
  EXPECT_NEAR(c[2].delta_percent, 25.0, 1e-12);
  EXPECT_EQ(c[3].delta_percent, 0.0);
  EXPECT_TRUE(c[0].holds);
  EXPECT_FALSE(c[1].holds);
  EXPECT_TRUE(c[2].holds);
  EXPECT_FALSE(c[3].holds);  // equal is not lower
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_EQ(c[m].paper_delta_percent, PaperTable1()[m].delta_percent);
    EXPECT_EQ(c[m].platform, "dynamic");
    EXPECT_TRUE(c[m].both_track);
    EXPECT_EQ(c[m].note, "");
  }
  EXPECT_EQ(c[0].smc, 0.2);
  EXPECT_EQ(c[0].smc_clegg, 0.15);
}

TEST(Claims, NotesSayWhichLoopDoesNotSettleOrDiverged) {
  const ControllerPair<Table1Row> loose{Row("SMC", 1.0, 1.0, 1.0, 1.0, false, 0.123456, 1.23456),
                                        Row("SMC+Clegg", 0.5, 0.5, 0.5, 0.5, true, 0.0098765, 0.0)};
  const Claims c = CompareClaims(loose, 10.0);
  EXPECT_TRUE(c[0].holds);
  EXPECT_FALSE(c[0].both_track);
  EXPECT_EQ(c[0].note,
            "SMC does not settle: max ||e|| over the last 10 s is 0.123 m (SMC) and 0.00988 m (SMC+Clegg), "
            "oscillating at 1.23 / 0 Hz; the comparison is between loops that do not track");
  ControllerPair<Table1Row> diverged = loose;
  diverged.smc_clegg.run.status = RunStatus::kDiverged;
  diverged.smc_clegg.run.message = "||e|| = 2.1 m > 2 m at t = 3.2 s";
  const Claims d = CompareClaims(diverged, 10.0);
  for (const Claim& claim : d) {
    EXPECT_FALSE(claim.holds) << claim.metric;
    EXPECT_EQ(claim.note, "SMC+Clegg diverged: ||e|| = 2.1 m > 2 m at t = 3.2 s");
  }
}

TEST(Table1Row, IsTheRunWithItsLogAndEvidence) {
  const Scenario s = ShortScenario(PlatformMode::kKinematic, 2.0);
  const ControllerConfig c = ShortController("smc_clegg");
  const Table1Row row = RunTable1Row(s, c, 1.0, 0.05);
  ASSERT_TRUE(row.result.log.has_value());
  EXPECT_EQ(row.result.log->t.size(), static_cast<std::size_t>(row.result.samples));
  EXPECT_EQ(row.run.platform, "kinematic");
  EXPECT_EQ(row.run.controller, "SMC+Clegg");
  ExpectSameMetrics(row.run.metrics, ClosedLoop(s).Run(c).metrics);
  EXPECT_EQ(row.run.metrics.resets(), row.result.metrics.resets());
  const RunEvidence ev = ComputeEvidence(row.result, 1.0, 0.05);
  EXPECT_EQ(row.evidence.tail_max_error, ev.tail_max_error);
  EXPECT_EQ(row.evidence.dominant_hz, ev.dominant_hz);
  EXPECT_EQ(row.evidence.tracks, ev.tracks);
  EXPECT_NEAR(row.evidence.tail_start, row.result.log->t.back() - 1.0, 1e-12);
}

// A tables document without what depends on the machine (run_info, wall_ms).
nlohmann::json WithoutTimes(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("run_info");
    j.erase("wall_ms");
    for (auto& [key, value] : j.items()) value = WithoutTimes(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = WithoutTimes(value);
  }
  return j;
}

TEST(Evidence, FindsTheFrequencyAndAmplitudeOfAnOscillatingError) {
  RunResult r;
  r.log.emplace();
  const double Ts = 0.01;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * Ts;
    r.log->t.push_back(t);
    r.log->e.push_back(TaskVector(0.3 * std::sin(2 * M_PI * 1.7 * t), 0.01, 0.0));
  }
  const RunEvidence ev = ComputeEvidence(r, 10.0, 0.05);
  EXPECT_NEAR(ev.tail_start, 19.99 - 10.0, 1e-9);
  EXPECT_NEAR(ev.dominant_hz, 1.7, 0.051);
  EXPECT_NEAR(ev.dominant_amplitude, 0.3, 0.01);
  EXPECT_NEAR(ev.tail_max_error, std::hypot(0.3, 0.01), 1e-3);
  EXPECT_FALSE(ev.tracks);
}

TEST(TablesComparison, AgreesWithinToleranceAndNamesWhatDiffers) {
  const std::string a = R"({"table1": [{"IAE": 1.0, "resets": 100, "wall_ms": 5, "status": "ok"}],
                             "run_info": {"threads": 2}, "claims": [{"holds": true}]})";
  EXPECT_TRUE(CompareTablesJson(a, a).empty());
  const std::string near = R"({"table1": [{"IAE": 1.0005, "resets": 110, "wall_ms": 9, "status": "ok"}],
                                "run_info": {"threads": 1}, "claims": [{"holds": true}]})";
  EXPECT_TRUE(CompareTablesJson(a, near).empty());
  const std::string far = R"({"table1": [{"IAE": 1.01, "resets": 100, "wall_ms": 5, "status": "diverged"}],
                               "run_info": {}, "claims": [{"holds": false}]})";
  const auto diffs = CompareTablesJson(a, far);
  ASSERT_EQ(diffs.size(), 3u);
  EXPECT_NE(diffs[0].find("claims[0].holds"), std::string::npos) << diffs[0];
  EXPECT_NE(diffs[1].find("table1[0].IAE"), std::string::npos) << diffs[1];
  EXPECT_NE(diffs[2].find("table1[0].status"), std::string::npos) << diffs[2];
  EXPECT_FALSE(CompareTablesJson(a, R"({"table1": []})").empty());
  EXPECT_THROW(CompareTablesJson(a, "not json"), std::runtime_error);
}

TEST(ReproduceConfig, ReadsTheBlockAndRejectsUnknownKeysWithFileAndLine) {
  const ReproduceStudy rs = ParseReproduceStudy(testing_util::kShortReproduceStudy, "short.yaml");
  EXPECT_EQ(rs.study.scenario.name, "short_repro");
  EXPECT_FALSE(rs.options.integrator.has_value());  // `integrator: study`
  EXPECT_EQ(rs.options.k_cl, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(rs.options.map_lambda1.points, 4);
  EXPECT_EQ(rs.options.monte_carlo.runs, 4);
  EXPECT_EQ(rs.options.monte_carlo.seed, 3u);
  EXPECT_EQ(rs.options.saturation_levels, (std::vector<double>{0, 0.5}));

  // The defaults without a block, and the resolved block reads back.
  const ReproduceStudy plain = ParseReproduceStudy("name: x\n", "x.yaml");
  ASSERT_TRUE(plain.options.integrator.has_value());
  EXPECT_EQ(plain.options.integrator->method, IntegratorMethod::kErk);
  EXPECT_EQ(plain.options.platforms.size(), 3u);
  const ReproduceStudy back = ParseReproduceStudy("name: x\n" + ToYaml(rs.options), "back.yaml");
  EXPECT_EQ(ToYaml(back.options), ToYaml(rs.options));

  try {
    ParseReproduceStudy("name: x\nreproduce:\n  monte_carlo: {runs: 4, bnd: 0.1}\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("reproduce.monte_carlo.bnd"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'band'"), std::string::npos) << what;
  }
  try {
    ParseReproduceStudy("name: x\nreprodce: {}\n", "typo.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'reproduce'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseReproduceStudy("name: x\nreproduce: {monte_carlo: {band: 1.5}}\n", "b.yaml"), ConfigError);
  EXPECT_THROW(ParseReproduceStudy("name: x\nreproduce: {platforms: [dynamc]}\n", "p.yaml"), ConfigError);
  EXPECT_THROW(ParseReproduceStudy("name: x\ncontrollers:\n  - {name: A, type: smc}\n", "c.yaml"), ConfigError);
}

TEST(Reproduction, ShortStudyGivesTableClaimsAndEverySection) {
  const ReproduceStudy rs = ParseReproduceStudy(testing_util::kShortReproduceStudy, "short.yaml");
  // Progress in two units, each counting up to its own total.
  ReproduceProgressReport last;
  std::size_t reports = 0;
  const Reproduction rep = RunReproduction(rs.study, rs.options, [&](const ReproduceProgressReport& p) {
    EXPECT_GT(p.runs_done + p.linearisations_done, last.runs_done + last.linearisations_done);
    EXPECT_GE(p.runs_done, last.runs_done);
    EXPECT_GE(p.linearisations_done, last.linearisations_done);
    EXPECT_EQ(p.linearisations_done > last.linearisations_done, IsLinearisationPhase(p.phase)) << p.phase;
    last = p;
    ++reports;
  });
  EXPECT_EQ(last.runs_done, last.runs_total);
  EXPECT_EQ(last.linearisations_done, last.linearisations_total);
  EXPECT_EQ(static_cast<long>(last.runs_total), rep.runs);
  EXPECT_EQ(reports, last.runs_total + last.linearisations_total);  // one report per job
  // Three gain sets per variant and two maps of its grid: the linearisations.
  const std::size_t grid = static_cast<std::size_t>(rs.options.map_lambda1.points * rs.options.map_k_d.points);
  EXPECT_EQ(last.linearisations_total, rs.options.platforms.size() * (3 + 2 * grid));
  ASSERT_EQ(rep.platforms.size(), 3u);  // Table 1: 3 variants x 2 controllers, 12 claims
  EXPECT_FALSE(rep.integrator_check.ran);  // `integrator: study`
  for (std::size_t p = 0; p < rep.platforms.size(); ++p) {
    const PlatformReproduction& pl = rep.platforms[p];
    EXPECT_EQ(pl.platform, rs.options.platforms[p]);
    for (const Table1Row* r : {&pl.table1.smc, &pl.table1.smc_clegg}) {
      EXPECT_EQ(r->run.status, RunStatus::kOk) << r->run.platform;
      EXPECT_EQ(r->run.platform, ToString(pl.platform));
      EXPECT_TRUE(r->result.log.has_value());  // for the figures
    }
    EXPECT_EQ(pl.table1.smc.run.controller, "SMC");
    EXPECT_EQ(pl.table1.smc_clegg.run.controller, "SMC+Clegg");
    EXPECT_FALSE(pl.integrator_check.has_value());
    for (const Claim& c : pl.claims) {
      EXPECT_EQ(c.holds, c.smc_clegg < c.smc) << c.platform << " " << c.metric;
      EXPECT_NEAR(c.delta_percent, 100 * (c.smc - c.smc_clegg) / c.smc, 1e-9);
    }
    // Three gain sets, two 4 x 3 maps, the sweeps with every value.
    EXPECT_EQ(pl.stability.smc_flow.result.mode, ResetMode::kFlow);
    EXPECT_EQ(pl.stability.smc_clegg_flow.result.mode, ResetMode::kFlow);
    EXPECT_EQ(pl.stability.smc_clegg_reset.result.mode, ResetMode::kResetEverySample);
    EXPECT_EQ(pl.stability.smc_flow.controller, "SMC");
    EXPECT_EQ(pl.stability.smc_clegg_reset.controller, "SMC+Clegg");
    for (const StabilityMapRow* m : {&pl.map_flow, &pl.map_reset}) {
      EXPECT_EQ(m->map.radius.size(), 12u);
      EXPECT_EQ(m->map.radius.rows(), 4u);
      EXPECT_EQ(m->map.radius.cols(), 3u);
    }
    EXPECT_EQ(pl.map_flow.map.mode, ResetMode::kFlow);
    EXPECT_EQ(pl.map_reset.map.mode, ResetMode::kResetEverySample);
    EXPECT_EQ(pl.k_cl.points.size(), 3u);
    for (const ControllerPair<Sweep>* sw : {&pl.sample_time, &pl.noise, &pl.saturation}) {
      EXPECT_EQ(sw->smc.points.size(), 2u) << sw->smc.name;
      EXPECT_EQ(sw->smc_clegg.points.size(), 2u) << sw->smc.name;
      for (const SweepPoint& pt : sw->smc.points) EXPECT_EQ(pt.run.controller, "SMC");
      for (const SweepPoint& pt : sw->smc_clegg.points) EXPECT_EQ(pt.run.controller, "SMC+Clegg");
    }
  }
  ASSERT_EQ(rep.monte_carlo.size(), 1u);
  EXPECT_EQ(rep.monte_carlo[0].draws.size(), 4u);
  // B does not reach the kinematic variant nor the compensated one (whose
  // inner loop cancels the plant's own B exactly).
  ASSERT_EQ(rep.b_invariance.size(), 2u);
  for (const BInvariance& b : rep.b_invariance) EXPECT_LT(b.max_rel_diff, 1e-9) << b.platform;

  // The --json contract of the issue.
  const auto j = nlohmann::json::parse(ReproductionJson(rep, true));
  ASSERT_EQ(j["table1"].size(), 6u);
  for (const auto& row : j["table1"])
    for (const char* key : {"platform", "controller", "status", "IAE", "ISE", "TVu", "TVu_D", "max_error"})
      EXPECT_TRUE(row.contains(key)) << key;
  ASSERT_EQ(j["claims"].size(), 12u);
  for (const auto& c : j["claims"]) {
    EXPECT_TRUE(c["holds"].is_boolean());
    EXPECT_TRUE(c.contains("platform"));
    EXPECT_TRUE(c.contains("metric"));
  }
  EXPECT_FALSE(j["monte_carlo"][0].contains("draws"));  // compact
  // The same tables agree with themselves, and a second run on one thread
  // agrees with the first.
  ReproduceOptions one_thread = rs.options;
  one_thread.threads = 1;
  const Reproduction again = RunReproduction(rs.study, one_thread);
  EXPECT_EQ(again.threads, 1);
  const auto diffs = CompareTablesJson(ReproductionJson(rep), ReproductionJson(again));
  EXPECT_TRUE(diffs.empty()) << diffs.front();
  // Not just within tolerance: the same numbers, whatever the thread count.
  EXPECT_EQ(WithoutTimes(nlohmann::json::parse(ReproductionJson(rep))),
            WithoutTimes(nlohmann::json::parse(ReproductionJson(again))));
}

TEST(Reproduction, ItsStudiesAreThePublicAnalysesOnEachVariant) {
  ReproduceStudy rs = ParseReproduceStudy(testing_util::kShortReproduceStudy, "short.yaml");
  rs.options.platforms = {PlatformMode::kCompensated};
  rs.options.monte_carlo.platforms = {PlatformMode::kDynamic};  // not among `platforms`: allowed
  rs.options.monte_carlo.runs = 2;
  const Reproduction rep = RunReproduction(rs.study, rs.options);
  ASSERT_EQ(rep.platforms.size(), 1u);
  const PlatformReproduction& pl = rep.platforms[0];
  const ReproduceOptions& o = rs.options;
  Scenario s = rs.study.scenario;  // `integrator: study`: the study's own
  s.plant.platform = PlatformMode::kCompensated;
  const ControllerConfig& smc = rep.smc;
  const ControllerConfig& clegg = rep.smc_clegg;

  const Table1Row t = RunTable1Row(s, smc, o.tail_window, o.tracking_bound);
  ExpectSameMetrics(pl.table1.smc.run.metrics, t.run.metrics);
  EXPECT_EQ(pl.table1.smc.evidence.tail_max_error, t.evidence.tail_max_error);
  const Claims claims = CompareClaims(pl.table1, o.tail_window);
  for (std::size_t m = 0; m < claims.size(); ++m) {
    EXPECT_EQ(pl.claims[m].delta_percent, claims[m].delta_percent);
    EXPECT_EQ(pl.claims[m].holds, claims[m].holds);
  }
  const auto same_sweep = [](const Sweep& a, const Sweep& b) {
    ASSERT_EQ(a.points.size(), b.points.size()) << a.name;
    EXPECT_EQ(a.name, b.name);
    for (std::size_t v = 0; v < a.points.size(); ++v) {
      EXPECT_EQ(a.points[v].value, b.points[v].value) << a.name;
      ExpectSameMetrics(a.points[v].run.metrics, b.points[v].run.metrics);
    }
  };
  same_sweep(pl.k_cl, RunKclSweep(s, clegg, o.k_cl, 2));
  same_sweep(pl.sample_time.smc, RunSampleTimeSweep(s, smc, o.sample_times, 2));
  same_sweep(pl.noise.smc_clegg, RunNoiseSweep(s, clegg, o.noise_levels, 2));
  same_sweep(pl.saturation.smc, RunSaturationSweep(s, smc, o.saturation_levels, o.saturation_base, 2));

  // The reset map: SMC+Clegg's law at the SMC controller's delta (no
  // stability_map.delta in the study).
  ControllerConfig at_delta = clegg;
  at_delta.delta = smc.delta;
  const StabilityMap map =
      ComputeStabilityMap(s, at_delta, ResetMode::kResetEverySample, o.map_lambda1, o.map_k_d, o.stability, 2);
  EXPECT_EQ(pl.map_reset.map.radius, map.radius);
  EXPECT_EQ(pl.map_reset.map.verdict, map.verdict);
  EXPECT_EQ(pl.map_reset.map.k_cl, clegg.k_cl);
  EXPECT_EQ(pl.stability.smc_clegg_reset.result.radius_excluding_neutral,
            AnalyseLocalStability(s, clegg, ResetMode::kResetEverySample, o.stability).radius_excluding_neutral);

  ASSERT_EQ(rep.monte_carlo.size(), 1u);
  Scenario dynamic = s;
  dynamic.plant.platform = PlatformMode::kDynamic;
  const MonteCarloResult mc = RunMonteCarlo(dynamic, smc, clegg, o.monte_carlo, 2);
  ASSERT_EQ(rep.monte_carlo[0].draws.size(), 2u);
  for (std::size_t n = 0; n < 2; ++n) {
    EXPECT_EQ(rep.monte_carlo[0].draws[n].B, mc.draws[n].B);
    ExpectSameMetrics(rep.monte_carlo[0].draws[n].smc_clegg.metrics, mc.draws[n].smc_clegg.metrics);
  }
  EXPECT_EQ(rep.monte_carlo[0].clegg_IAE.mean, mc.clegg_IAE.mean);
  // compensated is not in the Monte-Carlo: its invariance to B is shown instead.
  ASSERT_EQ(rep.b_invariance.size(), 1u);
  EXPECT_EQ(rep.b_invariance[0].platform, "compensated");
}

}  // namespace
}  // namespace cleggtune
