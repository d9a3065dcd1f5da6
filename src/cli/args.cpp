#include "cli/args.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace rodperc::cli {

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

double parse_double(const std::string& what, const std::string& text) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (!text.empty() && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (text.empty() || r.ec == std::errc::invalid_argument || r.ptr != e)
    throw UsageError(what + ": " + quoted(text) + " is not a number");
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(v))
    throw UsageError(what + ": " + quoted(text) + " is not a finite number");
  return v;
}

long long parse_integer(const std::string& what, const std::string& text, long long lo,
                        long long hi) {
  long long v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (!text.empty() && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (text.empty() || r.ec == std::errc::invalid_argument || r.ptr != e) {
    // 1e3 and 100.0 are integers written as floating point: accept them when exact.
    double d = 0;
    const auto rd = std::from_chars(b, e, d);
    if (!text.empty() && rd.ec == std::errc() && rd.ptr == e && std::isfinite(d) &&
        d == std::floor(d) && std::fabs(d) < 9e15) {
      v = static_cast<long long>(d);
    } else {
      throw UsageError(what + ": " + quoted(text) + " is not an integer");
    }
  } else if (r.ec == std::errc::result_out_of_range) {
    throw UsageError(what + ": " + quoted(text) + " is out of range " + std::to_string(lo) + ".." +
                     std::to_string(hi));
  }
  if (v < lo || v > hi)
    throw UsageError(what + " = " + std::to_string(v) + " is out of range: need " +
                     std::to_string(lo) + " <= value <= " + std::to_string(hi));
  return v;
}

Args::Args(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)),
      synopsis_(std::move(synopsis)),
      description_(std::move(description)) {}

Args& Args::option(const std::string& name, const std::string& metavar, const std::string& help,
                   const std::string& default_text) {
  opts_.push_back({name, metavar, help, default_text, false});
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  opts_.push_back({name, "", help, "", true});
  return *this;
}

Args& Args::positional(const std::string& name, const std::string& help, bool required) {
  pos_.push_back({name, help, required});
  return *this;
}

Args& Args::epilog(const std::string& text) {
  epilog_ = text;
  return *this;
}

const Args::Opt* Args::find(const std::string& name) const {
  for (const Opt& o : opts_)
    if (o.name == name) return &o;
  return nullptr;
}

std::string Args::suggestion(const std::string& name) const {
  std::string best;
  std::size_t bd = 4;
  for (const Opt& o : opts_) {
    std::string a = name, b = o.name;
    std::transform(a.begin(), a.end(), a.begin(), ::tolower);
    std::transform(b.begin(), b.end(), b.begin(), ::tolower);
    const std::size_t d = edit_distance(a, b);
    if (d < bd) {
      bd = d;
      best = o.name;
    }
  }
  return best.empty() ? "" : " (did you mean " + best + "?)";
}

void Args::fail(const std::string& message) const {
  throw UsageError(command_ + ": " + message + " (see rodperc " + command_ + " --help)");
}

bool Args::parse(const std::vector<std::string>& argv) {
  std::size_t next_pos = 0;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
  }
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' &&
        !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a, value;
      bool inline_value = false;
      const std::size_t eq = a.find('=');
      if (a.rfind("--", 0) == 0 && eq != std::string::npos) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        inline_value = true;
      }
      const Opt* o = find(name);
      if (!o) fail("unknown option " + name + suggestion(name));
      if (values_.count(name)) fail(name + " given twice");
      if (o->is_flag) {
        if (inline_value) fail(name + " takes no value");
        values_[name].assign(1, '1');  // (not = "1": GCC 12 -Wrestrict false positive)
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= argv.size()) fail(name + " needs a value (" + o->metavar + ")");
        const std::string& nx = argv[i + 1];
        if (nx.rfind("--", 0) == 0 && find(nx.substr(0, nx.find('='))))
          fail(name + " needs a value (" + o->metavar + "), got option " + nx);
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      if (next_pos >= pos_.size()) fail("unexpected argument '" + a + "'");
      values_[pos_[next_pos++].name] = a;
    }
  }
  for (std::size_t k = next_pos; k < pos_.size(); ++k)
    if (pos_[k].required) fail("missing " + pos_[k].name);
  return true;
}

std::string Args::help() const {
  std::ostringstream os;
  os << "usage: " << synopsis_ << "\n\n" << description_ << "\n";
  if (!pos_.empty()) {
    os << "\narguments:\n";
    for (const Pos& p : pos_) os << "  " << p.name << "\n      " << p.help << "\n";
  }
  os << "\noptions:\n";
  for (const Opt& o : opts_) {
    os << "  " << o.name << (o.is_flag ? "" : " " + o.metavar) << "\n      " << o.help;
    if (!o.default_text.empty()) os << " [default: " << o.default_text << "]";
    os << "\n";
  }
  os << "  --help\n      show this help and exit\n";
  if (!epilog_.empty()) os << "\n" << epilog_ << "\n";
  return os.str();
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::string Args::str(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    const Opt* o = find(name);
    fail("missing " + name + (o && !o->metavar.empty() ? " " + o->metavar : ""));
  }
  return it->second;
}

std::string Args::str(const std::string& name, const std::string& def) const {
  auto it = values_.find(name);
  return it == values_.end() ? def : it->second;
}

double Args::parse_number(const std::string& name, const std::string& v) const {
  return parse_double(command_ + ": " + name, v);
}

double Args::number(const std::string& name) const { return parse_number(name, str(name)); }

double Args::number(const std::string& name, double def) const {
  return has(name) ? parse_number(name, str(name)) : def;
}

long long Args::integer(const std::string& name, long long lo, long long hi) const {
  return parse_integer(command_ + ": " + name, str(name), lo, hi);
}

long long Args::integer(const std::string& name, long long def, long long lo, long long hi) const {
  return has(name) ? integer(name, lo, hi) : def;
}

std::uint64_t Args::u64(const std::string& name, std::uint64_t def) const {
  if (!has(name)) return def;
  const std::string v = str(name);
  std::uint64_t x = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size())
    fail(name + ": '" + v + "' is not a non-negative integer (0 to 18446744073709551615)");
  return x;
}

void Args::require_one_of(const std::string& a, const std::string& b) const {
  if (has(a) && has(b)) fail("give " + a + " or " + b + ", not both");
  if (!has(a) && !has(b)) fail("give " + a + " or " + b);
}

void Args::forbid_together(const std::string& a, const std::string& b) const {
  if (has(a) && has(b)) fail(a + " and " + b + " cannot be used together");
}

}  // namespace rodperc::cli
