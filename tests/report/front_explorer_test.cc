// The explorable report.html of `cleggtune tune` (report/front_explorer.h),
// driven in headless Chromium: a real MouseEvent('click') on a front point
// fills the details panel with that point's gains (equal to its row of
// front_<controller>.csv), its metrics and the `cleggtune pick` command,
// which picks that very row when run; a click on the knee shows its time
// response; a click on a legend entry hides that series only. The page
// loads nothing from outside itself.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/csv.h"
#include "cleggtune/sim/thinned_response.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;
using testing_util::RunCommand;

constexpr const char* kChromium = "/usr/bin/chromium";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t Column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv ReadCsv(const fs::path& file) {
  std::istringstream in(ReadText(file));
  Csv t;
  std::string line;
  std::getline(in, line);
  t.header = SplitCsvLine(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(SplitCsvLine(line));
  return t;
}

// The text between the end of the first element opening with `open_prefix`
// and the next `close` after it ("" when absent).
std::string Inner(const std::string& html, const std::string& open_prefix, const std::string& close) {
  const std::size_t a = html.find(open_prefix);
  if (a == std::string::npos) return "";
  const std::size_t b = html.find('>', a);
  const std::size_t c = html.find(close, b);
  if (b == std::string::npos || c == std::string::npos) return "";
  return html.substr(b + 1, c - b - 1);
}

class ExplorerReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-explorer-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    results_ = new fs::path(*dir_ / "pareto_ci");
    // The CI study as shipped (two controllers, the small recipe), no figure:
    // the page draws its own.
    const Output o = RunCli("tune '" + (fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/pareto_ci.yaml").string() +
                                "' --out '" + results_->string() + "' --no-figure",
                            *dir_);
    tune_code_ = o.code;
    tune_err_ = new std::string(o.err);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
    delete results_;
    delete tune_err_;
  }
  void SetUp() override { ASSERT_EQ(tune_code_, 0) << *tune_err_; }

  // report.html copied with `script` appended, opened in headless Chromium;
  // the DOM after the scripts ran (--dump-dom prints it once the page has
  // loaded, i.e. after every inline script, the appended one last).
  static std::string DumpAfter(const std::string& name, const std::string& script,
                               const fs::path& report = fs::path()) {
    const fs::path page = *dir_ / (name + ".html");
    std::ofstream(page) << ReadText(report.empty() ? *results_ / "report.html" : report) << "<script>\n" << script
                        << "\n</script>\n";
    const std::string cmd = std::string("timeout 120 ") + kChromium +
                            " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                            " --disable-background-networking --disable-component-update --disable-sync"
                            " --virtual-time-budget=5000 --user-data-dir='" +
                            (*dir_ / ("profile-" + name)).string() + "' --dump-dom 'file://" + page.string() + "'";
    const Output o = RunCommand(cmd, *dir_);
    EXPECT_EQ(o.code, 0) << "chromium failed:\n" << o.err.substr(0, 4000);
    return o.out;
  }

  static fs::path* dir_;
  static fs::path* results_;
  static int tune_code_;
  static std::string* tune_err_;
};

fs::path* ExplorerReport::dir_ = nullptr;
fs::path* ExplorerReport::results_ = nullptr;
int ExplorerReport::tune_code_ = -1;
std::string* ExplorerReport::tune_err_ = nullptr;

// A click as a user's: a MouseEvent dispatched on the element selected by
// its data attributes (a missing element throws, and the panel stays empty).
std::string ClickScript(const std::string& selector) {
  return "document.querySelector('" + selector + "').dispatchEvent(new MouseEvent('click', {bubbles: true, cancelable: true, view: window}));";
}

TEST_F(ExplorerReport, ClickOnAPointShowsItsGainsMetricsAndThePickCommandThatPicksIt) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed (" << kChromium << "): scripts/setup installs it";
  const Csv front = ReadCsv(*results_ / "front_SMC_Clegg.csv");
  ASSERT_GE(front.rows.size(), 3u);
  const std::size_t row = front.rows.size() / 2;  // a point inside the front, not an end
  const std::string rank = front.rows[row][front.Column("rank")];
  ASSERT_EQ(rank, std::to_string(row + 1));
  const std::string dom = DumpAfter("click", ClickScript("[data-series=\"SMC+Clegg\"][data-rank=\"" + rank + "\"]"));

  const std::string panel = Inner(dom, "<div class=\"cg-details\" data-role=\"details\"", "</div></div>");
  ASSERT_FALSE(panel.empty()) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("data-selected=\"SMC+Clegg " + rank + "\""), std::string::npos);
  EXPECT_NE(panel.find("<h3>SMC+Clegg #" + rank), std::string::npos) << panel.substr(0, 500);
  // The gains exactly as the CSV row writes them (every gain of the type).
  for (const char* gain : {"lambda1", "kD", "delta", "K_Cl"}) {
    const std::string cell = Inner(panel, std::string("<td data-gain=\"") + gain + "\"", "</td>");
    EXPECT_EQ(cell, front.rows[row][front.Column(gain)]) << gain;
  }
  // The metrics: the CSV's value to 4 significant digits, with its unit.
  for (const char* metric : {"IAE", "TVu", "max_error"}) {
    const std::string cell = Inner(panel, std::string("<td data-metric=\"") + metric + "\"", "</td>");
    const double csv = std::stod(front.rows[row][front.Column(metric)]);
    ASSERT_FALSE(cell.empty()) << metric;
    EXPECT_NEAR(std::stod(cell), csv, 5e-4 * std::abs(csv)) << metric << ": " << cell;
  }
  // The pick command, which picks that row when run as printed.
  const std::string command = Inner(panel, "<code data-role=\"pick\"", "</code>");
  EXPECT_EQ(command, "cleggtune pick " + results_->string() + " --controller SMC+Clegg --rank " + rank +
                         " --out picked.yaml");
  ASSERT_EQ(command.rfind("cleggtune ", 0), 0u);
  const Output pick = RunCommand("cd '" + dir_->string() + "' && '" + CLEGGTUNE_CLI + "' " + command.substr(10), *dir_);
  ASSERT_EQ(pick.code, 0) << pick.err;
  const std::string picked = ReadText(*dir_ / "picked.yaml");
  for (const char* gain : {"lambda1", "kD", "delta", "K_Cl"})
    EXPECT_NE(picked.find(std::string(gain) + ": " + front.rows[row][front.Column(gain)] + ","), std::string::npos)
        << gain << " in\n" << picked;
}

TEST_F(ExplorerReport, ClickOnTheKneeShowsItsTimeResponsePerAxisAndPerInput) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed (" << kChromium << "): scripts/setup installs it";
  const Csv front = ReadCsv(*results_ / "front_SMC.csv");
  std::string knee;
  for (const auto& r : front.rows)
    if (r[front.Column("knee")] == "1") knee = r[front.Column("rank")];
  ASSERT_FALSE(knee.empty());
  const std::string dom = DumpAfter("knee", ClickScript("[data-series=\"SMC\"][data-rank=\"" + knee + "\"]"));
  EXPECT_NE(dom.find("data-selected=\"SMC " + knee + "\""), std::string::npos);
  EXPECT_NE(dom.find("<h3>SMC #" + knee + " (knee)</h3>"), std::string::npos);
  // One plot of the error per axis, one per input in its unit.
  EXPECT_NE(dom.find("data-signal=\"e_x e_y e_z\""), std::string::npos);
  for (const char* input : {"u", "omega", "dth1", "dth2", "dth3"})
    EXPECT_NE(dom.find(std::string("data-signal=\"") + input + "\""), std::string::npos) << input;
  EXPECT_NE(dom.find("u (m/s): peak "), std::string::npos);
  EXPECT_NE(dom.find("omega (rad/s): peak "), std::string::npos);
}

TEST_F(ExplorerReport, LegendClickHidesThatSeriesOnly) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed (" << kChromium << "): scripts/setup installs it";
  const std::string dom = DumpAfter("legend", ClickScript("[data-legend=\"SMC\"]"));
  const std::regex group("<g data-series-group=\"([^\"]*)\"[^>]*>");
  std::vector<std::string> hidden, shown;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), group); it != std::sregex_iterator(); ++it)
    ((*it)[0].str().find("data-hidden=\"1\"") != std::string::npos ? hidden : shown).push_back((*it)[1].str());
  EXPECT_EQ(hidden, std::vector<std::string>{"SMC"});
  EXPECT_EQ(shown, (std::vector<std::string>{"SMC configured", "SMC+Clegg", "SMC+Clegg configured"}));
  EXPECT_NE(dom.find("<g data-series-group=\"SMC\" fill=\"#1f77b4\" style=\"display:none\""), std::string::npos);
  EXPECT_NE(dom.find("data-legend=\"SMC\" class=\"off\""), std::string::npos);
}

// compare's report.html: the same component, one figure per group; a
// click shows the point's gains and the pick command of its directory.
TEST_F(ExplorerReport, CompareReportClickShowsThePointOfItsDirectory) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed (" << kChromium << "): scripts/setup installs it";
  const fs::path out = *dir_ / "compared";
  const Output o = RunCli("compare '" + results_->string() + "' --out '" + out.string() + "' --no-figure", *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const Csv front = ReadCsv(*results_ / "front_SMC.csv");
  const std::size_t row = front.rows.size() / 3;
  const std::string rank = front.rows[row][front.Column("rank")];
  const std::string dom =
      DumpAfter("compare", ClickScript("[data-series=\"SMC\"][data-rank=\"" + rank + "\"]"), out / "report.html");
  EXPECT_NE(dom.find("data-selected=\"SMC " + rank + "\""), std::string::npos);
  const std::string panel = Inner(dom, "<div class=\"cg-details\" data-role=\"details\"", "</div></div>");
  for (const char* gain : {"lambda1", "kD", "delta"})
    EXPECT_EQ(Inner(panel, std::string("<td data-gain=\"") + gain + "\"", "</td>"), front.rows[row][front.Column(gain)])
        << gain;
  EXPECT_EQ(Inner(panel, "<code data-role=\"pick\"", "</code>"),
            "cleggtune pick " + results_->string() + " --controller SMC --rank " + rank + " --out picked.yaml");
}

TEST_F(ExplorerReport, PageIsSelfContainedAndSmall) {
  const std::string html = ReadText(*results_ / "report.html");
  // Nothing loaded from elsewhere: no src/href but data: URIs, anchors and the
  // static figure beside the page; the only URL is the SVG namespace.
  const std::regex ref("(src|href)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[2].str();
    EXPECT_TRUE(v.rfind("data:", 0) == 0 || v.rfind("#", 0) == 0 || v == "pareto.svg") << v;
  }
  std::string rest = html;
  for (std::size_t p; (p = rest.find("http://www.w3.org/2000/svg")) != std::string::npos;) rest.erase(p, 26);
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
  // 2 fronts of about 130 points, 31 responses each: well under a megabyte.
  EXPECT_LT(html.size(), 700u * 1000u);
}

// The envelope keeps every peak: a one-sample spike survives 1000 samples
// thinned to 150 intervals, each input carries its limit and its unit.
TEST(ThinResponse, KeepsEachIntervalsMinimumAndMaximumAndTheLimits) {
  RunLog log;
  for (int k = 0; k < 1000; ++k) {
    log.t.push_back(0.01 * k);
    TaskVector e = TaskVector::Constant(0.001 * std::sin(0.01 * k));
    if (k == 537) e[1] = 0.25;
    log.e.push_back(e);
    Input u = Input::Constant(0.1);
    if (k == 12) u[3] = -0.7;
    log.U.push_back(u);
  }
  Scenario sc;
  sc.limits = (Input() << 0.5, 1.0, 0.8, 0.8, 0.8).finished();
  sc.actuator_limits.joint_velocity = Eigen::Vector3d(0.9, 0.6, 0.9);
  const ThinnedResponse r = ThinResponse(sc, log, 150);
  EXPECT_DOUBLE_EQ(r.t0, 0.0);
  EXPECT_DOUBLE_EQ(r.t1, 9.99);
  ASSERT_EQ(r.errors.size(), 3u);
  ASSERT_EQ(r.inputs.size(), 5u);  // no wheel_speed: no wheel signals
  EXPECT_EQ(r.errors[1].hi.size(), 150u);
  double hi = 0, lo = 0;
  for (double v : r.errors[1].hi) hi = std::max(hi, v);
  for (double v : r.inputs[3].lo) lo = std::min(lo, v);
  EXPECT_DOUBLE_EQ(hi, 0.25);
  EXPECT_DOUBLE_EQ(lo, -0.7);
  EXPECT_EQ(r.inputs[0].name, "u");
  EXPECT_EQ(r.inputs[0].unit, "m/s");
  EXPECT_EQ(r.inputs[1].unit, "rad/s");
  EXPECT_DOUBLE_EQ(r.inputs[0].limit, 0.5);
  EXPECT_DOUBLE_EQ(r.inputs[3].limit, 0.6);  // the tighter of limits and joint_velocity
  EXPECT_DOUBLE_EQ(r.inputs[2].limit, 0.8);
  // Fewer samples than intervals: one interval per sample.
  log.t.resize(20);
  log.e.resize(20);
  log.U.resize(20);
  EXPECT_EQ(ThinResponse(sc, log, 150).inputs[0].lo.size(), 20u);
  EXPECT_TRUE(ThinResponse(sc, RunLog{}, 150).errors.empty());
}

// A robust study's page says so (the statistic, the number of plants) and
// draws each controller's nominal front beside its robust one.
TEST(ExplorerRobustReport, SaysRobustWithTheStatisticAndDrawsTheNominalFrontBeside) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-explorer-robust");
  const fs::path out = dir / "robust_ci";
  const Output o = RunCli("tune '" + (fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/robust_ci.yaml").string() + "' --out '" +
                              out.string() + "' --no-figure",
                          dir);
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string html = ReadText(out / "report.html");
  EXPECT_NE(html.find("<strong>Robust study</strong>: every metric of a front point (objectives and constraints) is "
                      "the max over 4 plant samples (the worst of 4 plants)."),
            std::string::npos);
  EXPECT_NE(html.find("Pareto fronts of IAE and TVu (max over 4 plant samples)"), std::string::npos);
  for (const char* c : {"SMC", "SMC+Clegg"}) {
    EXPECT_NE(html.find(std::string("{\"key\":\"") + c + " nominal\",\"name\":\"" + c + " nominal front under the samples ("),
              std::string::npos)
        << c;
    EXPECT_NE(html.find(std::string("{\"key\":\"") + c + "\",\"name\":\"" + c + " robust front ("), std::string::npos) << c;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace cleggtune
