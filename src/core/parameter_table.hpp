#pragma once
// One declaration per input parameter of a struct (Material, RunParams, BedProtocol): its name,
// unit, valid range, help text, whether it enters the task id, and its member. The sweep
// reader, the store's task columns, the options of `rodperc run`, the checks before a task
// runs and the parameter tables of docs/sweep_format.md are all generated from these tables,
// so that a bound, a unit or a name cannot differ between them (HOOMD-blue's ParameterDict is
// the model). Plain C++: no JSON, HDF5 or MPI here.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/error.hpp"

namespace rodperc {

// A range of numbers: closed or open at each end, an infinite end being no bound. Every value
// a range holds is finite. For integer parameters, lo and hi are inclusive integer limits.
struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool contains(double x) const {
    if (!std::isfinite(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    return hi_open ? x < hi : x <= hi;
  }
};
constexpr ParamRange kAnyFinite{};
constexpr ParamRange positive_range() {
  return {0.0, std::numeric_limits<double>::infinity(), true, false};
}
constexpr ParamRange non_negative_range() {
  return {0.0, std::numeric_limits<double>::infinity(), false, false};
}
constexpr ParamRange closed_range(double lo, double hi) { return {lo, hi, false, false}; }
constexpr ParamRange open_closed_range(double lo, double hi) { return {lo, hi, true, false}; }
constexpr ParamRange open_range(double lo, double hi) { return {lo, hi, true, true}; }

// Which parameters are part of a task's canonical inputs (and so of its id). A parameter added
// after stores exist enters only when it differs from its default: the canonical form, and the
// id, of every task written before it existed stay what they were.
enum class IdRule : unsigned char { Always, UnlessDefault };

// A word for a value: the values of an enumerated parameter ("hooke" -> 0), or the two words
// of a boolean given as a word on the command line ("cylinder" false, "spheres" true).
struct ParamChoice {
  const char* word;
  int value;
};

// An enumerated member, seen as the int of its enumerator.
template <class S>
struct EnumMember {
  int (*get)(const S&);
  void (*set)(S&, int);
};

enum class ParamKind : unsigned char { Real, Integer, Boolean, Choice };

// A member of a member (IndexParams::vp.min_rod_fraction), a real or an integer, through
// functions: a member pointer cannot name it.
template <class S>
struct NestedMember {
  ParamKind kind;  // Real or Integer
  double (*get)(const S&);
  void (*set)(S&, double);
};

template <class S>
using ParamMember = std::variant<double S::*, int S::*, bool S::*, EnumMember<S>, NestedMember<S>>;

// The option of `rodperc run` a parameter has when its `cli` is left out: "--" and the name
// without its unit suffix, '_' as '-' (kt_ratio -> --kt-ratio, t_end_T -> --t-end).
inline constexpr const char* kDerivedCli = nullptr;
// A parameter `rodperc run` does not take.
inline constexpr const char* kNoCli = "";

template <class S>
struct Parameter {
  const char* name;  // the member's name, the sweep key and the store's column
  const char* unit;  // "1" for a pure number, else as in the name: "T", "d_L", "V", "dyn/cm"
  ParamMember<S> member;
  ParamRange range;  // numbers and integers; unused for booleans and enumerations
  const char* help;  // what it is (one line: CLI help, store column, docs)
  IdRule id = IdRule::Always;
  const char* cli = kDerivedCli;  // the option of `rodperc run`, or kNoCli
  // Enumerations: every value's word. Booleans: empty for a flag, or the words of false and
  // true, in that order, for an option taking a word.
  std::vector<ParamChoice> choices = {};
  // An end that is another parameter (a rule across fields that the struct's check applies
  // after the range): shown in place of that end in the docs ("phi_initial").
  const char* lo_is = nullptr;
  const char* hi_is = nullptr;
  // The default as the docs and the CLI help show it, when a number would hide its meaning
  // ("2/7"); nullptr: the struct's default value.
  const char* default_text = nullptr;
};

template <class S>
ParamKind kind_of(const Parameter<S>& p) {
  switch (p.member.index()) {
    case 0:
      return ParamKind::Real;
    case 1:
      return ParamKind::Integer;
    case 2:
      return ParamKind::Boolean;
    case 3:
      return ParamKind::Choice;
    default:
      return std::get<NestedMember<S>>(p.member).kind;
  }
}

// The value of a numeric (real or integer), boolean (0/1) or enumerated (its int) parameter.
template <class S>
double param_value(const Parameter<S>& p, const S& s) {
  return std::visit(
      [&](const auto& m) -> double {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, EnumMember<S>> || std::is_same_v<M, NestedMember<S>>)
          return m.get(s);
        else
          return static_cast<double>(s.*m);
      },
      p.member);
}

// Sets a parameter from a value already checked to be in range (an integral value for an
// integer, 0/1 for a boolean, one of the choices' values for an enumeration).
template <class S>
void set_param(const Parameter<S>& p, S& s, double v) {
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, EnumMember<S>>)
          m.set(s, static_cast<int>(v));
        else if constexpr (std::is_same_v<M, NestedMember<S>>)
          m.set(s, v);
        else if constexpr (std::is_same_v<M, bool S::*>)
          s.*m = v != 0;
        else if constexpr (std::is_same_v<M, int S::*>)
          s.*m = static_cast<int>(v);
        else
          s.*m = v;
      },
      p.member);
}

// Whether the parameter is part of the canonical inputs of s (IdRule).
template <class S>
bool enters_id(const Parameter<S>& p, const S& s) {
  static const S kDefault{};
  return p.id == IdRule::Always || param_value(p, s) != param_value(p, kDefault);
}

// The word of an enumerated value (or of a two-word boolean); nullptr when none.
template <class S>
const char* choice_word(const Parameter<S>& p, int value) {
  if (kind_of(p) == ParamKind::Boolean) {
    if (p.choices.size() != 2) return nullptr;
    return p.choices[value ? 1 : 0].word;
  }
  for (const ParamChoice& c : p.choices)
    if (c.value == value) return c.word;
  return nullptr;
}

// Text of numbers for messages and docs: integers from 1e5 on as "1e7" / "2e9" when that is
// exact, every other number in its shortest round-trip form ("0.08", "2.2e-04" as "0.00022").
std::string param_number_text(double x);

// The range as the docs write it: "(0, 1]", "> 0", ">= 0", "integer in [1, 1e8]", "integer
// >= 0", with lo_is / hi_is in place of their ends; "boolean"; "\"hooke\" or \"hertz\"".
std::string describe_valid(ParamKind kind, const ParamRange& r, const char* lo_is = nullptr,
                           const char* hi_is = nullptr);
template <class S>
std::string describe_valid(const Parameter<S>& p) {
  if (kind_of(p) == ParamKind::Choice) {
    std::string t;
    for (std::size_t i = 0; i < p.choices.size(); ++i)
      t += std::string(i == 0                      ? ""
                       : i + 1 == p.choices.size() ? " or "
                                                   : ", ") +
           "\"" + p.choices[i].word + "\"";
    return t;
  }
  return describe_valid(kind_of(p), p.range, p.lo_is, p.hi_is);
}

// The condition a value must meet, as refusals state it: "0 < skin_d_L <= 1 d_L",
// "n_rods >= 1", "1 <= n_rods <= 1e8".
std::string need_text(const char* name, const char* unit, const ParamRange& r);

// "<where> = <value> is invalid: need <condition>": the refusal of a value out of its range,
// the value named as the caller's input names it ("run.skin_d_L", "--skin").
std::string out_of_range_message(const std::string& where, double value, const char* name,
                                 const char* unit, const ParamRange& r);

// The default as shown: default_text, the word of an enumeration or a two-word boolean,
// "true"/"false", or the number.
template <class S>
std::string default_text(const Parameter<S>& p) {
  if (p.default_text) return p.default_text;
  static const S kDefault{};
  const double v = param_value(p, kDefault);
  switch (kind_of(p)) {
    case ParamKind::Boolean:
      return v != 0 ? "true" : "false";
    case ParamKind::Choice: {
      const char* w = choice_word(p, static_cast<int>(v));
      return w ? w : param_number_text(v);
    }
    default:
      return param_number_text(v);
  }
}

// The option of `rodperc run` ("--kt-ratio"), or "" when it takes none.
std::string derived_cli_name(const char* name);
template <class S>
std::string cli_option(const Parameter<S>& p) {
  if (p.cli == kDerivedCli) return derived_cli_name(p.name);
  return p.cli;
}

// The parameter of that name (a std::logic_error when the table has none: a caller's typo).
template <class S>
const Parameter<S>& find_parameter(const std::vector<Parameter<S>>& table,
                                   const std::string& name) {
  for (const Parameter<S>& p : table)
    if (name == p.name) return p;
  throw std::logic_error("no parameter " + name + " in the table");
}

// The first parameter of s outside its range, as an InputError naming it "<prefix><name>"
// ("run.skin_d_L = 5 is invalid: need 0 < skin_d_L <= 1 d_L"); nothing when all are inside.
// Enumerations must hold one of their choices.
template <class S>
void check_ranges(const S& s, const std::vector<Parameter<S>>& table, const std::string& prefix) {
  for (const Parameter<S>& p : table) {
    const double v = param_value(p, s);
    switch (kind_of(p)) {
      case ParamKind::Real:
      case ParamKind::Integer:
        if (!p.range.contains(v))
          throw InputError(out_of_range_message(prefix + p.name, v, p.name, p.unit, p.range));
        break;
      case ParamKind::Choice:
        if (!choice_word(p, static_cast<int>(v)))
          throw InputError(prefix + p.name + " = " + param_number_text(v) +
                           " is invalid: need one of " + describe_valid(p));
        break;
      case ParamKind::Boolean:
        break;
    }
  }
}

}  // namespace rodperc
