// The searched gains and their scaled coordinates. The search works in the
// unit box: a gain g in [min, max] has coordinate
//   log scale:    x = log(g / min) / log(max / min)
//   linear scale: x = (g - min) / (max - min)
// so that equal steps in x are equal ratios for lambda1, kD, delta (which act
// multiplicatively) and equal differences for the proportion K_Cl.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/config/schema.h"

namespace cleggtune::tuning {

enum class GainScale { kLog, kLinear };
}  // namespace cleggtune::tuning

namespace cleggtune {
template <>
struct EnumTable<tuning::GainScale> {
  static constexpr EnumEntry<tuning::GainScale> kEntries[] = {
      {tuning::GainScale::kLog, "log", "x = log(g / min) / log(max / min): equal steps are equal ratios"},
      {tuning::GainScale::kLinear, "linear", "x = (g - min) / (max - min)"},
  };
};
}  // namespace cleggtune

namespace cleggtune::tuning {
// The enum-table functions, visible next to this namespace's own ToString
// overloads (which would otherwise hide them).
using cleggtune::EnumNames;
using cleggtune::ParseEnum;
using cleggtune::ToString;

struct GainRange {
  std::string name;  // lambda1 | kD | delta | K_Cl
  double min = 0.0;
  double max = 1.0;
  GainScale scale = GainScale::kLinear;

  // x in [0, 1] -> gain, rounded to 12 significant digits (so 28 -> x -> 28
  // exactly) and clamped to [min, max]; x = 0 and 1 give the bounds exactly.
  double ToValue(double x) const;
  double ToScaled(double value) const;  // gain -> x (clamped to [0, 1])

  // The keys of `gains.<name>:` in a recipe (min, max, scale), with the
  // gain's domain and the rules that make the range searchable.
  template <typename Archive>
  void Serialize(Archive* a);
};

// The range a gain may take whatever the search box (its key's range in the
// controller types that have it); Any() for an unknown gain.
Range GainDomain(const std::string& name);

// Gains searched for one controller, in a fixed order.
struct SearchSpace {
  std::vector<GainRange> gains;

  int Dimension() const { return static_cast<int>(gains.size()); }
  std::vector<double> ToValues(const std::vector<double>& x) const;
  std::vector<double> ToScaled(const std::vector<double>& values) const;
  // Gains whose coordinate lies within `tolerance` (in x) of 0 or 1, as
  // "lambda1=min", "K_Cl=max"; empty when none. There the bound, not the
  // plant, limits the front point.
  std::vector<std::string> OnBound(const std::vector<double>& x, double tolerance = kOnBoundTolerance) const;

  static constexpr double kOnBoundTolerance = 1e-3;
};

}  // namespace cleggtune::tuning
