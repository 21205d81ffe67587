// Shared by the test programs that run the built `cleggtune` binary.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cleggtune::testing_util {

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

struct Output {
  int code = -1;    // exit code, -1 when the process did not exit normally
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `command` through the shell; stdout captured, stderr through a file in `dir`.
inline Output RunCommand(const std::string& command, const std::filesystem::path& dir) {
  const std::filesystem::path err = dir / "stderr.txt";
  const std::string cmd = command + " 2> '" + err.string() + "'";
  Output o;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) o.out.append(buf.data(), n);
  const int status = pclose(p);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.err = ReadText(err);
  return o;
}

// `cleggtune ARGS` (the binary the tests were built with).
inline Output RunCli(const std::string& args, const std::filesystem::path& dir) {
  return RunCommand(std::string("'") + CLEGGTUNE_CLI + "' " + args, dir);
}

}  // namespace cleggtune::testing_util
