// Rate and time left of long work, for the progress lines the CLI draws.
// Arithmetic and text only: nothing here prints, and the caller supplies the
// clock (seconds on any monotonic clock), so the numbers can be checked with
// hand-made times.
//
//   ProgressMeter runs("runs", /*total=*/300, /*start=*/0.0);
//   runs.Update(4.0, 12);          // 12 of 300 done at t = 4 s
//   runs.Line();                   // "12/300 runs, 3 runs/s, 1 min 36 s left"
//
// The rate is the slope of `done` over a sliding window of the last
// `window` seconds (from the newest update at or before now - window to the
// newest update): it follows a change of pace (the long runs of a sample-time
// sweep, answers replayed from a cache) within one window, yet does not jump
// with every update. Until the window is filled the slope is taken from the
// start. The time left is (total - done) / rate.
//
// Work counted in several units that cannot be added (runs and
// linearisations) uses one meter per unit; TimeLeftText sums their times left.
// A meter whose work waits while another unit's runs is paused: its clock
// (and so its rate) counts only the time it was active, and while paused it
// keeps the last rate it measured.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace cleggtune {

class ProgressMeter {
 public:
  // `unit` is plural ("runs", "evaluations", "MiB"); `decimals` is how done
  // and total are written (0 for counts, 1 for MiB).
  ProgressMeter(std::string unit, double total, double start_time, double window = 10.0,
                int decimals = 0);

  // `done` of the total are finished at time t (s). Updates with an earlier t
  // than the last are ignored; `done` may go down (a restarted phase) and the
  // window then starts afresh.
  void Update(double t, double done);
  // From t until the next Update the work of this meter is not running
  // (another unit's is): that time is left out of its rate. A meter made
  // for a phase that starts later is paused at once.
  void Pause(double t);
  // The amount of work changed (a controller that stopped before its budget).
  void SetTotal(double total) { total_ = total; }

  double done() const { return samples_.back().done; }
  double total() const { return total_; }
  const std::string& unit() const { return unit_; }

  // Units per second over the window; nullopt until two updates span a
  // positive time with progress between them.
  std::optional<double> Rate() const;
  // 0 when done >= total; nullopt while the rate is unknown or zero.
  std::optional<double> SecondsLeft() const;

  // "12/300 runs, 3 runs/s, 1 min 36 s left"; parts that are unknown are
  // left out ("12/300 runs" before a rate is known).
  std::string Line() const;
  // "12/300 runs" / "12/300 runs, 3 runs/s": without the time left.
  std::string Count() const;
  std::string CountAndRate() const;

 private:
  struct Sample {
    double t, done;
  };
  std::string unit_;
  double total_;
  double window_;
  int decimals_;
  std::deque<Sample> samples_;  // oldest first, t in active time; never empty
  bool paused_ = false;
  double pause_start_ = 0.0;
  double paused_total_ = 0.0;   // s not counted in the active time
};

// The time left of all meters together: "6 s left"; "at least 6 s left"
// when a meter with work left has no rate yet (its share is unknown); ""
// when nothing is known.
std::string TimeLeftText(const std::vector<const ProgressMeter*>& meters);

// "0.4 s" (below 1 s), "6 s", "2 min 05 s", "1 h 02 min"; negative as 0.
std::string FormatDuration(double seconds);
// "45 runs/s", "2.5 runs/s", "0.031 runs/s": two significant digits below
// 10 per second, whole numbers above.
std::string FormatRate(double per_second, const std::string& unit);

}  // namespace cleggtune
