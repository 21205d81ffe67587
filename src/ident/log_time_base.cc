// The time base of a log, shared by the CSV and bag readers: raw stamps in
// the file's unit (chosen by `time_unit: auto` from the stamps) become
// seconds from the first command; measurements before it, and outside the
// window, are dropped.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {
namespace {

std::string Fmt(double v, int digits = 6) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

// The (upper) median, reordering `v` in place (no copy: v may hold the
// intervals of a 10-million-sample log).
double MedianInPlace(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

double SecondsPerUnit(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kSeconds: return 1.0;
    case TimeUnit::kMilliseconds: return 1e-3;
    case TimeUnit::kMicroseconds: return 1e-6;
    case TimeUnit::kNanoseconds: return 1e-9;
    case TimeUnit::kAuto: return 0.0;
  }
  return 0.0;
}

void FinishLogTimes(PlatformLog* log, double raw_base, TimeUnit unit,
                    const std::optional<std::array<double, 2>>& window, const std::string& key,
                    int header_line) {
  LogTimeBase& tb = log->time;
  const double first_command = log->command.t.empty() ? 0.0 : log->command.t.front();
  std::vector<double> steps;
  steps.reserve(log->t.size());
  for (std::size_t k = 1; k < log->t.size(); ++k) steps.push_back(log->t[k] - log->t[k - 1]);
  const double raw_step = MedianInPlace(steps);
  const bool have_steps = !steps.empty();
  steps = {};  // free it before the log is transformed
  const double raw_origin = raw_base + first_command;
  auto is_date = [](double seconds) { return seconds >= 946684800.0 && seconds < 4102444800.0; };  // 2000..2100
  const TimeUnit units[4] = {TimeUnit::kSeconds, TimeUnit::kMilliseconds, TimeUnit::kMicroseconds,
                             TimeUnit::kNanoseconds};
  tb.detected = unit == TimeUnit::kAuto;
  if (unit == TimeUnit::kAuto) {
    TimeUnit chosen = TimeUnit::kAuto;
    for (TimeUnit u : units) {
      if (is_date(raw_origin * SecondsPerUnit(u))) {
        chosen = u;
        tb.reason = std::string("the first stamp ") + Fmt(raw_origin, 13) + " is a date since the epoch in " +
                    ToString(u);
      }
    }
    if (chosen == TimeUnit::kAuto && !have_steps) {
      chosen = TimeUnit::kSeconds;
      tb.reason = "a single measurement: seconds assumed";
    }
    if (chosen == TimeUnit::kAuto) {
      double best = std::numeric_limits<double>::infinity();
      for (TimeUnit u : units) {
        const double step = raw_step * SecondsPerUnit(u);
        if (!(step >= kMinMedianInterval && step <= kMaxMedianInterval)) continue;
        const double distance = std::abs(std::log10(step / 0.01));
        if (distance < best) {
          best = distance;
          chosen = u;
        }
      }
      if (chosen == TimeUnit::kAuto) {
        throw ConfigError(log->source, header_line, key + ".time_unit",
                          "time_unit: auto cannot tell the unit of the stamps: the median step " + Fmt(raw_step) +
                              " (in the file's unit) is outside [1e-4, 1] s in s, ms, us and ns alike; give "
                              "time_unit: s | ms | us | ns");
      }
      tb.reason = std::string("median step ") + Fmt(raw_step) + " is " + Fmt(raw_step * SecondsPerUnit(chosen)) +
                  " s in " + ToString(chosen) + ", the unit that puts it nearest 10 ms";
    }
    unit = chosen;
  }
  tb.unit = unit;
  const double scale = SecondsPerUnit(unit);
  tb.origin_seconds = raw_origin * scale;
  tb.epoch = is_date(tb.origin_seconds);
  for (double& t : log->command.t) t = (t - first_command) * scale;
  for (double& t : log->t) t = (t - first_command) * scale;
  tb.median_interval = raw_step * scale;
  if (have_steps && !(tb.median_interval >= kMinMedianInterval && tb.median_interval <= kMaxMedianInterval)) {
    throw ConfigError(log->source, header_line, key + ".time_unit",
                      "the median interval between measurements is " + Fmt(tb.median_interval) + " s with time_unit " +
                          ToString(unit) + (tb.detected ? " (detected: " + tb.reason + ")" : "") +
                          "; it must lie in [1e-4, 1] s: the unit of the stamps is wrong (give time_unit: s | ms | "
                          "us | ns) or this is not a velocity log");
  }

  // Measurements before the first command have no input: dropped.
  auto keep_measurements = [&](double from, double to) {
    std::size_t a = static_cast<std::size_t>(std::lower_bound(log->t.begin(), log->t.end(), from) - log->t.begin());
    std::size_t b = static_cast<std::size_t>(std::upper_bound(log->t.begin(), log->t.end(), to) - log->t.begin());
    if (a == 0 && b == log->t.size()) return std::size_t{0};
    auto cut = [&](auto& v) {
      if (v.empty()) return;
      v.erase(v.begin() + b, v.end());
      v.erase(v.begin(), v.begin() + a);
    };
    const std::size_t dropped = log->t.size() - (b - a);
    cut(log->t);
    cut(log->u);
    cut(log->omega);
    cut(log->line);
    return dropped;
  };
  if (const std::size_t before = keep_measurements(0.0, std::numeric_limits<double>::infinity())) {
    log->notes.push_back(std::to_string(before) + " measurement(s) before the first command dropped");
  }
  if (!log->t.empty()) tb.span = {log->t.front(), log->t.back()};
  if (window) {
    const double t0 = (*window)[0], t1 = (*window)[1];
    const std::size_t dropped = keep_measurements(t0, t1);
    // Commands: from the one holding at t0 to the last one at or before t1.
    CommandSeries& c = log->command;
    const std::size_t a = HeldCommandIndex(c, t0);
    std::size_t b = static_cast<std::size_t>(std::upper_bound(c.t.begin(), c.t.end(), t1) - c.t.begin());
    b = std::max(b, a + 1);
    for (auto* v : {&c.t, &c.u_ref, &c.omega_ref}) {
      v->erase(v->begin() + b, v->end());
      v->erase(v->begin(), v->begin() + a);
    }
    log->notes.push_back("window [" + Fmt(t0) + ", " + Fmt(t1) + "] s: " + std::to_string(log->t.size()) +
                         " measurements kept, " + std::to_string(dropped) + " dropped");
  }
  if (log->t.size() < (window || have_steps ? 2u : 1u)) {
    throw ConfigError(log->source, header_line, key + (window ? ".window" : ""),
                      "only " + std::to_string(log->t.size()) +
                          " measurement(s) at or after the first command" +
                          (window ? " inside the window [" + Fmt((*window)[0]) + ", " + Fmt((*window)[1]) +
                                        "] s (the log's measurements span [" + Fmt(tb.span[0]) + ", " +
                                        Fmt(tb.span[1]) + "] s from the first command)"
                                  : "") +
                          "; at least 2 are needed");
  }
}

}  // namespace cleggtune
