#include "core/table.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace rodperc {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

std::string quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c == '\n' ? ' ' : c;
  }
  return o + "\"";
}

constexpr std::size_t kWideLimit = 64;

bool in_main_csv(const Column& c) { return c.family.empty() && c.width <= kWideLimit; }

std::string cell(const Column& c, std::size_t row, std::size_t k) {
  const std::size_t at = row * c.width + k;
  switch (c.kind) {
    case Column::Kind::F64:
      return fmt(c.f[at]);
    case Column::Kind::I64:
      return std::to_string(c.i[at]);
    case Column::Kind::Str:
      return quote(c.s[at]);
  }
  return "";
}
}  // namespace

Column& Table::add(const std::string& col, Column::Kind kind, const std::string& units,
                   const std::string& desc, std::size_t width, const std::string& family) {
  if (find(col)) throw std::logic_error("index table " + name + ": column " + col + " added twice");
  Column c;
  c.name = col;
  c.kind = kind;
  c.units = units;
  c.description = desc;
  c.width = width == 0 ? 1 : width;
  c.family = family;
  columns.push_back(std::move(c));
  if (rows) {
    const std::size_t r = rows;
    rows = 0;
    resize(r);
  }
  return columns.back();
}

Column* Table::find(const std::string& n) {
  for (Column& c : columns)
    if (c.name == n) return &c;
  return nullptr;
}
const Column* Table::find(const std::string& n) const {
  for (const Column& c : columns)
    if (c.name == n) return &c;
  return nullptr;
}

void Table::resize(std::size_t r) {
  rows = r;
  for (Column& c : columns) {
    switch (c.kind) {
      case Column::Kind::F64:
        c.f.resize(r * c.width, kNaN);
        break;
      case Column::Kind::I64:
        c.i.resize(r * c.width, 0);
        break;
      case Column::Kind::Str:
        c.s.resize(r * c.width);
        break;
    }
  }
}

static Column& need(Table& t, const std::string& n, Column::Kind k) {
  Column* c = t.find(n);
  if (!c || c->kind != k)
    throw std::logic_error("index table " + t.name + ": no column " + n + " of that type");
  return *c;
}

void Table::set(const std::string& n, std::size_t row, double v) {
  need(*this, n, Column::Kind::F64).f.at(row) = v;
}
void Table::set_int(const std::string& n, std::size_t row, std::int64_t v) {
  need(*this, n, Column::Kind::I64).i.at(row) = v;
}
void Table::set_str(const std::string& n, std::size_t row, const std::string& v) {
  need(*this, n, Column::Kind::Str).s.at(row) = v;
}
void Table::set_array(const std::string& n, std::size_t row, const std::vector<double>& v) {
  Column& c = need(*this, n, Column::Kind::F64);
  for (std::size_t k = 0; k < c.width; ++k) c.f.at(row * c.width + k) = k < v.size() ? v[k] : kNaN;
}
void Table::set_int_array(const std::string& n, std::size_t row,
                          const std::vector<std::int64_t>& v) {
  Column& c = need(*this, n, Column::Kind::I64);
  for (std::size_t k = 0; k < c.width; ++k) c.i.at(row * c.width + k) = k < v.size() ? v[k] : 0;
}

void write_csv(const Table& t, std::ostream& os) {
  bool first = true;
  for (const Column& c : t.columns) {
    if (!in_main_csv(c)) continue;
    for (std::size_t k = 0; k < c.width; ++k) {
      os << (first ? "" : ",") << (c.width == 1 ? c.name : c.name + "_" + std::to_string(k));
      first = false;
    }
  }
  os << "\n";
  for (std::size_t r = 0; r < t.rows; ++r) {
    first = true;
    for (const Column& c : t.columns) {
      if (!in_main_csv(c)) continue;
      for (std::size_t k = 0; k < c.width; ++k) {
        os << (first ? "" : ",") << cell(c, r, k);
        first = false;
      }
    }
    os << "\n";
  }
}

std::vector<std::string> families(const Table& t) {
  std::vector<std::string> out;
  for (const Column& c : t.columns) {
    if (c.family.empty()) continue;
    bool seen = false;
    for (const auto& f : out) seen = seen || f == c.family;
    if (!seen) out.push_back(c.family);
  }
  return out;
}

void write_csv_family(const Table& t, const std::string& family, std::ostream& os) {
  std::vector<const Column*> keys, cols;
  for (const std::string& k : t.key_columns)
    if (const Column* c = t.find(k)) keys.push_back(c);
  for (const Column& c : t.columns)
    if (c.family == family) cols.push_back(&c);
  bool first = true;
  for (const Column* c : keys) {
    os << (first ? "" : ",") << c->name;
    first = false;
  }
  os << (first ? "" : ",") << "point";
  for (const Column* c : cols) os << "," << c->name;
  os << "\n";
  if (cols.empty()) return;
  const std::size_t w = cols.front()->width;
  for (std::size_t r = 0; r < t.rows; ++r) {
    for (std::size_t k = 0; k < w; ++k) {
      bool pad = true;
      for (const Column* c : cols) {
        if (c->kind == Column::Kind::F64 && !std::isnan(c->f[r * c->width + k])) pad = false;
      }
      if (pad) continue;
      first = true;
      for (const Column* c : keys) {
        os << (first ? "" : ",") << cell(*c, r, 0);
        first = false;
      }
      os << (first ? "" : ",") << k;
      for (const Column* c : cols) os << "," << (k < c->width ? cell(*c, r, k) : "");
      os << "\n";
    }
  }
}

}  // namespace rodperc
