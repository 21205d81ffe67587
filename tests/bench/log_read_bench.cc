// Reading logs: the bag fixtures (container, decompression and CDR decoding
// of both topics into a log) and a generated single-rate CSV of N rows
// (streaming parse into columns of doubles). Peak memory of the large CSV is
// measured outside, e.g.
//   /usr/bin/time -v build/tests/bench/log_read_bench --benchmark_filter='ReadCsv/10000000'
// (the 10-million-row file, ~0.5 GB, is written once to the temp directory).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {
namespace {

const char* const kBags[] = {"long_zstd.mcap", "long_nosummary.mcap", "long_be_stamped.mcap",
                             "short_plain.mcap", "short_lz4.mcap", "short_sqlite"};

void BM_ReadBagLog(benchmark::State& state) {
  const std::string path = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/" + kBags[state.range(0)];
  std::size_t messages = 0;
  for (auto _ : state) {
    const PlatformLog log = ReadBagLog(path, {}, "bench");
    messages = log.size() + log.command.size();
    benchmark::DoNotOptimize(log.t.data());
  }
  state.SetLabel(kBags[state.range(0)]);
  state.counters["messages"] = static_cast<double>(messages);
}
BENCHMARK(BM_ReadBagLog)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

std::string CsvOfRows(std::int64_t rows) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("cleggtune_bench_" + std::to_string(rows) + ".csv")).string();
  if (std::filesystem::exists(path)) return path;
  std::FILE* f = std::fopen((path + ".tmp").c_str(), "w");
  std::fprintf(f, "t,u_ref,omega_ref,u,omega\n");
  for (std::int64_t k = 0; k < rows; ++k) {
    std::fprintf(f, "%.4f,%.6f,%.6f,%.6f,%.6f\n", 0.01 * k, 0.3 + 1e-6 * (k % 1000), -0.5, 0.25 + 1e-6 * (k % 777),
                 0.125);
  }
  std::fclose(f);
  std::filesystem::rename(path + ".tmp", path);
  return path;
}

void BM_ReadCsv(benchmark::State& state) {
  const std::string path = CsvOfRows(state.range(0));
  LogReadOptions options;
  options.time_unit = TimeUnit::kSeconds;
  for (auto _ : state) {
    const PlatformLog log = ReadPlatformLog(path, options, "bench");
    benchmark::DoNotOptimize(log.t.data());
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  state.counters["rows"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_ReadCsv)->Arg(100000)->Arg(10000000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace cleggtune
