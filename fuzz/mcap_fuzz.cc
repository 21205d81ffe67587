// libFuzzer target: an MCAP file (the MCAP reader, chunk decompression, the
// schemas' ros2msg and the CDR messages behind it). Seeds: the MCAP fixtures.
#include <cstddef>
#include <cstdint>

#include "bag_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cleggtune::fuzz::ScratchFile file("input.mcap");
  cleggtune::fuzz::FuzzBagFile(file.Write(data, size));
  return 0;
}
