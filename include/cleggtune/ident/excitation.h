// Synthetic identification experiments (`cleggtune excite`): drive the
// platform model (eq. 9) open loop with designed inputs on u_ref and
// omega_ref, sample it (optionally with jittered time stamps), and add seeded
// measurement noise and outliers to u and omega. This is how a user designs
// an experiment and how the tests get logs with a known answer.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

enum class SignalType {
  kConstant,   // offset
  kSteps,      // offset + amplitude * level, a new seeded level in [-1, 1] every `period` s
  kPrbs,       // offset +- amplitude, maximum-length LFSR of `prbs_order` bits, bit time `period`
  kMultisine,  // offset + amplitude * peak-normalised sum of sines (Schroeder phases)
};

template <>
struct EnumTable<SignalType> {
  static constexpr EnumEntry<SignalType> kEntries[] = {
      {SignalType::kConstant, "constant", "the offset alone"},
      {SignalType::kSteps, "steps", "offset + amplitude x a seeded level in [-1, 1], a new one every period"},
      {SignalType::kPrbs, "prbs",
       "offset +- amplitude, a maximum-length LFSR sequence of prbs_order bits, one bit per period"},
      {SignalType::kMultisine, "multisine",
       "offset + amplitude x a peak-normalised sum of sines (Schroeder phases)"},
  };
};

struct ExcitationSignal {
  SignalType type = SignalType::kMultisine;
  double amplitude = 0.3;  // peak deviation from offset (m/s or rad/s)
  double offset = 0.0;
  double period = 1.0;     // steps: level hold time; prbs: bit time (s)
  int prbs_order = 10;     // 2..20; the sequence repeats after 2^order - 1 bits
  // Multisine: the component frequencies (Hz); when empty, `components`
  // frequencies log-spaced on [f_min, f_max].
  std::vector<double> frequencies;
  double f_min = 0.05;
  double f_max = 2.0;
  int components = 10;

  // `name` prefixes the messages ("excitation.u_ref").
  bool IsValid(const std::string& name, std::string* error) const;
};

// The signal at the times t (s, increasing, t[0] >= 0); `seed` draws the step
// levels and the PRBS register's initial state.
std::vector<double> SampleSignal(const ExcitationSignal& signal, const std::vector<double>& t,
                                 std::uint64_t seed);

// Maximum-length PRBS bits (0/1) of an LFSR with `order` bits (2..20),
// starting from a nonzero register drawn from `seed`; period 2^order - 1.
std::vector<int> PrbsBits(int order, std::size_t count, std::uint64_t seed);

// omega_ref's default: PRBS +-0.8 rad/s with a 0.5 s bit time.
inline ExcitationSignal DefaultOmegaExcitation() {
  ExcitationSignal s;
  s.type = SignalType::kPrbs;
  s.amplitude = 0.8;
  s.period = 0.5;
  return s;
}

struct ExcitationConfig {
  std::array<double, 6> B{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};  // truth
  double duration = 60.0;     // s; samples k = 0 .. round(duration / sample_time) - 1
  double sample_time = 0.01;  // s
  // Time-stamp jitter: t_k = k Ts + U(-jitter, jitter) for k >= 1 (s, < Ts/2).
  // The inputs switch at the jittered stamps, as on a real logger.
  double jitter = 0.0;
  double u0 = 0.0, omega0 = 0.0;  // initial velocities (m/s, rad/s)
  ExcitationSignal u_ref;
  ExcitationSignal omega_ref = DefaultOmegaExcitation();
  // Integration of eq. 9 between samples: RK4 with this many substeps per
  // sample interval (inputs are held, so the solution is smooth inside it).
  int substeps = 20;
  // Gaussian measurement noise (m/s, rad/s, or a fraction of the noise-free
  // signal's RMS when `relative_noise`), and outliers: a fraction of the
  // samples of each output replaced by true + sign * amplitude * U(0.5, 1).
  double u_noise_std = 0.0;
  double omega_noise_std = 0.0;
  bool relative_noise = false;
  double outlier_fraction = 0.0;
  double outlier_amplitude = 0.0;
  std::uint64_t seed = 1;  // excitation levels and jitter
  std::uint64_t noise_seed = 2;

  bool IsValid(std::string* error) const;
};

struct ExcitationResult {
  PlatformLog log;                 // what a logger would record
  std::vector<double> u_true;      // noise-free u at the log's time stamps
  std::vector<double> omega_true;  // noise-free omega
  double u_noise_std = 0.0;        // absolute noise std actually used
  double omega_noise_std = 0.0;
  std::size_t outliers = 0;        // samples replaced, both outputs together
};

// Throws std::invalid_argument when `config.IsValid()` fails, and
// std::runtime_error if the simulation leaves the finite numbers.
ExcitationResult GenerateExcitation(const ExcitationConfig& config);

// Deterministic random numbers (same on every platform and standard library):
// mt19937_64 bits turned into U[0, 1) and Box-Muller normals.
class Random {
 public:
  explicit Random(std::uint64_t seed);
  double Uniform();  // [0, 1)
  double Normal();   // N(0, 1)
  std::uint64_t Bits();

 private:
  std::mt19937_64 engine_;  // its output sequence is fixed by the C++ standard
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace cleggtune
