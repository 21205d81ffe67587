#include "cleggtune/tuning/robust.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/common/rng.h"
#include "schema/archives.h"
#include "schema/json_archive.h"
#include "tuning/robust_file.h"

namespace cleggtune::tuning {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

Matrix6 ToMatrix(const std::array<double, 36>& c) {
  Matrix6 m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = c[static_cast<std::size_t>(6 * i + j)];
  return m;
}

// Why a 6 x 6 matrix is not a covariance ("" when it is one): finite,
// symmetric to rounding, and positive semi-definite (every pivot of the
// LDLT factorisation >= -1e-12 times the largest diagonal entry).
std::string CovarianceError(const Matrix6& m) {
  if (!m.allFinite()) return "must be finite";
  const double scale = std::max(m.diagonal().cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  for (int i = 0; i < 6; ++i) {
    if (m(i, i) < 0) return "has a negative variance on the diagonal (B" + std::to_string(i + 1) + ")";
    for (int j = 0; j < i; ++j) {
      if (std::abs(m(i, j) - m(j, i)) > 1e-9 * scale)
        return "is not symmetric (entries " + std::to_string(i * 6 + j) + " and " + std::to_string(j * 6 + i) +
               " differ)";
    }
  }
  const Eigen::LDLT<Matrix6> ldlt(m);
  if (ldlt.info() != Eigen::Success) return "cannot be factorised";
  if (ldlt.vectorD().minCoeff() < -1e-12 * scale) return "is not positive semi-definite";
  return "";
}

// A with A A^T = m for a positive semi-definite m: P^T L D^1/2 of Eigen's
// pivoted LDLT (m = P^T L D L^T P), tiny negative pivots of rounding set to 0.
Matrix6 SquareRoot(const Matrix6& m) {
  const Eigen::LDLT<Matrix6> ldlt(m);
  const Eigen::Matrix<double, 6, 1> d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  Matrix6 L = ldlt.matrixL();
  Matrix6 A = L * d.asDiagonal();
  return ldlt.transpositionsP().transpose() * A;
}

double Uniform(std::uint64_t* state) { return UniformFromBits(SplitMix64(state)); }

// Six standard normals by the Box-Muller transform (three pairs).
std::array<double, 6> Normals(std::uint64_t* state) {
  std::array<double, 6> z{};
  for (std::size_t i = 0; i < 6; i += 2) {
    const double u1 = 1.0 - Uniform(state);  // in (0, 1]: log(u1) is finite
    const double u2 = Uniform(state);
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    z[i] = r * std::cos(a);
    z[i + 1] = r * std::sin(a);
  }
  return z;
}

}  // namespace

std::array<double, 36> PlantUncertainty::Covariance() const {
  std::array<double, 36> c{};
  if (covariance && covariance->size() == 36) {
    std::copy(covariance->begin(), covariance->end(), c.begin());
  } else if (B_std) {
    for (std::size_t i = 0; i < 6; ++i) c[7 * i] = (*B_std)[i] * (*B_std)[i];
  }
  return c;
}

template <typename Archive>
void PlantUncertainty::Serialize(Archive* a) {
  a->Visit("from", &from,
           Key().OmitDefault().Doc("an identified.yaml of `cleggtune identify` (relative to this file): normal with its "
                                   "plant.B as mean and its identification.covariance"));
  a->Visit("B_std", &B_std,
           Key().OmitDefault().Unit("SI units").In(Range::NonNegative()).Doc(
               "independent normal around the mean with these standard deviations of B1..B6"));
  a->Visit("covariance", &covariance,
           Key().OmitDefault().Length(36).Doc("the 6 x 6 covariance of B1..B6, row-major (symmetric, positive "
                                              "semi-definite)"));
  a->Visit("mean", &mean, Key().OmitDefault().Unit("SI units").Doc("the mean of B1..B6 (default: the scenario's B)"));
  a->Visit("scale", &scale, Key().In(Range::NonNegative()).Doc("multiplies every standard deviation"));
  a->Visit("input_delay_mean", &input_delay_mean,
           Key().OmitDefault().Unit("s").In(Range::NonNegative()).Doc(
               "the mean of plant.input_delay drawn jointly with B (set by `from` when the identified.yaml estimated it)"));
  a->Visit("input_delay_covariance", &input_delay_covariance,
           Key().OmitDefault().Length(7).Doc(
               "[cov(d, B1), ..., cov(d, B6), var(d)] of the input delay d (s) with B; with input_delay_mean"));
  a->Check({"input_delay_covariance"}, [this]() -> std::string {
    if (input_delay_covariance.has_value() != input_delay_mean.has_value())
      return "input_delay_mean and input_delay_covariance go together";
    if (input_delay_covariance && !((*input_delay_covariance)[6] >= 0)) return "var(d), the last entry, must be >= 0";
    return "";
  });
  a->Check({"from", "B_std", "covariance"}, [this]() -> std::string {
    const int given = (from ? 1 : 0) + (B_std ? 1 : 0) + (covariance ? 1 : 0);
    if (given == 1) return "";
    return given == 0 ? "give the uncertainty of B: from (an identified.yaml), B_std or covariance"
                      : "give one of from, B_std and covariance, not " + std::to_string(given);
  });
  a->Check({"covariance"}, [this]() -> std::string {
    if (!covariance || covariance->size() != 36) return "";
    const std::string why = CovarianceError(ToMatrix(Covariance()));
    return why.empty() ? "" : "the covariance " + why;
  });
  a->Check({"mean"}, [this]() -> std::string {
    if (mean && !((*mean)[0] > 0 && (*mean)[1] > 0)) return "B1 and B2 of the mean must be > 0 (they divide eq. 9)";
    return "";
  });
}
CLEGGTUNE_SERIALIZE(PlantUncertainty);

template <typename Archive>
void RobustOptions::Serialize(Archive* a) {
  // The batched run holds S plants in lockstep: 4096 is its bound, stated
  // in the range so that `cleggtune keys` documents it.
  a->Visit("samples", &samples, Key().In(Range::Closed(1, 4096)).Doc("plant samples S per candidate (one batched run)"));
  a->Visit("seed", &seed, Key().Doc("seed of the plant samples (drawn once: every candidate sees the same plants)"));
  a->Visit("plant_uncertainty", &plant_uncertainty, Key().Doc("the normal distribution the samples of B are drawn from"));
  a->Visit("statistic", &statistic, Key().Doc("what every metric of a candidate becomes over its samples"));
  a->Visit("alpha", &alpha,
           Key().In(Range::GreaterThan(0.0).And(Range::AtMost(1.0))).Doc(
               "cvar: the share of worst samples averaged (ceil(alpha S) of them)"));
  a->Visit("nominal_front", &nominal_front,
           Key().Doc("also search the nominal front (the scenario's B) and evaluate it under the same samples"));
  a->Visit("noise_seeds", &noise_seeds,
           Key().OmitDefault().In(Range::Closed(0, 4096)).Doc(
               "noise sequences N (noise.seed, noise.seed + 1, ...): each plant sample runs under each of them, S x N "
               "robust samples, the same for every candidate; 0: the scenario's noise sequence only"));
  a->Check({"noise_seeds"}, [this]() -> std::string {
    return Members() > 4096 ? "samples x noise_seeds = " + std::to_string(Members()) +
                                  " robust samples; the batched run holds at most 4096"
                            : "";
  });
}
CLEGGTUNE_SERIALIZE(RobustOptions);

void LoadUncertaintyFile(const yaml::ConfigNode& from_node, PlantUncertainty* u) {
  const std::string path = from_node.ResolvePath(from_node.AsString());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    from_node.Fail("cannot open '" + path + "'" + (std::filesystem::exists(path, ec) ? ": not a regular file" : ": no such file"));
  const yaml::ConfigNode doc = yaml::LoadFile(path, "identified plant");
  if (const yaml::ConfigNode usable = doc["usable"];
      usable.IsPresent() && usable.IsScalar() && usable.AsString() == "false")
    from_node.Fail("'" + path + "' is marked `usable: false` (its identification failed the acceptance rule)");
  const yaml::ConfigNode B = doc["plant"]["B"];
  if (!B.IsPresent()) from_node.Fail("'" + path + "' has no plant.B (not an identified.yaml of `cleggtune identify`)");
  const yaml::ConfigNode cov = doc["identification"]["covariance"];
  if (!cov.IsPresent() || cov.IsNull())
    from_node.Fail("'" + path + "' has no identification.covariance (the full covariance of B1..B6); "
                   "identified.yaml files written before it was added hold only std: run `cleggtune identify` again");
  std::array<double, 6> mean = B.AsDoubleArray<6>();
  if (!(mean[0] > 0 && mean[1] > 0)) B.Fail("B1 and B2 must be > 0");
  const std::vector<yaml::ConfigNode> rows = cov.Items();
  // 7 x 7: B1..B6 and the estimated input delay (identify's 7th row and column).
  const std::size_t n = rows.size();
  if (n != 6 && n != 7)
    cov.Fail("expected 6 rows of 6 numbers (7 of 7 with input_delay), got " + std::to_string(rows.size()) + " rows");
  std::vector<double> c, delay_row;
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double> r = rows[i].AsDoubles(n);
    if (i < 6) c.insert(c.end(), r.begin(), r.begin() + 6);
    if (n == 7 && i < 6) delay_row.push_back(r[6]);
    if (i == 6) {
      for (std::size_t j = 0; j < 6; ++j) {
        if (std::abs(r[j] - delay_row[j]) > 1e-9 * std::max({std::abs(r[j]), std::abs(delay_row[j]), 1e-300}))
          rows[i].Fail("the covariance is not symmetric (row 7, column " + std::to_string(j + 1) + ")");
      }
      if (!(r[6] >= 0)) rows[i].Fail("var(input_delay), the last entry, must be >= 0");
      delay_row.push_back(r[6]);
    }
  }
  std::array<double, 36> ca{};
  std::copy(c.begin(), c.end(), ca.begin());
  if (const std::string why = CovarianceError(ToMatrix(ca)); !why.empty()) cov.Fail("the covariance " + why);
  u->from.reset();
  u->B_std.reset();
  u->covariance = c;
  u->mean = mean;
  u->source = path;
  u->input_delay_mean.reset();
  u->input_delay_covariance.reset();
  if (n == 7) {
    const yaml::ConfigNode d = doc["plant"]["input_delay"];
    if (!d.IsPresent()) cov.Fail("a 7 x 7 covariance needs plant.input_delay in '" + path + "'");
    u->input_delay_mean = d.AsDouble(Range::NonNegative());
    u->input_delay_covariance = delay_row;
  }
  if (const yaml::ConfigNode ident = doc["identification"]["identifiable"]; ident.IsPresent() && ident.IsSequence()) {
    std::string held;
    const std::vector<yaml::ConfigNode> items = ident.Items();
    for (std::size_t i = 0; i < items.size() && i < 6; ++i) {
      if (items[i].IsScalar() && items[i].AsString() == "false") held += (held.empty() ? "B" : ", B") + std::to_string(i + 1);
    }
    if (!held.empty())
      u->notes.push_back(held + " not identifiable in " + path +
                         ": their rows and columns of the covariance are zero, so they keep the identified values");
  }
}

std::vector<std::uint64_t> RobustNoiseSeeds(const RobustOptions& o, std::uint64_t scenario_seed) {
  std::vector<std::uint64_t> seeds;
  for (int j = 0; j < o.noise_seeds; ++j) seeds.push_back(scenario_seed + static_cast<std::uint64_t>(j));
  return seeds;
}

RobustMembers RobustMembersOf(const std::vector<PlatformB>& plants, const std::vector<std::uint64_t>& noise_seeds,
                              const std::vector<double>& input_delays) {
  if (!input_delays.empty() && input_delays.size() != plants.size())
    throw std::invalid_argument("one input delay per plant sample (" + std::to_string(plants.size()) + "), got " +
                                std::to_string(input_delays.size()));
  RobustMembers m;
  if (noise_seeds.empty()) {
    m.B = plants;
    m.input_delay = input_delays;
    return m;
  }
  for (std::uint64_t seed : noise_seeds) {
    for (std::size_t s = 0; s < plants.size(); ++s) {
      m.B.push_back(plants[s]);
      if (!input_delays.empty()) m.input_delay.push_back(input_delays[s]);
      m.noise_seeds.push_back(seed);
    }
  }
  return m;
}

PlantSamples DrawPlantSamples(const RobustOptions& o, const PlatformB& scenario_B) {
  PlantSamples out;
  const PlantUncertainty& u = o.plant_uncertainty;
  out.mean = u.mean ? *u.mean : scenario_B;
  const Matrix6 sigma = ToMatrix(u.Covariance()) * (u.scale * u.scale);
  if (const std::string why = CovarianceError(sigma); !why.empty())
    throw std::invalid_argument("robust.plant_uncertainty: the covariance " + why);
  for (int i = 0; i < 6; ++i) out.std[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, sigma(i, i)));
  const Matrix6 A = SquareRoot(sigma);
  constexpr int kMaxDraws = 1000;
  // The delay's conditional normal: gain = Sigma_BB^+ c (pseudo-inverse:
  // zero rows of fixed or unidentifiable B), variance var(d) - c^T gain.
  const bool delay = u.input_delay_mean && u.input_delay_covariance && u.input_delay_covariance->size() == 7;
  Eigen::Matrix<double, 6, 1> gain = Eigen::Matrix<double, 6, 1>::Zero();
  double sd_d = 0.0;
  if (delay) {
    Eigen::Matrix<double, 6, 1> c;
    for (int i = 0; i < 6; ++i) c[i] = (*u.input_delay_covariance)[static_cast<std::size_t>(i)] * u.scale * u.scale;
    const double var_d = (*u.input_delay_covariance)[6] * u.scale * u.scale;
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(sigma);
    const Eigen::Matrix<double, 6, 1> lambda = eig.eigenvalues();
    const double lmax = std::max(lambda.maxCoeff(), 0.0);
    Eigen::Matrix<double, 6, 1> inv = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 6; ++i) inv[i] = lambda[i] > 1e-12 * lmax ? 1.0 / lambda[i] : 0.0;
    gain = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose() * c;
    const double conditional = var_d - c.dot(gain);
    if (conditional < -1e-9 * std::max(var_d, std::numeric_limits<double>::min()))
      throw std::invalid_argument("robust.plant_uncertainty: the covariance of B and input_delay is not positive semi-definite");
    sd_d = std::sqrt(std::max(0.0, conditional));
  }
  for (int s = 0; s < o.samples; ++s) {
    std::uint64_t state = SplitMix64Hash(o.seed ^ SplitMix64Hash(static_cast<std::uint64_t>(s) + 1));
    PlatformB b{};
    for (int draw = 0;; ++draw) {
      if (draw == kMaxDraws)
        throw std::invalid_argument("robust.plant_uncertainty: " + std::to_string(kMaxDraws) +
                                    " draws of plant sample " + std::to_string(s) +
                                    " all had B1 <= 0 or B2 <= 0; the uncertainty is too wide for eq. 9");
      const std::array<double, 6> z = Normals(&state);
      Eigen::Matrix<double, 6, 1> zv;
      for (int i = 0; i < 6; ++i) zv[i] = z[static_cast<std::size_t>(i)];
      const Eigen::Matrix<double, 6, 1> d = A * zv;
      for (int i = 0; i < 6; ++i) b[static_cast<std::size_t>(i)] = out.mean[static_cast<std::size_t>(i)] + d[i];
      if (b[0] > 0 && b[1] > 0 && std::isfinite(b[0]) && std::isfinite(b[1])) break;
      ++out.redrawn;
    }
    out.B.push_back(b);
    if (delay) {
      // The delay from its normal conditional on this B, drawn after B from
      // the same generator (so B is what a 6 x 6 covariance gives).
      Eigen::Matrix<double, 6, 1> dB;
      for (int i = 0; i < 6; ++i) dB[i] = b[static_cast<std::size_t>(i)] - out.mean[static_cast<std::size_t>(i)];
      const double mean_d = *u.input_delay_mean + gain.dot(dB);
      double d = -1.0;
      for (int draw = 0; draw < kMaxDraws; ++draw) {
        d = mean_d + sd_d * Normals(&state)[0];
        if (d >= 0) break;
        ++out.delay_redrawn;
      }
      out.input_delay.push_back(d >= 0 ? d : 0.0);
    }
  }
  return out;
}

std::string PlantSamplesCsv(const std::vector<PlatformB>& samples, const std::vector<double>& input_delay) {
  const bool delays = !input_delay.empty() && input_delay.size() == samples.size();
  std::string s = delays ? "sample,B1,B2,B3,B4,B5,B6,input_delay\n" : "sample,B1,B2,B3,B4,B5,B6\n";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    s += std::to_string(i);
    for (double b : samples[i]) {
      s += ',';
      s += ShortestRoundTrip(b);
    }
    if (delays) {
      s += ',';
      s += ShortestRoundTrip(input_delay[i]);
    }
    s += "\n";
  }
  return s;
}

std::vector<PlatformB> ReadPlantSamplesCsv(const std::string& path) {
  // The CSV caps and the results-file size cap (common/csv.h); every B a
  // finite number, B1 and B2 > 0 (they divide eq. 9).
  InputFile file = InputFile::Open(path, "plant samples", kMaxResultsCsvBytes);
  const CsvTable csv = ReadCsvTable(file);
  const std::vector<std::string> expected = {"sample", "B1", "B2", "B3", "B4", "B5", "B6"};
  if (csv.header.size() < expected.size() || !std::equal(expected.begin(), expected.end(), csv.header.begin()))
    throw ConfigError(path, 1, "", "expected the header sample,B1,B2,B3,B4,B5,B6");
  // An 8th column: the samples' input delays (not part of the B returned).
  const std::size_t fields = csv.header.size() == 8 && csv.header[7] == "input_delay" ? 8 : 7;
  std::vector<PlatformB> out;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::vector<std::string>& cells = csv.rows[r];
    const int line = csv.lines[r];
    PlatformB b{};
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const std::string& cell = cells[k];
      const std::string key = k < expected.size() ? expected[k] : "";
      double x = 0;
      const char* begin = cell.data() + (!cell.empty() && cell[0] == '+' ? 1 : 0);
      const auto [ptr, ec] = std::from_chars(begin, cell.data() + cell.size(), x);
      if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size())
        throw ConfigError(path, line, key, "not a number: " + QuoteExcerpt(cell));
      if (!std::isfinite(x)) throw ConfigError(path, line, key, "not a finite number: " + QuoteExcerpt(cell));
      if ((k == 1 || k == 2) && !(x > 0))
        throw ConfigError(path, line, key, "must be > 0 (it divides eq. 9), got " + cell);
      if (k > 0 && k < 7) b[k - 1] = x;
    }
    if (cells.size() != fields)
      throw ConfigError(path, line, "", "expected " + std::to_string(fields) + " fields, got " + std::to_string(cells.size()));
    out.push_back(b);
  }
  if (out.empty()) throw ConfigError(path, 0, "", "no plant sample");
  return out;
}

int CvarCount(int samples, double alpha) {
  const double x = alpha * static_cast<double>(samples);
  const double nearest = std::round(x);
  const double m = std::abs(x - nearest) <= 1e-9 * std::max(1.0, x) ? nearest : std::ceil(x);
  return std::clamp(static_cast<int>(m), 1, std::max(samples, 1));
}

double RobustStatisticOf(const std::vector<double>& values, RobustStatistic statistic, double alpha) {
  if (values.empty()) return std::nan("");
  switch (statistic) {
    case RobustStatistic::kMean: {
      double sum = 0.0;
      for (double v : values) sum += v;
      return sum / static_cast<double>(values.size());
    }
    case RobustStatistic::kMax: {
      double m = values.front();
      for (double v : values) m = std::isnan(v) || v > m ? v : m;  // NaN wins: never feasible
      return m;
    }
    case RobustStatistic::kCvar: {
      std::vector<double> sorted = values;
      // Largest first; NaN first of all (it must not hide in the tail).
      std::sort(sorted.begin(), sorted.end(), [](double a, double b) {
        if (std::isnan(a)) return !std::isnan(b);
        if (std::isnan(b)) return false;
        return a > b;
      });
      const int m = CvarCount(static_cast<int>(values.size()), alpha);
      double sum = 0.0;
      for (int i = 0; i < m; ++i) sum += sorted[static_cast<std::size_t>(i)];
      return sum / static_cast<double>(m);
    }
  }
  return std::nan("");
}

// ---- the robust problem ----

RobustClosedLoopProblem::RobustClosedLoopProblem(const ClosedLoop& nominal, const BatchedClosedLoop& batch,
                                                 RobustStatistic statistic, double alpha, ControllerConfig base,
                                                 SearchSpace space, std::vector<std::string> parameter_names)
    : ClosedLoopProblem(nominal, std::move(base), std::move(space), std::move(parameter_names)),
      batch_(batch), statistic_(statistic), alpha_(alpha) {}

Evaluation RobustClosedLoopProblem::Evaluate(const std::vector<double>& x) const {
  return EvaluateController(Controller(x));
}

Evaluation RobustClosedLoopProblem::EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const {
  return EvaluateController(Controller(x), limits);
}

Evaluation RobustClosedLoopProblem::Summarise(const BatchRunResult& runs) const {
  const long n = batch_.scenario().simulation.NumSamples();
  const double Ts = batch_.scenario().simulation.sample_time;
  Evaluation e;
  e.completed = true;
  long min_samples = n;
  int first = -1;  // the sample that decided the candidate's fate
  for (std::size_t m = 0; m < runs.members.size(); ++m) {
    const RunResult& r = runs.members[m];
    min_samples = std::min(min_samples, r.samples);
    if (r.status == RunStatus::kOk) continue;
    e.completed = false;
    // The earliest stop; at a tie a failure of the sample itself before the
    // batch's stop of the others (kConstraint).
    if (first < 0) {
      first = static_cast<int>(m);
      continue;
    }
    const RunResult& f = runs.members[static_cast<std::size_t>(first)];
    if (r.samples < f.samples ||
        (r.samples == f.samples && f.status == RunStatus::kConstraint && r.status != RunStatus::kConstraint))
      first = static_cast<int>(m);
  }
  if (e.completed) {
    e.status = "ok";
    e.progress = 1.0;
  } else {
    const RunResult& f = runs.members[static_cast<std::size_t>(first)];
    e.status = ToString(f.status);
    e.progress = n > 0 ? static_cast<double>(min_samples) / static_cast<double>(n) : 1.0;
    // With noise seeds the members are seed-major (RobustMembersOf): name
    // the plant sample and the noise.seed, each as a user can rerun it.
    const std::vector<std::uint64_t>& seeds = batch_.noise_seeds();
    std::string which = "plant sample " + std::to_string(first);
    if (!seeds.empty()) {
      std::size_t plants = 0;
      while (plants < seeds.size() && seeds[plants] == seeds[0]) ++plants;
      which = "plant sample " + std::to_string(static_cast<std::size_t>(first) % plants) + " under noise.seed " +
              std::to_string(seeds[static_cast<std::size_t>(first)]);
    }
    e.message = which + ": " + f.message;
  }
  const std::vector<std::string> names = RunMetricNames();
  e.metrics.assign(names.size(), 0.0);
  std::vector<double> values(runs.members.size());
  for (int i = 0; i < kSamplesIndex; ++i) {  // the catalogue's metrics: the statistic
    for (std::size_t m = 0; m < runs.members.size(); ++m) values[m] = RunMetric(runs.members[m].metrics, i, Ts);
    e.metrics[static_cast<std::size_t>(i)] = RobustStatisticOf(values, statistic_, alpha_);
  }
  double min_stop = std::numeric_limits<double>::infinity();
  for (const RunResult& r : runs.members) min_stop = std::min(min_stop, r.stop_time);
  e.metrics[kSamplesIndex] = static_cast<double>(min_samples);
  e.metrics[kStopTimeIndex] = runs.members.empty() ? 0.0 : min_stop;
  return e;
}

Evaluation RobustClosedLoopProblem::EvaluateController(const ControllerConfig& controller,
                                                       const EvaluationLimits& limits, BatchRunResult* out) const {
  const long n = batch_.scenario().simulation.NumSamples();
  const double Ts = batch_.scenario().simulation.sample_time;
  ExceedanceWatch watch(limits, n, RunMetricNames());
  BatchRunOptions options;
  // The search stops between evaluations on Ctrl-C: a batch cut off halfway
  // must never be archived as a result (as ClosedLoopProblem's runs).
  options.cancel = nullptr;
  const bool watching = !limits.max_bounds.empty();
  if (watching || limits.early_stop) {
    std::vector<double> values(static_cast<std::size_t>(batch_.size()));
    options.stop_after_sample = [&, values](const std::vector<Metrics>& running, int stopped_early) mutable {
      long samples = 0;
      for (const Metrics& m : running) samples = std::max(samples, m.samples);
      std::string why;
      if (watching) {
        why = watch.Observe(samples, [&](int metric) {
          for (std::size_t m = 0; m < running.size(); ++m) values[m] = RunMetric(running[m], metric, Ts);
          return RobustStatisticOf(values, statistic_, alpha_);
        });
      }
      if (stopped_early > 0) {
        // A failed sample makes the candidate infeasible: nothing after
        // this sample is recorded, and with early_stop the batch ends.
        watch.MarkDecided();
        if (limits.early_stop && why.empty()) why = "a plant sample stopped early";
      }
      return limits.early_stop ? why : std::string();
    };
  }
  BatchRunResult runs = batch_.Run(controller, options);
  Evaluation e = Summarise(runs);
  if (watching) e.exceeded = watch.exceeded();
  if (out) *out = std::move(runs);
  return e;
}

}  // namespace cleggtune::tuning
