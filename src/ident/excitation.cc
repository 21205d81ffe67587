#include "cleggtune/ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/ident/platform_simulation.h"

namespace cleggtune {
namespace {

// The loops over the samples (up to 1e8 of them) poll the flag every 4096.
inline void PollCancellation(std::size_t k) {
  if ((k & 4095u) == 0) ThrowIfCancelled();
}

// Feedback taps (1-based bit positions) of maximum-length Fibonacci LFSRs,
// orders 2..20 (primitive polynomials; the period is checked in the tests).
const std::vector<int>& Taps(int order) {
  static const std::vector<std::vector<int>> taps = {
      {}, {}, {2, 1}, {3, 2}, {4, 3}, {5, 3}, {6, 5}, {7, 6}, {8, 6, 5, 4}, {9, 5}, {10, 7},
      {11, 9}, {12, 11, 10, 4}, {13, 12, 11, 8}, {14, 13, 12, 2}, {15, 14}, {16, 15, 13, 4},
      {17, 14}, {18, 11}, {19, 18, 17, 14}, {20, 17}};
  return taps[order];
}

double Rms(const std::vector<double>& y) {
  double s = 0.0;
  for (double v : y) s += v * v;
  return y.empty() ? 0.0 : std::sqrt(s / y.size());
}

void Check(bool ok, std::ostringstream& why, const std::string& text) {
  if (!ok) why << text << "; ";
}

std::string Finish(std::ostringstream& why, std::string* error) {
  std::string s = why.str();
  if (!s.empty() && error) *error = s.substr(0, s.size() - 2);
  return s;
}

}  // namespace

Random::Random(std::uint64_t seed) : engine_(seed) {}

std::uint64_t Random::Bits() { return engine_(); }

double Random::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double Random::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

bool ExcitationSignal::IsValid(const std::string& name, std::string* error) const {
  std::ostringstream why;
  Check(std::isfinite(amplitude) && amplitude >= 0, why, name + ".amplitude = " + std::to_string(amplitude) + " must be >= 0");
  Check(std::isfinite(offset), why, name + ".offset must be finite");
  if (type == SignalType::kSteps || type == SignalType::kPrbs) {
    Check(std::isfinite(period) && period > 0, why, name + ".period = " + std::to_string(period) + " must be > 0");
  }
  if (type == SignalType::kPrbs) {
    Check(prbs_order >= 2 && prbs_order <= 20, why, name + ".prbs_order = " + std::to_string(prbs_order) + " must be in 2..20");
  }
  if (type == SignalType::kMultisine) {
    if (frequencies.empty()) {
      Check(f_min > 0 && f_max >= f_min && std::isfinite(f_max), why,
            name + ": need 0 < f_min <= f_max (got " + std::to_string(f_min) + ", " + std::to_string(f_max) + ")");
      Check(components >= 1, why, name + ".components must be >= 1");
    }
    for (double f : frequencies) Check(f > 0 && std::isfinite(f), why, name + ".frequencies must be > 0");
  }
  return Finish(why, error).empty();
}

std::vector<int> PrbsBits(int order, std::size_t count, std::uint64_t seed) {
  const std::vector<int>& taps = Taps(order);
  const std::uint32_t mask = (1u << order) - 1u;
  Random rng(seed);
  std::uint32_t reg = 0;
  while (reg == 0) reg = static_cast<std::uint32_t>(rng.Bits()) & mask;
  std::vector<int> bits(count);
  for (std::size_t i = 0; i < count; ++i) {
    bits[i] = static_cast<int>(reg & 1u);
    std::uint32_t feedback = 0;
    for (int tap : taps) feedback ^= (reg >> (order - tap)) & 1u;
    reg = ((reg >> 1) | (feedback << (order - 1))) & mask;
  }
  return bits;
}

std::vector<double> SampleSignal(const ExcitationSignal& s, const std::vector<double>& t,
                                 std::uint64_t seed) {
  std::vector<double> y(t.size(), s.offset);
  if (t.empty()) return y;
  const double t_end = t.back();
  switch (s.type) {
    case SignalType::kConstant:
      break;
    case SignalType::kSteps: {
      Random rng(seed);
      const std::size_t n = static_cast<std::size_t>(std::floor(t_end / s.period)) + 1;
      std::vector<double> level(n);
      for (double& l : level) l = 2.0 * rng.Uniform() - 1.0;
      for (std::size_t k = 0; k < t.size(); ++k) {
        const std::size_t j = std::min(n - 1, static_cast<std::size_t>(std::floor(t[k] / s.period)));
        y[k] += s.amplitude * level[j];
      }
      break;
    }
    case SignalType::kPrbs: {
      const std::size_t n = static_cast<std::size_t>(std::floor(t_end / s.period)) + 1;
      const std::vector<int> bits = PrbsBits(s.prbs_order, n, seed);
      for (std::size_t k = 0; k < t.size(); ++k) {
        const std::size_t j = std::min(n - 1, static_cast<std::size_t>(std::floor(t[k] / s.period)));
        y[k] += s.amplitude * (bits[j] ? 1.0 : -1.0);
      }
      break;
    }
    case SignalType::kMultisine: {
      std::vector<double> f = s.frequencies;
      if (f.empty()) {
        for (int i = 0; i < s.components; ++i) {
          const double x = s.components == 1 ? 0.0 : static_cast<double>(i) / (s.components - 1);
          f.push_back(s.f_min * std::pow(s.f_max / s.f_min, x));
        }
      }
      // Schroeder phases phi_i = -pi i (i - 1) / K keep the crest factor low.
      const int K = static_cast<int>(f.size());
      std::vector<double> raw(t.size(), 0.0);
      double peak = 0.0;
      for (std::size_t k = 0; k < t.size(); ++k) {
        PollCancellation(k);
        double v = 0.0;
        for (int i = 0; i < K; ++i) {
          const double phi = -std::numbers::pi * (i + 1) * i / K;
          v += std::sin(2.0 * std::numbers::pi * f[i] * t[k] + phi);
        }
        raw[k] = v;
        peak = std::max(peak, std::abs(v));
      }
      for (std::size_t k = 0; k < t.size(); ++k) y[k] += peak > 0 ? s.amplitude * raw[k] / peak : 0.0;
      break;
    }
  }
  return y;
}

bool ExcitationConfig::IsValid(std::string* error) const {
  std::ostringstream why;
  for (int i = 0; i < 6; ++i) {
    Check(std::isfinite(B[i]), why, "plant.B[" + std::to_string(i) + "] must be finite");
  }
  Check(B[0] > 0, why, "plant.B[0] (B1) must be > 0");
  Check(B[1] > 0, why, "plant.B[1] (B2) must be > 0");
  Check(std::isfinite(sample_time) && sample_time > 0, why, "excitation.sample_time must be > 0");
  Check(std::isfinite(duration) && duration >= 2 * sample_time, why,
        "excitation.duration must be at least two sample times");
  Check(std::isfinite(jitter) && jitter >= 0 && jitter < 0.5 * sample_time, why,
        "excitation.jitter = " + std::to_string(jitter) + " must be in [0, sample_time / 2)");
  Check(substeps >= 1 && substeps <= 10000, why, "integrator.substeps must be in 1..10000");
  Check(std::isfinite(u0) && std::isfinite(omega0), why, "initial_state must be finite");
  Check(u_noise_std >= 0 && omega_noise_std >= 0, why, "noise std must be >= 0");
  Check(outlier_fraction >= 0 && outlier_fraction <= 0.5, why, "noise.outlier_fraction must be in [0, 0.5]");
  Check(outlier_amplitude >= 0, why, "noise.outlier_amplitude must be >= 0");
  std::string e;
  if (!u_ref.IsValid("excitation.u_ref", &e)) why << e << "; ";
  if (!omega_ref.IsValid("excitation.omega_ref", &e)) why << e << "; ";
  const double nyquist = 0.5 / sample_time;
  for (const ExcitationSignal* s : {&u_ref, &omega_ref}) {
    if (s->type != SignalType::kMultisine) continue;
    double fmax = s->frequencies.empty() ? s->f_max : 0.0;
    for (double f : s->frequencies) fmax = std::max(fmax, f);
    Check(fmax < nyquist, why, "multisine frequency " + std::to_string(fmax) +
                                   " Hz is not below the Nyquist frequency " + std::to_string(nyquist) + " Hz");
  }
  return Finish(why, error).empty();
}

ExcitationResult GenerateExcitation(const ExcitationConfig& c) {
  std::string error;
  if (!c.IsValid(&error)) throw std::invalid_argument(error);
  const std::size_t n = static_cast<std::size_t>(std::llround(c.duration / c.sample_time));
  Random seeds(c.seed);
  const std::uint64_t u_seed = seeds.Bits(), omega_seed = seeds.Bits(), jitter_seed = seeds.Bits();

  ExcitationResult r;
  PlatformLog& log = r.log;
  log.source = "excite";
  log.t.resize(n);
  Random jitter_rng(jitter_seed);
  for (std::size_t k = 0; k < n; ++k) {
    log.t[k] = k * c.sample_time;
    if (k > 0 && c.jitter > 0) log.t[k] += (2.0 * jitter_rng.Uniform() - 1.0) * c.jitter;
  }
  // A single-rate log: each sample's command switches at its stamp.
  log.command.t = log.t;
  log.command.u_ref = SampleSignal(c.u_ref, log.t, u_seed);
  log.command.omega_ref = SampleSignal(c.omega_ref, log.t, omega_seed);

  r.u_true.resize(n);
  r.omega_true.resize(n);
  // The inputs switch at the (jittered) stamps and are held in between, so
  // every interval is a smooth IVP that RK4 with h = Ts / substeps solves to
  // ~(h / tau)^4 relative error (tau = B1/B4 ~ 0.26 s: ~1e-13 at 0.5 ms).
  const double max_step = c.sample_time / c.substeps;
  const bool finite = SimulatePlatform<double, double>(
      c.B.data(), c.u0, c.omega0, log, n, InputHold::kZeroOrderHold, max_step,
      [&](std::size_t k, double u, double omega) {
        PollCancellation(k);
        r.u_true[k] = u;
        r.omega_true[k] = omega;
      });
  if (!finite) {
    throw std::runtime_error("excite: the platform simulation left the finite numbers; check B and the excitation");
  }

  r.u_noise_std = c.relative_noise ? c.u_noise_std * Rms(r.u_true) : c.u_noise_std;
  r.omega_noise_std = c.relative_noise ? c.omega_noise_std * Rms(r.omega_true) : c.omega_noise_std;
  Random noise(c.noise_seed);
  log.u.resize(n);
  log.omega.resize(n);
  for (std::size_t k = 0; k < n; ++k) log.u[k] = r.u_true[k] + r.u_noise_std * noise.Normal();
  for (std::size_t k = 0; k < n; ++k) log.omega[k] = r.omega_true[k] + r.omega_noise_std * noise.Normal();

  if (c.outlier_fraction > 0) {
    const std::size_t m = static_cast<std::size_t>(std::llround(c.outlier_fraction * n));
    for (int output = 0; output < 2; ++output) {
      const std::vector<double>& truth = output == 0 ? r.u_true : r.omega_true;
      std::vector<double>& y = output == 0 ? log.u : log.omega;
      const double amplitude =
          c.relative_noise ? c.outlier_amplitude * Rms(truth) : c.outlier_amplitude;
      // Partial Fisher-Yates: m distinct samples.
      std::vector<std::size_t> index(n);
      for (std::size_t k = 0; k < n; ++k) index[k] = k;
      for (std::size_t i = 0; i < m; ++i) {
        const std::size_t j = i + static_cast<std::size_t>(noise.Uniform() * (n - i));
        std::swap(index[i], index[std::min(j, n - 1)]);
        const std::size_t k = index[i];
        const double sign = noise.Uniform() < 0.5 ? -1.0 : 1.0;
        y[k] = truth[k] + sign * amplitude * (0.5 + 0.5 * noise.Uniform());
      }
      r.outliers += m;
    }
  }
  return r;
}

}  // namespace cleggtune
