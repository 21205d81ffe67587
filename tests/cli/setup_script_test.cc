// scripts/setup in a copied tree: the CMake cache names the old directories
// and `cmake -S . -B build` fails; remove_stale_cmake_cache (sourced by
// scripts/setup) removes it so that cmake configures afresh, and leaves the
// cache of the tree itself alone. On a tiny project (no compiler needed).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCommand;

// Appended piece by piece: g++ 12 reports a false -Wrestrict on "'" + string.
std::string Quote(const fs::path& p) {
  std::string q = "'";
  q += p.string();
  q += '\'';
  return q;
}

Output Configure(const fs::path& tree, const fs::path& scratch) {
  return RunCommand("cmake -S " + Quote(tree) + " -B " + Quote(tree / "build") + " > /dev/null", scratch);
}

Output RemoveStale(const fs::path& tree, const fs::path& scratch) {
  const fs::path lib = fs::path(CLEGGTUNE_SOURCE_DIR) / "scripts/lib/cmake_cache.sh";
  // Under `set -euo pipefail`, as scripts/setup runs it.
  return RunCommand("bash -c 'set -euo pipefail; source " + lib.string() + "; remove_stale_cmake_cache " +
                        (tree / "build").string() + " " + tree.string() + "'",
                    scratch);
}

TEST(SetupScript, ACopiedTreeIsReconfiguredAndAnOwnCacheIsKept) {
  const fs::path scratch = fs::temp_directory_path() / ("cleggtune-setup-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch / "original");
  std::ofstream(scratch / "original/CMakeLists.txt")
      << "cmake_minimum_required(VERSION 3.20)\nproject(tiny LANGUAGES NONE)\n";
  ASSERT_EQ(Configure(scratch / "original", scratch).code, 0) << ReadText(scratch / "stderr.txt");

  // The tree's own cache: left alone.
  const std::string own = ReadText(scratch / "original/build/CMakeCache.txt");
  Output o = RemoveStale(scratch / "original", scratch);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.err, "");
  EXPECT_EQ(ReadText(scratch / "original/build/CMakeCache.txt"), own);

  // A copy: cmake refuses the cache...
  fs::copy(scratch / "original", scratch / "copy", fs::copy_options::recursive);
  o = Configure(scratch / "copy", scratch);
  ASSERT_NE(o.code, 0) << "cmake accepted a cache made elsewhere: the test would prove nothing";
  EXPECT_NE(o.err.find("CMakeCache.txt"), std::string::npos) << o.err;
  // ...until the stale one is removed (with a note), and then configures.
  o = RemoveStale(scratch / "copy", scratch);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("was made for another tree"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(scratch / "copy/build/CMakeCache.txt"));
  EXPECT_FALSE(fs::exists(scratch / "copy/build/CMakeFiles"));
  ASSERT_EQ(Configure(scratch / "copy", scratch).code, 0) << ReadText(scratch / "stderr.txt");
  const std::string cache = ReadText(scratch / "copy/build/CMakeCache.txt");
  EXPECT_NE(cache.find("CMAKE_HOME_DIRECTORY:INTERNAL=" + fs::canonical(scratch / "copy").string() + "\n"),
            std::string::npos);

  // A tree moved away from where its cache was made (the old place gone).
  fs::rename(scratch / "original", scratch / "moved");
  o = RemoveStale(scratch / "moved", scratch);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("source 'gone'"), std::string::npos) << o.err;
  EXPECT_EQ(Configure(scratch / "moved", scratch).code, 0) << ReadText(scratch / "stderr.txt");
  // No build directory at all: nothing to do.
  fs::create_directories(scratch / "fresh/build");
  EXPECT_EQ(RemoveStale(scratch / "fresh", scratch).code, 0);

  fs::remove_all(scratch);
}

TEST(SetupScript, ParsesAsBash) {
  const fs::path scratch = fs::temp_directory_path() / ("cleggtune-setup-n-" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  for (const char* script : {"scripts/setup", "scripts/lib/cmake_cache.sh"}) {
    const fs::path p = fs::path(CLEGGTUNE_SOURCE_DIR) / script;
    const Output o = RunCommand("bash -n " + Quote(p), scratch);
    EXPECT_EQ(o.code, 0) << script << ": " << o.err;
  }
  fs::remove_all(scratch);
}

}  // namespace
