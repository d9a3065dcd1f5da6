#pragma once
// The options of a parameter table (core/parameter_table.hpp) on a command line: one option per
// parameter that has a CLI name, its help, unit and default from the table, and the table's
// range checked when it is read, so that `rodperc run` takes what a sweep takes.
#include <climits>
#include <set>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "core/parameter_table.hpp"

namespace rodperc::cli {

namespace detail {

inline std::string metavar_of(ParamKind kind, const std::string& unit) {
  if (unit == "1") return kind == ParamKind::Integer ? "N" : "X";
  if (unit == "d_L") return "D";
  std::string m;
  for (char c : unit)
    if (c == '/')
      m += '_';
    else if (c != '^')
      m += static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  return m;
}

template <class S>
std::string words_of(const Parameter<S>& p) {
  std::string w;
  for (const ParamChoice& c : p.choices) {
    if (!w.empty()) w += '|';
    w += c.word;
  }
  return w;
}

}  // namespace detail

// Declares the options of the table's parameters, but those named in by_hand (which the
// command declares itself, with a form the table cannot say: --trace-rods N|all).
template <class S>
void add_parameter_options(Args& a, const std::vector<Parameter<S>>& table,
                           const std::set<std::string>& by_hand = {}) {
  for (const Parameter<S>& p : table) {
    const std::string opt = cli_option(p);
    if (opt.empty() || by_hand.count(p.name)) continue;
    const ParamKind k = kind_of(p);
    std::string help = p.help;
    if (std::string(p.unit) != "1") help += " [" + std::string(p.unit) + "]";
    if (k == ParamKind::Boolean && p.choices.empty())
      a.flag(opt, help);
    else if (k == ParamKind::Choice)
      a.option(opt, detail::words_of(p), help, default_text(p));
    else if (k == ParamKind::Boolean)  // two words: the default's
      a.option(opt, detail::words_of(p), help,
               choice_word(p, static_cast<int>(param_value(p, S{}))));
    else
      a.option(opt, detail::metavar_of(k, p.unit), help + "; " + describe_valid(p),
               default_text(p));
  }
}

// Sets each parameter whose option was given (the others keep s's values); a value outside the
// table's range is a UsageError naming the option: "--skin = 5 is invalid: need 0 < skin_d_L
// <= 1 d_L".
template <class S>
void read_parameter_options(const Args& a, const std::vector<Parameter<S>>& table, S& s,
                            const std::set<std::string>& by_hand = {}) {
  for (const Parameter<S>& p : table) {
    const std::string opt = cli_option(p);
    if (opt.empty() || by_hand.count(p.name) || !a.has(opt)) continue;
    switch (kind_of(p)) {
      case ParamKind::Real:
      case ParamKind::Integer: {
        const double v = kind_of(p) == ParamKind::Real
                             ? a.number(opt)
                             : static_cast<double>(a.integer(opt, INT_MIN, INT_MAX));
        if (!p.range.contains(v)) a.fail(out_of_range_message(opt, v, p.name, p.unit, p.range));
        set_param(p, s, v);
        break;
      }
      case ParamKind::Boolean:
        if (p.choices.empty()) {
          set_param(p, s, 1.0);
          break;
        }
        [[fallthrough]];
      case ParamKind::Choice: {
        const std::string w = a.str(opt);
        bool found = false;
        for (const ParamChoice& c : p.choices)
          if (w == c.word) {
            set_param(p, s, c.value);
            found = true;
          }
        if (!found)
          a.fail(opt + " = " + w + " is invalid: use " + detail::words_of(p) + " (" +
                 std::string(p.name) + ")");
        break;
      }
    }
  }
}

}  // namespace rodperc::cli
