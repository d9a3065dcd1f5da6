#pragma once
// A column table: what `rodperc index` computes (src/index), independent of how it is stored.
// It lives in core, below both, so that the store writes a table as one HDF5 group with one
// dataset per column (src/store/index_io.hpp) without depending on the index library; the CSV
// writer below writes the same columns as text. Physics-free, no HDF5.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace rodperc {

struct Column {
  enum class Kind { F64, I64, Str };
  std::string name, units, description;
  Kind kind = Kind::F64;
  std::size_t width = 1;  // values per row: 1 for a scalar column, > 1 for a (rows, width) array
  // Curves share a family name: the columns of one family have the same width and are written
  // to CSV together in long form (one line per row and point), not as width columns.
  std::string family;
  std::vector<double> f;        // Kind::F64, rows * width, row-major
  std::vector<std::int64_t> i;  // Kind::I64
  std::vector<std::string> s;   // Kind::Str (width 1)
};

struct Table {
  std::string name, description;
  std::size_t rows = 0;
  std::vector<Column> columns;
  // Columns that name a row in long-form CSV files (e.g. R, Lstar, n).
  std::vector<std::string> key_columns;

  // Add a column (values appended later, row by row, with the set_* helpers).
  Column& add(const std::string& name, Column::Kind kind, const std::string& units,
              const std::string& description, std::size_t width = 1,
              const std::string& family = "");
  Column* find(const std::string& name);
  const Column* find(const std::string& name) const;
  // Sizes every column for `rows` rows (F64: NaN, I64: 0, Str: "").
  void resize(std::size_t rows);
  void set(const std::string& name, std::size_t row, double v);
  void set_int(const std::string& name, std::size_t row, std::int64_t v);
  void set_str(const std::string& name, std::size_t row, const std::string& v);
  void set_array(const std::string& name, std::size_t row,
                 const std::vector<double>& v);  // padded with NaN
  void set_int_array(const std::string& name, std::size_t row, const std::vector<std::int64_t>& v);
};

// The table's scalar and narrow array columns (width <= 64: name_0 .. name_{w-1}), curves left
// out. NaN is written as "nan", strings are quoted when they hold a comma or a quote.
void write_csv(const Table& t, std::ostream& os);
// The columns of one curve family in long form: key columns, "point", then the family's
// columns; NaN points (padding) are left out.
void write_csv_family(const Table& t, const std::string& family, std::ostream& os);
std::vector<std::string> families(const Table& t);

}  // namespace rodperc
