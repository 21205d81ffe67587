#include "cleggtune/tuning/search_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cleggtune/control/controller.h"
#include "schema/archives.h"
#include "schema/json_archive.h"

namespace cleggtune::tuning {
namespace {

// 12 significant digits: far below any step the search takes (>= 1e-4 in x),
// and it lets a gain typed in a config (28) survive the trip through x
// (exp(log(28)) = 27.999999999999996), so the configured gains, a front
// point pasted back into a study and its row in evaluations.csv coincide.
double Round12(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", v);
  return std::strtod(buffer, nullptr);
}

}  // namespace

Range GainDomain(const std::string& name) {
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    if (const ControllerKey* k = t.FindKey(name)) return k->spec.range;
  }
  return Range::Any();
}

template <typename Archive>
void GainRange::Serialize(Archive* a) {
  const Range domain = GainDomain(name);
  a->Visit("min", &min, Key().In(domain).Doc("lower bound of the search box"));
  a->Visit("max", &max, Key().In(domain).Doc("upper bound of the search box"));
  a->Visit("scale", &scale, Key().Doc("how x in [0, 1] maps onto [min, max]"));
  a->Visit("zero", &zero,
           Key().OmitDefault().Doc("search the value 0 too: x in [0, 0.1) stands for 0, [0.1, 1] maps onto [min, max]"));
  a->Check({"min", "max"}, [this]() -> std::string {
    if (min < max) return "";
    return "the lower bound must be < the upper bound, got min " + yaml::FormatNumber(min) + " >= max " +
           yaml::FormatNumber(max);
  });
  a->Check({"min"}, [this]() -> std::string {
    if (scale != GainScale::kLog || min > 0) return "";
    return "a log scale needs min > 0, got min " + yaml::FormatNumber(min) + " (use scale: linear)";
  });
  a->Check({"zero"}, [this, &domain]() -> std::string {
    if (!zero) return "";
    if (!domain.Contains(0.0))
      return "zero: true searches " + name + " = 0, which is outside its allowed values (" + domain.Describe() + ")";
    if (!(min > 0))
      return "zero: true needs min > 0 (0 is searched separately, below the range), got min " +
             yaml::FormatNumber(min);
    return "";
  });
  // The search maps x in [0, 1] to min (max/min)^x (log) or min + x (max -
  // min): both must be finite, and the range must survive the 12 digits
  // gains are rounded to, or every point lands on a bound.
  a->Check({"max"}, [this]() -> std::string {
    if (!(min < max) || (scale == GainScale::kLog && !(min > 0))) return "";  // reported above
    const double span = scale == GainScale::kLog ? max / min : max - min;
    if (!std::isfinite(span) || !std::isfinite(std::log(span)))
      return "the range [" + yaml::FormatNumber(min) + ", " + yaml::FormatNumber(max) + "] is too wide to search: " +
             (scale == GainScale::kLog ? std::string("max / min") : std::string("max - min")) +
             " overflows a double; narrow it";
    if (!((max - min) > 1e-9 * std::max(std::abs(min), std::abs(max))))
      return "the range [" + yaml::FormatNumber(min) + ", " + yaml::FormatNumber(max) +
             "] is narrower than the 12 significant digits gains are rounded to; widen it or fix the gain";
    return "";
  });
}
CLEGGTUNE_SERIALIZE(GainRange);

double GainRange::ToValue(double x) const {
  x = std::clamp(x, 0.0, 1.0);
  if (zero) {
    if (x < kZeroBand) return 0.0;
    // [x0, 1] -> [0, 1]; x0 itself gives exactly 0, so min below.
    x = (x - kZeroBand) / (1.0 - kZeroBand);
  }
  // The ends map exactly onto the bounds (no exp/log round-off), so a gain on
  // its bound is written as the bound.
  if (x == 0.0) return min;
  if (x == 1.0) return max;
  const double v = scale == GainScale::kLog ? min * std::exp(x * std::log(max / min))
                                            : min + x * (max - min);
  return std::clamp(Round12(v), min, max);
}

double GainRange::ToScaled(double value) const {
  if (zero && value == 0.0) return 0.5 * kZeroBand;
  double x = scale == GainScale::kLog ? std::log(value / min) / std::log(max / min)
                                      : (value - min) / (max - min);
  x = std::clamp(std::isfinite(x) ? x : 0.0, 0.0, 1.0);
  return zero ? kZeroBand + x * (1.0 - kZeroBand) : x;
}

const char* GainRange::BoundAt(double x, double tolerance) const {
  // The tolerance is a share of the range's own coordinate span (1 - x0).
  const double lo = zero ? kZeroBand : 0.0;
  if (zero && x < kZeroBand) return "";  // the value 0: searched, not a bound
  if (x <= lo + tolerance * (1.0 - lo)) return "min";
  if (x >= 1.0 - tolerance * (1.0 - lo)) return "max";
  return "";
}

std::vector<double> SearchSpace::ToValues(const std::vector<double>& x) const {
  std::vector<double> v(gains.size());
  for (std::size_t i = 0; i < gains.size(); ++i) v[i] = gains[i].ToValue(x[i]);
  return v;
}

std::vector<double> SearchSpace::ToScaled(const std::vector<double>& values) const {
  std::vector<double> x(gains.size());
  for (std::size_t i = 0; i < gains.size(); ++i) x[i] = gains[i].ToScaled(values[i]);
  return x;
}

std::vector<std::string> SearchSpace::OnBound(const std::vector<double>& x, double tolerance) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < gains.size() && i < x.size(); ++i) {
    const std::string bound = gains[i].BoundAt(x[i], tolerance);
    if (!bound.empty()) out.push_back(gains[i].name + "=" + bound);
  }
  return out;
}

}  // namespace cleggtune::tuning
