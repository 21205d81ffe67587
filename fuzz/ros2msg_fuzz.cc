// libFuzzer target: a ros2msg message definition (the parser, type
// resolution, the numeric-field listing and the CDR reader compiled from
// it). The input is the definition text; bytes after a first NUL, if any,
// are a CDR message decoded with it. Seeds: the schemas of the MCAP
// fixtures (fuzz/seeds/ros2msg, written by fuzz/make_seeds.py).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "msg_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cleggtune;
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t text_size = nul ? static_cast<std::size_t>(nul - data) : size;
  const std::string text(reinterpret_cast<const char*>(data), text_size);
  bag::MsgSchema schema;
  bool parsed = false;
  fuzz::Tolerant(
      [&] {
        schema = bag::ParseRos2Msg("fuzz_msgs/msg/Root", text);
        parsed = true;
        (void)schema.HasHeader();
      },
      fuzz::Tolerance{.invalid_argument = true});
  if (!parsed) return 0;
  // A path the type lacks: the message lists the numeric fields it has.
  static const std::uint8_t kEmpty[1] = {0};
  fuzz::DecodeWith(schema, {"no_such.field"}, kEmpty, 0);
  const std::uint8_t* cdr = nul ? nul + 1 : kEmpty;
  const std::size_t cdr_size = nul ? size - text_size - 1 : 0;
  fuzz::DecodeWith(schema, fuzz::ConcretePaths(schema, 16), cdr, cdr_size);
  return 0;
}
