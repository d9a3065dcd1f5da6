// Every bounded key of the sweep file, from the reader's own parameter table: its bounds are the
// ones docs/sweep_format.md states, the value just inside each end is accepted (and kept as
// given), the value just outside is refused with a message that starts with the key's JSON
// path. A bound moved, widened or dropped fails here even where no shipped sweep comes near it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc {
namespace {

using nlohmann::json;

constexpr double kNoBound = 1e307;  // the table's open ends are at +-1e308

// One end of a documented range: a number, another key (a rule across keys, checked
// elsewhere) or none.
struct DocEnd {
  enum Kind { None, Number, Key } kind = None;
  double value = 0;
  bool open = false;
};
struct DocRange {
  DocEnd lo, hi;
};

DocEnd doc_end(std::string t, bool open) {
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  while (!t.empty() && t.back() == ' ') t.pop_back();
  DocEnd e;
  e.open = open;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (!t.empty() && end == t.c_str() + t.size()) {
    e.kind = DocEnd::Number;
    e.value = v;
  } else {
    e.kind = DocEnd::Key;
  }
  return e;
}

// The "valid" column of the key tables of docs/sweep_format.md: "> 0", ">= 0", "integer >= 0",
// "(0, 0.3]", "integer in [10, 1e8], and ...", "number in (0, 100]: ...", "(phi_initial, 0.74)".
// Rows whose column is "boolean" have no range and are left out.
std::map<std::string, DocRange> documented_ranges() {
  std::ifstream in(std::string(RODPERC_SOURCE_DIR) + "/docs/sweep_format.md");
  EXPECT_TRUE(in.good());
  std::map<std::string, DocRange> out;
  std::string section, line;
  const std::regex heading(R"(^### `(material|bed|run)`)");
  const std::regex interval(R"(^(?:integer |number )?(?:in )?([\[(])([^,\])]+),([^\])]+)([\])]))");
  const std::regex half(R"(^(?:integer |number )?(>=|>) *([-0-9.e+]+))");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      section = std::regex_search(line, m, heading) ? m[1].str() : "";
      continue;
    }
    if (section.empty() || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '|');) cells.push_back(c);
    if (cells.size() < 4) continue;
    std::string valid = cells[3];
    while (!valid.empty() && valid.front() == ' ') valid.erase(valid.begin());
    DocRange r;
    if (std::regex_search(valid, m, interval)) {
      r.lo = doc_end(m[2].str(), m[1].str() == "(");
      r.hi = doc_end(m[3].str(), m[4].str() == ")");
    } else if (std::regex_search(valid, m, half)) {
      r.lo = doc_end(m[2].str(), m[1].str() == ">");
    } else {
      continue;  // boolean
    }
    const std::regex key("`([a-z_A-Z0-9]+)`");
    for (auto it = std::sregex_iterator(cells[1].begin(), cells[1].end(), key);
         it != std::sregex_iterator(); ++it)
      out["/" + section + "/" + (*it)[1].str()] = r;
  }
  return out;
}

const DocRange* documented(const std::string& path) {
  static const std::map<std::string, DocRange> ranges = documented_ranges();
  const auto it = ranges.find(path);
  return it == ranges.end() ? nullptr : &it->second;
}

// Other keys set with a key at one end, where a rule across keys would otherwise refuse the
// document for a reason that is not this bound.
json companions(const std::string& path, bool low_end) {
  if (path == "/bed/n_bed" && low_end)  // 10 spheres give a box side > 2.5 d_L only if loose
    return json::parse(R"({"bed": {"aspect_x": 1, "aspect_y": 1, "aspect_z": 1,
                                   "phi_max": 0.4, "phi_final": 0.35}})");
  if (path == "/run/t_end_T" && low_end)  // sample_dt_T <= t_end_T
    return {{"run", {{"sample_dt_T", std::numeric_limits<double>::denorm_min()}}}};
  return json::object();
}

json sweep_with(const std::string& pointer, const json& v, const json& extra) {
  json j = json::parse(R"({"grid": {"R": [7], "Lstar": [0.43]}})");
  j.merge_patch(extra);
  j[json::json_pointer(pointer)] = v;
  return j;
}

json value(const SweepKeyBounds& k, double x) {
  if (k.integer) return static_cast<long long>(x);
  return x;
}

// Accepted and kept as given; a refusal is allowed only by a rule across keys that names
// another path (the material's damping of a bed contact: "/material: ..."), never by the
// key's own path.
void expect_accepted(const SweepKeyBounds& k, double x, bool low_end) {
  SCOPED_TRACE(k.path + " = " + json(value(k, x)).dump() + " (inside)");
  try {
    const SweepSpec s =
        SweepSpec::from_json(sweep_with(k.path, value(k, x), companions(k.path, low_end)));
    const json back = s.to_json()[json::json_pointer(k.path)];
    EXPECT_EQ(back.get<double>(), x) << "stored as " << back.dump();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.rfind(k.path + ": ", 0), 0u) << "refused: " << m;
  }
}

void expect_refused(const SweepKeyBounds& k, double x) {
  SCOPED_TRACE(k.path + " = " + json(value(k, x)).dump() + " (outside)");
  try {
    SweepSpec::from_json(sweep_with(k.path, value(k, x), json::object()));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(k.path + ": ", 0), 0u) << m;
  }
}

TEST(SweepBounds, EveryBoundIsTheDocumentedOne) {
  // docs/sweep_format.md is the promise; the reader's table must say the same, end by end.
  const auto keys = sweep_key_bounds();
  EXPECT_GE(keys.size(), 35u);
  for (const SweepKeyBounds& k : keys) {
    SCOPED_TRACE(k.path);
    const DocRange* d = documented(k.path);
    ASSERT_NE(d, nullptr) << "a bounded key docs/sweep_format.md does not list";
    if (d->lo.kind == DocEnd::Number) {
      EXPECT_EQ(k.lo, d->lo.value);
      if (!k.integer) EXPECT_EQ(k.lo_open, d->lo.open);
    }
    if (d->hi.kind == DocEnd::Number) {
      EXPECT_EQ(k.hi, d->hi.value);
      if (!k.integer) EXPECT_EQ(k.hi_open, d->hi.open);
    } else if (d->hi.kind == DocEnd::None) {
      EXPECT_GE(k.hi, kNoBound) << "an upper bound the docs do not state";
    }
  }
}

TEST(SweepBounds, JustInsideEachEndIsAcceptedJustOutsideIsRefusedWithItsPath) {
  const double inf = std::numeric_limits<double>::infinity();
  int ends = 0;
  for (const SweepKeyBounds& k : sweep_key_bounds()) {
    const DocRange* d = documented(k.path);
    ASSERT_NE(d, nullptr) << k.path;
    // An end the docs give as another key ("(phi_initial, 0.74)") is that rule's, not this one.
    if (k.lo > -kNoBound && d->lo.kind == DocEnd::Number) {
      ++ends;
      if (k.integer) {
        expect_accepted(k, k.lo, true);
        expect_refused(k, k.lo - 1);
      } else {
        expect_accepted(k, k.lo_open ? std::nextafter(k.lo, inf) : k.lo, true);
        expect_refused(k, k.lo_open ? k.lo : std::nextafter(k.lo, -inf));
      }
    }
    if (k.hi < kNoBound && d->hi.kind == DocEnd::Number) {
      ++ends;
      if (k.integer) {
        expect_accepted(k, k.hi, false);
        expect_refused(k, k.hi + 1);
      } else {
        expect_accepted(k, k.hi_open ? std::nextafter(k.hi, -inf) : k.hi, false);
        expect_refused(k, k.hi_open ? k.hi : std::nextafter(k.hi, inf));
      }
    }
  }
  EXPECT_GE(ends, 50);
}

TEST(SweepBounds, AnInfiniteValueIsRefusedForEveryNumberKey) {
  // JSON text has no infinity, but a document built in memory can hold one.
  for (const SweepKeyBounds& k : sweep_key_bounds())
    if (!k.integer) expect_refused(k, std::numeric_limits<double>::infinity());
}

TEST(SweepBounds, TheGridAxesAndRodsPerBlockAtTheirDocumentedEdges) {
  // Read outside the parameter tables, so listed here from docs/sweep_format.md: R > 1,
  // L* > 0, A in [1, 64], n an integer in [1, 64], mu in [0, 100], rods_per_block an integer
  // in [0, 1e8].
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* base;  // the document, the value at `pointer` set on top
    const char* pointer;
    json v;
    bool accepted;
  };
  const char* by_lstar = R"({"grid": {"R": 7, "Lstar": 0.43}})";
  const char* by_a = R"({"grid": {"R": 7, "A": 2}})";
  const Case cases[] = {
      {by_lstar, "/grid/R", std::nextafter(1.0, inf), true},
      {by_lstar, "/grid/R", 1.0, false},
      {by_lstar, "/grid/Lstar", std::nextafter(0.0, inf), true},
      {by_lstar, "/grid/Lstar", 0.0, false},
      {by_a, "/grid/A", 1.0, true},
      {by_a, "/grid/A", std::nextafter(1.0, 0.0), false},
      {by_a, "/grid/A", 64.0, true},
      {by_a, "/grid/A", std::nextafter(64.0, inf), false},
      {by_lstar, "/grid/n", 1, true},
      {by_lstar, "/grid/n", 0, false},
      {by_lstar, "/grid/n", 64, true},
      {by_lstar, "/grid/n", 65, false},
      {by_lstar, "/grid/mu", 0.0, true},
      {by_lstar, "/grid/mu", std::nextafter(0.0, -inf), false},
      {by_lstar, "/grid/mu", 100.0, true},
      {by_lstar, "/grid/mu", std::nextafter(100.0, inf), false},
      {by_lstar, "/run/rods_per_block", 0, true},
      {by_lstar, "/run/rods_per_block", -1, false},
      {by_lstar, "/run/rods_per_block", 100'000'000, true},
      {by_lstar, "/run/rods_per_block", 100'000'001, false},
  };
  for (const Case& c : cases) {
    json j = json::parse(c.base);
    j[json::json_pointer(c.pointer)] = c.v;
    SCOPED_TRACE(std::string(c.pointer) + " = " + c.v.dump());
    try {
      SweepSpec::from_json(j);
      EXPECT_TRUE(c.accepted) << "accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_FALSE(c.accepted) << "refused: " << m;
      EXPECT_EQ(m.rfind(c.pointer, 0), 0u) << m;
    }
  }
}

}  // namespace
}  // namespace rodperc
