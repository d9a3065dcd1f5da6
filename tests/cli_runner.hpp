#pragma once
// Runs the rodperc binary of this build (RODPERC_BIN) as a user would, for the CLI tests: its
// exit code, stdout and stderr, with no standard input.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rodperc::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliOut {
  int code;
  std::string out, err;
};

// `args` as typed after `rodperc`; stdout and stderr go through files in `dir`; `env`:
// NAME=VALUE assignments for the command ("" for none).
inline CliOut run_rodperc(const std::string& args, const std::filesystem::path& dir,
                          const std::string& env = "") {
  const std::filesystem::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(RODPERC_BIN) + " " + args +
                          " > '" + o.string() + "' 2> '" + e.string() + "' < /dev/null";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

}  // namespace rodperc::testing
