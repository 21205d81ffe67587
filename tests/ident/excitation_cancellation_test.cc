// excite honours Ctrl-C (issue 19): its loops over the samples (the signal
// synthesis and the platform simulation, up to 1e8 samples) poll the flag,
// so a long excitation stops with Cancelled (exit 130) and writes nothing.
#include <gtest/gtest.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/ident/excitation.h"

namespace cleggtune {
namespace {

class ExcitationCancellation : public ::testing::Test {
 protected:
  void SetUp() override { ResetCancellation(); }
  void TearDown() override { ResetCancellation(); }
};

TEST_F(ExcitationCancellation, TheDefaultExcitationStopsOnTheFlag) {
  ExcitationConfig c;
  c.duration = 10.0;
  ASSERT_NO_THROW(GenerateExcitation(c));
  RequestCancellation();
  EXPECT_THROW(GenerateExcitation(c), Cancelled);
}

TEST_F(ExcitationCancellation, ThePlatformSimulationPollsTheFlagEvenForConstantInputs) {
  ExcitationConfig c;
  c.duration = 10.0;
  c.u_ref.type = SignalType::kConstant;
  c.omega_ref.type = SignalType::kConstant;
  RequestCancellation();
  EXPECT_THROW(GenerateExcitation(c), Cancelled);
}

}  // namespace
}  // namespace cleggtune
