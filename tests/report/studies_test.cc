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

namespace cleggtune {
namespace {

Scenario Short(PlatformMode mode, double duration = 4.0) {
  Scenario s;
  s.plant.platform = mode;
  s.simulation.duration = duration;
  s.simulation.integrator = {IntegratorMethod::kErk, 1e-8, 1e-10, 100000};
  s.reference.edge_time = 1.0;
  s.reference.side = 0.2;
  s.disturbances = {Disturbance{1.5, 1.7, Disturbance{}.input}};
  return s;
}

ControllerConfig Controller(const std::string& type) {
  ControllerConfig c;
  c.type = type;
  c.name = type == "smc" ? "SMC" : "SMC+Clegg";
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = 0.5;
  return c;
}

void ExpectSameMetrics(const Metrics& a, const Metrics& b) {
  EXPECT_EQ(a.IAE, b.IAE);
  EXPECT_EQ(a.ISE, b.ISE);
  EXPECT_EQ(a.TVu, b.TVu);
  EXPECT_EQ(a.TVu_D, b.TVu_D);
  EXPECT_EQ(a.max_error, b.max_error);
}

TEST(KclSweep, KclZeroPointEqualsTheSmcRun) {
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kCompensated}) {
    const Scenario s = Short(mode);
    const Sweep sweep = RunKclSweep(s, Controller("smc_clegg"), {0.0, 0.5, 1.0}, 2);
    ASSERT_EQ(sweep.points.size(), 3u);
    const RunResult smc = ClosedLoop(s).Run(Controller("smc"));
    ASSERT_EQ(sweep.points[0].run.status, RunStatus::kOk);
    EXPECT_EQ(sweep.points[0].value, 0.0);
    // K_Cl = 0 weights the reset integral by exactly zero (SPEC §2).
    ExpectSameMetrics(sweep.points[0].run.metrics, smc.metrics);
    // ... and K_Cl = 0.5 is a different law.
    EXPECT_NE(sweep.points[1].run.metrics.IAE, smc.metrics.IAE);
  }
}

TEST(MonteCarlo, ReproducibleForASeedAndIndependentOfThreads) {
  const Scenario s = Short(PlatformMode::kDynamic, 3.0);
  MonteCarloOptions o;
  o.runs = 6;
  o.band = 0.2;
  o.seed = 42;
  const auto smc = Controller("smc"), clegg = Controller("smc_clegg");
  const MonteCarloResult one = RunMonteCarlo(s, smc, clegg, o, 1);
  const MonteCarloResult three = RunMonteCarlo(s, smc, clegg, o, 3);
  const MonteCarloResult again = RunMonteCarlo(s, smc, clegg, o, 2);
  ASSERT_EQ(one.draws.size(), 6u);
  for (std::size_t i = 0; i < one.draws.size(); ++i) {
    EXPECT_EQ(one.draws[i].B, three.draws[i].B);
    EXPECT_EQ(one.draws[i].B, again.draws[i].B);
    ExpectSameMetrics(one.draws[i].smc.metrics, three.draws[i].smc.metrics);
    ExpectSameMetrics(one.draws[i].smc_clegg.metrics, three.draws[i].smc_clegg.metrics);
    ExpectSameMetrics(one.draws[i].smc_clegg.metrics, again.draws[i].smc_clegg.metrics);
  }
  EXPECT_EQ(one.share_clegg_better_IAE, three.share_clegg_better_IAE);
  EXPECT_EQ(one.smc_IAE.median, three.smc_IAE.median);
  // The draws differ from each other and the plant's B changes the result.
  EXPECT_NE(one.draws[0].B, one.draws[1].B);
  EXPECT_NE(one.draws[0].smc.metrics.IAE, one.draws[1].smc.metrics.IAE);
  // Another seed, other draws.
  o.seed = 43;
  EXPECT_NE(RunMonteCarlo(s, smc, clegg, o, 2).draws[0].B, one.draws[0].B);
}

TEST(MonteCarlo, DrawsStayInTheBandAndDependOnlyOnSeedAndIndex) {
  const std::array<double, 6> B = Scenario{}.plant.B;
  std::set<double> seen;
  for (int n = 0; n < 200; ++n) {
    const auto d = DrawB(B, 0.2, 7, n);
    EXPECT_EQ(d, DrawB(B, 0.2, 7, n));
    for (int i = 0; i < 6; ++i) {
      const double ratio = d[static_cast<std::size_t>(i)] / B[static_cast<std::size_t>(i)];
      EXPECT_GE(ratio, 0.8);
      EXPECT_LT(ratio, 1.2);
      seen.insert(ratio);
    }
  }
  EXPECT_EQ(seen.size(), 1200u);
  EXPECT_EQ(DrawB(B, 0.0, 7, 3), B);
}

TEST(Summarise, QuantilesInterpolateBetweenOrderStatistics) {
  const Distribution d = Summarise({4, 1, 3, 2, 5});
  EXPECT_EQ(d.count, 5);
  EXPECT_DOUBLE_EQ(d.mean, 3.0);
  EXPECT_DOUBLE_EQ(d.median, 3.0);
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.max, 5.0);
  EXPECT_DOUBLE_EQ(d.p05, 1.2);
  EXPECT_DOUBLE_EQ(d.p95, 4.8);
  EXPECT_DOUBLE_EQ(d.std, std::sqrt(2.5));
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
  std::size_t last_done = 0, total = 0;
  const Reproduction rep = RunReproduction(rs.study, rs.options, [&](const std::string&, std::size_t d, std::size_t t) {
    EXPECT_GT(d, last_done);
    last_done = d;
    total = t;
  });
  EXPECT_EQ(last_done, total);
  ASSERT_EQ(rep.table1.size(), 6u);
  ASSERT_EQ(rep.claims.size(), 12u);
  EXPECT_FALSE(rep.integrator_check.ran);  // `integrator: study`
  for (const Table1Row& r : rep.table1) EXPECT_EQ(r.run.status, RunStatus::kOk) << r.run.platform;
  for (const Claim& c : rep.claims) {
    EXPECT_EQ(c.holds, c.smc_clegg < c.smc) << c.platform << " " << c.metric;
    EXPECT_NEAR(c.delta_percent, 100 * (c.smc - c.smc_clegg) / c.smc, 1e-9);
  }
  EXPECT_EQ(rep.stability.size(), 9u);
  EXPECT_EQ(rep.maps_flow.size(), 3u);
  EXPECT_EQ(rep.maps_flow[0].map.radius.size(), 12u);
  EXPECT_EQ(rep.k_cl.points.size(), 9u);
  EXPECT_EQ(rep.sample_time.points.size(), 12u);
  EXPECT_EQ(rep.noise.points.size(), 12u);
  EXPECT_EQ(rep.saturation.points.size(), 12u);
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
  // The same tables agree with themselves, and a second run agrees with the first.
  const Reproduction again = RunReproduction(rs.study, rs.options);
  const auto diffs = CompareTablesJson(ReproductionJson(rep), ReproductionJson(again));
  EXPECT_TRUE(diffs.empty()) << diffs.front();
}

}  // namespace
}  // namespace cleggtune
