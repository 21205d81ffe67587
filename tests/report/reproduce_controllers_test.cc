// Which pair `cleggtune reproduce` compares: the first smc and smc_clegg of
// the study by default, or the pair named by --controllers or by the
// study's reproduce.controllers; the report says which and why.
#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/report/reproduce_config.h"
#include "report_test_util.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCommand;
using cleggtune::testing_util::TempDir;

Output Cli(const std::string& args, const fs::path& dir) {
  return RunCommand(std::string(CLEGGTUNE_CLI) + " " + args, dir);
}

// The short study with a second pair of gains after the first.
std::string FourControllers(const std::string& reproduce_extra = "") {
  std::string s = cleggtune::testing_util::kShortReproduceStudy;
  const std::string first = "  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}\n";
  const std::size_t at = s.find(first);
  EXPECT_NE(at, std::string::npos);
  s.insert(at + first.size(),
           "  - {name: Fast, type: smc, lambda1: 14, kD: 1.5, delta: 0.2}\n"
           "  - {name: FastClegg, type: smc_clegg, lambda1: 14, kD: 1.5, delta: 0.2, K_Cl: 0.3}\n");
  if (!reproduce_extra.empty()) s.replace(s.find("reproduce:\n"), 11, "reproduce:\n" + reproduce_extra);
  return s;
}

TEST(ReproduceControllers, DefaultIsTheFirstOfEachTypeAndTheReportSaysSo) {
  TempDir tmp;
  const fs::path study = tmp.Write("four.yaml", FourControllers());
  const fs::path out = tmp.path() / "out";
  const Output o = Cli("reproduce " + study.string() + " --json --no-figures --out " + out.string(), tmp.path());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["controllers"][0]["name"], "SMC");
  EXPECT_EQ(j["controllers"][1]["name"], "SMC+Clegg");
  const std::string report = ReadText(out / "report.md");
  EXPECT_NE(report.find("Compared: SMC and SMC+Clegg (the first smc and the first smc_clegg controller of the "
                        "study)"),
            std::string::npos)
      << report.substr(0, 1200);
}

TEST(ReproduceControllers, TheOptionPicksThePairAndItsGainsAreTheOnesRun) {
  TempDir tmp;
  const fs::path study = tmp.Write("four.yaml", FourControllers());
  const fs::path out = tmp.path() / "out";
  const Output o = Cli("reproduce " + study.string() + " --controllers Fast,FastClegg --json --no-figures --out " +
                           out.string(),
                       tmp.path());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  ASSERT_EQ(j["controllers"].size(), 2u);
  EXPECT_EQ(j["controllers"][0]["name"], "Fast");
  EXPECT_EQ(j["controllers"][0]["lambda1"], 14.0);
  EXPECT_EQ(j["controllers"][1]["name"], "FastClegg");
  EXPECT_EQ(j["controllers"][1]["K_Cl"], 0.3);
  // Table 1 holds the runs of that pair.
  EXPECT_EQ(j["table1"][0]["controller"], "Fast");
  EXPECT_EQ(j["table1"][1]["controller"], "FastClegg");
  const std::string report = ReadText(out / "report.md");
  EXPECT_NE(report.find("Compared: Fast and FastClegg (chosen by"), std::string::npos) << report.substr(0, 1200);

  // The same pair from the study's reproduce block gives the same tables.
  const fs::path keyed = tmp.Write("keyed.yaml", FourControllers("  controllers: [Fast, FastClegg]\n"));
  const Output k = Cli("reproduce " + keyed.string() + " --json --no-figures --out " + (tmp.path() / "k").string(),
                       tmp.path());
  ASSERT_EQ(k.code, 0) << k.err;
  const auto jk = nlohmann::json::parse(k.out);
  EXPECT_EQ(jk["controllers"], j["controllers"]);
  EXPECT_EQ(jk["table1"][0]["IAE"], j["table1"][0]["IAE"]);
  EXPECT_EQ(jk["table1"][1]["IAE"], j["table1"][1]["IAE"]);
}

TEST(ReproduceControllers, BadPairsAreErrorsBeforeAnyWork) {
  TempDir tmp;
  const fs::path study = tmp.Write("four.yaml", FourControllers());
  const fs::path out = tmp.path() / "out";
  Output o = Cli("reproduce " + study.string() + " --controllers Fastt,FastClegg --out " + out.string(), tmp.path());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("no controller named 'Fastt' in the study (did you mean 'Fast'?)"), std::string::npos)
      << o.err;
  o = Cli("reproduce " + study.string() + " --controllers FastClegg,Fast --out " + out.string(), tmp.path());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("must be of type smc; 'FastClegg' is smc_clegg"), std::string::npos) << o.err;
  o = Cli("reproduce " + study.string() + " --controllers Fast --out " + out.string(), tmp.path());
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(ReproduceControllers, TheKeyIsCheckedWithFileLineAndWrittenOnlyWhenSet) {
  using cleggtune::ParseReproduceStudy;
  try {
    ParseReproduceStudy(FourControllers("  controllers: [Fast, Clegg]\n"), "k.yaml");
    FAIL() << "an unknown name was accepted";
  } catch (const cleggtune::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("k.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find("reproduce.controllers"), std::string::npos) << what;
    EXPECT_NE(what.find("no controller named 'Clegg'"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseReproduceStudy(FourControllers("  controllers: [Fast]\n"), "k.yaml"), cleggtune::ConfigError);
  // Written back (resolved config) when set, absent when not: results of
  // studies without the key do not change.
  const auto set = ParseReproduceStudy(FourControllers("  controllers: [Fast, FastClegg]\n"), "k.yaml");
  EXPECT_NE(cleggtune::ToYaml(set.options).find("controllers: [Fast, FastClegg]"), std::string::npos)
      << cleggtune::ToYaml(set.options);
  const auto unset = ParseReproduceStudy(FourControllers(), "k.yaml");
  EXPECT_EQ(cleggtune::ToYaml(unset.options).find("controllers"), std::string::npos);
}

TEST(ReproduceProgress, CountsRunsAndLinearisationsApartWithTimeLeft) {
  TempDir tmp;
  const fs::path study = tmp.Write("short.yaml", cleggtune::testing_util::kShortReproduceStudy);
  const Output o = Cli("reproduce " + study.string() + " --no-figures --out " + (tmp.path() / "out").string(),
                       tmp.path());
  ASSERT_EQ(o.code, 0) << o.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.err, m, std::regex("done in [0-9.]+ s \\(([0-9]+) runs"))) << o.err;
  const std::string runs = m[1];
  // 3 variants x (3 gain sets + 2 maps of 4 x 3 points) linearisations.
  const std::string line = "reproduce short_repro \\(([a-zA-Z0-9 ]+)\\): [0-9]+/" + runs +
                           " runs(, [0-9.]+ runs/s)?; [0-9]+/81 linearisations(, [0-9.]+ linearisations/s)?"
                           "(; (at least )?[0-9.]+ (s|min [0-9]+ s) left)?";
  EXPECT_TRUE(std::regex_search(o.err, std::regex(line))) << o.err;
  // The last line of the work: everything done, nothing left.
  EXPECT_NE(o.err.find(runs + "/" + runs + " runs"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("81/81 linearisations"), std::string::npos) << o.err;
  EXPECT_TRUE(std::regex_search(o.err, std::regex("; [0-9.]+ s left"))) << o.err;
}

}  // namespace
