#include "sweep/json_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace rodperc::json_input {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string type_name(const json& v) {
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

[[noreturn]] void wrong_type(const json& v, const std::string& path, const std::string& want) {
  fail(path, "expected " + want + ", got " + brief(v) + " (" + type_name(v) + ")");
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string join(const std::string& path, const std::string& key) {
  std::string k;
  for (char c : key) {
    if (c == '~')
      k += "~0";
    else if (c == '/')
      k += "~1";
    else
      k += c;
  }
  return path + "/" + k;
}

std::string join(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

std::string number_text(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string shown(const std::string& path) {
  if (path.empty()) return "/";
  std::string s;
  for (unsigned char c : path) {
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      s += buf;
    } else {
      s += static_cast<char>(c);
    }
  }
  // A path 64 levels deep with long keys would fill the screen: its ends say where it is.
  constexpr std::size_t kMax = 240;
  if (s.size() > kMax)
    s = s.substr(0, kMax / 2) + "...(" + std::to_string(s.size()) + " characters)..." +
        s.substr(s.size() - kMax / 2);
  return s;
}

void fail(const std::string& path, const std::string& message) {
  throw InputError(shown(path) + ": " + message);
}

namespace {

// Appends a preview of v to out, stopping soon after out holds `limit` characters; recursion
// is bounded by kPreviewDepth whatever the nesting of v.
void preview(std::string& out, const json& v, int depth, std::size_t limit) {
  if (out.size() > limit) return;
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    // Only a prefix is escaped; a cut through a multi-byte character is replaced, not thrown.
    const json head(s.size() > limit ? s.substr(0, limit) : s);
    out += head.dump(-1, ' ', false, json::error_handler_t::replace);
    return;
  }
  if (!v.is_structured()) {
    out += v.dump();
    return;
  }
  const bool arr = v.is_array();
  if (v.empty()) {
    out += arr ? "[]" : "{}";
    return;
  }
  if (depth >= kPreviewDepth) {
    out += arr ? "[...]" : "{...}";
    return;
  }
  out += arr ? '[' : '{';
  bool first = true;
  for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it, first = false) {
    if (!first) out += ',';
    if (!arr) {
      preview(out, json(it.key()), depth + 1, limit);
      out += ':';
    }
    preview(out, *it, depth + 1, limit);
  }
  out += arr ? ']' : '}';
}

}  // namespace

std::string brief(const json& v, std::size_t max_chars) {
  std::string s;
  preview(s, v, 0, max_chars);
  if (s.size() > max_chars) s = s.substr(0, max_chars > 3 ? max_chars - 3 : 0) + "...";
  return s;
}

bool Bounds::contains(double x) const {
  if (!std::isfinite(x)) return false;  // whatever the bounds: inputs are finite doubles
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  return hi_open ? x < hi : x <= hi;
}

std::string Bounds::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
           (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + number_text(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + number_text(hi);
  return "finite";
}

Bounds positive() { return Bounds{0.0, kInf, true, false}; }
Bounds non_negative() { return Bounds{0.0, kInf, false, false}; }
Bounds closed(double lo, double hi) { return Bounds{lo, hi, false, false}; }
Bounds open_closed(double lo, double hi) { return Bounds{lo, hi, true, false}; }
Bounds open(double lo, double hi) { return Bounds{lo, hi, true, true}; }

double read_number(const json& v, const std::string& path, const std::string& name, Bounds b) {
  if (!v.is_number()) wrong_type(v, path, "a number");
  const double x = v.get<double>();
  if (!b.contains(x))
    fail(path, name + " = " + brief(v) + " is invalid: " + name + " must be " +
                   (std::isfinite(x) ? b.describe() : "finite"));
  return canonical_zero(x);
}

long long read_integer(const json& v, const std::string& path, const std::string& name,
                       long long lo, long long hi) {
  long long x = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    x = u > static_cast<std::uint64_t>(LLONG_MAX) ? LLONG_MAX : static_cast<long long>(u);
  } else if (v.is_number_integer()) {
    x = v.get<long long>();
  } else if (v.is_number_float() && std::nearbyint(v.get<double>()) == v.get<double>() &&
             std::fabs(v.get<double>()) < 9007199254740992.0) {
    x = static_cast<long long>(v.get<double>());
  } else {
    wrong_type(v, path, "an integer");
  }
  if (x < lo || x > hi) {
    const std::string range = hi == LLONG_MAX
                                  ? ">= " + std::to_string(lo)
                                  : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    fail(path, name + " = " + brief(v) + " is invalid: " + name + " must be " + range);
  }
  return x;
}

std::uint64_t read_u64(const json& v, const std::string& path, const std::string& name) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer()) {  // written with a minus sign: negative, or -0
    const auto x = v.get<std::int64_t>();
    if (x == 0) return 0;  // -0 is 0
    fail(path, name + " = " + std::to_string(x) + " is invalid: " + name + " must be >= 0");
  }
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (std::nearbyint(x) == x && x >= 0 && x < 9007199254740992.0)  // -0.0 >= 0: it is 0
      return static_cast<std::uint64_t>(x);
    if (std::nearbyint(x) == x && x < 0)
      fail(path, name + " = " + brief(v) + " is invalid: " + name + " must be >= 0");
  }
  wrong_type(v, path, "a non-negative integer");
}

bool read_bool(const json& v, const std::string& path) {
  if (!v.is_boolean()) wrong_type(v, path, "true or false");
  return v.get<bool>();
}

std::string read_string(const json& v, const std::string& path) {
  if (!v.is_string()) wrong_type(v, path, "a string");
  return v.get<std::string>();
}

Object::Object(const json& j, std::string path, std::vector<std::string> known)
    : j_(j), path_(std::move(path)) {
  if (!j_.is_object()) wrong_type(j_, path_, "an object");
  for (const auto& item : j_.items()) {
    if (std::find(known.begin(), known.end(), item.key()) != known.end()) continue;
    std::string hint;
    for (const auto& k : known)
      if (edit_distance(k, item.key()) <= std::max<std::size_t>(2, k.size() / 4))
        hint = " (did you mean \"" + k + "\"?)";
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    fail(join(path_, item.key()), "unknown key" + hint + "; known keys here: " + list);
  }
}

const json& Object::required(const std::string& key) const {
  if (!j_.contains(key)) fail(at(key), "missing (required)");
  return j_.at(key);
}

json parse_strict(const std::string& text, const std::string& source) {
  // The callback sees the parse as events; a stack of open containers gives the path of a
  // duplicate key. Array positions advance when an element (value or container) completes.
  struct Frame {
    explicit Frame(bool array) : is_array(array) {}
    bool is_array;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  auto here = [&stack] {
    std::string p;
    for (const auto& f : stack) p = f.is_array ? join(p, f.index) : join(p, f.key);
    return p;
  };
  auto element_done = [&stack] {
    if (!stack.empty() && stack.back().is_array) ++stack.back().index;
  };
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    switch (ev) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        // Here, before the value exists: everything after the parse (messages, copies,
        // comparisons, nlohmann's dump) recurses, and 10^5 levels overflow the stack.
        if (stack.size() >= static_cast<std::size_t>(kMaxNesting))
          throw InputError(source + ": " + shown(here()) + ": nested deeper than " +
                           std::to_string(kMaxNesting) + " levels of lists and objects (at most " +
                           std::to_string(kMaxNesting) + ")");
        stack.emplace_back(ev == json::parse_event_t::object_start ? false : true);
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        element_done();
        break;
      case json::parse_event_t::key: {
        auto& f = stack.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second)
          fail(here(), "duplicate key " + brief(json(f.key)) + " (JSON keeps only one of them)");
        break;
      }
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    const std::string at = here();
    throw InputError(source + ": not valid JSON" + (at.empty() ? "" : " at " + at) + ": " + what);
  } catch (const json::exception& e) {
    // Out of range numbers (1e400) and the like: the open containers still give the path.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    const std::string at = here();
    throw InputError(source + ": " + (at.empty() ? std::string("/") : at) + ": " + what +
                     " (numbers must be finite doubles, at most about 1.8e308)");
  }
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": is a directory, not a sweep or manifest file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rodperc::json_input
