#pragma once
// A small strict command-line parser shared by every `rodperc` subcommand.
//
//   Args a("run", "rodperc run --R R (--Lstar L | --A A) --out FILE [options]", "Run one task.");
//   a.option("--R", "R", "size ratio d_L / d_S (> 1)").flag("--clip-attractive", "clip ...");
//   if (!a.parse(argv)) return 0;             // --help was printed
//   double R = a.number("--R");               // required: UsageError when absent
//
// Accepts `--name value` and `--name=value`. Every refusal is a UsageError (an InputError,
// exit code 2) with one line naming the option: unknown options (with a "did you mean"),
// missing values, repeated options, non-numeric or non-finite numbers, integers out of range.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace rodperc::cli {

struct UsageError : InputError {
  using InputError::InputError;
};

class Args {
 public:
  Args(std::string command, std::string synopsis, std::string description);

  Args& option(const std::string& name, const std::string& metavar, const std::string& help,
               const std::string& default_text = "");
  Args& flag(const std::string& name, const std::string& help);
  Args& positional(const std::string& name, const std::string& help, bool required = true);
  Args& epilog(const std::string& text);

  // False when --help / -h was given (the help text is then printed on stdout).
  bool parse(const std::vector<std::string>& argv);
  std::string help() const;

  bool has(const std::string& name) const;         // option given, flag set, or positional present
  std::string str(const std::string& name) const;  // required
  std::string str(const std::string& name, const std::string& def) const;
  double number(const std::string& name) const;  // required, finite
  double number(const std::string& name, double def) const;
  long long integer(const std::string& name, long long lo, long long hi) const;  // required
  long long integer(const std::string& name, long long def, long long lo, long long hi) const;
  std::uint64_t u64(const std::string& name, std::uint64_t def) const;

  // Refusals that involve several options: UsageError("run: <message> (see rodperc run --help)").
  [[noreturn]] void fail(const std::string& message) const;
  void require_one_of(const std::string& a, const std::string& b) const;
  void forbid_together(const std::string& a, const std::string& b) const;

  const std::string& command() const { return command_; }

 private:
  struct Opt {
    std::string name, metavar, help, default_text;
    bool is_flag = false;
  };
  struct Pos {
    std::string name, help;
    bool required = true;
  };
  const Opt* find(const std::string& name) const;
  std::string suggestion(const std::string& name) const;
  double parse_number(const std::string& name, const std::string& v) const;

  std::string command_, synopsis_, description_, epilog_;
  std::vector<Opt> opts_;
  std::vector<Pos> pos_;
  std::map<std::string, std::string> values_;
};

// Strict parsing used by the above, exposed for tests: throws UsageError("<what>: ...").
double parse_double(const std::string& what, const std::string& text);
long long parse_integer(const std::string& what, const std::string& text, long long lo,
                        long long hi);

}  // namespace rodperc::cli
