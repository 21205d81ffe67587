// results/reset_family_comparison/ is what `cleggtune compare` writes from
// the committed fronts of results/reset_family/ and
// results/reset_family_compensated/: compare again and check that the
// committed comparison.json has not gone stale (and that the committed
// directories, which leave out summary.json and evaluations.csv, still read).
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/tuning/compare_results.h"
#include "test_util/cli_runner.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

// Differences between two JSON values (numbers within a relative 1e-12),
// ignoring the keys `skip`; "" when none.
std::string Diff(const json& a, const json& b, const std::string& path, const std::vector<std::string>& skip) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(y)) ? "" : path + ": " + a.dump() + " vs " + b.dump() + "\n";
  }
  if (a.type() != b.type()) return path + ": type differs\n";
  std::string out;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (std::find(skip.begin(), skip.end(), it.key()) != skip.end()) continue;
      if (!b.contains(it.key())) out += path + "." + it.key() + ": missing\n";
      else out += Diff(*it, b[it.key()], path + "." + it.key(), skip);
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key()) && std::find(skip.begin(), skip.end(), it.key()) == skip.end())
        out += path + "." + it.key() + ": extra\n";
    return out;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return path + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " items\n";
    for (std::size_t i = 0; i < a.size(); ++i) out += Diff(a[i], b[i], path + "[" + std::to_string(i) + "]", skip);
    return out;
  }
  return a == b ? "" : path + ": " + a.dump() + " vs " + b.dump() + "\n";
}

TEST(CommittedFamilyResults, TheComparisonMatchesTheCommittedFronts) {
  const fs::path committed = kSource / "results/reset_family_comparison/comparison.json";
  ASSERT_TRUE(fs::exists(committed)) << committed;
  std::vector<TunedResults> results;
  for (const char* d : {"results/reset_family", "results/reset_family_compensated"})
    results.push_back(LoadTunedResults((kSource / d).string()));
  ASSERT_EQ(results[0].fronts.size(), 6u);
  ASSERT_EQ(results[1].fronts.size(), 6u);
  EXPECT_EQ(results[0].platform, "dynamic");
  EXPECT_EQ(results[1].platform, "compensated");
  const ComparisonResult fresh = CompareResults(results, CompareOptions{});
  const json a = json::parse(ComparisonJson(fresh));
  const json b = json::parse(testing_util::ReadText(committed));
  const std::string diff = Diff(a["groups"], b["groups"], "groups", {"dirs", "notes"});
  EXPECT_TRUE(diff.empty()) << "regenerate with `cleggtune compare results/reset_family "
                               "results/reset_family_compensated --out results/reset_family_comparison`:\n"
                            << diff.substr(0, 3000);
  ASSERT_EQ(b["groups"].size(), 2u);
  EXPECT_EQ(b["groups"][0]["pairs"].size(), 7u);
  EXPECT_TRUE(fs::exists(kSource / "results/reset_family_comparison/fronts.png"));
  EXPECT_LT(fs::file_size(kSource / "results/reset_family_comparison/fronts.svg"), 400u * 1024) << "decimated";
}

}  // namespace
}  // namespace cleggtune::tuning
