// Reading a closed-loop recording (validate.h): a ROS 2 bag through the bag
// reader (ident/bag.h), or a CSV log whose columns default to those of a
// `simulate --out` log.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/printable.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/validate/validate.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

enum Field {
  kFt, kFx, kFy, kFpsi, kForientation, kFu, kFomega, kFth1, kFth2, kFth3, kFUu, kFUomega, kFUd1, kFUd2, kFUd3,
  kFhdX, kFhdY, kFhdZ, kFUDu, kFUDomega, kFUDd1, kFUDd2, kFUDd3, kFresets,
};

std::string FieldOr(const RecordingSource& s, int f, const std::string& fallback) {
  return s.fields[static_cast<std::size_t>(f)].empty() ? fallback : s.fields[static_cast<std::size_t>(f)];
}

// psi from a unit quaternion (rotation about z), unwrapped along the series.
void Unwrap(std::vector<double>* psi) {
  for (std::size_t k = 1; k < psi->size(); ++k) {
    double d = (*psi)[k] - (*psi)[k - 1];
    while (d > M_PI) {
      (*psi)[k] -= 2 * M_PI;
      d -= 2 * M_PI;
    }
    while (d < -M_PI) {
      (*psi)[k] += 2 * M_PI;
      d += 2 * M_PI;
    }
  }
}

bool InWindow(const RecordingSource& s, double t) {
  return !s.window || (t >= (*s.window)[0] - 1e-12 && t <= (*s.window)[1] + 1e-12);
}

// ---- CSV --------------------------------------------------------------------------

Recording ReadCsvRecording(const RecordingSource& s) {
  InputFile file = InputFile::Open(s.path, "recording");
  const CsvTable table = ReadCsvTable(file);
  auto column = [&](int f, bool required) -> int {
    const std::string name = FieldOr(s, f, kRecordingFieldNames[f]);
    const auto it = std::find(table.header.begin(), table.header.end(), name);
    if (it != table.header.end()) return static_cast<int>(it - table.header.begin());
    if (required) {
      std::string have;
      for (const std::string& h : table.header) have += (have.empty() ? "" : ", ") + Printable(h);
      throw ConfigError(s.path, 1, s.key + ".fields." + kRecordingFieldNames[f],
                        "the recording has no column '" + Printable(name) + "'; its columns: " + have);
    }
    return -1;
  };
  std::array<int, kRecordingFieldCount> col{};
  for (int f = 0; f < kRecordingFieldCount; ++f) {
    const bool optional = f == kForientation || f == kFu || f == kFomega || (f >= kFhdX && f <= kFhdZ) ||
                          (f >= kFUDu && f <= kFUDd3) || f == kFresets;
    col[static_cast<std::size_t>(f)] = f == kForientation ? -1 : column(f, !optional);
  }
  auto all = [&](int from, int to) {
    int present = 0;
    for (int f = from; f <= to; ++f) present += col[static_cast<std::size_t>(f)] >= 0;
    if (present != 0 && present != to - from + 1) {
      for (int f = from; f <= to; ++f) column(f, true);  // names the first missing one
    }
    return present != 0;
  };
  const bool velocity = all(kFu, kFomega);
  const bool reference = all(kFhdX, kFhdZ);
  const bool ud = all(kFUDu, kFUDd3);
  const bool resets = col[kFresets] >= 0;
  Recording r;
  r.source = s.path;
  r.has_velocity = velocity;
  auto number = [&](std::size_t row, int f) {
    const std::size_t c = static_cast<std::size_t>(col[static_cast<std::size_t>(f)]);
    const std::string& cell = c < table.rows[row].size() ? table.rows[row][c] : std::string();
    double v = 0;
    const char* b = cell.data();
    const char* e = b + cell.size();
    const auto res = std::from_chars(b, e, v);
    if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v)) {
      throw ConfigError(s.path, table.lines[row], s.key + ".fields." + kRecordingFieldNames[f],
                        "column '" + Printable(table.header[c]) + "': '" + Printable(cell) + "' is not a finite number");
    }
    return v;
  };
  double base = 0;
  double previous = -INFINITY;
  for (std::size_t row = 0; row < table.rows.size(); ++row) {
    const double raw = number(row, kFt);
    if (row == 0) base = raw;
    if (!(raw > previous)) {
      throw ConfigError(s.path, table.lines[row], s.key + ".fields.t",
                        "the time column must increase strictly; " + yaml::FormatNumber(raw) + " follows " + yaml::FormatNumber(previous));
    }
    previous = raw;
    const double t = raw - base;
    if (!InWindow(s, t)) continue;
    r.pose_t.push_back(t);
    r.x.push_back(number(row, kFx));
    r.y.push_back(number(row, kFy));
    r.psi.push_back(number(row, kFpsi));
    r.u.push_back(velocity ? number(row, kFu) : 0.0);
    r.omega.push_back(velocity ? number(row, kFomega) : 0.0);
    r.joints_t.push_back(t);
    r.theta.push_back({number(row, kFth1), number(row, kFth2), number(row, kFth3)});
    r.command_t.push_back(t);
    r.command.push_back({number(row, kFUu), number(row, kFUomega)});
    r.arm_command_t.push_back(t);
    r.arm_command.push_back({number(row, kFUd1), number(row, kFUd2), number(row, kFUd3)});
    if (reference) {
      r.reference_t.push_back(t);
      r.reference.push_back(TaskVector(number(row, kFhdX), number(row, kFhdY), number(row, kFhdZ)));
    }
    if (ud) {
      Input v;
      for (int i = 0; i < 5; ++i) v[i] = number(row, kFUDu + i);
      r.U_D.push_back(v);
    }
    if (resets) r.resets.push_back(static_cast<int>(std::lround(number(row, kFresets))));
  }
  if (r.pose_t.size() < 2)
    throw ConfigError(s.path, 0, s.key + (s.window ? ".window" : ".path"), "fewer than 2 rows to compare");
  r.stamps = "CSV rows: every signal at the row's time (column " + FieldOr(s, kFt, "t") + ", s)";
  if (!velocity) r.notes.push_back("no u, omega columns: no diagnosis is made (and task.initial_velocity: measured takes the study's)");
  return r;
}

// ---- bags ---------------------------------------------------------------------------

Recording ReadBagRecording(const RecordingSource& s) {
  const BagInfo info = ReadBagInfo(s.path, s.key);
  const bool has_reference = std::any_of(info.topics.begin(), info.topics.end(),
                                         [&](const BagTopic& t) { return t.name == s.topics.reference; });
  std::vector<BagSeriesRequest> requests(has_reference ? 4 : 3);
  BagSeriesRequest& odom = requests[0];
  odom.topic = s.topics.odometry;
  odom.topic_key = s.key + ".topics.odometry";
  odom.fields_key = s.key + ".fields";
  const std::string orientation = FieldOr(s, kForientation, "pose.pose.orientation");
  odom.fields = {FieldOr(s, kFx, "pose.pose.position.x"), FieldOr(s, kFy, "pose.pose.position.y"),
                 orientation + ".x", orientation + ".y", orientation + ".z", orientation + ".w",
                 FieldOr(s, kFu, "twist.twist.linear.x"), FieldOr(s, kFomega, "twist.twist.angular.z")};
  odom.field_names = {"x", "y", "orientation", "orientation", "orientation", "orientation", "u", "omega"};
  BagSeriesRequest& joints = requests[1];
  joints.topic = s.topics.joints;
  joints.topic_key = s.key + ".topics.joints";
  joints.names.assign(s.joint_names.begin(), s.joint_names.end());
  joints.names_key = s.key + ".joint_names";
  BagSeriesRequest& command = requests[2];
  command.topic = s.topics.command;
  command.topic_key = s.key + ".topics.command";
  command.fields_key = s.key + ".fields";
  command.fields = {s.fields[kFUu], s.fields[kFUomega]};
  command.field_names = {"U_u", "U_omega"};
  command.defaults = {{"geometry_msgs/msg/Twist", {"linear.x", "angular.z"}},
                      {"geometry_msgs/msg/TwistStamped", {"twist.linear.x", "twist.angular.z"}}};
  BagSeriesRequest arm;
  arm.topic = s.topics.arm_command;
  arm.topic_key = s.key + ".topics.arm_command";
  arm.fields_key = s.key + ".fields";
  arm.fields = {FieldOr(s, kFUd1, "data[0]"), FieldOr(s, kFUd2, "data[1]"), FieldOr(s, kFUd3, "data[2]")};
  arm.field_names = {"U_dth1", "U_dth2", "U_dth3"};
  requests.insert(requests.begin() + 3, arm);
  if (has_reference) {
    BagSeriesRequest& ref = requests[4];
    ref.topic = s.topics.reference;
    ref.topic_key = s.key + ".topics.reference";
    ref.fields_key = s.key + ".fields";
    ref.fields = {s.fields[kFhdX], s.fields[kFhdY], s.fields[kFhdZ]};
    ref.field_names = {"hd_x", "hd_y", "hd_z"};
    ref.defaults = {{"geometry_msgs/msg/PointStamped", {"point.x", "point.y", "point.z"}},
                    {"geometry_msgs/msg/Point", {"x", "y", "z"}},
                    {"geometry_msgs/msg/PoseStamped", {"pose.position.x", "pose.position.y", "pose.position.z"}}};
  }
  for (BagSeriesRequest& q : requests) {
    if (std::all_of(q.fields.begin(), q.fields.end(), [](const std::string& f) { return f.empty(); })) q.fields.clear();
  }
  const std::vector<BagSeries> series = ReadBagSeries(s.path, requests, s.key);
  // Every signal sorted by its stamp, relative to the first platform command.
  const BagSeries& c = series[2];
  const std::int64_t base = *std::min_element(c.stamp_ns.begin(), c.stamp_ns.end());
  auto order = [&](const BagSeries& b) {
    std::vector<std::size_t> idx(b.stamp_ns.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t z) { return b.stamp_ns[a] < b.stamp_ns[z]; });
    std::vector<std::size_t> kept;  // repeated stamps: the later message
    for (std::size_t i : idx) {
      if (!kept.empty() && b.stamp_ns[kept.back()] == b.stamp_ns[i]) kept.back() = i;
      else kept.push_back(i);
    }
    return kept;
  };
  auto seconds = [&](std::int64_t ns) { return 1e-9 * static_cast<double>(ns - base); };
  Recording r;
  r.source = s.path;
  r.has_velocity = true;
  for (std::size_t i : order(series[0])) {
    const double t = seconds(series[0].stamp_ns[i]);
    if (!InWindow(s, t)) continue;
    const auto& v = series[0].values;
    r.pose_t.push_back(t);
    r.x.push_back(v[0][i]);
    r.y.push_back(v[1][i]);
    const double qx = v[2][i], qy = v[3][i], qz = v[4][i], qw = v[5][i];
    r.psi.push_back(std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)));
    r.u.push_back(v[6][i]);
    r.omega.push_back(v[7][i]);
  }
  Unwrap(&r.psi);
  for (std::size_t i : order(series[1])) {
    const double t = seconds(series[1].stamp_ns[i]);
    if (!InWindow(s, t)) continue;
    r.joints_t.push_back(t);
    r.theta.push_back({series[1].values[0][i], series[1].values[1][i], series[1].values[2][i]});
  }
  for (std::size_t i : order(c)) {
    const double t = seconds(c.stamp_ns[i]);
    if (!InWindow(s, t)) continue;
    r.command_t.push_back(t);
    r.command.push_back({c.values[0][i], c.values[1][i]});
  }
  for (std::size_t i : order(series[3])) {
    const double t = seconds(series[3].stamp_ns[i]);
    if (!InWindow(s, t)) continue;
    r.arm_command_t.push_back(t);
    r.arm_command.push_back({series[3].values[0][i], series[3].values[1][i], series[3].values[2][i]});
  }
  if (has_reference) {
    for (std::size_t i : order(series[4])) {
      const double t = seconds(series[4].stamp_ns[i]);
      if (!InWindow(s, t)) continue;
      r.reference_t.push_back(t);
      r.reference.push_back(TaskVector(series[4].values[0][i], series[4].values[1][i], series[4].values[2][i]));
    }
  }
  const std::pair<const std::vector<double>*, const char*> checks[] = {
      {&r.pose_t, "odometry"}, {&r.joints_t, "joints"}, {&r.command_t, "command"}, {&r.arm_command_t, "arm_command"}};
  for (const auto& [t, name] : checks) {
    if (t->size() < 2)
      throw ConfigError(s.path, 0, s.key + ".topics." + name,
                        "fewer than 2 messages" + std::string(s.window ? " in the window" : ""));
  }
  auto describe = [](const BagSeries& b) {
    return Printable(b.topic) + (b.header_stamps ? " by header.stamp" : " by the log (receive) time");
  };
  r.stamps = "bag stamps (ns), s from the first command: " + describe(series[0]) + ", " + describe(series[1]) + ", " +
             describe(series[2]) + ", " + describe(series[3]) + (has_reference ? ", " + describe(series[4]) : "");
  if (!has_reference)
    r.notes.push_back("the bag has no topic " + Printable(s.topics.reference) + ": the error is against the study's reference");
  r.notes.insert(r.notes.end(), info.warnings.begin(), info.warnings.end());
  return r;
}

}  // namespace

Recording ReadRecording(const RecordingSource& source) {
  return source.bag ? ReadBagRecording(source) : ReadCsvRecording(source);
}

PlatformLog RecordingPlatformLog(const RecordingSource& source, const Recording& r, double start, double end) {
  PlatformLog log;
  if (source.bag) {
    // The same mapping identify uses (ReadBagLog): the command and the odometry twist.
    BagLogOptions o;
    o.command_topic = source.topics.command;
    o.odometry_topic = source.topics.odometry;
    o.fields = {source.fields[kFUu], source.fields[kFUomega], source.fields[kFu], source.fields[kFomega]};
    o.window = std::array<double, 2>{start, end};
    return ReadBagLog(source.path, o, source.key);
  }
  std::vector<double> t, u_ref, omega_ref, u, omega;
  for (std::size_t k = 0; k < r.pose_t.size(); ++k) {
    if (r.pose_t[k] < start - 1e-12 || r.pose_t[k] > end + 1e-12) continue;
    t.push_back(r.pose_t[k] - start);
    u_ref.push_back(r.command[k][0]);
    omega_ref.push_back(r.command[k][1]);
    u.push_back(r.u[k]);
    omega.push_back(r.omega[k]);
  }
  log = SingleRateLog(t, u_ref, omega_ref, u, omega, r.source);
  log.time.stamps = r.stamps;
  return log;
}

}  // namespace cleggtune
