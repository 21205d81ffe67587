#include "cleggtune/model/parameters.h"

#include <cmath>
#include <cstddef>
#include <string>

#include "cleggtune/common/number_format.h"

namespace cleggtune {
namespace {

// "plant.l2 = -1 must be > 0": the schema validator's words.
void Require(bool ok, const std::string& key, double value, const char* rule, std::string* why) {
  if (ok && std::isfinite(value)) return;
  *why += (why->empty() ? "" : "; ") + ("plant." + key) + " = " + YamlNumber(value) + " must be " + rule;
}

}  // namespace

bool CheckManipulatorParameters(const ManipulatorParameters& p, std::string* error) {
  std::string why;
  Require(p.l1 >= 0, "l1", p.l1, ">= 0", &why);
  Require(p.l2 > 0, "l2", p.l2, "> 0", &why);
  Require(p.l3 > 0, "l3", p.l3, "> 0", &why);
  Require(p.lm >= 0, "lm", p.lm, ">= 0", &why);
  Require(p.a >= 0, "a", p.a, ">= 0", &why);
  Require(p.b >= 0, "b", p.b, ">= 0", &why);
  for (std::size_t i = 0; i < p.B.size(); ++i)
    Require(i >= 2 || p.B[i] > 0, "B[" + std::to_string(i) + "]", p.B[i], i < 2 ? "> 0 (it divides eq. 9)" : "finite",
            &why);
  Require(p.velocity_loop_gain > 0, "velocity_loop_gain", p.velocity_loop_gain, "> 0", &why);
  if (p.nominal_B) {
    for (std::size_t i = 0; i < p.nominal_B->size(); ++i)
      Require(i >= 2 || (*p.nominal_B)[i] > 0, "nominal_B[" + std::to_string(i) + "]", (*p.nominal_B)[i],
              i < 2 ? "> 0 (it scales the inner loop's gain)" : "finite", &why);
  }
  Require(p.input_delay >= 0, "input_delay", p.input_delay, ">= 0", &why);
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

}  // namespace cleggtune
