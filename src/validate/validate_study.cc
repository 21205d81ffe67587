// The validate study file (docs/validate.md): a study (the picked study as
// its `scenario:` base, the identified.yaml as its `plant:`) plus the keys
// declared once below: controller, task, band, logs[], plots.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/validate/validate.h"
#include "ident/study_keys.h"
#include "schema/archives.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

using internal::kReads;
using internal::MapRule;
using internal::RefuseNull;
using internal::Rule;
using yaml::ConfigNode;

constexpr const char* kFieldDocs[kRecordingFieldCount] = {
    "CSV: the time column (s)",
    "the platform position x (m): CSV column, or bag field of the odometry (default pose.pose.position.x)",
    "the platform position y (m) (default pose.pose.position.y)",
    "CSV: the heading psi (rad)",
    "bags: the orientation quaternion of the odometry, whose .x .y .z .w are read (default pose.pose.orientation)",
    "the measured linear velocity u (m/s) (default twist.twist.linear.x; a CSV without it starts from u = 0)",
    "the measured angular velocity omega (rad/s) (default twist.twist.angular.z)",
    "CSV: the joint angle theta1 (rad) (bags: by joint_names)",
    "CSV: theta2 (rad)",
    "CSV: theta3 (rad)",
    "the command u (m/s) (default linear.x of the command topic)",
    "the command omega (rad/s) (default angular.z)",
    "the arm command dth1 (rad/s) (default data[0] of the arm command topic)",
    "the arm command dth2 (rad/s) (default data[1])",
    "the arm command dth3 (rad/s) (default data[2])",
    "the reference hd x (m) (default point.x of the reference topic; a CSV without hd_x..hd_z uses the study's reference)",
    "the reference hd y (m) (default point.y)",
    "the reference hd z (m) (default point.z)",
    "CSV: the discontinuous component U_D of u, when the controller publishes it (TVu_D)",
    "CSV: U_D of omega",
    "CSV: U_D of dth1",
    "CSV: U_D of dth2",
    "CSV: U_D of dth3",
    "CSV: the axis resets fired at each sample, when the controller publishes them",
};

struct TopicKeys {
  RecordingTopics* t = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("odometry", &t->odometry, Key().Doc("bags: the platform pose and twist (nav_msgs/msg/Odometry)"));
    a->Visit("joints", &t->joints, Key().Doc("bags: the arm joint angles (sensor_msgs/msg/JointState, by joint_names)"));
    a->Visit("command", &t->command, Key().Doc("bags: the platform command the controller sent (geometry_msgs/msg/Twist)"));
    a->Visit("arm_command", &t->arm_command,
             Key().Doc("bags: the arm's velocity command (std_msgs/msg/Float64MultiArray, data[0..2] = dth1..dth3)"));
    a->Visit("reference", &t->reference,
             Key().Doc("bags: the end-effector target hd (geometry_msgs/msg/PointStamped); used when the bag has the topic, "
                       "else the study's reference from task.start"));
  }
};

struct FieldKeys {
  std::array<std::optional<std::string>, kRecordingFieldCount> value;
  template <typename Archive>
  void Serialize(Archive* a) {
    for (int i = 0; i < kRecordingFieldCount; ++i) {
      RefuseNull(a, kRecordingFieldNames[i], "a string");
      a->Visit(kRecordingFieldNames[i], &value[static_cast<std::size_t>(i)], Key().OmitDefault().Doc(kFieldDocs[i]));
    }
  }
};

struct RecordingKeys {
  RecordingSource s;
  std::string path;  // as written
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("path", &path,
             Key().Required().Doc("a ROS 2 bag (MCAP, .db3 or a bag directory, by content) or a CSV log; relative to the study file"));
    if constexpr (kReads<Archive>) {
      s.path = a->At("path").ResolvePath(path);
      s.bag = IsBag(s.path);
      std::error_code ec;
      if (!std::filesystem::exists(s.path, ec)) a->At("path").Fail("no such file or directory: " + s.path);
    }
    TopicKeys topics{&s.topics};
    a->Visit("topics", &topics, Key().Flow().Doc("bags: the topics of the closed loop"));
    FieldKeys fields;
    for (int i = 0; i < kRecordingFieldCount; ++i) {
      if (!s.fields[i].empty()) fields.value[static_cast<std::size_t>(i)] = s.fields[i];
    }
    a->Visit("fields", &fields,
             Key().Flow().Doc("what each quantity is called: a CSV column (default: the names of a `simulate --out` "
                              "log) or a bag field path (default: by message type)"));
    for (int i = 0; i < kRecordingFieldCount; ++i) s.fields[i] = fields.value[static_cast<std::size_t>(i)].value_or("");
    std::vector<std::string> names(s.joint_names.begin(), s.joint_names.end());
    a->Visit("joint_names", &names,
             Key().Length(3).Doc("bags: the JointState names of theta1, theta2, theta3 (mapped by name, any order)"));
    if constexpr (kReads<Archive>) {
      if (names.size() != 3) a->At("joint_names").Fail("expected 3 joint names, got " + std::to_string(names.size()));
    }
    for (std::size_t i = 0; i < 3 && i < names.size(); ++i) s.joint_names[i] = names[i];
    a->Visit("window", &s.window,
             Key().OmitDefault().Unit("s").Doc("[t0, t1] s from the first command: only this part of the recording is read"));
    Rule(a, "window", [&]() -> std::string {
      return !s.window || (*s.window)[0] < (*s.window)[1] ? "" : "window: t0 must be < t1";
    });
    a->Visit("start", &s.start,
             Key().OmitDefault().Unit("s").In(Range::NonNegative()).Doc(
                 "the task's start on this recording (s from the first command); absent: task.start"));
  }
};

struct TaskKeys {
  std::optional<double>* start = nullptr;
  std::string* initial_velocity = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("initial_velocity", initial_velocity,
             Key().Choices({"study", "measured"}).Doc(
                 "the prediction's initial u, omega: study (the study's plant.initial_state, e.g. at rest) or measured "
                 "(the odometry twist at the start, with its noise); x, y, psi and the joints are always the recording's"));
    a->Visit("start", start,
             Key().NullAs("first_command").Unit("s").In(Range::NonNegative()).Doc(
                 "when the task started on the robot (t = 0 of the reference), s from the first command; "
                 "first_command: at the first command"));
  }
};

struct BandKeys {
  BandOptions* b = nullptr;
  std::string* model = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("samples", &b->samples,
             Key().In(Range::Closed(0, 4096)).Doc("plant samples drawn from the model's covariance (0: the nominal model only)"));
    a->Visit("seed", &b->seed, Key().Doc("seed of the plant draws (as robust tuning draws them)"));
    a->Visit("noise_seeds", &b->noise_seeds,
             Key().In(Range::Closed(0, 4096)).Doc(
                 "measurement-noise sequences per plant sample (noise.seed, noise.seed + 1, ...); 0: the scenario's one"));
    a->Visit("scale", &b->scale, Key().In(Range::NonNegative()).Doc("multiplies every standard deviation of the covariance"));
    a->Visit("quantiles", &b->quantiles,
             Key().In(Range::UnitInterval()).Doc("the band: [lower, upper] quantile of each metric over the samples"));
    MapRule(a, [&]() -> std::string {
      return b->quantiles[0] < b->quantiles[1] ? "" : "quantiles: the lower must be < the upper";
    });
    a->Visit("tolerance", &b->tolerance,
             Key().In(Range::NonNegative()).Doc("relative widening of the band (the solver's tolerance: a recording of "
                                                "exactly the model is inside)"));
    a->Visit("model", model,
             Key().Doc("the identified.yaml whose covariance (and input-delay variance) the band samples: plant (the "
                       "file `plant:` includes), none (noise only), or a path"));
    Rule(a, "samples", [&]() -> std::string {
      const long members = static_cast<long>(b->samples) * std::max(1, b->noise_seeds);
      return members > 4096 ? "samples x noise_seeds = " + std::to_string(members) + "; at most 4096" : "";
    });
  }
};

struct ValidateKeys {
  explicit ValidateKeys(ValidateStudy* study) : s(study) {}
  ValidateStudy* s = nullptr;
  std::string controller;  // as written ("" = the only one)
  std::optional<double> start;
  std::string initial_velocity = "study";
  std::string model = "plant";
  std::vector<RecordingKeys> logs;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("controller", &controller,
             Key().Doc("the controller that ran: the name of one of the study's controllers (the picked study's, "
                       "or `controllers:` given here); \"\": the only one"));
    TaskKeys task{&start, &initial_velocity};
    a->Visit("task", &task, Key().Doc("the task on the robot (its other keys are the study's: reference, disturbances, ...)"));
    BandKeys band{&s->band, &model};
    a->Visit("band", &band, Key().Doc("the prediction's band"));
    a->Visit("logs", &logs, Key().Required().Doc("the closed-loop recordings, each compared with its own prediction"));
    a->Visit("plots", &s->plots, Key().Doc("write figures/ (when gnuplot is available)"));
  }
};

// The identified.yaml's uncertainty (has_covariance false without one).
void ReadModelFile(const std::string& path, const ConfigNode& where, ValidatedModel* m, std::vector<double>* delay_row) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) where.Fail("cannot open '" + path + "': no such file");
  const ConfigNode doc = yaml::LoadFile(path, "identified plant");
  if (const ConfigNode usable = doc["usable"]; usable.IsPresent() && usable.IsScalar() && usable.AsString() == "false")
    where.Fail("'" + path + "' is marked `usable: false` (its identification failed the acceptance rule)");
  const ConfigNode ident = doc["identification"];
  const ConfigNode cov = ident["covariance"];
  if (cov.IsPresent() && !cov.IsNull()) {
    const std::vector<ConfigNode> rows = cov.Items();
    const std::size_t n = rows.size();
    if (n != 6 && n != 7) cov.Fail("expected 6 rows of 6 numbers (7 of 7 with input_delay), got " + std::to_string(n) + " rows");
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<double> r = rows[i].AsDoubles(n);
      for (std::size_t j = 0; j < 6 && i < 6; ++j) m->covariance[i][j] = r[j];
      if (n == 7 && i == 6) {
        m->input_delay_std = std::sqrt(std::max(0.0, r[6]));
        delay_row->assign(r.begin(), r.end());
      }
    }
    m->has_covariance = true;
  }
  const ConfigNode noise = ident["measurement_noise"];
  if (const ConfigNode u = noise["u_std"]; u.IsPresent() && u.IsScalar()) m->residual_std[0] = u.AsDouble();
  if (const ConfigNode w = noise["omega_std"]; w.IsPresent() && w.IsScalar()) m->residual_std[1] = w.AsDouble();
}

ValidateStudy ReadValidateStudy(const ConfigNode& root) {
  ValidateStudy v;
  v.path = root.file();
  ValidateKeys keys{&v};
  std::vector<std::string> extra = config::KeyNames(keys);
  v.study = ReadStudyConfig(root, extra);
  if (!root.IsMap()) root.Fail("expected a map of validate study keys");
  config::ReadArchive reader(root);
  keys.Serialize(&reader);
  if (keys.logs.empty()) root["logs"].Fail("needs at least one recording");
  for (std::size_t i = 0; i < keys.logs.size(); ++i) {
    keys.logs[i].s.key = "logs[" + std::to_string(i) + "]";
    v.logs.push_back(keys.logs[i].s);
  }
  v.start = keys.start.value_or(0.0);
  v.measured_initial_velocity = keys.initial_velocity == "measured";
  // The controller that ran.
  const std::vector<ControllerConfig>& cs = v.study.controllers;
  if (keys.controller.empty()) {
    if (cs.size() != 1) {
      std::string names;
      for (const ControllerConfig& c : cs) names += (names.empty() ? "" : ", ") + c.name;
      (root["controller"].IsPresent() ? root["controller"] : root).Fail(
          "the study has " + std::to_string(cs.size()) + " controllers (" + names + "); name the one that ran with `controller:`");
    }
    v.controller = cs.front();
  } else {
    std::vector<std::string> names;
    for (const ControllerConfig& c : cs) names.push_back(c.name);
    root["controller"].AsChoice(names);
    v.controller = *std::find_if(cs.begin(), cs.end(), [&](const ControllerConfig& c) { return c.name == keys.controller; });
  }
  // The model: the plant's B and delay; its uncertainty from the file.
  v.model.B = v.study.scenario.plant.B;
  v.model.input_delay = v.study.scenario.plant.input_delay;
  const ConfigNode model_node = root["band"]["model"];
  if (keys.model == "plant") {
    // The file the plant's B was written in, when it is an identified.yaml.
    const ConfigNode B = root["plant"]["B"];
    if (B.IsPresent() && B.file() != root.file()) {
      const ConfigNode doc = yaml::LoadFile(B.file(), "identified plant");
      if (doc["identification"].IsPresent()) v.model_file = B.file();
    }
  } else if (keys.model != "none") {
    v.model_file = model_node.ResolvePath(keys.model);
  }
  if (!v.model_file.empty())
    ReadModelFile(v.model_file, model_node.IsPresent() ? model_node : root["plant"], &v.model,
                  &v.input_delay_covariance);
  return v;
}

}  // namespace

std::vector<KeyDoc> ValidateKeysDoc() {
  ValidateStudy study;
  ValidateKeys keys{&study};
  keys.logs.push_back(RecordingKeys{});
  std::vector<KeyDoc> rows = config::DocumentStruct(keys);
  return rows;
}

ValidateStudy LoadValidateStudy(const std::string& path) { return ReadValidateStudy(LoadStudyDocument(path)); }

ValidateStudy ParseValidateStudy(const std::string& text, const std::string& file_label) {
  return ReadValidateStudy(ParseStudyDocument(text, file_label));
}

std::string ValidateStudyYaml(const ValidateStudy& study, const std::string& directory) {
  auto relative = [&](const std::string& p) {
    std::error_code ec;
    const std::filesystem::path r = std::filesystem::relative(std::filesystem::absolute(p, ec),
                                                              std::filesystem::absolute(directory, ec), ec);
    return ec || r.empty() ? p : r.string();
  };
  StudyConfig s = study.study;
  std::string out = "# Resolved validate study (every default written out); paths relative to this file.\n";
  out += ToYaml(s);
  ValidateStudy copy = study;
  ValidateKeys keys{&copy};
  keys.controller = study.controller.name;
  keys.start = study.start;
  keys.initial_velocity = study.measured_initial_velocity ? "measured" : "study";
  keys.model = study.model_file.empty() ? "none" : relative(study.model_file);
  for (const RecordingSource& r : study.logs) keys.logs.push_back(RecordingKeys{r, relative(r.path)});
  out += config::WriteYaml(keys);
  return out;
}

}  // namespace cleggtune
