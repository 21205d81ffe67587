// ros2msg parsing and CDR decoding: hand-built messages whose every byte is
// known (alignment, both byte orders) and the kitchen-sink message written by
// @foxglove/rosmsg2-serialization / @foxglove/cdr (tests/data/bags).
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ident/bag/ros2_message.h"
#include "test_util/expect_contains.h"

namespace cleggtune::bag {
namespace {

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";

std::vector<std::uint8_t> Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<double> Extract(const std::string& type, const std::string& definition,
                            const std::vector<std::string>& paths, const std::vector<std::uint8_t>& data) {
  const MsgSchema schema = ParseRos2Msg(type, definition);
  const CdrFieldReader reader(schema, paths);
  std::vector<double> values(paths.size(), -999.0);
  std::string error;
  EXPECT_TRUE(reader.Extract(data.data(), data.size(), values.data(), &error)) << error;
  return values;
}

TEST(Ros2Msg, ParsesNestedTypesArraysConstantsDefaultsAndHeaderShorthand) {
  const std::string text =
      "# comment line\n"
      "int32 KIND=3            # a constant: not serialised\n"
      "string NAME = \"x\"\n"
      "Header header\n"
      "Inner[2] pair\n"
      "other_pkg/Thing[] things\n"
      "float64[<=4] bounded\n"
      "string<=8 label 'abc'\n"
      "uint8 count 7           # a default value\n"
      "================================================================================\n"
      "MSG: test_pkg/Inner\n"
      "float32 a\n"
      "================================================================================\n"
      "MSG: other_pkg/msg/Thing\n"
      "int16 b\n";
  const MsgSchema s = ParseRos2Msg("test_pkg/msg/Root", text);
  EXPECT_EQ(s.types[0].name, "test_pkg/Root");
  ASSERT_EQ(s.types[0].fields.size(), 6u);
  const auto& f = s.types[0].fields;
  EXPECT_EQ(f[0].name, "header");
  EXPECT_EQ(s.types[f[0].type].name, "std_msgs/Header");  // from the built-ins
  EXPECT_TRUE(s.HasHeader());
  EXPECT_EQ(f[1].array, ArrayKind::kFixed);
  EXPECT_EQ(f[1].length, 2u);
  EXPECT_EQ(s.types[f[1].type].name, "test_pkg/Inner");  // same package as the root
  EXPECT_EQ(f[2].array, ArrayKind::kSequence);
  EXPECT_EQ(s.types[f[2].type].name, "other_pkg/Thing");  // pkg/msg/Type normalised
  EXPECT_EQ(f[3].array, ArrayKind::kBounded);
  EXPECT_EQ(f[3].length, 4u);
  EXPECT_EQ(f[4].primitive, Primitive::kString);
  EXPECT_EQ(f[5].primitive, Primitive::kUint8);
  const std::vector<std::string> paths = s.NumericPaths();
  const std::vector<std::string> expected = {"header.stamp.sec", "header.stamp.nanosec", "pair[0..1].a",
                                             "things[i].b", "bounded[i]", "count"};
  EXPECT_EQ(paths, expected);
}

TEST(Ros2Msg, UndefinedTypeAndMalformedLinesNameTheLine) {
  try {
    ParseRos2Msg("p/A", "float64 x\nNope y\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "line 2: field 'y' of p/A has type p/Nope, which the definition does not contain");
  }
  try {
    ParseRos2Msg("p/A", "float64\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "line 1: expected 'TYPE NAME'");
  }
}

// uint8 a; float64 b  -> a at payload byte 0, b aligned to 8 (7 padding bytes).
TEST(Cdr, AlignsEightByteFieldsRelativeToThePayloadInBothByteOrders) {
  const std::string def = "uint8 a\nfloat64 b\n";
  const std::vector<std::uint8_t> le = {0x00, 0x01, 0x00, 0x00, 0x07, 0, 0, 0, 0, 0, 0, 0,
                                        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0x3F};  // 1.5
  const std::vector<std::uint8_t> be = {0x00, 0x00, 0x00, 0x00, 0x07, 0, 0, 0, 0, 0, 0, 0,
                                        0x3F, 0xF8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  EXPECT_EQ(Extract("p/A", def, {"a", "b"}, le), (std::vector<double>{7.0, 1.5}));
  EXPECT_EQ(Extract("p/A", def, {"a", "b"}, be), (std::vector<double>{7.0, 1.5}));
}

// string s = "ab" (length 3 with the NUL), uint16 x at payload 8, int32[] v
// count at 12, elements at 16 and 20, float32 f at 24.
TEST(Cdr, StringsAndSequencesShiftTheAlignmentOfWhatFollows) {
  const std::string def = "string s\nuint16 x\nint32[] v\nfloat32 f\n";
  const std::vector<std::uint8_t> le = {0x00, 0x01, 0x00, 0x00,                          // header
                                        0x03, 0x00, 0x00, 0x00, 'a',  'b',  0x00, 0x00,  // s, 1 pad
                                        0x01, 0x02, 0x00, 0x00,                          // x = 513, 2 pad
                                        0x02, 0x00, 0x00, 0x00,                          // count 2
                                        0xFF, 0xFF, 0xFF, 0xFF, 0x05, 0x00, 0x00, 0x00,  // -1, 5
                                        0x00, 0x00, 0x00, 0x40};                         // 2.0f
  // (payload offsets: s 0..6, pad 7, x 8..9, pad 10..11, count 12..15, v 16..23, f 24..27)
  const std::vector<double> v = Extract("p/A", def, {"x", "v[0]", "v[1]", "f"}, le);
  EXPECT_EQ(v, (std::vector<double>{513.0, -1.0, 5.0, 2.0}));
}

TEST(Cdr, ShortDataAndOtherEncapsulationsAreErrorsWithTheByte) {
  const MsgSchema schema = ParseRos2Msg("p/A", "uint8 a\nfloat64 b\n");
  const CdrFieldReader reader(schema, {"b"});
  double v = 0;
  std::string error;
  const std::vector<std::uint8_t> cut = {0x00, 0x01, 0x00, 0x00, 0x07, 0, 0, 0, 0, 0, 0, 0, 0x00, 0x00};
  EXPECT_FALSE(reader.Extract(cut.data(), cut.size(), &v, &error));
  EXPECT_CONTAINS(error, "byte 12: the message ends (14 bytes) where 8 more are needed");
  const std::vector<std::uint8_t> pl = {0x00, 0x03, 0x00, 0x00, 0x07};
  EXPECT_FALSE(reader.Extract(pl.data(), pl.size(), &v, &error));
  EXPECT_CONTAINS(error, "not plain CDR");
  try {
    CdrFieldReader bad(schema, {"c"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "p/A has no field 'c'");
    EXPECT_CONTAINS(e.what(), "its numeric fields: a, b");
  }
}

// Every primitive, nested types, fixed / bounded / unbounded arrays: the
// values the library wrote (fixtures.json) must come back from both the
// little-endian (MessageWriter) and the big-endian (CdrWriter CDR_BE) bytes.
TEST(Cdr, ReadsTheKitchenSinkWrittenByTheFoxgloveLibrariesInBothByteOrders) {
  std::ifstream in(kData + "fixtures.json");
  const nlohmann::json manifest = nlohmann::json::parse(in);
  const std::string def = manifest["kitchen_sink"]["definition"];
  const nlohmann::json& v = manifest["kitchen_sink"]["value"];
  const std::vector<std::string> paths = {
      "flag", "i8", "u8", "b", "c", "i16", "u16", "i32", "u32", "i64", "u64", "f32", "f64", "after_string",
      "fixed3[0]", "fixed3[2]", "seq16[1]", "bounded[1]", "inner.tag", "inner.value", "inner.counts[1]",
      "inners[0].value", "inners[1].tag", "inners[1].counts[0]", "more_inners[0].counts[2]", "last_byte", "last"};
  const std::vector<double> expected = {
      1.0, v["i8"], v["u8"], v["b"], v["c"], v["i16"], v["u16"], v["i32"], v["u32"],
      static_cast<double>(std::stoll(v["i64"].get<std::string>())),
      static_cast<double>(std::stoull(v["u64"].get<std::string>())), v["f32"], v["f64"], v["after_string"],
      v["fixed3"][0], v["fixed3"][2], v["seq16"][1], v["bounded"][1], v["inner"]["tag"], v["inner"]["value"],
      v["inner"]["counts"][1], v["inners"][0]["value"], v["inners"][1]["tag"], v["inners"][1]["counts"][0],
      v["more_inners"][0]["counts"][2], v["last_byte"], v["last"]};
  for (const char* file : {"kitchen_sink.le.cdr", "kitchen_sink.be.cdr"}) {
    SCOPED_TRACE(file);
    const std::vector<double> got = Extract("cleggtune_test/msg/KitchenSink", def, paths, Bytes(kData + file));
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << paths[i];
  }
}

}  // namespace
}  // namespace cleggtune::bag
