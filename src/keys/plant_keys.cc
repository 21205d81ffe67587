// The key declaration of a study's `plant:` block over the schema's
// archives and IsValid through it. Outside model/: the controller runtime
// (docs/runtime.md) carries no reader; its own check is
// CheckManipulatorParameters (model/parameters.h).
#include "cleggtune/model/parameters.h"

#include <cstddef>
#include <string>

#include "schema/archives.h"
#include "schema/json_archive.h"

namespace cleggtune {

template <typename Archive>
void ManipulatorParameters::Serialize(Archive* ar) {  // (`a` is a key here)
  // l2 and l3 are the arm links the Jacobian divides by in the pseudoinverse;
  // the offsets may be zero.
  ar->Visit("l1", &l1, Key().Unit("m").In(Range::NonNegative()).Doc("arm link 1 (shoulder height above the base)"));
  ar->Visit("l2", &l2, Key().Unit("m").In(Range::Positive()).Doc("arm link 2"));
  ar->Visit("l3", &l3, Key().Unit("m").In(Range::Positive()).Doc("arm link 3"));
  ar->Visit("lm", &lm, Key().Unit("m").In(Range::NonNegative()).Doc("height of the arm's base on the platform"));
  ar->Visit("a", &a, Key().Unit("m").In(Range::NonNegative()).Doc("point of interest ahead of the wheel axis"));
  ar->Visit("b", &b, Key().Unit("m").In(Range::NonNegative()).Doc("arm offset from the point of interest"));
  ar->Visit("B", &B, Key().Unit("SI units (m, s, rad)").Doc("platform dynamics B1..B6 of eq. 9 (Martins et al. 2008); B1, B2 > 0"));
  // B1 and B2 divide eq. 9.
  for (int i = 0; i < 2; ++i) {
    ar->Check({i == 0 ? "B[0]" : "B[1]"}, [this, i]() -> std::string {
      if (B[static_cast<std::size_t>(i)] > 0) return "";
      return "must be > 0, got " + yaml::FormatNumber(B[static_cast<std::size_t>(i)]) + " (B" +
             (i == 0 ? "1" : "2") + " divides eq. 9)";
    });
  }
  ar->Visit("platform", &platform, Key().Doc("how u_c, omega_c reach the platform"));
  ar->Visit("velocity_loop_gain", &velocity_loop_gain,
           Key().Unit("1/s").In(Range::Positive()).Doc("kv of the `compensated` inner loop"));
  ar->Visit("nominal_B", &nominal_B,
            Key().OmitDefault().Unit("SI units (m, s, rad)").Doc(
                "the B the `compensated` inner loop cancels eq. 9 with (default: the plant's own B)"));
  ar->Visit("input_delay", &input_delay,
            Key().OmitDefault().Unit("s").In(Range::NonNegative()).Doc(
                "latency from a command's sample to its effect on the platform and the arm"));
  ar->Check({"nominal_B"}, [this]() -> std::string {
    if (nominal_B && !((*nominal_B)[0] > 0 && (*nominal_B)[1] > 0))
      return "B1 and B2 of nominal_B must be > 0 (they scale the inner loop's gain)";
    return "";
  });
}
CLEGGTUNE_SERIALIZE(ManipulatorParameters);

bool ManipulatorParameters::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "plant", &why)) return true;
  if (error) *error = why;
  return false;
}

}  // namespace cleggtune
