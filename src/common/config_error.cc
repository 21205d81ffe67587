#include "cleggtune/common/config_error.h"

#include <string>
#include <utility>

namespace cleggtune {
namespace {

// "FILE:LINE: KEY: MESSAGE"; the parts that are unknown (no file for text
// parsed from memory, line 0, the document as a whole) are left out rather
// than printed empty, so the message still reads as one sentence.
std::string Compose(const std::string& file, int line, const std::string& key,
                    const std::string& message) {
  std::string what;
  if (!file.empty()) {
    what.append(file);
    if (line > 0) what.append(":").append(std::to_string(line));
    what.append(": ");
  } else if (line > 0) {
    what.append("line ").append(std::to_string(line)).append(": ");
  }
  if (!key.empty()) what.append(key).append(": ");
  what.append(message);
  return what;
}

}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& message)
    : std::runtime_error(Compose(file, line, key, message)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

}  // namespace cleggtune
