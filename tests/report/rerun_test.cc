// Results that stay put: `cleggtune reproduce` run twice on an unchanged
// tree writes the same committed files, byte for byte; what changes from run
// to run (wall times, threads, date, OS) is only in run_info.json, which the
// repository's .gitignore keeps out of git with the PNG previews.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/render/gnuplot.h"
#include "report_test_util.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCommand;
using cleggtune::testing_util::TempDir;

// The files a reproduction commits, relative to its directory, with their
// contents: everything but run_info.json, the PNG previews, the manifest and
// the lock (the last two are .gitignore'd everywhere).
std::map<std::string, std::string> CommittedFiles(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel == "run_info.json" || e.path().extension() == ".png" || rel == ".cleggtune-manifest" ||
        rel == ".cleggtune.lock")
      continue;
    out[rel] = ReadText(e.path());
  }
  return out;
}

TEST(ReproduceRerun, AnUnchangedTreeWritesTheSameCommittedFiles) {
  // The same relative study path and --out in two directories, so that the
  // command line recorded in report.md is the same too; and a different
  // --threads each time: the thread count is how the work runs, not part of
  // a committed file (it once went into config.yaml's reproduce block).
  TempDir tmp;
  const std::string flags = cleggtune::GnuplotAvailable() ? "" : " --no-figures";
  std::map<std::string, std::string> files[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path d = tmp.path() / (i == 0 ? "first" : "second");
    fs::create_directories(d);
    tmp.Write((i == 0 ? "first/short.yaml" : "second/short.yaml"), cleggtune::testing_util::kShortReproduceStudy);
    const Output o = RunCommand("cd '" + d.string() + "' && " + CLEGGTUNE_CLI + " reproduce short.yaml --out out --threads " + (i == 0 ? "1" : "2") + flags, d);
    ASSERT_EQ(o.code, 0) << o.err;
    files[i] = CommittedFiles(d / "out");
    // The host facts are written, beside the committed files.
    const auto info = nlohmann::json::parse(ReadText(d / "out" / "run_info.json"));
    EXPECT_TRUE(info.contains("wall_ms"));
    EXPECT_TRUE(info.contains("os"));
    EXPECT_TRUE(info.contains("threads"));
    EXPECT_EQ(info["threads"], i == 0 ? 1 : 2);
    EXPECT_EQ(info["study"], "short_repro");
  }
  for (const char* name : {"tables.json", "config.yaml", "report.md", "report.html"})
    EXPECT_TRUE(files[0].count(name)) << name;
  if (cleggtune::GnuplotAvailable()) {
    EXPECT_TRUE(files[0].count("figures/fig4_kinematic.svg"));
  }
  ASSERT_EQ(files[0].size(), files[1].size());
  for (const auto& [name, text] : files[0]) {
    ASSERT_TRUE(files[1].count(name)) << name;
    EXPECT_TRUE(text == files[1][name]) << name << " differs between two runs of the same tree";
  }
  // tables.json holds no timing or host fact at all.
  const std::string tables = files[0]["tables.json"];
  for (const char* key : {"\"wall_ms\"", "\"run_info\"", "\"os\"", "\"threads\"", "\"hostname\""})
    EXPECT_EQ(tables.find(key), std::string::npos) << key;
}

}  // namespace
