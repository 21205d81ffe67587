// front_file.h: the one reader and writer of front_<controller>.csv, used
// by tune (writing), pick, compare and the report's figures (reading).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/front_file.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

TEST(FrontFile, WritesWhatItReads) {
  FrontTable t;
  t.gain_names = {"lambda1", "K_Cl"};
  t.metric_names = {"IAE", "TVu"};
  FrontRow r;
  r.rank = 1;
  r.gains = {1.5, std::nan("")};
  r.metrics = {0.01, 60.5};
  r.on_bound = {"lambda1=min", "delta=max"};
  r.knee = true;
  r.subproblem = "eps 1/3, start 2";
  t.rows.push_back(r);
  const std::string text = FrontTableCsv(t);
  EXPECT_EQ(text, "rank,lambda1,K_Cl,IAE,TVu,on_bound,bounds,knee,subproblem\n"
                  "1,1.5,,0.01,60.5,1,lambda1=min delta=max,1,\"eps 1/3, start 2\"\n");
  const fs::path p = fs::temp_directory_path() / ("cleggtune-front-file-" + std::to_string(::getpid()) + ".csv");
  Write(p, text);
  const FrontTable back = ReadFrontTable(p.string());
  fs::remove(p);
  EXPECT_EQ(FrontTableCsv(back), text);
  ASSERT_EQ(back.rows.size(), 1u);
  EXPECT_TRUE(std::isnan(back.rows[0].gains[1]));
  EXPECT_EQ(back.rows[0].subproblem, "eps 1/3, start 2");
}

TEST(FrontFile, ANominalFrontKeepsItsSampledColumns) {
  const std::string text =
      "rank,lambda1,IAE,TVu,sampled_status,sampled_feasible,sampled_IAE,sampled_TVu,on_bound,bounds,knee\n"
      "1,2,0.5,3,ok,1,0.75,4,0,,0\n"
      "2,3,0.25,5,diverged,0,nan,nan,0,,1\n";
  const fs::path p = fs::temp_directory_path() / ("cleggtune-front-nominal-" + std::to_string(::getpid()) + ".csv");
  Write(p, text);
  const FrontTable t = ReadFrontTable(p.string());
  fs::remove(p);
  EXPECT_TRUE(t.nominal);
  EXPECT_EQ(t.metric_names, (std::vector<std::string>{"IAE", "TVu", "sampled_IAE", "sampled_TVu"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1].sampled_status, "diverged");
  EXPECT_TRUE(t.rows[1].unusable.empty());  // a failed sampled run leaves the nominal point usable
  EXPECT_TRUE(t.rows[1].knee);
  EXPECT_EQ(FrontTableCsv(t), text);
}

TEST(FrontFile, ACellThatIsNotANumberNamesTheFileLineAndColumn) {
  const fs::path p = fs::temp_directory_path() / ("cleggtune-front-bad-" + std::to_string(::getpid()) + ".csv");
  Write(p, "rank,lambda1,IAE,TVu,on_bound,bounds,knee,subproblem\n1,2,0.5,3,0,,0,s\n2,2,abc,3,0,,0,s\n");
  try {
    ReadFrontTable(p.string());
    ADD_FAILURE() << "read a front with a non-number";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(p.string()), std::string::npos) << what;
    EXPECT_NE(what.find("IAE"), std::string::npos) << what;
    EXPECT_NE(what.find("abc"), std::string::npos) << what;
    EXPECT_EQ(e.line(), 3) << what;
  }
  fs::remove(p);
}

}  // namespace
}  // namespace cleggtune::tuning
