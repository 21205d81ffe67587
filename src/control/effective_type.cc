#include "cleggtune/control/effective_type.h"

#include <cmath>

#include "cleggtune/common/number_format.h"

namespace cleggtune {
namespace {

std::string Short(double x) { return Significant(x, 3); }

// The type `c.type` is without its reset element (smc_clegg -> smc), or "".
std::string WithoutReset(const std::string& type) {
  if (type == "smc_clegg" || type == "smc_reset") return "smc";
  if (type == "sta_reset") return "sta";
  return "";
}

}  // namespace

std::string EffectiveController::Text(const ControllerConfig& c) const {
  if (!Simpler(c)) return "";
  std::string s = "effectively " + (type != c.type ? type : c.type + " with");
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const EffectiveGain& g = gains[i];
    s += (i ? "; " : (type != c.type ? ": " : " ")) + g.key + " " + Short(g.value) + " acts as " + Short(g.acts_as) +
         " (" + g.why + ")";
  }
  return s;
}

EffectiveController EffectiveControllerOf(const ControllerConfig& c, double duration, double rtol) {
  EffectiveController out;
  out.type = c.type;
  const double t = duration;
  const std::string base = WithoutReset(c.type);
  bool reset_gone = false;
  if (c.HasKey("K_Cl") && c.k_cl == 0.0) {
    out.gains.push_back({"K_Cl", 0.0, 0.0, "no reset term in s"});
    reset_gone = true;
  } else if (c.HasKey("K_Cl")) {
    const double moved = 2.0 * std::abs(c.lambda1) * std::abs(c.k_cl) * t;
    if (moved <= rtol) {
      out.gains.push_back({"K_Cl", c.k_cl, 0.0,
                           "2 lambda1 K_Cl T = " + Short(moved) + " <= rtol " + Short(rtol) + ", T = " + Short(t) + " s"});
      reset_gone = true;
    }
  }
  bool pole_zero = !c.HasKey("pole") || c.pole == 0.0;
  if (!reset_gone && c.HasKey("pole") && c.pole != 0.0 && c.pole * t <= rtol) {
    out.gains.push_back({"pole", c.pole, 0.0, "pole T = " + Short(c.pole * t) + " <= rtol " + Short(rtol)});
    pole_zero = true;
  }
  bool gamma_zero = !c.HasKey("gamma") || c.gamma == 0.0;
  if (!reset_gone && c.HasKey("gamma")) {
    if (c.gamma != 1.0 && std::abs(1.0 - c.gamma) <= rtol) {
      out.gains.push_back({"gamma", c.gamma, 1.0, "|1 - gamma| = " + Short(std::abs(1.0 - c.gamma)) + " <= rtol " +
                                                      Short(rtol) + ": never resets"});
      if (pole_zero) reset_gone = true;  // R = I_all sample for sample
    } else if (c.gamma == 1.0 && pole_zero) {
      out.gains.push_back({"gamma", 1.0, 1.0, "never resets, and with pole 0 R = I_all"});
      reset_gone = true;
    } else if (c.gamma != 0.0 && std::abs(c.gamma) <= rtol) {
      out.gains.push_back({"gamma", c.gamma, 0.0, "|gamma| <= rtol " + Short(rtol)});
      gamma_zero = true;
    }
  }
  if (c.HasKey("k2") && c.k2 != 0.0) {
    const double scale = std::abs(c.k1) * std::sqrt(std::abs(c.delta));
    if (c.k2 * t <= rtol * scale)
      out.gains.push_back({"k2", c.k2, 0.0,
                           "k2 T = " + Short(c.k2 * t) + " <= rtol k1 sqrt(delta) = " + Short(rtol * scale)});
  }
  if (reset_gone && !base.empty()) {
    out.type = base;
  } else if (c.type == "smc_reset" && pole_zero && gamma_zero) {
    out.type = "smc_clegg";  // the Clegg integrator with full reset
    if (out.gains.empty()) out.gains.push_back({"pole", c.pole, 0.0, "pole 0 and gamma 0: the Clegg integrator"});
  }
  return out;
}

}  // namespace cleggtune
