// Identification logs of the platform (SPEC §6): commanded velocities
// u_ref, omega_ref (the inputs u_r, omega_r of eq. 9) and measured velocities
// u, omega, at strictly increasing, arbitrarily spaced time stamps.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace cleggtune {

// How the logged inputs are reconstructed between samples (SPEC §6).
enum class InputHold {
  kZeroOrderHold,  // u_ref(t) = u_ref[k] on [t_k, t_{k+1}) (default)
  kLinear,         // linear interpolation between u_ref[k] and u_ref[k+1]
};
const char* ToString(InputHold hold);
// Returns false if `name` is not zoh | linear.
bool ParseInputHold(const std::string& name, InputHold* hold);

// Header names of the five columns in a log file (any order; extra columns
// are ignored).
struct LogColumns {
  std::string t = "t";
  std::string u_ref = "u_ref";
  std::string omega_ref = "omega_ref";
  std::string u = "u";
  std::string omega = "omega";
};

struct PlatformLog {
  std::string source;  // file path (or a label) for messages and reports
  std::vector<double> t;          // s, strictly increasing
  std::vector<double> u_ref;      // m/s    commanded linear velocity  (u_r)
  std::vector<double> omega_ref;  // rad/s  commanded angular velocity (omega_r)
  std::vector<double> u;          // m/s    measured linear velocity
  std::vector<double> omega;      // rad/s  measured angular velocity
  std::vector<int> line;          // 1-based line in `source` per sample (empty if generated)

  std::size_t size() const { return t.size(); }
  // Line of sample k for messages (0 when unknown).
  int LineOf(std::size_t k) const { return k < line.size() ? line[k] : 0; }
};

// Reads a CSV log. The header is the first line that is neither blank nor a
// comment ('#'); the delimiter is ',' (or ';' / tab when the header has no
// comma); cells may have surrounding spaces or quotes.
//
// Throws ConfigError (file = the log, line = the offending line) for a
// missing file, a missing column (the message lists the file's columns), a
// non-numeric, empty, NaN or infinite cell, a short row, and a time stamp
// that is not greater than the previous one. `key` names the config entry
// in messages (e.g. "logs[0]").
PlatformLog ReadPlatformLog(const std::string& path, const LogColumns& columns,
                            const std::string& key = "log");
PlatformLog ParsePlatformLog(const std::string& text, const std::string& source,
                             const LogColumns& columns, const std::string& key = "log");

// CSV text of a log: optional '#' comment lines, a header with `columns`'
// names, then one row per sample with `precision` significant digits (time
// stamps get at least 9, so that jittered stamps survive).
std::string FormatPlatformLog(const PlatformLog& log, const LogColumns& columns = {},
                              int precision = 12,
                              const std::vector<std::string>& comments = {});

}  // namespace cleggtune
