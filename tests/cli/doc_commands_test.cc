// Every command README.md and docs/ show runs as printed on a fresh clone.
//
// The commands are read from the documents themselves: each line of a shell
// code block (fenced ``` with no language, sh, bash, shell or console, or an
// indented block) whose first word is a command of ours or of the tools
// around it (cleggtune, build/cleggtune, mpirun, srun, sbatch, scripts/...,
// ros2, cmake, ctest, cd, export), with a leading "$ " and a trailing
// "# comment" removed. Each must match a rule below, which says how it is
// checked: run as printed; run with a smaller budget appended (the issue's
// "cheap ones with small budgets"); run expecting the exit code the page
// shows (the misspelt-command examples); or not run, with the reason (a ROS
// installation, a Slurm cluster, the whole build). A command no rule covers
// fails the test: a new example cannot go unchecked.
//
// The study files' headers ("# Run: cleggtune tune studies/x.yaml") are
// read the same way.
//
// The commands of one document run in its order in a scratch copy of the
// repository's user-facing folders (studies, tuning, data, examples, results,
// tests/data), with the built binary as `cleggtune` on PATH and as
// build/cleggtune; `cd DIR` lines change the directory of the following
// commands. So README's robot-to-gains path runs from examples/my_robot as a
// user runs it: identify, tune (with a small budget), pick, simulate,
// sensitivity.
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/render/gnuplot.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCommand;

const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

struct DocCommand {
  std::string file;  // relative to the source tree, e.g. "README.md"
  int line = 0;
  std::string text;  // as printed, without "$ " and the trailing comment
};

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// The command without a trailing "# comment" (a '#' after a space, outside
// quotes).
std::string WithoutComment(const std::string& s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '#' && (i == 0 || s[i - 1] == ' ')) {
      return Trim(s.substr(0, i));
    }
  }
  return Trim(s);
}

bool IsCommand(const std::string& text) {
  static const std::regex first_word(
      R"re(^(cleggtune|build/cleggtune|mpirun|srun|sbatch|scancel|scripts/[a-z_]+|ros2|cmake|ctest|cd|export)(\s|$))re");
  return std::regex_search(text, first_word);
}

// The shell code blocks of a Markdown text: each a list of (line number,
// text) pairs.
std::vector<std::vector<std::pair<int, std::string>>> ShellBlocks(const std::string& text_of_file) {
  std::vector<std::vector<std::pair<int, std::string>>> blocks;
  std::istringstream in(text_of_file);
  std::string line;
  int number = 0;
  bool fenced = false, shell_fence = false, previous_blank = true, indented = false;
  auto open_block = [&] { blocks.emplace_back(); };
  while (std::getline(in, line)) {
    ++number;
    const std::string t = Trim(line);
    if (t.rfind("```", 0) == 0) {
      if (!fenced) {
        const std::string info = Trim(t.substr(3));
        shell_fence = info.empty() || info == "sh" || info == "bash" || info == "shell" || info == "console";
        if (shell_fence) open_block();
      }
      fenced = !fenced;
      previous_blank = false;
      indented = false;
      continue;
    }
    if (fenced) {
      if (shell_fence && !t.empty()) blocks.back().emplace_back(number, t);
      continue;
    }
    const std::size_t first = line.find_first_not_of(' ');
    const bool blank = first == std::string::npos;
    if (!blank && first >= 4 && (previous_blank || indented)) {
      if (!indented) open_block();
      indented = true;
    }
    if (!blank && first < 4) indented = false;
    if (indented && !blank) blocks.back().emplace_back(number, t);
    previous_blank = blank;
  }
  return blocks;
}

// The commands of a Markdown text. In a block that shows prompts ("$ "),
// only the prompted lines are commands (the others are their output).
std::vector<DocCommand> CommandsInText(const std::string& text_of_file, const std::string& rel) {
  std::vector<DocCommand> out;
  for (const auto& block : ShellBlocks(text_of_file)) {
    bool prompts = false;
    for (const auto& [n, t] : block) prompts = prompts || t.rfind("$ ", 0) == 0;
    std::string pending;  // a command continued with a trailing backslash
    int pending_line = 0;
    for (const auto& [number, t] : block) {
      std::string text = t;
      if (pending.empty()) {
        if (prompts && text.rfind("$ ", 0) != 0) continue;
        if (text.rfind("$ ", 0) == 0) text = text.substr(2);
        if (!IsCommand(text)) continue;
        pending_line = number;
      } else {
        text = pending + " " + text;
      }
      if (!text.empty() && text.back() == '\\') {
        pending = Trim(text.substr(0, text.size() - 1));
        continue;
      }
      pending.clear();
      out.push_back({rel, pending_line, WithoutComment(text)});
    }
  }
  return out;
}

// The commands a study file's header comment prints: "# Run: cleggtune ..."
// and the "#      cleggtune ..." lines under it, without a trailing
// "(explanation)" set off by two spaces.
std::vector<DocCommand> CommandsOfStudyFile(const std::string& rel) {
  std::vector<DocCommand> out;
  std::istringstream in(ReadText(kSource / rel));
  std::string line;
  int number = 0;
  bool in_run = false;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("#", 0) != 0) break;  // the header comment only
    std::string text;
    const std::size_t run = line.find("Run:");
    if (run != std::string::npos) {
      text = Trim(line.substr(run + 4));
      in_run = true;
    } else if (in_run && IsCommand(Trim(line.substr(1)))) {
      text = Trim(line.substr(1));
    } else {
      in_run = false;
      continue;
    }
    if (const std::size_t note = text.find("  ("); note != std::string::npos) text = Trim(text.substr(0, note));
    if (IsCommand(text)) out.push_back({rel, number, text});
  }
  return out;
}

std::vector<DocCommand> CommandsOf(const std::string& rel) {
  if (rel.rfind("studies/", 0) == 0) return CommandsOfStudyFile(rel);
  return CommandsInText(ReadText(kSource / rel), rel);
}

enum class How { kRun, kRunWith, kExpectExit, kSkip };

struct Rule {
  std::string file;     // the document ("" any)
  std::string pattern;  // ECMAScript regex, searched in the command
  How how;
  std::string arg;      // kRunWith: appended; kExpectExit: the code; kSkip: why
};

// First match wins.
const std::vector<Rule>& Rules() {
  static const std::vector<Rule> rules = {
      // Not ours to run here.
      {"", R"re(^ros2 )re", How::kSkip, "needs a ROS 2 installation and a robot"},
      {"", R"re(^(sbatch|scancel|srun) )re", How::kSkip,
       "needs a Slurm cluster: tests/slurm runs docs/distributed.md's sbatch script on a real one"},
      {"", R"re(^scripts/(run|test|setup))re", How::kSkip, "installs packages and builds: .ci/run runs both"},
      {"", R"re(^scripts/fuzz)re", How::kSkip, "the sanitizer build: .ci/run runs it"},
      {"", R"re(^(cmake|ctest))re", How::kSkip, "builds or tests the tree itself"},
      {"", R"re(^export PATH=)re", How::kSkip, "the test puts the built binary on PATH itself"},
      {"docs/distributed.md", R"re(^(cd|export) .*SLURM)re", How::kSkip, "lines of the sbatch script (tests/slurm)"},
      // Examples of mistakes: they must fail as the page shows.
      {"docs/cli.md", R"re(cleggtune simualte )re", How::kExpectExit, "2"},
      {"docs/cli.md", R"re(--jsn$)re", How::kExpectExit, "2"},
      // The same reproduction again in another output form: tests/report runs
      // these options on a short study (reproduce_cli_test: --json and
      // --no-figures, rerun_test: --threads), so the page's first and --check
      // lines alone run the whole reproduction here.
      {"docs/reproduce.md", R"re(^cleggtune reproduce --(json|no-figures|threads))re", How::kSkip,
       "the option is run on a short study by tests/report"},
      // The example of a recording outside its band, with the flag that makes
      // that exit 1.
      {"", R"re(validate_outside\.yaml --require-within-band)re", How::kExpectExit, "1"},
      // Long searches, with a small budget (they run as printed otherwise; a
      // --resume then continues the small study of the line before it).
      {"", R"re(cleggtune tune )re", How::kRunWith, " --evaluations 16 --seconds 60"},
      // Everything else runs as printed.
      {"", R"re(.)re", How::kRun, ""},
  };
  return rules;
}

const Rule* RuleFor(const DocCommand& c) {
  for (const Rule& r : Rules())
    if ((r.file.empty() || r.file == c.file) && std::regex_search(c.text, std::regex(r.pattern))) return &r;
  return nullptr;
}

// A scratch copy of what a user of a fresh clone has beside the binary.
struct Scratch {
  fs::path root = cleggtune::testing_util::FreshTestDirectory("cleggtune-doc-commands");
  Scratch() {
    for (const char* dir : {"studies", "tuning", "data", "examples", "results", "tests/data"}) {
      fs::create_directories((root / dir).parent_path());
      fs::copy(kSource / dir, root / dir, fs::copy_options::recursive);
    }
    fs::remove_all(root / "tests/data/bags/node_modules");
    // Outputs a user has not made yet on a fresh clone, .gitignore'd there.
    std::vector<fs::path> made;
    for (const auto& e : fs::recursive_directory_iterator(root / "examples"))
      if (e.is_directory() && e.path().filename() == "results") made.push_back(e.path());
    for (const fs::path& p : made) fs::remove_all(p);
    fs::create_directories(root / "bin");
    fs::create_directories(root / "build");
    fs::create_symlink(CLEGGTUNE_CLI, root / "bin/cleggtune");
    fs::create_symlink(CLEGGTUNE_CLI, root / "build/cleggtune");
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs the commands of `file` in order; returns what went wrong.
std::vector<std::string> RunDocument(const std::string& file, int* ran) {
  std::vector<std::string> problems;
  if (CommandsOf(file).empty()) return problems;
  const Scratch scratch;
  fs::path cwd = scratch.root;
  const std::string path = (scratch.root / "bin").string() + ":" + std::getenv("PATH");
  for (const DocCommand& c : CommandsOf(file)) {
    const std::string where = c.file + ":" + std::to_string(c.line) + ": `" + c.text + "`";
    const Rule* rule = RuleFor(c);
    if (!rule) {
      problems.push_back(where + ": no rule says how to check it (add one to tests/cli/doc_commands_test.cc)");
      continue;
    }
    if (rule->how == How::kSkip) continue;
    if (c.text.rfind("cd ", 0) == 0) {
      cwd = (cwd / Trim(c.text.substr(3))).lexically_normal();
      if (!fs::is_directory(cwd)) problems.push_back(where + ": no such directory in a fresh clone");
      continue;
    }
    if (!cleggtune::GnuplotAvailable() && c.text.find("--plot") != std::string::npos) continue;
    // mpirun lines run where the binary was built with MPI and a launcher is
    // installed (as the MPI tests do).
    if (c.text.rfind("mpirun ", 0) == 0 && (!CLEGGTUNE_TESTS_MPI || std::system("command -v mpirun > /dev/null") != 0))
      continue;
    std::string command = c.text + (rule->how == How::kRunWith ? rule->arg : "");
    const int expected = rule->how == How::kExpectExit ? std::stoi(rule->arg) : 0;
    const Output o = RunCommand("cd " + Quote(cwd.string()) + " && PATH=" + Quote(path) + " " + command +
                                    " > " + Quote((scratch.root / "stdout.txt").string()),
                                scratch.root);
    ++*ran;
    if (o.code != expected)
      problems.push_back(where + ": exit code " + std::to_string(o.code) + " (expected " +
                         std::to_string(expected) + ")\n" + o.err.substr(0, 2000));
  }
  return problems;
}

// README.md, docs/*.md and the study files (whose headers print how to run them).
std::vector<std::string> Documents() {
  std::vector<std::string> docs;
  for (const auto& e : fs::directory_iterator(kSource / "docs"))
    if (e.path().extension() == ".md") docs.push_back("docs/" + e.path().filename().string());
  for (const auto& e : fs::directory_iterator(kSource / "studies"))
    if (e.path().extension() == ".yaml") docs.push_back("studies/" + e.path().filename().string());
  std::sort(docs.begin(), docs.end());
  docs.insert(docs.begin(), "README.md");
  return docs;
}

class DocCommands : public ::testing::TestWithParam<std::string> {};

TEST_P(DocCommands, RunAsPrintedOnAFreshClone) {
  int ran = 0;
  const std::vector<std::string> problems = RunDocument(GetParam(), &ran);
  std::string list;
  for (const std::string& p : problems) list += "\n  " + p;
  EXPECT_TRUE(problems.empty()) << problems.size() << " command(s) of " << GetParam() << " failed:" << list;
}

INSTANTIATE_TEST_SUITE_P(Docs, DocCommands, ::testing::ValuesIn(Documents()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name;
                           for (char c : info.param) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

TEST(DocCommandsReader, FindsTheReadmesRobotPathAndEveryRuleIsUsed) {
  // The reader sees the README's commands (it would pass vacuously on none):
  // the robot-to-gains path has its identify, tune, pick and simulate lines.
  const std::vector<DocCommand> readme = CommandsOf("README.md");
  for (const char* needle : {"cleggtune identify ", "cleggtune tune ", "cleggtune pick ", "cleggtune simulate ",
                             "cleggtune sensitivity "}) {
    bool found = false;
    for (const DocCommand& c : readme) found = found || c.text.find(needle) != std::string::npos;
    EXPECT_TRUE(found) << needle;
  }
  // Every rule but the catch-all matches some command (no dead rules).
  std::vector<DocCommand> all;
  for (const std::string& d : Documents())
    for (const DocCommand& c : CommandsOf(d)) all.push_back(c);
  for (const Rule& r : Rules()) {
    if (r.pattern == ".") continue;
    bool used = false;
    for (const DocCommand& c : all)
      used = used || ((r.file.empty() || r.file == c.file) && std::regex_search(c.text, std::regex(r.pattern)));
    EXPECT_TRUE(used) << "the rule " << r.pattern << " matches no command any more: remove it";
  }
}

TEST(DocCommandsReader, ReadsShellBlocksOnly) {
  // Prompts and comments removed, continuation lines joined; YAML and C
  // blocks are not shell, prose is not a command, an indented block is.
  const std::string doc =
      "Run it:\n\n    $ cleggtune tune a.yaml   # results/a/; Ctrl-C, then --resume\n"
      "    cleggtune 0.1.0 (its output, not a command)\n\nThen:\n\n"
      "    cleggtune pick r --where 'IAE<=0.02 # no' \\\n        --out p.yaml\n\n"
      "cleggtune simulate in prose.yaml\n\n"
      "```yaml\ncd: not a command\n```\n```c\ncleggtune_controller_step(law);\n```\n"
      "```sh\nbuild/cleggtune keys\n```\n";
  const std::vector<DocCommand> got = CommandsInText(doc, "case.md");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].text, "cleggtune tune a.yaml");
  EXPECT_EQ(got[0].line, 3);
  EXPECT_EQ(got[1].text, "cleggtune pick r --where 'IAE<=0.02 # no' --out p.yaml");
  EXPECT_EQ(got[1].line, 8);
  EXPECT_EQ(got[2].text, "build/cleggtune keys");
}

}  // namespace
