// libFuzzer target: a rosbag2 SQLite3 file (.db3; the SQLite bag reader and
// the CDR messages it holds). Seeds: the .db3 fixture.
#include <cstddef>
#include <cstdint>

#include "bag_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cleggtune::fuzz::ScratchFile file("input.db3");
  cleggtune::fuzz::FuzzBagFile(file.Write(data, size));
  return 0;
}
