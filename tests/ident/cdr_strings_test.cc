// bag::ExtractStrings (ident/bag/ros2_message.h): the `name` strings of a
// sensor_msgs/JointState-like message, built byte by byte, which validate
// uses to read the arm's joint positions by name.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ident/bag/ros2_message.h"

namespace cleggtune::bag {
namespace {

// uint32 seq (a leading field to skip), string[] name, float64[] position.
const char* kDefinition = "uint32 seq\nstring[] name\nfloat64[] position\n";

std::vector<std::uint8_t> Message() {
  return {0x00, 0x01, 0x00, 0x00,                                      // header (little endian)
          0x07, 0x00, 0x00, 0x00,                                      // seq = 7
          0x02, 0x00, 0x00, 0x00,                                      // 2 names
          0x03, 0x00, 0x00, 0x00, 'j', '2', 0x00, 0x00,                // "j2" (+1 pad)
          0x03, 0x00, 0x00, 0x00, 'j', '1', 0x00, 0x00,                // "j1" (+1 pad)
          0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,              // 2 positions (+4 pad to 8)
          0, 0, 0, 0, 0, 0, 0xF0, 0x3F, 0, 0, 0, 0, 0, 0, 0, 0x40};  // 1.0, 2.0
}

TEST(CdrStrings, ReadsTheNamesAfterSkippingTheFieldsBefore) {
  const MsgSchema schema = ParseRos2Msg("p/Joints", kDefinition);
  const std::vector<std::uint8_t> m = Message();
  std::vector<std::string> names;
  std::string error;
  ASSERT_TRUE(ExtractStrings(schema, "name", m.data(), m.size(), &names, &error)) << error;
  EXPECT_EQ(names, (std::vector<std::string>{"j2", "j1"}));
  // The element a name picks is read as any numeric path.
  const CdrFieldReader reader(schema, {"position[1]"});
  double v = 0;
  ASSERT_TRUE(reader.Extract(m.data(), m.size(), &v, &error)) << error;
  EXPECT_EQ(v, 2.0);
}

TEST(CdrStrings, NotAStringArrayOrTruncatedIsAnError) {
  const MsgSchema schema = ParseRos2Msg("p/Joints", kDefinition);
  std::vector<std::uint8_t> m = Message();
  std::vector<std::string> names;
  std::string error;
  EXPECT_FALSE(ExtractStrings(schema, "position", m.data(), m.size(), &names, &error));
  EXPECT_NE(error.find("not an array of strings"), std::string::npos) << error;
  EXPECT_FALSE(ExtractStrings(schema, "nope", m.data(), m.size(), &names, &error));
  EXPECT_NE(error.find("has no field 'nope'"), std::string::npos) << error;
  m.resize(18);  // inside the first name
  EXPECT_FALSE(ExtractStrings(schema, "name", m.data(), m.size(), &names, &error));
  EXPECT_NE(error.find("byte"), std::string::npos) << error;
}

}  // namespace
}  // namespace cleggtune::bag
