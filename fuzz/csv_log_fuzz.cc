// libFuzzer target: a CSV identification log (the streaming CSV log reader,
// the CSV splitter, the time-unit detection and the window), read as a file
// twice: with the default options, and as a multi-rate log (a t_command
// column) in seconds with a window. Seeds: data/platform.csv and the small
// logs of fuzz/seeds/csv_log.
#include <cstddef>
#include <cstdint>

#include "cleggtune/ident/platform_log.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cleggtune;
  static fuzz::ScratchFile file("input.csv");
  const std::string& path = file.Write(data, size);
  fuzz::Tolerant([&] { (void)ReadPlatformLog(path, LogReadOptions{}, "logs[0]"); });
  LogReadOptions multi;
  multi.columns.t_command = "t_command";
  multi.time_unit = TimeUnit::kSeconds;
  multi.window = {{0.1, 1.0}};
  fuzz::Tolerant([&] { (void)ReadPlatformLog(path, multi, "logs[1]"); });
  return 0;
}
