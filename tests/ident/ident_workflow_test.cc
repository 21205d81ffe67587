// The two identification workflows in their four steps: a study -> RunExcite
// / RunIdentify (computation only: no file is read or written) -> the typed
// result -> WriteExcite / WriteIdentify (the files, atomically).
#include <algorithm>
#include <array>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/ident/ident_study.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("cleggtune-identwf-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

bool IsEmptyDirectory(const fs::path& p) { return fs::is_empty(p); }

// 2 s at 100 Hz, noise on both outputs (seeded), the paper's B.
constexpr const char* kExcite = R"(
name: wf
output: out/nested/log.csv
precision: 17
excitation:
  duration: 2
  sample_time: 0.01
noise: {u_std: 0.001, omega_std: 0.002}
)";

TEST(ExciteWorkflow, RunIsTheGeneratorAndWritesNothing) {
  TempDir dir;
  const ExciteStudy study = ParseExciteStudy(kExcite, (dir.path() / "excite.yaml").string());
  const ExciteResult r = RunExcite(study);
  EXPECT_TRUE(IsEmptyDirectory(dir.path())) << "RunExcite must not write";
  EXPECT_EQ(r.study.name, "wf");
  EXPECT_EQ(r.study.output, study.output);
  // The same numbers as the generator called directly (it is seeded).
  const ExcitationResult direct = GenerateExcitation(study.excitation);
  ASSERT_EQ(r.excitation.log.size(), 200u);  // round(2 / 0.01) samples
  ASSERT_EQ(r.excitation.log.size(), direct.log.size());
  for (std::size_t k = 0; k < direct.log.size(); ++k) {
    EXPECT_EQ(r.excitation.log.t[k], direct.log.t[k]) << k;
    EXPECT_EQ(r.excitation.log.u[k], direct.log.u[k]) << k;
    EXPECT_EQ(r.excitation.log.omega[k], direct.log.omega[k]) << k;
  }
  EXPECT_EQ(r.excitation.u_noise_std, 0.001);
  EXPECT_EQ(r.excitation.omega_noise_std, 0.002);
}

TEST(ExciteWorkflow, WriteCreatesTheDirectoryAndTheLogReadsBack) {
  TempDir dir;
  const ExciteStudy study = ParseExciteStudy(kExcite, (dir.path() / "excite.yaml").string());
  const ExciteResult r = RunExcite(study);
  const fs::path output = dir.path() / "out/nested/log.csv";
  EXPECT_EQ(fs::path(study.output), output);  // resolved against the study file
  const std::size_t bytes = WriteExcite(r, study.output);
  const std::string text = Slurp(output);
  EXPECT_EQ(text, ExciteLogCsv(study, r.excitation));
  EXPECT_EQ(bytes, text.size());
  // No staging file is left beside it.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(output.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  // 17 significant digits: the velocities read back to the last bit.
  const PlatformLog back = ReadPlatformLog(output.string(), LogReadOptions{}, "log");
  ASSERT_EQ(back.size(), r.excitation.log.size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back.u[k], r.excitation.log.u[k]) << k;
    EXPECT_EQ(back.omega[k], r.excitation.log.omega[k]) << k;
  }
}

TEST(ExciteWorkflow, ASimulationThatOverflowsIsAConfigErrorAtPlantB) {
  // B1 -> 0 and B3 -> inf: u' = (B3 omega^2 - B4 u + u_r) / B1 leaves the
  // doubles within the first sample once omega_ref turns the platform.
  const std::string yaml = R"(
name: wf
plant: {B: [1.0e-300, 0.25, 1.0e300, 1.0, 0.0, 1.0]}
excitation:
  duration: 1
  u_ref: {type: constant, offset: 0}
  omega_ref: {type: constant, offset: 1}
)";
  const ExciteStudy study = ParseExciteStudy(yaml, "/tmp/overflow.yaml");
  try {
    RunExcite(study);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/tmp/overflow.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("plant.B"), std::string::npos) << what;
    EXPECT_NE(what.find("left the finite numbers"), std::string::npos) << what;
  }
}

// 20 s of the default excitation with 1 % relative noise: every parameter
// is identifiable, so the result is a fit worth writing.
IdentifyStudy SmallStudy(const fs::path& dir) {
  ExciteStudy e = ParseExciteStudy("name: small\nprecision: 17\nexcitation: {duration: 20}\n"
                                   "noise: {u_std: 0.01, omega_std: 0.01, relative: true}\n",
                                   (dir / "excite.yaml").string());
  WriteExcite(RunExcite(e), (dir / "log.csv").string());
  std::ofstream(dir / "study.yaml") << "name: small\nlogs: [log.csv]\nplots: false\n";
  return LoadIdentifyStudy((dir / "study.yaml").string());
}

TEST(IdentifyWorkflow, RunKeepsTheStudyAndTheLogsAndIsIdentifyPlatform) {
  TempDir dir;
  const IdentifyStudy study = SmallStudy(dir.path());
  const std::vector<PlatformLog> logs = ReadStudyLogs(study);
  const auto entries = [&] {
    return std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator());
  };
  const auto entries_before = entries();

  const IdentifyResult r = RunIdentify(study, logs);
  EXPECT_EQ(entries(), entries_before) << "RunIdentify must not write";

  EXPECT_EQ(r.study.name, "small");
  EXPECT_EQ(r.study.path, study.path);
  ASSERT_EQ(r.logs.size(), 1u);
  ASSERT_EQ(r.logs[0].size(), logs[0].size());
  for (std::size_t k = 0; k < logs[0].size(); ++k) ASSERT_EQ(r.logs[0].u[k], logs[0].u[k]) << k;
  // The fit is IdentifyPlatform's with the study's options (deterministic).
  const IdentificationResult direct = IdentifyPlatform(logs, study.options);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(r.identification.B[i], direct.B[i]) << i;
    EXPECT_EQ(r.identification.std_error[i], direct.std_error[i]) << i;
    for (int j = 0; j < 6; ++j) EXPECT_EQ(r.identification.covariance[i][j], direct.covariance[i][j]) << i << j;
  }
  EXPECT_EQ(r.identification.iterations, direct.iterations);
  EXPECT_TRUE(r.identification.usable);
  // The paper's B (the truth of the log) lies in every 95 % interval.
  constexpr std::array<double, 6> kTrueB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(r.identification.identifiable[i]) << i;
    EXPECT_LE(r.identification.ci95[i][0], kTrueB[i]) << i;
    EXPECT_GE(r.identification.ci95[i][1], kTrueB[i]) << i;
  }
}

TEST(IdentifyWorkflow, WriteWritesTheResultAsOneSet) {
  TempDir dir;
  const IdentifyStudy study = SmallStudy(dir.path());
  const IdentifyResult r = RunIdentify(study, ReadStudyLogs(study));
  const fs::path out = dir.path() / "results";
  OutputDirectory results = OutputDirectory::Open(out.string(), "identify");
  results.CheckTargets(IdentifyOutputFiles());
  WriteIdentify(results, r);
  // The files hold the result's numbers and the texts its builders make.
  const json j = json::parse(Slurp(out / "summary.json"));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(j["B"][i].get<double>(), r.identification.B[i]) << i;
  // The logs the result kept tell summary.json their size and time base.
  EXPECT_EQ(j["logs"][0]["samples"].get<std::size_t>(), r.logs[0].size());
  EXPECT_EQ(j["logs"][0]["commands"].get<std::size_t>(), r.logs[0].command.size());
  EXPECT_EQ(j["logs"][0]["time"]["unit"], "s");
  EXPECT_EQ(Slurp(out / "identified.yaml"), IdentifiedYaml(r.study, r.identification));
  EXPECT_EQ(Slurp(out / "config.yaml"), IdentifyStudyYaml(r.study, out.string()));
  // config.yaml is a study that reads back to the same options.
  const IdentifyStudy again = LoadIdentifyStudy((out / "config.yaml").string());
  ASSERT_EQ(again.logs.size(), 1u);
  EXPECT_EQ(fs::weakly_canonical(again.logs[0].path), fs::weakly_canonical(study.logs[0].path));
  EXPECT_EQ(again.options.validation_fraction, study.options.validation_fraction);
  // Every file written is one IdentifyOutputFiles names (plots: false: no figures).
  const std::vector<std::string> names = IdentifyOutputFiles();
  for (const auto& e : fs::directory_iterator(out)) {
    if (!e.is_regular_file() || e.path().filename().string().front() == '.') continue;
    EXPECT_NE(std::find(names.begin(), names.end(), e.path().filename().string()), names.end()) << e.path();
  }
}

}  // namespace
}  // namespace cleggtune
