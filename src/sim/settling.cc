#include "cleggtune/sim/settling.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cleggtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

// t (s) and e (m) of consecutive samples ending at the run's last one.
RunEvidence EvidenceOf(const std::vector<double>& t, const std::vector<TaskVector>& e, RunStatus status,
                       double tail_window, double tracking_bound, OscillationSearch search,
                       std::size_t max_samples) {
  RunEvidence ev;
  if (t.empty()) return ev;
  ev.available = true;
  const std::size_t n_all = t.size();
  const double t_end = t.back();
  ev.tail_start = std::max(0.0, t_end - tail_window);
  std::size_t first = 0;
  while (first < n_all && t[first] < ev.tail_start - 1e-12) ++first;
  const std::size_t n = n_all - first;
  double sum_sq = 0.0;
  for (std::size_t k = first; k < n_all; ++k) {
    const double err = e[k].norm();
    ev.tail_max_error = std::max(ev.tail_max_error, err);
    sum_sq += err * err;
  }
  ev.tail_rms_error = n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
  ev.tracks = status == RunStatus::kOk && ev.tail_max_error < tracking_bound;

  // Strongest oscillation of e over the tail: a direct DFT of each axis
  // (mean removed) at the bins m / (n Ts), m = 1 .. n/2.
  const bool wanted = search == OscillationSearch::kAlways || !ev.tracks;
  if (wanted && n >= 8 && n <= max_samples) {
    const double Ts = n_all > 1 ? t[1] - t[0] : 1.0;
    double best = 0.0, best_hz = 0.0;
    for (int axis = 0; axis < kTaskSize; ++axis) {
      double mean = 0.0;
      for (std::size_t k = first; k < n_all; ++k) mean += e[k][axis];
      mean /= static_cast<double>(n);
      for (std::size_t m = 1; m <= n / 2; ++m) {
        double re = 0.0, im = 0.0;
        const double w = 2.0 * kPi * static_cast<double>(m) / static_cast<double>(n);
        for (std::size_t k = 0; k < n; ++k) {
          const double v = e[first + k][axis] - mean;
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
  return ev;
}

}  // namespace

RunEvidence ComputeEvidence(const RunResult& result, double tail_window, double tracking_bound,
                            OscillationSearch search, std::size_t max_oscillation_samples) {
  if (result.log && !result.log->t.empty())
    return EvidenceOf(result.log->t, result.log->e, result.status, tail_window, tracking_bound, search,
                      max_oscillation_samples);
  if (result.tail)
    return EvidenceOf(result.tail->t, result.tail->e, result.status, tail_window, tracking_bound, search,
                      max_oscillation_samples);
  return RunEvidence{};
}

}  // namespace cleggtune
