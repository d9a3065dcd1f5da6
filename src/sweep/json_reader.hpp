#pragma once
// Strict reading of JSON input (sweep files, manifests). Every refusal is an InputError whose
// message starts with the JSON pointer (RFC 6901) of the offending value, so a user can find
// it in the file: "/run/n_rods: expected an integer, got \"100\" (a string)".
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rodperc::json_input {

using nlohmann::json;

std::string join(const std::string& path, const std::string& key);  // escapes ~ and /
std::string join(const std::string& path, std::size_t index);
// "/" for the document root, so that every message starts with a path; control characters
// escaped and the path shortened to its first and last characters when very long (keys may
// be anything a JSON string holds).
std::string shown(const std::string& path);

[[noreturn]] void fail(const std::string& path, const std::string& message);

// Shortest round-trip text of a number for messages: "5", "0.43", "1e-05".
std::string number_text(double x);

// Compact JSON text of a value, shortened for messages: at most max_chars characters and
// kPreviewDepth levels ("[[[...]]]"), built without serialising the whole value.
std::string brief(const json& v, std::size_t max_chars = 80);
inline constexpr int kPreviewDepth = 4;

// Lists and objects nested deeper than this are refused while parsing, before any code that
// recurses (serialising, copying, comparing) sees the value.
inline constexpr int kMaxNesting = 64;

// -0 as 0: the two compare equal and give the same physics, but nlohmann writes "-0.0", so
// every number that reaches a canonical form or a task id goes through this.
inline double canonical_zero(double x) { return x == 0 ? 0.0 : x; }

// A closed or open interval with a human description ("must be > 1", "must be in (0, 1]").
struct Bounds {
  // Infinite: no bound on that side (every value read must be finite anyway).
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool contains(double x) const;
  std::string describe() const;
};
Bounds positive();      // (0, inf)
Bounds non_negative();  // [0, inf)
Bounds closed(double lo, double hi);
Bounds open_closed(double lo, double hi);  // (lo, hi]
Bounds open(double lo, double hi);

// Value readers: type check, then range check ("<path>: <name> = 0.5 is invalid: <name>
// must be > 1"). Integral floats (1e3) count as integers: JSON has one number type.
double read_number(const json& v, const std::string& path, const std::string& name, Bounds b);
long long read_integer(const json& v, const std::string& path, const std::string& name,
                       long long lo, long long hi);
std::uint64_t read_u64(const json& v, const std::string& path, const std::string& name);
bool read_bool(const json& v, const std::string& path);
std::string read_string(const json& v, const std::string& path);

// An object whose keys are all known (checked on construction, with a "did you mean" hint).
class Object {
 public:
  Object(const json& j, std::string path, std::vector<std::string> known);
  const std::string& path() const { return path_; }
  std::string at(const std::string& key) const { return join(path_, key); }
  bool has(const std::string& key) const { return j_.contains(key); }
  const json& operator[](const std::string& key) const { return j_.at(key); }
  // Missing required key: "<path>/<key>: missing (required)".
  const json& required(const std::string& key) const;

 private:
  const json& j_;
  std::string path_;
};

// Parses text as strict JSON (no comments), refusing duplicate keys, which nlohmann would
// otherwise resolve silently to the last one, and nesting deeper than kMaxNesting levels.
// Syntax errors start with `source`.
json parse_strict(const std::string& text, const std::string& source);
// Reads a whole file; InputError when it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace rodperc::json_input
