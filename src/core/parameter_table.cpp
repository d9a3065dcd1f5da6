#include "core/parameter_table.hpp"

#include <cstdio>
#include <cstdlib>

namespace rodperc {

std::string param_number_text(double x) {
  if (x == 0) return "0";
  if (std::isfinite(x) && std::fabs(x) >= 1e5 && std::fabs(x) < 1e18 && x == std::floor(x)) {
    // 10000000 as 1e7, 2000000000 as 2e9: the bounds read as they are meant.
    int e = 0;
    double m = x;
    while (std::fmod(m, 10.0) == 0) {
      m /= 10.0;
      ++e;
    }
    if (std::fabs(m) < 10) return param_number_text(m) + "e" + std::to_string(e);
  }
  char buf[32];
  if (std::fabs(x) < 1e5 && x == std::floor(x)) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

namespace {
std::string unit_suffix(const char* unit) {
  const std::string u = unit ? unit : "1";
  return u.empty() || u == "1" ? "" : " " + u;
}
}  // namespace

std::string describe_valid(ParamKind kind, const ParamRange& r, const char* lo_is,
                           const char* hi_is) {
  if (kind == ParamKind::Boolean) return "boolean";
  const std::string prefix = kind == ParamKind::Integer ? "integer " : "";
  const bool has_lo = lo_is || std::isfinite(r.lo), has_hi = hi_is || std::isfinite(r.hi);
  const std::string lo = lo_is ? lo_is : param_number_text(r.lo);
  const std::string hi = hi_is ? hi_is : param_number_text(r.hi);
  if (has_lo && has_hi)
    return prefix + (prefix.empty() ? "" : "in ") + (r.lo_open ? "(" : "[") + lo + ", " + hi +
           (r.hi_open ? ")" : "]");
  if (has_lo) return prefix + (r.lo_open ? "> " : ">= ") + lo;
  if (has_hi) return prefix + (r.hi_open ? "< " : "<= ") + hi;
  return prefix.empty() ? "finite" : "integer";
}

std::string need_text(const char* name, const char* unit, const ParamRange& r) {
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  const std::string n = name;
  std::string t;
  if (has_lo && has_hi)
    t = param_number_text(r.lo) + (r.lo_open ? " < " : " <= ") + n + (r.hi_open ? " < " : " <= ") +
        param_number_text(r.hi);
  else if (has_lo)
    t = n + (r.lo_open ? " > " : " >= ") + param_number_text(r.lo);
  else if (has_hi)
    t = n + (r.hi_open ? " < " : " <= ") + param_number_text(r.hi);
  else
    return "a finite " + n;
  return t + unit_suffix(unit);
}

std::string out_of_range_message(const std::string& where, double value, const char* name,
                                 const char* unit, const ParamRange& r) {
  return where + " = " + param_number_text(value) + " is invalid: need " + need_text(name, unit, r);
}

std::string derived_cli_name(const char* name) {
  std::string n = name;
  // The unit suffixes of the names (t_end_T, drop_gap_d_L, k_n_dyn_cm): the option says the
  // quantity, its help the unit.
  for (const char* suffix : {"_d_L", "_T", "_V", "_dyn_cm", "_g_s", "_g_cm3", "_cm_s2", "_cm"}) {
    const std::string s = suffix;
    if (n.size() > s.size() && n.compare(n.size() - s.size(), s.size(), s) == 0) {
      n.erase(n.size() - s.size());
      break;
    }
  }
  for (char& c : n)
    if (c == '_') c = '-';
  return "--" + n;
}

}  // namespace rodperc
