// Reading identification logs: column mapping, formats, and every bad-input
// case with the message's content (file:line, what the file has).
#include "cleggtune/ident/platform_log.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "test_util/expect_contains.h"

namespace cleggtune {
namespace {

// Substring check with the whole text in the failure message.
std::string ErrorOf(const std::string& text, const LogColumns& columns = {}) {
  try {
    ParsePlatformLog(text, "log.csv", columns, "logs[0]");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlatformLog, ReadsMappedColumnsInAnyOrderWithSpacesQuotesAndComments) {
  const std::string text =
      "# written by a logger\n"
      "\n"
      " \"odom.w\" , time, cmd.v ,cmd.w, odom.v, extra\n"
      "0.5, 0.0, 0.1, 0.2, 0.3, x\n"
      "# a comment between rows\n"
      "0.6, 0.013, +0.11, -0.2, 3.5e-1, y\n";
  LogColumns c;
  c.t = "time";
  c.u_ref = "cmd.v";
  c.omega_ref = "cmd.w";
  c.u = "odom.v";
  c.omega = "odom.w";
  const PlatformLog log = ParsePlatformLog(text, "log.csv", c);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_DOUBLE_EQ(log.t[1], 0.013);
  EXPECT_DOUBLE_EQ(log.command.u_ref[1], 0.11);
  EXPECT_DOUBLE_EQ(log.command.omega_ref[1], -0.2);
  EXPECT_DOUBLE_EQ(log.u[1], 0.35);
  EXPECT_DOUBLE_EQ(log.omega[0], 0.5);
  EXPECT_EQ(log.LineOf(0), 4);
  EXPECT_EQ(log.LineOf(1), 6);
}

TEST(PlatformLog, AcceptsSemicolonAndTabDelimitersAndCrLf) {
  const PlatformLog a = ParsePlatformLog("t;u_ref;omega_ref;u;omega\r\n0;1;2;3;4\r\n", "a", {});
  EXPECT_DOUBLE_EQ(a.omega[0], 4.0);
  const PlatformLog b = ParsePlatformLog("t\tu_ref\tomega_ref\tu\tomega\n0\t1\t2\t3\t4\n", "b", {});
  EXPECT_DOUBLE_EQ(b.u[0], 3.0);
}

TEST(PlatformLog, MissingColumnListsWhatTheFileHasAndSuggests) {
  const std::string e = ErrorOf("# c\ntime,u_ref,omega_ref,u,omgea\n0,0,0,0,0\n");
  EXPECT_CONTAINS(e, "log.csv:2: logs[0].columns:");
  EXPECT_CONTAINS(e, "t = 't'");
  EXPECT_CONTAINS(e, "omega = 'omega' (did you mean 'omgea'?)");
  EXPECT_CONTAINS(e, "the file has columns: time, u_ref, omega_ref, u, omgea");
  EXPECT_EQ(e.find("u_ref = "), std::string::npos) << e;
}

TEST(PlatformLog, NonNumericCellNamesFileLineAndColumn) {
  const std::string e = ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,0,abc,0,0\n");
  EXPECT_CONTAINS(e, "log.csv:3: logs[0].columns.omega_ref: column 'omega_ref': 'abc' is not a number");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,,0,0\n"), "log.csv:2:");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,1.5x,0,0\n"), "'1.5x' is not a number");
}

TEST(PlatformLog, NanAndInfinityAreRejectedWithFileLine) {
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,0,0,nan,0\n"), "log.csv:3: logs[0].columns.u: column 'u': 'nan' (NaN or infinite) is not allowed");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,0,0,NaN\n"), "log.csv:2:");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,inf,0,0,0\n"), "NaN or infinite");
}

TEST(PlatformLog, TimeNotStrictlyIncreasingNamesBothLines) {
  const std::string e = ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.02,0,0,0,0\n# x\n0.02,0,0,0,0\n");
  EXPECT_CONTAINS(e, "log.csv:5: logs[0].columns.t: time must be strictly increasing: t = 0.02 is not "
                           "greater than t = 0.02 on line 3");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n1,0,0,0,0\n0.5,0,0,0,0\n"), "log.csv:3:");
}

TEST(PlatformLog, ShortRowAndEmptyFilesAreErrors) {
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n0,0,0\n"), "log.csv:2: logs[0].columns.u: the row has 3 cells, the header 5");
  EXPECT_CONTAINS(ErrorOf("# only comments\n"), "no header");
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u,omega\n"), "no data rows");
}

TEST(PlatformLog, MissingFileIsAConfigErrorNamingTheKey) {
  try {
    ReadPlatformLog("/nonexistent/dir/log.csv", {}, "logs[3]");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "/nonexistent/dir/log.csv: logs[3].path: cannot open");
  }
}

TEST(PlatformLog, FormatRoundTripsAtFullPrecision) {
  const PlatformLog log = SingleRateLog({0.0, 0.0123456789012, 0.02}, {0.1, -0.2, 1.0 / 3.0}, {1e-9, 2.0, -3.0},
                                        {0.5, 0.25, 0.125}, {-0.5, std::acos(-1.0), 1e300});
  LogColumns names;
  names.t = "time";
  const std::string text = FormatPlatformLog(log, names, 17, {"hello"});
  EXPECT_EQ(text.rfind("# hello\ntime,u_ref,omega_ref,u,omega\n", 0), 0u);
  const PlatformLog back = ParsePlatformLog(text, "x", names);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.t[k], log.t[k]);
    EXPECT_EQ(back.command.u_ref[k], log.command.u_ref[k]);
    EXPECT_EQ(back.omega[k], log.omega[k]);
  }
}

TEST(InputHold, ParsesBothNames) {
  InputHold h = InputHold::kLinear;
  EXPECT_TRUE(ParseEnum("zoh", &h));
  EXPECT_EQ(h, InputHold::kZeroOrderHold);
  EXPECT_TRUE(ParseEnum("linear", &h));
  EXPECT_EQ(h, InputHold::kLinear);
  EXPECT_FALSE(ParseEnum("foh", &h));
}

}  // namespace
}  // namespace cleggtune
