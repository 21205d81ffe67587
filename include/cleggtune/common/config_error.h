// Bad user input: an exception that names the file, line, key and what is
// allowed. main() turns it into exit code 2; library code never exits.
#pragma once

#include <stdexcept>
#include <string>

namespace cleggtune {

class ConfigError : public std::runtime_error {
 public:
  // what() is "FILE:LINE: KEY: MESSAGE" (LINE 1-based; omitted when 0).
  ConfigError(std::string file, int line, std::string key, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace cleggtune
