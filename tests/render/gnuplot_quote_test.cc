// GnuplotEscape / GnuplotQuote (render/gnuplot.h), the one quoting of text
// (names, titles, labels, paths) written into gnuplot scripts: quotes,
// backslashes and line breaks in the text must neither end the literal nor
// run as commands.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/subprocess.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {
namespace fs = std::filesystem;

TEST(GnuplotQuote, DoublesQuotesKeepsBackslashesAndTabsAndTurnsLineBreaksIntoSpaces) {
  EXPECT_EQ(GnuplotQuote(""), "''");
  EXPECT_EQ(GnuplotQuote("SMC+Clegg"), "'SMC+Clegg'");
  EXPECT_EQ(GnuplotEscape("it's"), "it''s");
  EXPECT_EQ(GnuplotEscape("''"), "''''");
  EXPECT_EQ(GnuplotEscape("a\\b\\"), "a\\b\\");  // no escapes inside single quotes
  EXPECT_EQ(GnuplotEscape("say \"hi\""), "say \"hi\"");
  EXPECT_EQ(GnuplotEscape("a\tb"), "a\tb");
  EXPECT_EQ(GnuplotEscape("one\ntwo\r\nthree"), "one two  three");
  EXPECT_EQ(GnuplotEscape(std::string("nul\0here", 8)), "nul here");
  EXPECT_EQ(GnuplotEscape("\x1b[31m\x7f"), " [31m ");
  EXPECT_EQ(GnuplotEscape("m\xc2\xb7s"), "m\xc2\xb7s");  // UTF-8 passes unchanged
}

// gnuplot itself reads the literal back: what it prints is the text (line
// breaks as spaces), and a command hidden after a line break never runs.
TEST(GnuplotQuote, GnuplotReadsHostileTextBackAsOneLiteralAndRunsNothingInIt) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "no gnuplot on PATH";
  const fs::path dir = testing_util::FreshTestDirectory("gnuplot_quote");
  const fs::path marker = dir / "ran";
  const std::string hostile = "it's a \\ \"name\"\n'; system 'touch " + marker.string() + "'; print '\r\nend\\";
  {
    std::ofstream script(dir / "print.gp", std::ios::binary);
    script << "set print '-'\nprint " << GnuplotQuote(hostile) << "\nprint 'after'\n";
  }
  std::string out;
  ChildOptions options;
  options.captured = &out;
  const ChildResult r = RunChild({"gnuplot", (dir / "print.gp").string()}, options);
  EXPECT_TRUE(r.exited);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(out, "it's a \\ \"name\" '; system 'touch " + marker.string() + "'; print '  end\\\nafter\n");
  EXPECT_FALSE(fs::exists(marker));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune
