// A YAML text is one document, and reading it ends: yaml-cpp's LoadAll never
// returned on a ',' outside a flow collection (an endless run of empty
// documents, each kept until memory ran out; found by fuzz/study_yaml_fuzz.cc,
// inputs in fuzz/regressions/study_yaml/). Each document must start after
// the previous one, and more than one is refused at the second.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/study/study_config.h"
#include "schema/yaml_reader.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

ConfigError ErrorOf(const std::string& text) {
  try {
    yaml::LoadString(text, "study.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text;
  return ConfigError("", 0, "", "");
}

TEST(YamlDocumentCount, AStrayCommaOutsideAnyCollectionIsAnErrorAtItsLine) {
  struct Case {
    std::string text;
    int line;
    std::string found;
  };
  for (const Case& c : {Case{",", 1, "unexpected ',' at column 1"},
                        Case{" ,", 1, "unexpected ',' at column 2"},
                        Case{", ,", 1, "unexpected ','"},
                        Case{"[a, b]\n,\n", 2, "unexpected ',' at column 1"},
                        Case{"{a: b},", 1, "unexpected ','"},
                        Case{"- a\n,", 2, "unexpected ','"},
                        Case{"# a comment\n\n, x\n", 3, "unexpected ',' at column 1"}}) {
    SCOPED_TRACE(c.text);
    const ConfigError e = ErrorOf(c.text);
    EXPECT_EQ(e.file(), "study.yaml");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_NE(std::string(e.what()).find("invalid YAML: " + c.found), std::string::npos) << e.what();
  }
}

TEST(YamlDocumentCount, SeveralDocumentsAreRefusedAtTheSecondAndOneIsRead) {
  // The line of the second document's first node.
  const ConfigError e = ErrorOf("a: 1\n---\nb: 2\n---\nc: 3\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("contains 3 YAML documents ('---'); expected one"), std::string::npos)
      << e.what();
  // One document, with or without its markers; an empty text is null.
  EXPECT_EQ(yaml::LoadString("---\na: 1\n...\n", "x.yaml")["a"].AsInt(), 1);
  EXPECT_EQ(yaml::LoadString("a: [1, 2]\nb: {c: 3}\n", "x.yaml")["b"]["c"].AsInt(), 3);
  EXPECT_TRUE(yaml::LoadString("", "x.yaml").IsNull());
  EXPECT_TRUE(yaml::LoadString("# only a comment\n", "x.yaml").IsNull());
}

TEST(YamlDocumentCount, TheCliRefusesSuchAStudyWithExitCode2) {
  const std::filesystem::path dir = testing_util::FreshTestDirectory("cleggtune-yaml-documents");
  std::ofstream(dir / "study.yaml") << "# a study\n,\n";
  const std::string study = (dir / "study.yaml").string();
  const auto o = testing_util::RunCli("simulate '" + study + "' --out '" + (dir / "out").string() + "'", dir);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find(study + ":2: invalid YAML: unexpected ',' at column 1"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune
