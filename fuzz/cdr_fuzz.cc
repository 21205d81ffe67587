// libFuzzer target: CDR messages (the CDR field reader) of fixed types: the
// kitchen-sink type of tests/data/bags (every primitive, strings, bounded and
// unbounded sequences, fixed arrays, nested types) and the standard types
// that identification reads (Odometry, TwistStamped, Twist,
// TwistWithCovarianceStamped). The input is one message, decoded as each.
// Seeds: tests/data/bags/kitchen_sink.{le,be}.cdr and the messages of the
// MCAP fixtures (fuzz/seeds/cdr, written by fuzz/make_seeds.py).
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "msg_fuzz.h"

namespace {

using cleggtune::bag::MsgSchema;

// The definition of tests/data/bags/fixtures.json's kitchen_sink.
const char kKitchenSink[] =
      "# alignment after every size\n"
      "int32 KONST=7\n"
      "bool flag\n"
      "int8 i8\n"
      "uint8 u8\n"
      "byte b\n"
      "char c\n"
      "int16 i16\n"
      "uint16 u16\n"
      "int32 i32\n"
      "uint32 u32\n"
      "int64 i64\n"
      "uint64 u64\n"
      "float32 f32\n"
      "float64 f64\n"
      "string name\n"
      "string<=8 short_name\n"
      "uint8 after_string\n"
      "float64[3] fixed3\n"
      "int16[] seq16\n"
      "float64[<=4] bounded\n"
      "string[] words\n"
      "Inner inner\n"
      "Inner[2] inners\n"
      "Inner[] more_inners\n"
      "uint8 last_byte\n"
      "float64 last\n"
      "\n"
      "================================================================================\n"
      "MSG: cleggtune_test/Inner\n"
      "uint8 tag\n"
      "float64 value\n"
      "string label\n"
      "int32[] counts\n";

struct Decoder {
  MsgSchema schema;
  std::vector<std::string> paths;
};

std::vector<Decoder> MakeDecoders() {
  std::vector<std::pair<std::string, std::string>> types = {
      {"cleggtune_test/msg/KitchenSink", kKitchenSink}};
  for (const char* t : {"nav_msgs/msg/Odometry", "geometry_msgs/msg/TwistStamped", "geometry_msgs/msg/Twist",
                        "geometry_msgs/msg/TwistWithCovarianceStamped"}) {
    types.emplace_back(t, cleggtune::bag::BuiltinDefinition(t));
  }
  std::vector<Decoder> out;
  for (const auto& [type, text] : types) {
    Decoder d;
    d.schema = cleggtune::bag::ParseRos2Msg(type, text);
    d.paths = cleggtune::fuzz::ConcretePaths(d.schema, 64);
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<Decoder> decoders = MakeDecoders();
  for (const Decoder& d : decoders) {
    cleggtune::fuzz::DecodeWith(d.schema, d.paths, data, size);
    // Only the first field: the reader stops after the last wanted one.
    cleggtune::fuzz::DecodeWith(d.schema, {d.paths.front()}, data, size);
  }
  return 0;
}
