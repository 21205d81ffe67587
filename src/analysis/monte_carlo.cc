#include "cleggtune/analysis/monte_carlo.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "analysis/analysis_codec.h"
#include "cleggtune/common/rng.h"

namespace cleggtune {
namespace {

void Finish(MonteCarloResult* mc) {
  std::vector<double> a_iae, b_iae, a_tvu, b_tvu;
  int both = 0, better_iae = 0, better_tvu = 0, better_both = 0;
  for (const MonteCarloDraw& d : mc->draws) {
    const bool a_ok = d.smc.status == RunStatus::kOk;
    const bool b_ok = d.smc_clegg.status == RunStatus::kOk;
    if (a_ok) {
      a_iae.push_back(d.smc.metrics[Metric::kIAE]);
      a_tvu.push_back(d.smc.metrics[Metric::kTVu]);
    } else {
      ++mc->diverged_smc;
    }
    if (b_ok) {
      b_iae.push_back(d.smc_clegg.metrics[Metric::kIAE]);
      b_tvu.push_back(d.smc_clegg.metrics[Metric::kTVu]);
    } else {
      ++mc->diverged_clegg;
    }
    if (a_ok && b_ok) {
      ++both;
      const bool i = d.smc_clegg.metrics[Metric::kIAE] < d.smc.metrics[Metric::kIAE];
      const bool t = d.smc_clegg.metrics[Metric::kTVu] < d.smc.metrics[Metric::kTVu];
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

}  // namespace

bool MonteCarloOptions::IsValid(std::string* error) const {
  std::string why;
  if (runs < 0 || runs > 100000) why += "monte_carlo.runs must be in [0, 100000]; ";
  if (!(band >= 0 && band < 1)) why += "monte_carlo.band must be in [0, 1); ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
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
  for (std::size_t i = 0; i < B.size(); ++i) {
    const double u = UniformFromBits(rng());
    B[i] = nominal[i] * (1.0 + band * (2.0 * u - 1.0));
  }
  return B;
}

void AddMonteCarlo(const Scenario& scenario, const ControllerConfig& smc, const ControllerConfig& smc_clegg,
                   const MonteCarloOptions& options, MonteCarloResult* mc, TaskList* tasks) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  *mc = MonteCarloResult{};
  mc->platform = ToString(scenario.plant.platform);
  mc->draws.assign(static_cast<std::size_t>(options.runs), MonteCarloDraw{});
  const std::string phase = "monte carlo " + mc->platform;
  for (int n = 0; n < options.runs; ++n) {
    MonteCarloDraw& draw = mc->draws[static_cast<std::size_t>(n)];
    draw.index = n;
    draw.B = DrawB(scenario.plant.B, options.band, options.seed, n);
    for (int c = 0; c < 2; ++c) {
      tasks->Add(
          phase,
          [&draw, c, scenario, smc, smc_clegg] {
            Scenario s = scenario;
            // The `compensated` inner loop keeps the nominal B (the controller's
            // model of the platform) while the true B is drawn: a mismatch.
            if (s.plant.platform == PlatformMode::kCompensated) s.plant.nominal_B = scenario.plant.CompensationB();
            s.plant.B = draw.B;
            const ClosedLoop loop(s);
            const ControllerConfig& cc = c == 0 ? smc : smc_clegg;
            (c == 0 ? draw.smc : draw.smc_clegg) = ToRecord(ToString(s.plant.platform), loop.Run(cc));
          },
          [&draw, c](ByteCodec& codec) { Code(codec, c == 0 ? draw.smc : draw.smc_clegg); });
    }
  }
  tasks->Then([mc] { Finish(mc); });
}

MonteCarloResult RunMonteCarlo(const Scenario& scenario, const ControllerConfig& smc,
                               const ControllerConfig& smc_clegg, const MonteCarloOptions& options,
                               int threads, const std::function<void(std::size_t)>& done) {
  MonteCarloResult mc;
  TaskList tasks;
  AddMonteCarlo(scenario, smc, smc_clegg, options, &mc, &tasks);
  tasks.Run(threads, [&](const std::string&, std::size_t finished, std::size_t) {
    if (done) done(finished);
  });
  return mc;
}

}  // namespace cleggtune
