#pragma once
// Internals of the index tables (campaign_index.cpp): the groups of tasks the tables pool, and
// the filling of one group row, section by section. Not part of the public API.
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "index/campaign_index.hpp"

namespace rodperc::index::detail {

// A loaded task with the keys it was grouped by: R and L* as the task table gave them
// (IndexTask), never recomputed from its geometry (A / R is not the stored, rounded L*).
struct Item {
  int row = 0;
  std::string id;
  const TaskResult* result = nullptr;
  double R = 0, Lstar = 0;
};

struct Group {
  double R = 0, Lstar = 0, A = 0;
  int n = 0;      // -1: several
  double mu = 0;  // every task of a group has this mu
  std::vector<const Item*> tasks;
};

inline std::string num(double x, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

std::string key_of(const Group& g, bool with_n);

// Columns shared by the tasks, groups_n and groups tables (group_columns.cpp).
void add_group_columns(Table& t, bool per_task, bool curves, const IndexParams& p);

// The (value, error) column pairs of a group table: every scalar "<q>_err<units>" column whose
// value "<q><units>" exists (vp_err_ols_V has none: it is not an error of a stated value).
std::vector<std::pair<std::string, std::string>> error_columns(const Table& t);

// Errors across beds: when the group pools two or more bed seeds, each error column becomes
// max(within-bed error, delete-one-bed jackknife error) and the within-bed one moves to
// "<err>_within_bed"; the "errors" column says which (group_rows.cpp).
void apply_bed_errors(Table& t, std::size_t row, const Group& g, const IndexParams& p);

// One row of a group table; the quantities that could not be computed go to `unfitted`
// (group_rows.cpp).
void fill_group_row(Table& t, std::size_t row, const Group& g, bool per_task, bool curves,
                    const IndexParams& p, const std::string& key, std::vector<Unfitted>& unfitted);

// Per (R, mu): L*_c and c over the trapping groups of `groups` (critical_table.cpp).
Table critical_table(const Table& groups, const IndexParams& p, std::vector<Unfitted>& unfitted);

}  // namespace rodperc::index::detail
