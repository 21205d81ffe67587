// Every Markdown link of the documentation resolves: the file (or folder) a
// relative link names exists, and the #anchor it names is a heading (or an
// explicit <a id>/<a name>) of that file, with GitHub's anchor rule. Links in
// code spans and code blocks are not links and are skipped, as GitHub does;
// http(s) and mailto links are not fetched (no network in the tests).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::testing_util::ReadText;

const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

// The Markdown a reader of the repository sees: every .md file outside build
// trees, git's folder and installed npm packages.
std::vector<fs::path> MarkdownFiles() {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(kSource); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name == ".git" || name == "node_modules" || name.rfind("build", 0) == 0 ||
                               name == "results" || name == "fuzz")) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && it->path().extension() == ".md") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The lines outside fenced code blocks, with code spans blanked, and the
// number of each line (1-based). Indented code blocks (4 spaces after a blank
// line, outside a list) are dropped too.
std::vector<std::pair<int, std::string>> ProseLines(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(text);
  std::string line;
  bool fenced = false, previous_blank = true, indented_block = false;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t first = line.find_first_not_of(' ');
    const bool blank = first == std::string::npos;
    if (!blank && (line.compare(first, 3, "```") == 0 || line.compare(first, 3, "~~~") == 0)) {
      fenced = !fenced;
      previous_blank = false;
      continue;
    }
    if (fenced) continue;
    if (!blank && first >= 4 && (previous_blank || indented_block)) {
      indented_block = true;
      continue;
    }
    if (!blank) indented_block = false;
    previous_blank = blank;
    // Blank code spans (`...`), so that a link-like text inside one is not read.
    std::string prose = line;
    for (std::size_t i = 0; i < prose.size();) {
      if (prose[i] != '`') {
        ++i;
        continue;
      }
      std::size_t ticks = prose.find_first_not_of('`', i) - i;
      if (i + ticks > prose.size()) break;
      const std::string fence(ticks, '`');
      const std::size_t close = prose.find(fence, i + ticks);
      if (close == std::string::npos) break;
      std::fill(prose.begin() + static_cast<long>(i), prose.begin() + static_cast<long>(close + ticks), ' ');
      i = close + ticks;
    }
    out.emplace_back(number, prose);
  }
  return out;
}

// GitHub's heading anchors: lower case, punctuation other than '-' and '_'
// removed, spaces to '-', and -1, -2 ... for repeats. Inline Markdown
// (code ticks, emphasis, links) contributes its text only.
std::set<std::string> Anchors(const std::string& text) {
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  std::istringstream in(text);
  std::string line;
  bool fenced = false;
  static const std::regex explicit_anchor(R"re(<a\s+(?:id|name)\s*=\s*"([^"]+)")re");
  while (std::getline(in, line)) {
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && (line.compare(first, 3, "```") == 0 || line.compare(first, 3, "~~~") == 0))
      fenced = !fenced;
    if (fenced) continue;
    for (std::sregex_iterator m(line.begin(), line.end(), explicit_anchor), end; m != end; ++m)
      anchors.insert((*m)[1].str());
    if (line.empty() || line[0] != '#') continue;
    std::size_t hashes = line.find_first_not_of('#');
    if (hashes == std::string::npos || hashes > 6 || line[hashes] != ' ') continue;
    std::string heading = line.substr(hashes + 1);
    // [text](target) -> text
    heading = std::regex_replace(heading, std::regex(R"re(\[([^\]]*)\]\([^)]*\))re"), "$1");
    std::string slug;
    for (char c : heading) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (std::isalnum(u) || c == '-' || c == '_' || u >= 0x80) {
        slug += static_cast<char>(u < 0x80 ? std::tolower(u) : u);
      } else if (c == ' ') {
        slug += '-';
      }
    }
    const int n = seen[slug]++;
    anchors.insert(n == 0 ? slug : slug + "-" + std::to_string(n));
  }
  return anchors;
}

struct Link {
  fs::path file;
  int line = 0;
  std::string target;
};

std::vector<Link> Links(const fs::path& file) {
  std::vector<Link> links;
  // [text](target "title") and ![alt](target); <target> form included.
  static const std::regex inline_link(R"re(\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\))re");
  static const std::regex reference_link(R"re(^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$)re");
  for (const auto& [number, prose] : ProseLines(ReadText(file))) {
    for (std::sregex_iterator m(prose.begin(), prose.end(), inline_link), end; m != end; ++m)
      links.push_back({file, number, (*m)[1].str()});
    std::smatch m;
    if (std::regex_match(prose, m, reference_link)) links.push_back({file, number, m[1].str()});
  }
  return links;
}

std::string Where(const Link& link) {
  return fs::relative(link.file, kSource).string() + ":" + std::to_string(link.line) + ": (" + link.target + ")";
}

TEST(DocLinks, EveryRelativeLinkAndAnchorResolves) {
  const std::vector<fs::path> files = MarkdownFiles();
  ASSERT_GT(files.size(), 10u) << "the documentation was not found under " << kSource;
  std::map<fs::path, std::set<std::string>> anchors;
  int checked = 0, anchors_checked = 0;
  std::vector<std::string> broken;
  for (const fs::path& file : files) {
    for (const Link& link : Links(file)) {
      const std::string& t = link.target;
      if (t.rfind("http://", 0) == 0 || t.rfind("https://", 0) == 0 || t.rfind("mailto:", 0) == 0) continue;
      ++checked;
      const std::size_t hash = t.find('#');
      const std::string path_part = t.substr(0, hash);
      const fs::path target = path_part.empty() ? file : (file.parent_path() / path_part).lexically_normal();
      if (!fs::exists(target)) {
        broken.push_back(Where(link) + " names a file that does not exist");
        continue;
      }
      if (hash == std::string::npos) continue;
      const std::string anchor = t.substr(hash + 1);
      if (target.extension() != ".md") {
        broken.push_back(Where(link) + " has an anchor into a file that is not Markdown");
        continue;
      }
      if (!anchors.count(target)) anchors[target] = Anchors(ReadText(target));
      ++anchors_checked;
      if (!anchors[target].count(anchor))
        broken.push_back(Where(link) + " names #" + anchor + ", which is not a heading of " +
                         fs::relative(target, kSource).string());
    }
  }
  std::string list;
  for (const std::string& b : broken) list += "\n  " + b;
  EXPECT_TRUE(broken.empty()) << broken.size() << " broken link(s):" << list;
  // The check saw the documentation's links (it would pass vacuously on none).
  EXPECT_GT(checked, 50) << "links found";
  EXPECT_GT(anchors_checked, 5) << "anchors found";
}

TEST(DocLinks, TheAnchorRuleIsGitHubs) {
  const std::set<std::string> a = Anchors(
      "# The command line: commands, exit codes\n## `cleggtune tune`\n## Repeat\n## Repeat\n"
      "```\n# not a heading\n```\n### Tuning recipe (`recipe`)\n<a id=\"custom\"></a>\n");
  EXPECT_TRUE(a.count("the-command-line-commands-exit-codes"));
  EXPECT_TRUE(a.count("cleggtune-tune"));
  EXPECT_TRUE(a.count("repeat"));
  EXPECT_TRUE(a.count("repeat-1"));
  EXPECT_TRUE(a.count("tuning-recipe-recipe"));
  EXPECT_TRUE(a.count("custom"));
  EXPECT_FALSE(a.count("not-a-heading"));
}

TEST(DocLinks, LinksInCodeAreNotLinks) {
  const auto lines = ProseLines("see [a](x.md) and `[b](y.md)`\n\n    [c](z.md)\n```\n[d](w.md)\n```\n");
  std::string prose;
  for (const auto& [n, l] : lines) prose += l + "\n";
  EXPECT_NE(prose.find("(x.md)"), std::string::npos);
  EXPECT_EQ(prose.find("y.md"), std::string::npos);
  EXPECT_EQ(prose.find("z.md"), std::string::npos);
  EXPECT_EQ(prose.find("w.md"), std::string::npos);
}

}  // namespace
