#include "sweep/sweep_spec.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <variant>

#include "bed/bed_parameters.hpp"
#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "core/material_parameters.hpp"
#include "dem/run_parameters.hpp"
#include "sweep/grid_axis.hpp"
#include "sweep/json_reader.hpp"

namespace rodperc {

using nlohmann::json;
namespace ji = json_input;

namespace {

// The parameter tables of the physics layer (core/material_parameters.hpp,
// dem/run_parameters.hpp, bed/bed_parameters.hpp) give the keys, their ranges and which of them
// enter the canonical form: reading, writing and the list of known keys come from the same
// lines, so a field added to a struct needs one line in its table and nothing here.
ji::Bounds bounds_of(const ParamRange& r) { return {r.lo, r.hi, r.lo_open, r.hi_open}; }

// The grid axis "mu" takes the values the run key "mu" takes.
ji::Bounds mu_bounds() { return bounds_of(find_parameter(run_parameters(), "mu").range); }

template <class S>
json fields_to_json(const S& s, const std::vector<Parameter<S>>& fields) {
  json j = json::object();
  for (const auto& f : fields) {
    if (!enters_id(f, s)) continue;  // a parameter added later, at its default
    std::visit(
        [&](const auto& m) {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, double S::*>)
            j[f.name] = ji::canonical_zero(s.*m);  // nlohmann writes -0 as "-0.0"
          else if constexpr (std::is_same_v<M, EnumMember<S>>)
            j[f.name] = choice_word(f, m.get(s));
          else if constexpr (std::is_same_v<M, NestedMember<S>>)
            j[f.name] = ji::canonical_zero(m.get(s));
          else
            j[f.name] = s.*m;
        },
        f.member);
  }
  return j;
}

template <class S>
void zeros_of_fields(S& s, const std::vector<Parameter<S>>& fields) {
  for (const auto& f : fields)
    if (auto* d = std::get_if<double S::*>(&f.member)) s.*(*d) = ji::canonical_zero(s.*(*d));
}

// One of the words of an enumerated parameter.
template <class S>
int read_choice(const json& v, const std::string& path, const Parameter<S>& f) {
  const std::string w = ji::read_string(v, path);
  for (const ParamChoice& c : f.choices)
    if (w == c.word) return c.value;
  ji::fail(path, std::string(f.name) + " = " + ji::brief(v) + " is invalid: " + f.name +
                     " must be " + describe_valid(f));
}

std::vector<double> canonical_zeros(std::vector<double> v) {
  for (double& x : v) x = ji::canonical_zero(x);
  return v;
}

template <class S>
void fields_from_json(S& s, const json& j, const std::string& path,
                      const std::vector<Parameter<S>>& fields) {
  std::vector<std::string> names;
  for (const auto& f : fields) names.emplace_back(f.name);
  const ji::Object obj(j, path, names);
  for (const auto& f : fields) {
    if (!obj.has(f.name)) continue;
    const json& v = obj[f.name];
    const std::string p = obj.at(f.name);
    switch (kind_of(f)) {
      case ParamKind::Real:
        set_param(f, s, ji::read_number(v, p, f.name, bounds_of(f.range)));
        break;
      case ParamKind::Integer:
        set_param(
            f, s,
            static_cast<double>(ji::read_integer(v, p, f.name, static_cast<long long>(f.range.lo),
                                                 static_cast<long long>(f.range.hi))));
        break;
      case ParamKind::Boolean:
        set_param(f, s, ji::read_bool(v, p) ? 1.0 : 0.0);
        break;
      case ParamKind::Choice:
        set_param(f, s, read_choice(v, p, f));
        break;
    }
  }
}

[[noreturn]] void refuse_value(const std::string& path, const std::string& name, double x,
                               const std::string& why) {
  ji::fail(path, name + " = " + ji::number_text(x) + " is invalid: " + why);
}

// A list of numbers, a single number, or a range {"from","to","step"|"count"}.
std::vector<double> read_axis(const json& v, const std::string& path, const std::string& name,
                              ji::Bounds b) {
  std::vector<double> out;
  if (v.is_number()) {
    out.push_back(ji::read_number(v, path, name, b));
  } else if (v.is_array()) {
    if (v.empty()) ji::fail(path, "empty list: give at least one " + name);
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(ji::read_number(v[i], ji::join(path, i), name, b));
  } else if (v.is_object()) {
    const ji::Object o(v, path, {"from", "to", "step", "count"});
    const double from = ji::read_number(o.required("from"), o.at("from"), name, b);
    const double to = ji::read_number(o.required("to"), o.at("to"), name, b);
    if (to < from) refuse_value(o.at("to"), "to", to, "a range needs to >= from");
    if (o.has("step") == o.has("count"))
      ji::fail(path, "a range needs exactly one of \"step\" and \"count\"");
    constexpr long long kMaxPoints = 100000;
    if (o.has("step")) {
      const double step = ji::read_number(o["step"], o.at("step"), "step", ji::positive());
      const double span = (to - from) / step;
      if (span >= kMaxPoints) ji::fail(o.at("step"), "the range has more than 100000 points");
      out = expand_range(from, to, step);
    } else {
      const auto count = ji::read_integer(o["count"], o.at("count"), "count", 1, kMaxPoints);
      out = expand_range_count(from, to, static_cast<std::size_t>(count));
    }
    for (double x : out)
      if (!b.contains(x)) refuse_value(path, name, x, name + " must be " + b.describe());
  } else {
    ji::fail(path,
             "expected a number, a list of numbers or a range {\"from\", \"to\", "
             "\"step\" or \"count\"}, got " +
                 ji::brief(v));
  }
  // A map of the values seen, not a scan of those before: a list of 10^5 values stays linear.
  std::unordered_map<double, std::size_t> first;
  first.reserve(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto [it, fresh] = first.emplace(out[i], i);
    if (!fresh)
      refuse_value(v.is_array() ? ji::join(path, i) : path, name, out[i],
                   "it appears twice (index " + std::to_string(it->second) + " and " +
                       std::to_string(i) + ")");
  }
  return out;
}

int read_n_value(const json& v, const std::string& path) {
  if (v.is_string()) {
    if (v.get<std::string>() == "auto") return kAutoN;
    ji::fail(path, "expected an integer or \"auto\", got " + ji::brief(v));
  }
  return static_cast<int>(ji::read_integer(v, path, "n", 1, kMaxConstituents));
}

std::vector<int> read_n(const json& v, const std::string& path) {
  std::vector<int> out;
  if (!v.is_array()) {
    out.push_back(read_n_value(v, path));
    return out;
  }
  if (v.empty()) ji::fail(path, "empty list: give at least one n, or \"auto\"");
  for (std::size_t i = 0; i < v.size(); ++i) {
    const int n = read_n_value(v[i], ji::join(path, i));
    for (int m : out)
      if (m == n) ji::fail(ji::join(path, i), "n = " + ji::brief(v[i]) + " appears twice");
    out.push_back(n);
  }
  return out;
}

json n_to_json(int n) { return n == kAutoN ? json("auto") : json(n); }

std::vector<std::uint64_t> read_seeds(const json& v, const std::string& path) {
  std::vector<std::uint64_t> out;
  if (v.is_object()) {
    const ji::Object o(v, path, {"count", "first"});
    const auto count = ji::read_integer(o.required("count"), o.at("count"), "count", 1, 1'000'000);
    const std::uint64_t first =
        o.has("first") ? ji::read_u64(o["first"], o.at("first"), "first") : 1;
    if (first > UINT64_MAX - static_cast<std::uint64_t>(count - 1))
      ji::fail(o.at("first"), "first + count - 1 exceeds 2^64 - 1");
    for (long long i = 0; i < count; ++i) out.push_back(first + static_cast<std::uint64_t>(i));
    return out;
  }
  if (!v.is_array()) {
    out.push_back(ji::read_u64(v, path, "seed"));
    return out;
  }
  if (v.empty()) ji::fail(path, "empty list: give at least one seed");
  std::unordered_set<std::uint64_t> seen;  // not a scan of the seeds before: 10^6 may be listed
  seen.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto s = ji::read_u64(v[i], ji::join(path, i), "seed");
    if (!seen.insert(s).second)
      ji::fail(ji::join(path, i), "seed " + std::to_string(s) + " appears twice");
    out.push_back(s);
  }
  return out;
}

const ji::Bounds kRBounds = ji::open(1, std::numeric_limits<double>::infinity());
const ji::Bounds kLstarBounds = ji::positive();
const ji::Bounds kABounds = ji::closed(1, kMaxConstituents);

// Exactly one of "Lstar" and "A"; returns which, and the JSON value.
bool read_length_key(const ji::Object& o) {
  if (o.has("Lstar") && o.has("A")) ji::fail(o.at("A"), "give either \"Lstar\" or \"A\", not both");
  if (!o.has("Lstar") && !o.has("A")) ji::fail(o.at("Lstar"), "missing: give \"Lstar\" or \"A\"");
  return o.has("Lstar");
}

GridSpec read_grid(const json& v, const std::string& path) {
  const ji::Object o(v, path, {"R", "Lstar", "A", "n", "mu", "seeds"});
  GridSpec g;
  g.path = path;
  g.R = read_axis(o.required("R"), o.at("R"), "R", kRBounds);
  g.by_Lstar = read_length_key(o);
  g.values = g.by_Lstar ? read_axis(o["Lstar"], o.at("Lstar"), "Lstar", kLstarBounds)
                        : read_axis(o["A"], o.at("A"), "A", kABounds);
  g.n = o.has("n") ? read_n(o["n"], o.at("n")) : std::vector<int>{kAutoN};
  if (o.has("mu")) g.mu = read_axis(o["mu"], o.at("mu"), "mu", mu_bounds());
  g.seeds = o.has("seeds") ? read_seeds(o["seeds"], o.at("seeds")) : std::vector<std::uint64_t>{1};
  return g;
}

ExplicitTask read_task(const json& v, const std::string& path) {
  const ji::Object o(v, path, {"R", "Lstar", "A", "n", "seed", "run"});
  ExplicitTask t;
  t.path = path;
  t.R = ji::read_number(o.required("R"), o.at("R"), "R", kRBounds);
  t.by_Lstar = read_length_key(o);
  t.value = t.by_Lstar ? ji::read_number(o["Lstar"], o.at("Lstar"), "Lstar", kLstarBounds)
                       : ji::read_number(o["A"], o.at("A"), "A", kABounds);
  t.n = o.has("n") ? read_n_value(o["n"], o.at("n")) : kAutoN;
  t.seed = o.has("seed") ? ji::read_u64(o["seed"], o.at("seed"), "seed") : 1;
  if (o.has("run")) {
    RunParams probe;
    fields_from_json(probe, o["run"], o.at("run"), run_parameters());  // validates names and ranges
    // As given, but -0 written as 0: the override is part of the canonical form.
    t.run_override = o["run"];
    for (auto& item : t.run_override.items())
      if (item.value().is_number_float())
        item.value() = ji::canonical_zero(item.value().get<double>());
  }
  return t;
}

void check_cross_fields(const SweepSpec& s, const std::string& base) {
  const auto& b = s.bed;
  if (!(b.phi_max > b.phi_initial))
    refuse_value(base + "/bed/phi_max", "phi_max", b.phi_max,
                 "need phi_max > phi_initial = " + ji::number_text(b.phi_initial));
  if (!(b.phi_final <= b.phi_max))
    refuse_value(base + "/bed/phi_final", "phi_final", b.phi_final,
                 "need phi_final <= phi_max = " + ji::number_text(b.phi_max));
  if (s.run.sample_dt_T > s.run.t_end_T)
    refuse_value(base + "/run/sample_dt_T", "sample_dt_T", s.run.sample_dt_T,
                 "need sample_dt_T <= t_end_T = " + ji::number_text(s.run.t_end_T));
  // An explicit task's run: its overrides on top of the sweep's, under the same rule.
  for (const auto& t : s.tasks) {
    if (t.run_override.empty()) continue;
    const RunParams r = apply_run_override(s.run, t);
    if (r.sample_dt_T > r.t_end_T) {
      const bool own = t.run_override.contains("sample_dt_T");
      refuse_value(t.path + "/run/" + (own ? "sample_dt_T" : "t_end_T"),
                   own ? "sample_dt_T" : "t_end_T", own ? r.sample_dt_T : r.t_end_T,
                   "need sample_dt_T = " + ji::number_text(r.sample_dt_T) +
                       " <= t_end_T = " + ji::number_text(r.t_end_T));
    }
  }
  try {  // the check run_task applies, as a backstop: what plan accepts runs
    validate_run_params(s.run);
  } catch (const InputError& e) {
    ji::fail(base + "/run", e.what());
  }
  try {  // the bed builder's own checks (box size against n_bed, ...), as a backstop
    validate_bed_protocol(b);
  } catch (const InputError& e) {
    ji::fail(base + "/bed", e.what());
  }
  try {  // bed-bed contacts (m_eff = m_L / 2) must be underdamped; rod contacts are per task
    const double m_L = s.material.m_L_g();
    contact_timing(0.5 * m_L, s.material);
  } catch (const InputError& e) {
    ji::fail(base + "/material", std::string("bed contacts: ") + e.what());
  }
}

}  // namespace

json material_to_json(const Material& m) { return fields_to_json(m, material_parameters()); }

void canonicalise_zeros(TaskInput& in) {
  in.size_ratio = ji::canonical_zero(in.size_ratio);
  in.A = ji::canonical_zero(in.A);
  zeros_of_fields(in.material, material_parameters());
  zeros_of_fields(in.run, run_parameters());
}

void canonicalise_zeros(BedProtocol& b) { zeros_of_fields(b, bed_parameters()); }
json run_to_json(const RunParams& r) { return fields_to_json(r, run_parameters()); }

RunParams apply_run_override(const RunParams& base, const ExplicitTask& t) {
  RunParams r = base;
  if (!t.run_override.empty())
    fields_from_json(r, t.run_override, t.path + "/run", run_parameters());
  return r;
}
json bed_to_json(const BedProtocol& b) { return fields_to_json(b, bed_parameters()); }

json SweepSpec::to_json() const {
  json j;
  j["rodperc_sweep"] = kSweepFormatVersion;
  j["name"] = name;
  j["description"] = description;
  j["material"] = material_to_json(material);
  j["bed"] = bed_to_json(bed);
  j["run"] = run_to_json(run);
  j["run"]["rods_per_block"] = rods_per_block;
  j["skip_invalid"] = skip_invalid;
  json grid_list = json::array();
  for (const auto& g : grids) {
    json gj;
    gj["R"] = canonical_zeros(g.R);
    gj[g.by_Lstar ? "Lstar" : "A"] = canonical_zeros(g.values);
    if (g.n.size() == 1 && g.n[0] == kAutoN) {
      gj["n"] = "auto";
    } else {
      gj["n"] = json::array();
      for (int n : g.n) gj["n"].push_back(n_to_json(n));
    }
    // Only when given: the canonical form of a sweep without a mu axis stays what it was.
    if (!g.mu.empty()) gj["mu"] = canonical_zeros(g.mu);
    gj["seeds"] = g.seeds;
    grid_list.push_back(gj);
  }
  j["grid"] = grid_list.size() == 1 ? grid_list[0] : grid_list;
  j["tasks"] = json::array();
  for (const auto& t : tasks) {
    json tj = {{"R", ji::canonical_zero(t.R)},
               {t.by_Lstar ? "Lstar" : "A", ji::canonical_zero(t.value)},
               {"n", n_to_json(t.n)},
               {"seed", t.seed}};
    if (!t.run_override.empty()) tj["run"] = t.run_override;
    j["tasks"].push_back(tj);
  }
  return j;
}

SweepSpec SweepSpec::from_json(const json& j, const std::string& source) {
  return from_json_at(j, source, "");
}

SweepSpec SweepSpec::from_json_at(const json& j, const std::string& source,
                                  const std::string& base) {
  try {
    const ji::Object o(j, base,
                       {"rodperc_sweep", "name", "description", "material", "bed", "run", "grid",
                        "tasks", "skip_invalid"});
    SweepSpec s;
    s.source = source;
    if (o.has("rodperc_sweep") &&
        ji::read_integer(o["rodperc_sweep"], o.at("rodperc_sweep"), "rodperc_sweep", 0,
                         LLONG_MAX) != kSweepFormatVersion)
      ji::fail(o.at("rodperc_sweep"), "sweep format " + ji::brief(o["rodperc_sweep"]) +
                                          " is not known to this rodperc (it reads format " +
                                          std::to_string(kSweepFormatVersion) + ")");
    if (o.has("name")) s.name = ji::read_string(o["name"], o.at("name"));
    if (o.has("description"))
      s.description = ji::read_string(o["description"], o.at("description"));
    if (o.has("skip_invalid"))
      s.skip_invalid = ji::read_bool(o["skip_invalid"], o.at("skip_invalid"));
    if (o.has("material"))
      fields_from_json(s.material, o["material"], o.at("material"), material_parameters());
    if (o.has("run")) {
      // rods_per_block is read here, not from the field table: it is dispatch, not a run
      // parameter of the tasks (no task id, no RunParams member).
      json run = o["run"];
      if (run.is_object() && run.contains("rods_per_block")) {
        s.rods_per_block = static_cast<int>(
            ji::read_integer(run["rods_per_block"], ji::join(o.at("run"), "rods_per_block"),
                             "rods_per_block", 0, 100'000'000));
        run.erase("rods_per_block");
      }
      fields_from_json(s.run, run, o.at("run"), run_parameters());
    }
    if (o.has("bed")) {
      if (o["bed"].is_object() && o["bed"].contains("seed"))
        ji::fail(ji::join(o.at("bed"), "seed"),
                 "not allowed: each task's bed is built with the task's own seed (one bed per "
                 "seed); set seeds in \"grid\" or \"tasks\"");
      fields_from_json(s.bed, o["bed"], o.at("bed"), bed_parameters());
    }
    if (o.has("grid")) {
      const json& g = o["grid"];
      if (g.is_array()) {
        for (std::size_t i = 0; i < g.size(); ++i)
          s.grids.push_back(read_grid(g[i], ji::join(o.at("grid"), i)));
      } else {
        s.grids.push_back(read_grid(g, o.at("grid")));
      }
    }
    if (o.has("tasks")) {
      const json& t = o["tasks"];
      if (!t.is_array()) ji::fail(o.at("tasks"), "expected a list of tasks, got " + ji::brief(t));
      for (std::size_t i = 0; i < t.size(); ++i)
        s.tasks.push_back(read_task(t[i], ji::join(o.at("tasks"), i)));
    }
    if (s.grids.empty() && s.tasks.empty())
      ji::fail(o.at("grid"), "missing: the sweep defines no tasks; give \"grid\" and/or \"tasks\"");
    check_cross_fields(s, base);
    return s;
  } catch (const InputError& e) {
    if (source.empty() || source.front() == '<') throw;
    throw InputError(std::string(e.what()) + " (in " + source + ")");
  }
}

SweepSpec SweepSpec::parse(const std::string& text, const std::string& source) {
  return from_json(ji::parse_strict(text, source), source);
}

SweepSpec SweepSpec::from_file(const std::string& path) {
  return parse(ji::read_text_file(path), path);
}

std::vector<std::string> diff_json(const json& a, const json& b, const std::string& path) {
  std::vector<std::string> out;
  if (a == b) return out;
  auto append = [&out](std::vector<std::string> more) {
    out.insert(out.end(), more.begin(), more.end());
  };
  if (a.is_object() && b.is_object()) {
    for (const auto& item : a.items()) {
      const std::string p = ji::join(path, item.key());
      if (!b.contains(item.key()))
        out.push_back(p + ": " + ji::brief(item.value(), 120) + " vs absent");
      else
        append(diff_json(item.value(), b.at(item.key()), p));
    }
    for (const auto& item : b.items())
      if (!a.contains(item.key()))
        out.push_back(ji::join(path, item.key()) + ": absent vs " + ji::brief(item.value(), 120));
  } else if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) append(diff_json(a[i], b[i], ji::join(path, i)));
  } else {
    out.push_back(ji::shown(path) + ": " + ji::brief(a, 120) + " vs " + ji::brief(b, 120));
  }
  return out;
}

std::vector<std::string> diff_specs(const SweepSpec& a, const SweepSpec& b) {
  return diff_json(a.to_json(), b.to_json());
}

namespace {
template <class S>
void add_bounds(std::vector<SweepKeyBounds>& out, const std::string& section,
                const std::vector<Parameter<S>>& fields) {
  for (const auto& f : fields) {
    const ParamKind k = kind_of(f);
    if (k == ParamKind::Boolean || k == ParamKind::Choice) continue;
    out.push_back({"/" + section + "/" + f.name, k == ParamKind::Integer, f.range.lo, f.range.hi,
                   f.range.lo_open, f.range.hi_open});
  }
}
}  // namespace

std::vector<SweepKeyBounds> sweep_key_bounds() {
  std::vector<SweepKeyBounds> out;
  add_bounds(out, "material", material_parameters());
  add_bounds(out, "run", run_parameters());
  add_bounds(out, "bed", bed_parameters());
  return out;
}

namespace {
template <class S>
std::string markdown_table(const std::vector<Parameter<S>>& table) {
  std::string t =
      "| key | default | valid | unit | in the task id | `rodperc run` | meaning |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const auto& p : table) {
    const std::string cli = cli_option(p);
    t += "| `" + std::string(p.name) + "` | " + default_text(p) + " | " + describe_valid(p) +
         " | " + p.unit + " | " +
         (p.id == IdRule::Always ? std::string("yes") : "unless " + default_text(p)) + " | " +
         (cli.empty() ? std::string("") : "`" + cli + "`") + " | " + p.help + " |\n";
  }
  return t;
}
}  // namespace

std::string parameter_table_markdown(const std::string& section) {
  if (section == "material") return markdown_table(material_parameters());
  if (section == "run") return markdown_table(run_parameters());
  if (section == "bed") return markdown_table(bed_parameters());
  throw InputError("parameter table '" + section + "' is not known: use material, run or bed");
}

}  // namespace rodperc
