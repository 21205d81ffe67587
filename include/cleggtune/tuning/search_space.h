// The searched gains and their scaled coordinates. The search works in the
// unit box: a gain g in [min, max] has coordinate
//   log scale:    x = log(g / min) / log(max / min)
//   linear scale: x = (g - min) / (max - min)
// so that equal steps in x are equal ratios for lambda1, kD, delta (which act
// multiplicatively) and equal differences for the proportion K_Cl.
//
// A gain with `zero: true` also takes the value 0, which a log scale cannot
// reach (the pole of a reset element, whose 0 is the Clegg integrator): the
// bottom band x in [0, x0) of its coordinate stands for 0 and [x0, 1] maps
// onto [min, max] as above, x0 = GainRange::kZeroBand = 0.1:
//   x <  x0:  g = 0
//   x >= x0:  g = min (max/min)^((x - x0)/(1 - x0))   (log)
//                 min + (x - x0)/(1 - x0) (max - min)  (linear)
// and 0 maps back to the middle of the band, x0/2, so a local search
// started there stays at 0 unless a step of x0/2 pays. A tenth of the
// coordinate gives the zero case the weight a global design gives any tenth
// of the range (a Sobol design of n points puts ~n/10 there).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/schema/schema.h"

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
  std::string name;  // lambda1 | kD | delta | K_Cl | pole | gamma | k1 | k2
  double min = 0.0;
  double max = 1.0;
  GainScale scale = GainScale::kLinear;
  bool zero = false;  // the value 0 is searched too (the band x < kZeroBand)

  static constexpr double kZeroBand = 0.1;

  // x in [0, 1] -> gain, rounded to 12 significant digits (so 28 -> x -> 28
  // exactly) and clamped to [min, max]; x = 0 and 1 give the bounds exactly
  // (with `zero`: x in [0, x0) gives 0 exactly, x0 gives min).
  double ToValue(double x) const;
  // gain -> x (clamped to [0, 1]); with `zero`, 0 -> x0/2 and a value in
  // (0, min] -> x0.
  double ToScaled(double value) const;
  // "min" or "max" when x lies within `tolerance` times the coordinate span
  // of [min, max] (1, or 1 - x0 with `zero`) of a bound's coordinate, else
  // "". With `zero`, the band is no bound (0 is a searched value, the end of
  // the gain's domain): "min" means x in [x0, x0 + tolerance (1 - x0)].
  const char* BoundAt(double x, double tolerance) const;

  // The keys of `gains.<name>:` in a recipe (min, max, scale, zero), with
  // the gain's domain and the rules that make the range searchable.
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
  // Gains whose coordinate lies within `tolerance` of its range's span of a
  // bound (GainRange::BoundAt), as "lambda1=min", "K_Cl=max"; empty when
  // none. There the bound, not the plant, limits the front point.
  std::vector<std::string> OnBound(const std::vector<double>& x, double tolerance = kOnBoundTolerance) const;

  static constexpr double kOnBoundTolerance = 1e-3;
};

}  // namespace cleggtune::tuning
