// The written report: every figure the Markdown references exists, every
// figure of the HTML is embedded, and the HTML opens in headless Chromium
// without errors with all its figures decoded (issue 5).
#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/report/report.h"
#include "cleggtune/report/reproduce_config.h"
#include "report_test_util.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadText;
using testing_util::RunCommand;
using testing_util::TempDir;

constexpr const char* kChromium = "/usr/bin/chromium";

// Inverse of PercentEncode (%XX -> the byte).
std::string PercentDecode(const std::string& in) {
  std::string out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '%' && i + 2 < in.size()) {
      out += static_cast<char>(std::stoi(in.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += in[i];
    }
  }
  return out;
}

class WrittenReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!GnuplotAvailable()) return;
    dir_ = new TempDirHolder();
    const ReproduceStudy rs = ParseReproduceStudy(testing_util::kShortReproduceStudy, "short.yaml");
    rep_ = new Reproduction(RunReproduction(rs.study, rs.options));
    ReportOptions ro;
    ro.command = "report_html_test";
    OutputDirectory out = OutputDirectory::Open(dir_->path.string(), "reproduce");
    files_ = new ReportFiles(WriteReproduction(*rep_, out, ro));
  }
  static void TearDownTestSuite() {
    delete files_;
    delete rep_;
    delete dir_;
    files_ = nullptr;
    rep_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!files_) GTEST_SKIP() << "gnuplot not on PATH: the report's figures cannot be drawn";
  }

  struct TempDirHolder {
    fs::path path = fs::temp_directory_path() / ("cleggtune-report-html-" + std::to_string(::getpid()));
    TempDirHolder() {
      fs::remove_all(path);
      fs::create_directories(path);
    }
    ~TempDirHolder() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static TempDirHolder* dir_;
  static Reproduction* rep_;
  static ReportFiles* files_;
};

WrittenReport::TempDirHolder* WrittenReport::dir_ = nullptr;
Reproduction* WrittenReport::rep_ = nullptr;
ReportFiles* WrittenReport::files_ = nullptr;

TEST_F(WrittenReport, WritesEveryFigureAsSvgAndPng) {
  // Figs. 3, 4, 5 per platform, the stability map, four sweeps, one Monte-Carlo.
  EXPECT_EQ(files_->figures.size(), 3u * 3u + 1u + 4u + 1u);
  for (const std::string& stem : files_->figures) {
    for (const char* ext : {".svg", ".png"}) {
      ASSERT_TRUE(fs::exists(stem + ext)) << stem << ext;
      EXPECT_GT(fs::file_size(stem + ext), 1000u) << stem << ext;
    }
    EXPECT_EQ(ReadText(stem + ".png").substr(0, 8), "\x89PNG\r\n\x1a\n") << stem;
    EXPECT_NE(ReadText(stem + ".svg").find("<svg"), std::string::npos) << stem;
  }
}

TEST_F(WrittenReport, MarkdownReferencesOnlyFiguresThatExist) {
  const std::string md = ReadText(files_->markdown);
  const std::regex link(R"(\]\((figures/[^)]+)\))");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it, ++n) {
    EXPECT_TRUE(fs::exists(fs::path(files_->dir) / (*it)[1].str())) << (*it)[1].str();
  }
  EXPECT_EQ(n, files_->figures.size());  // the SVG of each (the PNG is a local preview, not committed)
  for (const char* section : {"## Findings", "## Table 1 side by side", "## Local stability", "## K_Cl sweep",
                              "## Sample-time sweep", "## Measurement noise", "## Input saturation",
                              "## Monte-Carlo", "## Future work of the paper, answered",
                              "## Configuration, seeds and versions"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  EXPECT_NE(md.find("reproduce:"), std::string::npos);  // the resolved block
  EXPECT_NE(md.find("SUNDIALS"), std::string::npos);    // versions
}

// The future-work section points from results/<study>/ to the repository's
// committed studies and docs: every such link must resolve from results/paper/.
TEST_F(WrittenReport, FutureWorkLinksResolveFromTheDefaultResultsDirectory) {
  const std::string md = ReadText(files_->markdown);
  const std::size_t at = md.find("## Future work of the paper, answered");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  const std::regex link(R"(\]\((\.\./[^)]+)\))");
  const fs::path from = fs::path(CLEGGTUNE_SOURCE_DIR) / "results" / "paper";
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(section.begin(), section.end(), link); it != std::sregex_iterator(); ++it, ++n)
    EXPECT_TRUE(fs::exists(from / (*it)[1].str())) << (*it)[1].str();
  EXPECT_GE(n, 3u);
  EXPECT_NE(section.find("reset_family"), std::string::npos);
}

TEST_F(WrittenReport, HtmlIsSelfContainedWithEveryFigureEmbedded) {
  const std::string html = ReadText(files_->html);
  // (std::regex recurses per character: far too deep for megabytes of base64.)
  std::size_t n = 0;
  for (std::size_t pos = html.find("<img "); pos != std::string::npos; pos = html.find("<img ", pos + 1), ++n) {
    const std::size_t src = html.find("src=\"", pos);
    ASSERT_NE(src, std::string::npos);
    const std::size_t begin = src + 5, end = html.find('"', begin);
    ASSERT_NE(end, std::string::npos);
    const std::string value = html.substr(begin, end - begin);
    // The SVG as percent-encoded text (stays compressible in git, unlike base64).
    const std::string prefix = "data:image/svg+xml;charset=utf-8,";
    ASSERT_EQ(value.rfind(prefix, 0), 0u) << "not embedded: " << value.substr(0, 80);
    const std::string svg = PercentDecode(value.substr(prefix.size()));
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    // Nothing that would end the attribute or start markup is left raw.
    EXPECT_EQ(value.find_first_of("<>\"#&", prefix.size()), std::string::npos);
  }
  EXPECT_EQ(n, files_->figures.size());
  // Nothing else is loaded from outside the file.
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
}

TEST_F(WrittenReport, OpensInHeadlessChromiumWithAllFiguresDecoded) {
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << "chromium is not installed (" << kChromium
                 << "); `apt-get install chromium` (scripts/test installs it) to run this check";
  }
  TempDir profile;  // a fresh user-data-dir: no state from earlier runs
  const std::string cmd = std::string("timeout 120 ") + kChromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --enable-logging=stderr --v=0 --user-data-dir='" +
                          (profile.path() / "profile").string() + "' --dump-dom 'file://" +
                          fs::absolute(files_->html).string() + "'";
  const testing_util::Output o = RunCommand(cmd, profile.path());
  ASSERT_EQ(o.code, 0) << "chromium failed:\n" << o.err.substr(0, 4000);
  // The page's load handler records how many images decoded.
  const std::string expected =
      "data-figures-loaded=\"" + std::to_string(files_->figures.size()) + "/" + std::to_string(files_->figures.size()) + "\"";
  EXPECT_NE(o.out.find(expected), std::string::npos)
      << "expected " << expected << " in the DOM; body tag: " << o.out.substr(o.out.find("<body"), 120);
  EXPECT_NE(o.out.find("Table 1 side by side"), std::string::npos);
  EXPECT_EQ(o.out.find("<p class=\"warning\">"), std::string::npos);  // added by the page when a figure fails
  // Page errors (script errors, console messages) are logged as CONSOLE lines.
  std::size_t pos = 0;
  while ((pos = o.err.find(":CONSOLE", pos)) != std::string::npos) {
    const std::size_t end = o.err.find('\n', pos);
    ADD_FAILURE() << "console message: " << o.err.substr(pos, end - pos);
    pos = end;
  }
}

}  // namespace
}  // namespace cleggtune
