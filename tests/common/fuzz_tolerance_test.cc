// The fuzz targets' rule of what a reader may throw (fuzz/fuzz_target.h):
// the documented refusals pass, anything else aborts with its type and
// message, which libFuzzer and the ctest replay (Fuzz.<target>) report as a
// finding.
#include <yaml-cpp/yaml.h>

#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

#include "../../fuzz/fuzz_target.h"

namespace cleggtune::fuzz {
namespace {

TEST(FuzzTolerance, DocumentedRefusalsPass) {
  Tolerant([] { throw ConfigError("bag.mcap", 0, "logs[0]", "byte offset 12: truncated"); });
  Tolerant([] { throw Cancelled(); });
  Tolerant([] { throw std::runtime_error("cannot read 'x': Input/output error"); });
  Tolerant([] { throw std::invalid_argument("line 3: unknown type 'Foo'"); }, Tolerance{.invalid_argument = true});
  Tolerant([] {});
}

TEST(FuzzToleranceDeathTest, EverythingElseIsAFindingNamingTheException) {
  // A standard function's own complaint that escaped unchecked.
  EXPECT_DEATH(Tolerant([] { throw std::out_of_range("stoll"); }), "cleggtune fuzz finding: .*out_of_range.*stoll");
  EXPECT_DEATH(Tolerant([] { throw std::invalid_argument("stod"); }, Tolerance{.invalid_argument = true}),
               "uncaught std::invalid_argument.*stod");
  // invalid_argument is documented only where a target says so.
  EXPECT_DEATH(Tolerant([] { throw std::invalid_argument("line 3: bad"); }), "uncaught std::invalid_argument");
  EXPECT_DEATH(Tolerant([] { throw std::bad_alloc(); }), "undocumented exception.*bad_alloc");
  // Subclasses of std::runtime_error other than ConfigError and Cancelled.
  EXPECT_DEATH(Tolerant([] { throw YAML::ParserException(YAML::Mark::null_mark(), "end of map not found"); }),
               "undocumented exception.*ParserException");
  EXPECT_DEATH(Tolerant([] { throw std::system_error(std::make_error_code(std::errc::io_error)); }),
               "undocumented exception.*system_error");
  EXPECT_DEATH(Tolerant([] { throw 42; }), "non-std type");
}

}  // namespace
}  // namespace cleggtune::fuzz
