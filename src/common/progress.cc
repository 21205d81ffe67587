#include "cleggtune/common/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "cleggtune/common/number_format.h"

namespace cleggtune {

ProgressMeter::ProgressMeter(std::string unit, double total, double start_time, double window, int decimals)
    : unit_(std::move(unit)), total_(total), window_(window > 0 ? window : 10.0), decimals_(decimals) {
  samples_.push_back({start_time, 0.0});
}

void ProgressMeter::Pause(double t) {
  if (paused_) return;
  paused_ = true;
  pause_start_ = std::max(t, samples_.back().t + paused_total_);
}

void ProgressMeter::Update(double t_clock, double done) {
  bool resumed = false;
  if (paused_) {
    if (t_clock < pause_start_) return;
    paused_total_ += t_clock - pause_start_;
    paused_ = false;
    resumed = true;
  }
  const double t = t_clock - paused_total_;  // active time
  if (t < samples_.back().t) return;
  if (done < samples_.back().done) {
    // A new phase counting from less: the old slope is meaningless.
    samples_.clear();
    samples_.push_back({t, done});
    return;
  }
  if (resumed) {
    // What finished across the pause took no active time that we know of:
    // it moves the whole history up instead of steepening the slope.
    const double jump = done - samples_.back().done;
    for (Sample& s : samples_) s.done += jump;
  }
  if (t == samples_.back().t) {
    samples_.back().done = done;
  } else {
    samples_.push_back({t, done});
  }
  // Keep one anchor at or before t - window: the slope then spans at least
  // the window once the history is long enough.
  while (samples_.size() >= 2 && samples_[1].t <= t - window_) samples_.pop_front();
}

std::optional<double> ProgressMeter::Rate() const {
  if (samples_.size() < 2) return std::nullopt;
  const Sample& a = samples_.front();
  const Sample& b = samples_.back();
  const double span = b.t - a.t;
  // Nothing finished within the window (the first report of a phase at
  // iteration 0, a stall): a rate of 0 would promise no end at all.
  if (!(span > 0) || !(b.done > a.done)) return std::nullopt;
  return (b.done - a.done) / span;
}

std::optional<double> ProgressMeter::SecondsLeft() const {
  const double left = total_ - done();
  if (!(left > 0)) return 0.0;
  const std::optional<double> rate = Rate();
  if (!rate || !(*rate > 0)) return std::nullopt;
  return left / *rate;
}

std::string ProgressMeter::Count() const {
  return Fixed(done(), decimals_) + "/" + Fixed(total_, decimals_) + " " + unit_;
}

std::string ProgressMeter::CountAndRate() const {
  std::string text = Count();
  if (const std::optional<double> rate = Rate()) text += ", " + FormatRate(*rate, unit_);
  return text;
}

std::string ProgressMeter::Line() const {
  std::string text = CountAndRate();
  if (const std::string left = TimeLeftText({this}); !left.empty()) text += ", " + left;
  return text;
}

std::string TimeLeftText(const std::vector<const ProgressMeter*>& meters) {
  double known = 0.0;
  bool unknown = false;
  for (const ProgressMeter* m : meters) {
    if (const std::optional<double> s = m->SecondsLeft()) {
      known += *s;
    } else {
      unknown = true;
    }
  }
  if (unknown) return known > 0 ? "at least " + FormatDuration(known) + " left" : "";
  return FormatDuration(known) + " left";
}

std::string FormatDuration(double seconds) {
  const double s = std::max(0.0, seconds);
  char text[48];
  // Tenths below 10 s: at the end of a run a whole second is a large part
  // of what is left.
  if (s < 9.95) {
    std::snprintf(text, sizeof text, "%.1f s", s);
  } else if (s < 59.5) {
    std::snprintf(text, sizeof text, "%.0f s", s);
  } else if (s < 3599.5) {
    const long whole = std::lround(s);
    std::snprintf(text, sizeof text, "%ld min %02ld s", whole / 60, whole % 60);
  } else {
    const long minutes = std::lround(s / 60.0);
    std::snprintf(text, sizeof text, "%ld h %02ld min", minutes / 60, minutes % 60);
  }
  return text;
}

std::string FormatRate(double per_second, const std::string& unit) {
  const double r = std::max(0.0, per_second);
  return (r >= 9.5 ? Fixed(r, 0) : Significant(r, 2)) + " " + unit + "/s";
}

}  // namespace cleggtune
