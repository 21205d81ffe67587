// The layer rule of src/layers.txt: a folder of src/ and include/cleggtune/
// includes only folders on lower lines of that file. The checker below reads
// the include graph from the sources themselves (every `#include "..."` whose
// first path component, after an optional `cleggtune/`, is a folder of the
// list), so a cycle between folders cannot be added without this test
// naming the file and line that adds it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

struct Layers {
  std::map<std::string, int> rank;  // folder -> line index (0 lowest)
  std::vector<std::string> problems;
};

Layers ReadLayers(const fs::path& file) {
  Layers layers;
  std::ifstream in(file);
  if (!in) {
    layers.problems.push_back(file.string() + ": cannot be read");
    return layers;
  }
  std::string line;
  int rank = 0, line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string folder;
    bool any = false;
    while (words >> folder) {
      any = true;
      if (!layers.rank.emplace(folder, rank).second)
        layers.problems.push_back(file.string() + ":" + std::to_string(line_no) + ": '" + folder +
                                  "' is listed twice");
    }
    if (any) ++rank;
  }
  return layers;
}

// The folder a source file belongs to: src/<folder>/... or
// include/cleggtune/<folder>/...; "" for anything else.
std::string FolderOf(const fs::path& root, const fs::path& file) {
  const fs::path rel = fs::relative(file, root);
  auto it = rel.begin();
  if (it == rel.end()) return "";
  const std::string top = it->string();
  if (top == "src") {
    ++it;
  } else if (top == "include") {
    if (++it == rel.end() || it->string() != "cleggtune") return "";
    ++it;
  } else {
    return "";
  }
  if (it == rel.end()) return "";
  const fs::path folder = *it;
  if (++it == rel.end()) return "";  // a file directly under src/
  return folder.string();
}

// Every violation of the rule under `root`, as "file:line: message".
std::vector<std::string> LayerViolations(const fs::path& root, const Layers& layers) {
  std::vector<std::string> out;
  static const std::regex kInclude(R"(^\s*#\s*include\s*"(?:cleggtune/)?([A-Za-z0-9_]+)/)");
  std::set<std::string> folders_seen;
  for (const char* base : {"src", "include/cleggtune"}) {
    if (!fs::is_directory(root / base)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / base)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext != ".h" && ext != ".cc") continue;
      const std::string from = FolderOf(root, entry.path());
      if (from.empty()) continue;
      const std::string where = fs::relative(entry.path(), root).string();
      folders_seen.insert(from);
      const auto from_rank = layers.rank.find(from);
      if (from_rank == layers.rank.end()) {
        out.push_back(where + ": folder '" + from + "' is not in src/layers.txt");
        continue;
      }
      std::ifstream in(entry.path());
      std::string line;
      int line_no = 0;
      while (std::getline(in, line)) {
        ++line_no;
        std::smatch m;
        if (!std::regex_search(line, m, kInclude)) continue;
        const std::string to = m[1];
        if (to == from) continue;
        const auto to_rank = layers.rank.find(to);
        if (to_rank == layers.rank.end()) continue;  // not a folder of ours (e.g. "gtest/")
        if (to_rank->second == from_rank->second) {
          out.push_back(where + ":" + std::to_string(line_no) + ": " + from + "/ includes its peer " +
                        to + "/ (same line of src/layers.txt)");
        } else if (to_rank->second > from_rank->second) {
          out.push_back(where + ":" + std::to_string(line_no) + ": " + from + "/ includes " + to +
                        "/, a layer above it");
        }
      }
    }
  }
  for (const auto& [folder, rank] : layers.rank)
    if (!folders_seen.count(folder))
      out.push_back("src/layers.txt: folder '" + folder + "' has no sources");
  return out;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

void Write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

TEST(Layering, TheSourcesFollowTheLayersFile) {
  const Layers layers = ReadLayers(kSource / "src/layers.txt");
  ASSERT_TRUE(layers.problems.empty()) << Join(layers.problems);
  ASSERT_GE(layers.rank.size(), 10u);
  const auto violations = LayerViolations(kSource, layers);
  EXPECT_TRUE(violations.empty()) << "the include graph breaks the layer rule of src/layers.txt:\n"
                                  << Join(violations);
}

TEST(Layering, PublicHeadersNeedNothingButTheStandardLibraryAndEigen) {
  static const std::regex kSystem(R"(^\s*#\s*include\s*<([^>]+)>)");
  std::vector<std::string> bad;
  for (const auto& entry : fs::recursive_directory_iterator(kSource / "include/cleggtune")) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path());
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      std::smatch m;
      if (!std::regex_search(line, m, kSystem)) continue;
      const std::string header = m[1];
      // (The C API, cleggtune/runtime.h, is plain C: its standard header is <stddef.h>.)
      const bool standard =
          (header.find('/') == std::string::npos && header.find('.') == std::string::npos) || header == "stddef.h";
      if (!standard && header.rfind("Eigen/", 0) != 0)
        bad.push_back(fs::relative(entry.path(), kSource).string() + ":" + std::to_string(line_no) + ": <" +
                      header + ">");
    }
  }
  EXPECT_TRUE(bad.empty()) << "public headers may include only the standard library and Eigen:\n" << Join(bad);
}

// The checker itself, on a small tree with one legal include, an upward
// include, a peer include and an unlisted folder.
TEST(Layering, TheCheckerNamesEachBrokenInclude) {
  const fs::path root = fs::temp_directory_path() / ("cleggtune_layering_" + std::to_string(::getpid()));
  fs::remove_all(root);
  Write(root / "src/layers.txt", "low\nmid peer\nhigh\n");
  Write(root / "include/cleggtune/low/a.h", "#pragma once\n#include <vector>\n");
  Write(root / "src/mid/b.cc", "#include \"cleggtune/low/a.h\"\n#include \"mid/private.h\"\n");
  Write(root / "src/mid/private.h", "#pragma once\n");
  Write(root / "src/peer/c.cc", "// peer\n#include \"cleggtune/mid/b.h\"\n");
  Write(root / "src/low/d.cc", "#include \"cleggtune/low/a.h\"\n\n#include \"high/e.h\"\n");
  Write(root / "src/high/e.h", "#include \"gtest/gtest.h\"\n");
  Write(root / "src/stray/f.cc", "#include \"low/a.h\"\n");
  const Layers layers = ReadLayers(root / "src/layers.txt");
  ASSERT_TRUE(layers.problems.empty()) << Join(layers.problems);
  EXPECT_EQ(layers.rank.at("low"), 0);
  EXPECT_EQ(layers.rank.at("peer"), 1);
  EXPECT_EQ(layers.rank.at("high"), 2);
  std::vector<std::string> v = LayerViolations(root, layers);
  std::sort(v.begin(), v.end());
  const std::vector<std::string> expected{
      "src/low/d.cc:3: low/ includes high/, a layer above it",
      "src/peer/c.cc:2: peer/ includes its peer mid/ (same line of src/layers.txt)",
      "src/stray/f.cc: folder 'stray' is not in src/layers.txt",
  };
  EXPECT_EQ(v, expected);
  Write(root / "src/layers.txt", "low\nmid peer low\n");
  EXPECT_EQ(ReadLayers(root / "src/layers.txt").problems,
            std::vector<std::string>{(root / "src/layers.txt").string() + ":2: 'low' is listed twice"});
  fs::remove_all(root);
}

}  // namespace
