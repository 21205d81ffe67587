// The in-memory identification log: a single-rate log from columns, and the
// inputs between their stamps as the hold reconstructs them. Reading
// (ident/csv_log_reader.cc, ident/bag/bag_log.cc), the time base
// (ident/log_time_base.cc) and writing (ident/csv_log_writer.cc) are in
// their own files.
#include "cleggtune/ident/platform_log.h"

#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace cleggtune {

PlatformLog SingleRateLog(std::vector<double> t, std::vector<double> u_ref, std::vector<double> omega_ref,
                          std::vector<double> u, std::vector<double> omega, std::string source) {
  PlatformLog log;
  log.source = std::move(source);
  log.command.t = t;
  log.command.u_ref = std::move(u_ref);
  log.command.omega_ref = std::move(omega_ref);
  log.t = std::move(t);
  log.u = std::move(u);
  log.omega = std::move(omega);
  return log;
}

std::size_t HeldCommandIndex(const CommandSeries& c, double time, std::size_t hint) {
  const std::size_t n = c.t.size();
  if (n == 0) return 0;
  std::size_t k = std::min(hint, n - 1);
  if (c.t[k] > time) {
    // Backwards: binary search on the prefix.
    const auto it = std::upper_bound(c.t.begin(), c.t.begin() + k, time);
    return it == c.t.begin() ? 0 : static_cast<std::size_t>(it - c.t.begin()) - 1;
  }
  while (k + 1 < n && c.t[k + 1] <= time) ++k;
  return k;
}

std::array<double, 2> CommandAt(const CommandSeries& c, double time, InputHold hold, std::size_t* hint) {
  if (c.t.empty()) return {0.0, 0.0};
  const std::size_t k = HeldCommandIndex(c, time, hint ? *hint : 0);
  if (hint) *hint = k;
  if (hold == InputHold::kLinear && k + 1 < c.t.size() && time > c.t[k]) {
    const double s = (time - c.t[k]) / (c.t[k + 1] - c.t[k]);
    return {c.u_ref[k] + s * (c.u_ref[k + 1] - c.u_ref[k]), c.omega_ref[k] + s * (c.omega_ref[k + 1] - c.omega_ref[k])};
  }
  return {c.u_ref[k], c.omega_ref[k]};
}

}  // namespace cleggtune
