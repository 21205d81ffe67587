// The bash completion script: generated from the binary's own parser, it
// lists every command and each command's options (compared here with what
// --help says), bash accepts it, it completes in a real bash, and the build
// installs the same text.
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;
using cleggtune::testing_util::RunCommand;

class Completion : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-completion");
    const Output o = RunCli("completion bash", dir_);
    ASSERT_EQ(o.code, 0) << o.err;
    script_ = o.out;
    std::ofstream(dir_ / "cleggtune.bash") << script_;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // What bash offers for the words of `line` (the last word is completed;
  // a trailing space starts a new, empty word), one per line, sorted.
  std::string Complete(const std::string& line) {
    std::vector<std::string> words;
    std::istringstream in(line);
    for (std::string w; in >> w;) words.push_back(w);
    if (!line.empty() && line.back() == ' ') words.push_back("");
    std::string array;
    for (const std::string& w : words) array += " '" + w + "'";
    std::ofstream(dir_ / "run.bash") << "source ./cleggtune.bash\n"
                                     << "COMP_WORDS=(" << array << ")\n"
                                     << "COMP_CWORD=" << words.size() - 1 << "\n"
                                     << "_cleggtune\n"
                                     << "printf '%s\\n' \"${COMPREPLY[@]}\" | sort\n";
    const Output o = RunCommand("cd '" + dir_.string() + "' && bash ./run.bash", dir_);
    EXPECT_EQ(o.code, 0) << o.err;
    return o.out;
  }

  fs::path dir_;
  std::string script_;
};

// The commands of `cleggtune --help` ("Subcommands:" section).
std::vector<std::string> HelpCommands(const fs::path& dir) {
  const Output o = RunCli("--help", dir);
  std::vector<std::string> commands;
  const std::size_t at = o.out.find("Subcommands:");
  EXPECT_NE(at, std::string::npos) << o.out;
  std::istringstream in(o.out.substr(at));
  std::string line;
  std::getline(in, line);
  const std::regex row("^  ([a-z][a-z0-9-]*) .*");
  for (std::smatch m; std::getline(in, line);)
    if (std::regex_match(line, m, row)) commands.push_back(m[1]);
  return commands;
}

// The options of `cleggtune COMMAND --help`: every -x / --xyz at a line's start.
std::set<std::string> HelpOptions(const std::string& command, const fs::path& dir) {
  const Output o = RunCli(command + " --help", dir);
  std::set<std::string> options;
  std::istringstream in(o.out);
  const std::regex name("(^|,)(--?[a-zA-Z][a-zA-Z0-9-]*)");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  -", 0) != 0) continue;
    std::string first = line.substr(2, line.find(' ', 2) - 2);  // "-h,--help"
    for (std::sregex_iterator it(first.begin(), first.end(), name), end; it != end; ++it) options.insert((*it)[2]);
  }
  return options;
}

TEST_F(Completion, BashAcceptsTheScript) {
  const Output o = RunCommand("bash -n '" + (dir_ / "cleggtune.bash").string() + "'", dir_);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(script_.find("complete -F _cleggtune cleggtune"), std::string::npos);
}

TEST_F(Completion, EveryCommandAndEachOfItsOptionsIsInTheScript) {
  const std::vector<std::string> commands = HelpCommands(dir_);
  ASSERT_GE(commands.size(), 7u);  // bag-info completion excite identify reproduce simulate tune, at least
  for (const std::string& command : commands) {
    // The command's branch of the script, and the words it offers for "-".
    const std::size_t at = script_.find("\n    " + command + ")\n");
    ASSERT_NE(at, std::string::npos) << command;
    const std::size_t end = script_.find("\n      ;;\n", at);
    const std::string branch = script_.substr(at, end - at);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(branch, m, std::regex("compgen -W '(-[^']*)'"))) << branch;
    std::set<std::string> offered;
    std::istringstream words(m[1].str());
    for (std::string w; words >> w;) offered.insert(w);
    const std::set<std::string> options = HelpOptions(command, dir_);
    EXPECT_GE(options.size(), 2u) << command;  // at least -h, --help
    EXPECT_EQ(offered, options) << command;
  }
  // And the first word offers every command.
  std::string first = Complete("cleggtune ");
  for (const std::string& command : commands) EXPECT_NE(first.find(command + "\n"), std::string::npos) << command;
}

TEST_F(Completion, CompletesCommandsOptionsChoicesAndFiles) {
  EXPECT_EQ(Complete("cleggtune sim"), "simulate\n");
  EXPECT_EQ(Complete("cleggtune simulate --j"), "--json\n");
  EXPECT_EQ(Complete("cleggtune simulate study.yaml --p"), "--plot\n");
  EXPECT_EQ(Complete("cleggtune reproduce --no-"), "--no-figures\n");
  EXPECT_EQ(Complete("cleggtune completion "), "bash\n");
  EXPECT_EQ(Complete("cleggtune tune --threads "), "\n");  // a number: nothing to offer
  std::ofstream(dir_ / "my_study.yaml") << "name: x\n";
  EXPECT_EQ(Complete("cleggtune simulate my_"), "my_study.yaml\n");
  EXPECT_EQ(Complete("cleggtune simulate --out my_"), "my_study.yaml\n");
}

TEST_F(Completion, TheBuildGeneratesTheSameScriptAndOutputWritesIt) {
  // CMake runs `cleggtune completion bash --output build/completions/cleggtune`.
  const fs::path built = fs::path(CLEGGTUNE_CLI).parent_path() / "completions" / "cleggtune";
  ASSERT_TRUE(fs::exists(built)) << built;
  EXPECT_EQ(ReadText(built), script_);
  const fs::path file = dir_ / "written";
  const Output o = RunCli("completion bash --output " + file.string(), dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(ReadText(file), script_);
  EXPECT_EQ(RunCli("completion fish", dir_).code, 2);
}

}  // namespace
