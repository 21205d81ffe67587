// The `validate` workflow (docs/validate.md): did the robot do what the tool
// predicted? A recording of the closed loop on the robot (a ROS 2 bag or a
// CSV log) is compared with the prediction of the same run by the model:
//
//   LoadValidateStudy -> ReadRecording (each logs[] entry) -> RunValidate
//   (pure: no files, no printing) -> ValidateResult -> WriteValidate
//
// The study is a study (every study key: the picked study as its `scenario:`
// base, the identified.yaml as its `plant:`, task overrides such as
// `disturbances: []`) plus the keys `controller`, `task`, `band` and `logs`.
// Per recording: the achieved end-effector path (forward kinematics of the
// measured pose and joints), the achieved metrics (the metric catalogue's,
// on the commands as recorded), the nominal prediction from the recorded
// initial state, and the band of the same metrics over plant samples (the
// identified covariance, the measurement noise, the latency), with a verdict
// per metric: inside, better or worse than the band.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/ident/platform_log.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/validate/diagnosis.h"

namespace cleggtune {

// Topic names of a bag recording (validate's defaults).
struct RecordingTopics {
  std::string odometry = "/odom";                      // nav_msgs/msg/Odometry
  std::string joints = "/joint_states";                // sensor_msgs/msg/JointState
  std::string command = "/cmd_vel";                    // geometry_msgs/msg/Twist
  std::string arm_command = "/arm_controller/commands";  // std_msgs/msg/Float64MultiArray
  std::string reference = "/ee_target";                // geometry_msgs/msg/PointStamped (optional)
};

// The quantities of a recording, in the order of kRecordingFieldNames: a
// CSV column name or a bag field path each ("" takes the default).
inline constexpr int kRecordingFieldCount = 24;
inline constexpr const char* kRecordingFieldNames[kRecordingFieldCount] = {
    "t",     "x",       "y",      "psi",    "orientation", "u",      "omega",  "theta1",
    "theta2", "theta3", "U_u",    "U_omega", "U_dth1",     "U_dth2", "U_dth3", "hd_x",
    "hd_y",  "hd_z",    "UD_u",   "UD_omega", "UD_dth1",   "UD_dth2", "UD_dth3", "resets"};

// One logs[] entry of a validate study.
struct RecordingSource {
  std::string path;  // resolved against the study file
  std::string key;   // "logs[0]", for messages
  bool bag = false;  // by content (ident/bag.h IsBag), else a CSV log
  RecordingTopics topics;
  std::array<std::string, kRecordingFieldCount> fields{};  // overrides ("" = default)
  std::array<std::string, 3> joint_names{"joint1", "joint2", "joint3"};
  // [t0, t1] s from the first command: only this part of the recording is read.
  std::optional<std::array<double, 2>> window;
  // The task's start on this recording (s from the first command); unset: task.start.
  std::optional<double> start;
};

struct BandOptions {
  int samples = 32;           // plant samples S (0: the nominal model only)
  std::uint64_t seed = 1;     // of the plant draws (tuning/robust.h DrawPlantSamples)
  int noise_seeds = 0;        // noise sequences per plant sample (0: the scenario's one)
  double scale = 1.0;         // multiplies every standard deviation of the covariance
  std::array<double, 2> quantiles{0.05, 0.95};  // the band's lower and upper quantile
  double tolerance = 1e-6;    // relative: the band is widened by it (solver tolerance)
};

struct ValidateStudy {
  std::string path;    // the study file
  StudyConfig study;   // scenario (the task and the model) and its controllers
  ControllerConfig controller;  // the one that ran
  double start = 0.0;  // task.start: s from the first command
  // task.initial_velocity: the prediction starts from the measured u, omega
  // (else from the study's plant.initial_state ones; pose and joints are
  // always the recording's).
  bool measured_initial_velocity = false;
  BandOptions band;
  std::vector<RecordingSource> logs;
  // The identified.yaml the plant came from ("" for a plant block) and what
  // it says of the uncertainty.
  std::string model_file;
  ValidatedModel model;
  // The 7th row of a 7 x 7 covariance, [cov(d, B1) .. cov(d, B6), var(d)]
  // (empty otherwise): the band draws the delay jointly with B.
  std::vector<double> input_delay_covariance;
  bool plots = true;
};

ValidateStudy LoadValidateStudy(const std::string& path);
ValidateStudy ParseValidateStudy(const std::string& text, const std::string& file_label);
// The keys validate adds to a study (controller, task, band, logs[], plots),
// for `cleggtune keys` and docs/keys.md.
std::vector<KeyDoc> ValidateKeysDoc();
// The resolved study (every default written out) as YAML that
// LoadValidateStudy reads back from `directory` (paths relative to it).
std::string ValidateStudyYaml(const ValidateStudy& study, const std::string& directory);

// A closed-loop recording as read: every signal at its own stamps, times in
// s from the first platform command.
struct Recording {
  std::string source;
  std::vector<double> pose_t;  // odometry (CSV: the rows)
  std::vector<double> x, y, psi, u, omega;  // psi unwrapped (continuous)
  bool has_velocity = false;   // u, omega recorded (the initial state and the diagnosis need them)
  std::vector<double> joints_t;
  std::vector<std::array<double, 3>> theta;
  std::vector<double> command_t;  // platform command [u, omega]
  std::vector<std::array<double, 2>> command;
  std::vector<double> arm_command_t;  // arm command [dth1, dth2, dth3]
  std::vector<std::array<double, 3>> arm_command;
  std::vector<double> reference_t;  // hd (empty: not recorded)
  std::vector<TaskVector> reference;
  std::vector<Input> U_D;    // per pose row (CSV only; empty: not recorded)
  std::vector<int> resets;   // per pose row (CSV only; empty: not recorded)
  std::vector<std::string> notes;
  std::string stamps;        // how the stamps were read
};

// Reads one logs[] entry (bag: ident/bag.h ReadBagSeries; CSV: the columns).
// ConfigError names the file, the key (logs[0].topics.joints, ...) and what
// the file has (the topics, the joint names, the columns).
Recording ReadRecording(const RecordingSource& source);
// The recording's platform commands and odometry twist as identify reads
// them (ReadBagLog for a bag, the CSV's U_u/U_omega and u/omega columns).
PlatformLog RecordingPlatformLog(const RecordingSource& source, const Recording& recording, double start,
                                 double end);

// The three verdicts of a metric against its band.
enum class Verdict { kInside, kBetter, kWorse };
const char* VerdictName(Verdict v);

struct MetricVerdict {
  std::string name;        // the catalogue's
  bool recorded = true;    // false: the recording cannot tell (no verdict)
  bool replayed = false;   // TVu_D, resets: from the law replayed on the recording (no U_D / resets in it)
  double achieved = 0.0, predicted = 0.0;
  std::array<double, 2> band{};  // [lo, hi], the nominal prediction included
  Verdict verdict = Verdict::kInside;
};

// The time series the figures draw, at the controller instants.
struct ValidateSeries {
  std::vector<double> t;  // s from the task start
  std::vector<TaskVector> achieved_e, predicted_e, band_lo, band_hi;
  std::vector<Input> achieved_U, predicted_U;
};

struct LogValidation {
  std::string source;
  double start = 0.0;     // s from the first command
  long samples = 0;       // N controller instants compared
  double sample_time = 0.0;
  bool recorded_reference = false;  // hd from the recording (else the study's reference)
  State initial_state = State::Zero();
  Metrics achieved;
  RunResult predicted;    // the nominal run (with its log)
  std::vector<MetricVerdict> metrics;
  bool inside = true;
  int band_members = 0;
  int band_stopped = 0;   // members that stopped early (diverged): their metrics bound nothing
  ValidateSeries series;
  std::vector<std::string> notes;
  // Without recorded U_D / resets: the largest difference between the
  // commands of the law replayed on the recording and the recorded ones
  // (NaN when the recording carries U_D and resets).
  double replay_max_difference = NAN;
};

struct ValidateResult {
  ValidateStudy study;
  std::vector<LogValidation> logs;
  bool inside = true;      // every metric of every log inside its band
  std::string band_source; // what the band samples: "covariance of FILE (scale 1)", "noise only ..."
  bool delay_drawn = false;
  Diagnosis diagnosis;
  double wall_ms = 0.0;
};

// Reads every recording and computes everything (no files, no printing).
// Throws ConfigError for bad recordings (file, key), Cancelled on Ctrl-C.
ValidateResult RunValidate(const ValidateStudy& study);

std::string ValidateSummaryJson(const ValidateResult& result, int indent = 2);
std::string ValidateReportMarkdown(const ValidateResult& result, const std::string& figure_note);
// Files WriteValidate writes without figures (for CheckTargets).
std::vector<std::string> ValidateOutputFiles(const ValidateResult* result = nullptr);
// report.md, report.html, summary.json, config.yaml and (with plots and
// gnuplot) figures/, as one set. Returns notes (e.g. why figures were skipped).
std::vector<std::string> WriteValidate(OutputDirectory& out, const ValidateResult& result);

}  // namespace cleggtune
