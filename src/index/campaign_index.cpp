#include "index/campaign_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "index/group_rows.hpp"

namespace rodperc::index {

using namespace detail;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using K = Column::Kind;

std::vector<Group> make_groups(const std::vector<const Item*>& tasks, bool by_n, bool by_task) {
  std::vector<Group> out;
  for (const Item* it : tasks) {
    const TaskResult& r = *it->result;
    const double R = it->R, L = it->Lstar;
    const int n = r.geometry.n;
    // Callers hand one (R, L*, mu) at a time; mu is part of the test all the same.
    const double mu = r.input.run.mu;
    Group* g = nullptr;
    if (!by_task)
      for (Group& c : out)
        if (c.R == R && c.Lstar == L && c.mu == mu && (!by_n || c.n == n)) g = &c;
    if (!g) {
      out.push_back(Group{R, L, r.geometry.A, n, mu, {}});
      g = &out.back();
    }
    if (g->n != n) g->n = -1;
    g->tasks.push_back(it);
  }
  std::stable_sort(out.begin(), out.end(), [](const Group& a, const Group& b) {
    if (a.mu != b.mu) return a.mu < b.mu;
    if (a.R != b.R) return a.R < b.R;
    if (a.Lstar != b.Lstar) return a.Lstar < b.Lstar;
    return a.n < b.n;
  });
  return out;
}

Table group_table(const std::string& name, const std::string& desc, bool per_task, bool curves,
                  const IndexParams& p) {
  Table t;
  t.name = name;
  t.description = desc;
  t.key_columns = per_task ? std::vector<std::string>{"row", "R", "Lstar", "n", "mu", "seed"}
                           : std::vector<std::string>{"R", "Lstar", "n", "mu"};
  add_group_columns(t, per_task, curves, p);
  return t;
}

void append_groups(Table& t, const std::vector<Group>& groups, bool per_task, bool curves,
                   bool with_n, const IndexParams& p, std::vector<Unfitted>& unfitted) {
  for (const Group& g : groups) {
    std::string key = key_of(g, with_n || per_task);
    if (per_task)
      key += " seed=" + std::to_string(g.tasks.front()->result->input.seed) + " (row " +
             std::to_string(g.tasks.front()->row) + ")";
    const std::size_t row = t.rows;
    t.resize(row + 1);
    fill_group_row(t, row, g, per_task, curves, p, key, unfitted);
    if (per_task)
      t.set_str("errors", row, "within-bed only (one bed)");
    else
      apply_bed_errors(t, row, g, p);
  }
}

}  // namespace

std::vector<double> density_over_sin(const std::vector<std::int64_t>& hist, double lo, double hi) {
  std::vector<double> out(hist.size(), kNaN);
  double total = 0;
  for (std::int64_t h : hist) total += static_cast<double>(h);
  if (!(total > 0) || hist.empty()) return out;
  const double deg = M_PI / 180.0, w = (hi - lo) / static_cast<double>(hist.size());
  for (std::size_t k = 0; k < hist.size(); ++k) {
    const double a = lo + w * static_cast<double>(k), b = a + w;
    const double solid = std::cos(a * deg) - std::cos(b * deg);
    out[k] = static_cast<double>(hist[k]) / total / solid;
  }
  return out;
}

const Table* StoreIndex::find(const std::string& name) const {
  for (const Table& t : tables)
    if (t.name == name) return &t;
  return nullptr;
}

StoreIndex build_index(const std::vector<IndexTask>& all, const TaskLoader& load,
                       const IndexParams& p) {
  StoreIndex idx;
  idx.params = p;
  Table ex;
  ex.name = "excluded";
  ex.description = "tasks left out of the index (not finished, failed or corrupt)";
  ex.key_columns = {"row"};
  ex.add("row", K::I64, "1", "row of /tasks");
  ex.add("id", K::Str, "", "task id");
  ex.add("state", K::Str, "", "pending, failed or corrupt");
  ex.add("reason", K::Str, "", "failure or corruption reason");
  auto exclude = [&](const IndexTask& t, const std::string& state) {
    const std::size_t r = ex.rows;
    ex.resize(r + 1);
    ex.set_int("row", r, t.row);
    ex.set_str("id", r, t.id);
    ex.set_str("state", r, state);
    ex.set_str("reason", r, t.detail);
  };
  // (mu, R, L*) super-groups of the done tasks, in order of mu, R, then L*; within one, n then
  // row. mu = 0 first: a frictionless store's tables are those of an index without mu. The keys
  // are compared exactly: they are the task table's own values (L* the rounded key of
  // /tasks/Lstar), so every row of /index joins /tasks on equality, and a tolerance would only
  // merge points the sweep kept apart.
  std::vector<std::vector<const IndexTask*>> supers;
  for (const IndexTask& t : all) {
    if (t.state != "done") {
      exclude(t, t.state);
      continue;
    }
    std::vector<const IndexTask*>* s = nullptr;
    for (auto& c : supers)
      if (c.front()->mu == t.mu && c.front()->R == t.R && c.front()->Lstar == t.Lstar) s = &c;
    if (!s) {
      supers.emplace_back();
      s = &supers.back();
    }
    s->push_back(&t);
  }
  std::sort(supers.begin(), supers.end(), [](const auto& a, const auto& b) {
    if (a.front()->mu != b.front()->mu) return a.front()->mu < b.front()->mu;
    if (a.front()->R != b.front()->R) return a.front()->R < b.front()->R;
    return a.front()->Lstar < b.front()->Lstar;
  });
  Table tasks = group_table("tasks", "per finished task", true, false, p);
  Table gn = group_table("groups_n", "per (R, L*, n, mu), pooled over seeds", false, true, p);
  Table gr =
      group_table("groups", "per (R, L*, mu), pooled over seeds, at the paper's n when present",
                  false, true, p);
  gr.add("n_series", K::I64, "1", "values of n with tasks at this (R, L*, mu) (rows of groups_n)");
  gr.add("vp_n_chi2_dof", K::F64, "1",
         "n-independence of v_p: chi2/dof of the groups_n values about their weighted mean (NaN: "
         "one n)");
  gr.add("lambda_n_chi2_dof", K::F64, "1", "the same for lambda");
  std::vector<Unfitted> task_unfitted,
      gn_unfitted;  // per-task misses are expected (few rods): listed last
  for (auto& s : supers) {
    std::stable_sort(s.begin(), s.end(), [](const IndexTask* a, const IndexTask* b) {
      return a->n != b->n ? a->n < b->n : a->row < b->row;
    });
    std::vector<TaskResult> results;
    results.reserve(s.size());
    std::vector<Item> items;
    for (const IndexTask* t : s) results.push_back(load(*t));
    // The loader must give each task the mu it was grouped by (the store's /tasks/mu).
    for (std::size_t i = 0; i < s.size(); ++i)
      if (results[i].input.run.mu != s[i]->mu)
        throw InputError("index: task " + s[i]->id + " was grouped at mu = " + num(s[i]->mu) +
                         " but its result has mu = " + num(results[i].input.run.mu));
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (results[i].rods.empty()) {
        exclude(*s[i], "done (no rods)");
        continue;
      }
      items.push_back(Item{s[i]->row, s[i]->id, &results[i], s[i]->R, s[i]->Lstar});
    }
    if (items.empty()) continue;
    std::vector<const Item*> ptrs;
    for (const Item& it : items) ptrs.push_back(&it);
    idx.tasks_used += static_cast<int>(items.size());
    append_groups(tasks, make_groups(ptrs, true, true), true, false, true, p, task_unfitted);
    const std::size_t gn0 = gn.rows;
    append_groups(gn, make_groups(ptrs, true, false), false, true, true, p, gn_unfitted);
    // groups: the tasks at the paper's n (its rule, n = "auto") when the (R, L*) has them, else
    // every n; an n series of the same (R, L*) is kept out of it and checked below.
    const int n_auto = auto_constituents(items.front().result->geometry.A);
    std::vector<const Item*> main;
    for (const Item* it : ptrs)
      if (it->result->geometry.n == n_auto) main.push_back(it);
    if (main.empty()) main = ptrs;
    const std::size_t gr0 = gr.rows;
    append_groups(gr, make_groups(main, false, false), false, true, false, p, idx.unfitted);
    // n-independence: chi2/dof of the per-n values about their weighted mean.
    auto consistency = [&](const char* val, const char* err) {
      const Column* v = gn.find(val);
      const Column* e = gn.find(err);
      double sw = 0, swx = 0;
      int k = 0;
      for (std::size_t r = gn0; r < gn.rows; ++r) {
        if (!std::isfinite(v->f[r]) || !(e->f[r] > 0)) continue;
        const double w = 1 / (e->f[r] * e->f[r]);
        sw += w;
        swx += w * v->f[r];
        ++k;
      }
      if (k < 2) return kNaN;
      const double mu = swx / sw;
      double chi2 = 0;
      for (std::size_t r = gn0; r < gn.rows; ++r) {
        if (!std::isfinite(v->f[r]) || !(e->f[r] > 0)) continue;
        chi2 += (v->f[r] - mu) * (v->f[r] - mu) / (e->f[r] * e->f[r]);
      }
      return chi2 / (k - 1);
    };
    gr.set_int("n_series", gr0, static_cast<std::int64_t>(gn.rows - gn0));
    gr.set("vp_n_chi2_dof", gr0, consistency("vp_V", "vp_err_V"));
    gr.set("lambda_n_chi2_dof", gr0, consistency("lambda_d_L", "lambda_err_d_L"));
  }
  idx.tasks_excluded = static_cast<int>(ex.rows);
  Table crit = critical_table(gr, p, idx.unfitted);
  idx.unfitted.insert(idx.unfitted.end(), gn_unfitted.begin(), gn_unfitted.end());
  idx.unfitted.insert(idx.unfitted.end(), task_unfitted.begin(), task_unfitted.end());
  idx.tables.push_back(std::move(tasks));
  idx.tables.push_back(std::move(gn));
  idx.tables.push_back(std::move(gr));
  idx.tables.push_back(std::move(crit));
  idx.tables.push_back(std::move(ex));
  Table un;
  un.name = "unfitted";
  un.description = "every quantity that could not be computed, with the reason (its value is NaN)";
  un.add("table", K::Str, "", "table of the quantity");
  un.add("key", K::Str, "", "row of that table (R, L*, n, seed)");
  un.add("quantity", K::Str, "", "the quantity");
  un.add("reason", K::Str, "", "why it is NaN");
  un.resize(idx.unfitted.size());
  for (std::size_t i = 0; i < idx.unfitted.size(); ++i) {
    un.set_str("table", i, idx.unfitted[i].table);
    un.set_str("key", i, idx.unfitted[i].key);
    un.set_str("quantity", i, idx.unfitted[i].quantity);
    un.set_str("reason", i, idx.unfitted[i].reason);
  }
  idx.tables.push_back(std::move(un));
  return idx;
}

}  // namespace rodperc::index

namespace rodperc::index {

StoreIndex build_index(const std::vector<TaskResult>& results, const IndexParams& p) {
  std::vector<IndexTask> tasks;
  for (std::size_t i = 0; i < results.size(); ++i) {
    IndexTask t;
    t.row = static_cast<int>(i);
    t.id = "task" + std::to_string(i);
    // The keys a store's task table would hold for these inputs.
    t.R = results[i].geometry.size_ratio;
    t.Lstar = Lstar_key(results[i].geometry.A, results[i].geometry.size_ratio);
    t.n = results[i].geometry.n;
    t.mu = results[i].input.run.mu;
    tasks.push_back(t);
  }
  return build_index(
      tasks, [&](const IndexTask& t) { return results[static_cast<std::size_t>(t.row)]; }, p);
}

}  // namespace rodperc::index