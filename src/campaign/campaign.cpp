#include "campaign/campaign.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "campaign/agreement.hpp"
#include "campaign/execute_task.hpp"
#include "campaign/polling.hpp"
#include "campaign/progress.hpp"
#include "campaign/protocol.hpp"
#include "campaign/resources.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "store/space.hpp"
#include "store/store.hpp"
#include "store/store_lock.hpp"

namespace rodperc::campaign {

std::atomic<bool> g_stop_requested{false};

namespace {

void on_stop_signal(int) { g_stop_requested.store(true); }

}  // namespace

// Public (campaign.hpp): `rodperc plan` sizes the store from the same layout.
store::StoreLayoutSpec layout_of_tasks(const std::string& kind, const Material& material,
                                       const std::vector<Task>& tasks,
                                       std::vector<store::BedSlot> beds) {
  store::StoreLayoutSpec s;
  s.kind = kind;
  s.material = material;
  s.beds = std::move(beds);
  // Hashed: a sweep of 10^6 seeds has 10^6 beds, and an ordered map of them took seconds.
  std::unordered_map<std::string_view, int> bed_index;
  bed_index.reserve(s.beds.size());
  for (std::size_t b = 0; b < s.beds.size(); ++b)
    bed_index.emplace(s.beds[b].id, static_cast<int>(b));
  s.tasks.reserve(tasks.size());
  for (const Task& t : tasks) {
    const auto it = bed_index.find(t.bed.id);
    if (it == bed_index.end())
      throw InputError("task " + t.id + ": its bed " + t.bed.id + " is not among the store's " +
                       std::to_string(s.beds.size()) + " beds");
    s.tasks.push_back({t.id, t.input, it->second});
  }
  return s;
}

store::StoreLayoutSpec layout_of(const SweepSpec& spec, const TaskTable& table,
                                 const std::string& manifest) {
  std::vector<store::BedSlot> slots;
  const std::vector<BedKey> beds = table.beds();
  slots.reserve(beds.size());
  for (const BedKey& b : beds) {
    store::BedSlot slot;
    slot.id = b.id;
    slot.n_spheres = b.protocol.n_bed;
    slot.origin = "protocol";
    slot.protocol = b.protocol;
    slots.push_back(slot);
  }
  store::StoreLayoutSpec s =
      layout_of_tasks("campaign", spec.material, table.tasks, std::move(slots));
  s.meta["sweep"] = spec.to_json().dump(2);
  if (!manifest.empty()) s.meta["manifest"] = manifest;
  return s;
}

void check_resources(const SweepSpec& spec, const TaskTable& table, const std::string& manifest,
                     const std::string& store_path, int workers_here, bool store_exists,
                     const std::string& who) {
  check_resources(estimate_resources(layout_of(spec, table, manifest)), table.tasks.size(),
                  store_path, workers_here, store_exists, who);
}

void check_resources(const Resources& r, std::size_t n_tasks, const std::string& store_path,
                     int workers_here, bool store_exists, const std::string& who) {
  // The disk first: it does not depend on where the job runs.
  if (!store_exists)
    store::require_space(
        store_path, r.store.total_bytes, r.store.total_bytes,
        who + ": the store " + store_path + " (" + std::to_string(n_tasks) + " tasks)");
  require_memory(
      r.worker_peak_bytes, workers_here, who + ": " + r.largest_task,
      "lower run.n_rods or run.t_end_T, raise run.sample_dt_T, or run fewer ranks per node");
}

namespace {

// Store rows by task id, for one look-up per task instead of StoreInfo::task_row's scan per
// task (quadratic: hours for a store of 10^6 tasks). The keys view info's ids.
std::unordered_map<std::string_view, int> rows_by_id(const store::StoreInfo& info) {
  std::unordered_map<std::string_view, int> rows;
  rows.reserve(info.tasks.size());
  for (std::size_t i = 0; i < info.tasks.size(); ++i)
    rows.emplace(info.tasks[i].id, static_cast<int>(i));
  return rows;
}

// The store at `path` must hold this sweep (as created from it) and every task of `table`.
void check_existing_store(const std::string& path, const SweepSpec& spec, const TaskTable& table,
                          const Options& opt) {
  std::unique_ptr<store::StoreReader> r;
  try {
    r = std::make_unique<store::StoreReader>(path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("store " + path + " cannot be opened (" + e.what() +
                     "); it is not a rodperc store or it is damaged: move it away to start afresh");
  }
  if (r->info().kind != "campaign")
    throw InputError("store " + path + " is a '" + r->info().kind +
                     "' store (rodperc run), not a campaign store: choose another --store");
  const std::string stored = r->meta("sweep");
  if (stored.empty()) throw InputError("store " + path + " records no sweep definition");
  nlohmann::json a, b = spec.to_json();
  try {
    a = nlohmann::json::parse(stored);
  } catch (const std::exception&) {
    throw InputError("store " + path + ": its recorded sweep definition is unreadable");
  }
  std::vector<std::string> diffs;
  for (const std::string& d : diff_json(a, b))
    if (d.rfind("/description", 0) != 0 && d.rfind("/name", 0) != 0 &&
        d.rfind("/run/rods_per_block", 0) != 0)  // dispatch only: may change on resume
      diffs.push_back(d);
  if (!diffs.empty()) {
    std::ostringstream os;
    os << "store " << path << " holds another sweep (store vs file): ";
    for (std::size_t i = 0; i < diffs.size() && i < 6; ++i) os << (i ? "; " : "") << diffs[i];
    if (diffs.size() > 6) os << "; ... (" << diffs.size() << " differences)";
    os << ". Use another --store, or the sweep file the store was made from";
    throw InputError(os.str());
  }
  const auto rows = rows_by_id(r->info());
  for (const Task& t : table.tasks)
    if (rows.find(t.id) == rows.end())
      throw InputError(
          "store " + path + " has no task " + t.id + " (R = " + std::to_string(t.input.size_ratio) +
          ", L* = " + std::to_string(t.Lstar) + "): it was made by another sweep or code version");
  if (r->info().code_version != kCodeVersion && !opt.allow_code_version_change)
    throw InputError(
        "store " + path + " was written by rodperc " + r->info().code_version + ", this is " +
        kCodeVersion +
        ": mixing versions breaks reproducibility (pass --allow-version-change to resume anyway)");
}

// One unit of work (protocol.hpp): a whole task, a block of its rods, or its combine.
struct WorkUnit {
  int row = 0;
  Unit unit = Unit::Whole;
  int rod_begin = 0, rod_end = 0;
  std::int64_t cost = 0;  // estimated rod-steps
};

struct Plan {
  std::vector<WorkUnit> units;     // to run, in dispatch order (largest first)
  std::vector<int> rows;           // tasks to finish (store rows), in dispatch order
  std::vector<std::int64_t> cost;  // by store row
  std::vector<int> bed_of_row;
  std::vector<char> bed_written;   // by bed index
  std::vector<int> blocks_of_row;  // blocks still to store, by row (0: whole or combine)
  int total = 0, done = 0, failed = 0;
  int split_tasks = 0, rods_done_before = 0;  // tasks in blocks; rods found stored
  std::int64_t total_cost = 0, done_cost = 0;
};

// Rods per block of a task: the sweep's run.rods_per_block when set; otherwise automatic:
// only when the workers outnumber the tasks to run, as many blocks as give every worker about
// kAutoBlocksPerWorker of them, none below kMinAutoRodsPerBlock rods (docs/sweep_format.md).
// 0: the task is not split. Dispatch only: the stored results do not depend on it.
constexpr int kAutoBlocksPerWorker = 3;
constexpr int kMinAutoRodsPerBlock = 4;
int rods_per_block_of(int n_rods, int explicit_rpb, int workers, int tasks_to_run) {
  if (explicit_rpb > 0) return explicit_rpb < n_rods ? explicit_rpb : 0;
  if (workers <= tasks_to_run || tasks_to_run == 0) return 0;
  const int blocks = (kAutoBlocksPerWorker * workers + tasks_to_run - 1) / tasks_to_run;
  const int rpb = std::max(kMinAutoRodsPerBlock, (n_rods + blocks - 1) / blocks);
  return rpb < n_rods ? rpb : 0;
}

Plan make_plan(store::StoreWriter& w, const TaskTable& table, const Options& opt, int workers,
               int rods_per_block) {
  Plan p;
  const auto& info = w.info();
  p.cost.assign(info.tasks.size(), 0);
  p.bed_of_row.assign(info.tasks.size(), 0);
  p.blocks_of_row.assign(info.tasks.size(), 0);
  for (std::size_t i = 0; i < info.tasks.size(); ++i) p.bed_of_row[i] = info.tasks[i].bed_index;
  for (std::size_t b = 0; b < info.beds.size(); ++b)
    p.bed_written.push_back(w.verify_bed(static_cast<int>(b)).state == store::TaskState::Done);
  std::vector<std::vector<char>> rods_done;
  const auto rows = rows_by_id(info);
  for (int pos : table.dispatch_order()) {
    const Task& t = table.tasks[static_cast<std::size_t>(pos)];
    const auto found = rows.find(t.id);
    if (found == rows.end())
      throw RuntimeFailure("store " + info.path + " has no row for task " + t.id);
    const int row = found->second;
    p.cost[static_cast<std::size_t>(row)] = t.est_rod_steps;
    ++p.total;
    p.total_cost += t.est_rod_steps;
    const store::TaskStatus st = w.verify_task(row);
    if (st.state == store::TaskState::Done) {
      ++p.done;
      p.done_cost += t.est_rod_steps;
    } else if (st.state == store::TaskState::Failed && !opt.retry_failed) {
      ++p.failed;
      p.done_cost += t.est_rod_steps;
    } else {
      p.rows.push_back(row);
      // A failed task reruns from scratch; any other keeps the rods it has stored.
      rods_done.push_back(st.state == store::TaskState::Failed
                              ? std::vector<char>(static_cast<std::size_t>(t.input.run.n_rods), 0)
                              : w.verify_rods(row));
    }
  }
  const int to_run = static_cast<int>(p.rows.size());
  for (std::size_t k = 0; k < p.rows.size(); ++k) {
    const int row = p.rows[k];
    const std::vector<char>& ok = rods_done[k];
    const int n = static_cast<int>(ok.size());
    const std::int64_t cost = p.cost[static_cast<std::size_t>(row)];
    const auto stored = static_cast<int>(std::count(ok.begin(), ok.end(), 1));
    p.rods_done_before += stored;
    int rpb = rods_per_block_of(n, rods_per_block, workers, to_run);
    if (stored == n) {  // every block stored, the task not yet combined
      p.units.push_back({row, Unit::Combine, 0, n, 0});
      continue;
    }
    if (rpb == 0 && stored == 0) {
      p.units.push_back({row, Unit::Whole, 0, n, cost});
      continue;
    }
    if (rpb == 0) rpb = n;  // some rods stored: the rest in blocks, then the combine
    ++p.split_tasks;
    // Blocks on the grid of rpb rods, each cut to its rods not yet stored.
    for (int b0 = 0; b0 < n; b0 += rpb) {
      const int b1 = std::min(n, b0 + rpb);
      for (int i = b0; i < b1;) {
        if (ok[static_cast<std::size_t>(i)]) {
          ++i;
          continue;
        }
        int j = i;
        while (j < b1 && !ok[static_cast<std::size_t>(j)]) ++j;
        p.units.push_back({row, Unit::Block, i, j, cost * (j - i) / std::max(n, 1)});
        ++p.blocks_of_row[static_cast<std::size_t>(row)];
        i = j;
      }
    }
  }
  // Largest first at unit granularity (stable: equal costs keep the table's order).
  std::stable_sort(p.units.begin(), p.units.end(),
                   [](const WorkUnit& a, const WorkUnit& b) { return a.cost > b.cost; });
  return p;
}

// The worker's side of one unit: bed (built once per worker), run, write.
class TaskRunner {
 public:
  TaskRunner(store::StoreWriter& w, const TaskTable& table, int rank) : w_(w), rank_(rank) {
    for (const Task& t : table.tasks) by_id_[t.id] = &t;
  }
  // Returns the report for the master.
  Report run(const Assignment& a) {
    const int row = static_cast<int>(a.row);
    const store::TaskLayout& lay = w_.info().tasks[static_cast<std::size_t>(row)];
    const Task& task = *by_id_.at(lay.id);
    Report rep;
    rep.row = row;
    rep.unit = a.unit;
    rep.rod_begin = a.rod_begin;
    Execution ex;
    if (static_cast<Unit>(a.unit) == Unit::Combine) {
      ex = combine_task(w_, row, rank_, 1e-6 * static_cast<double>(a.wall_us),
                        static_cast<std::int32_t>(a.dem_lanes));
    } else {
      const Bed& bed = bed_for(lay.bed_index, task);
      if (a.write_bed) w_.write_bed(lay.bed_index, bed, compute_bed_stats(bed));
      if (static_cast<Unit>(a.unit) == Unit::Block)
        ex = execute_block(w_, row, bed, task.input, static_cast<int>(a.rod_begin),
                           static_cast<int>(a.rod_end), rank_);
      else
        ex = execute_task(w_, row, bed, task.input, rank_);
    }
    rep.kind = static_cast<std::int64_t>(ex.done ? ReportKind::Done : ReportKind::Failed);
    if (ex.done) rep.trapped = ex.result.trapped_count();
    rep.rods = static_cast<std::int64_t>(ex.result.rods.size());
    rep.wall_us = std::llround(1e6 * ex.result.wall_s);
    rep.dem_lanes = ex.result.dem_lanes;
    return rep;
  }
  const std::set<int>& beds_held() const { return held_; }

 private:
  const Bed& bed_for(int index, const Task& task) {
    auto it = beds_.find(index);
    if (it != beds_.end()) return it->second;
    Bed bed = build_bed(task.bed.protocol, task.input.material);
    const std::string& want = w_.info().beds[static_cast<std::size_t>(index)].id;
    if (bed.id != want)
      throw RuntimeFailure("bed built for " + want + " has id " + bed.id +
                           " (code version mismatch?)");
    held_.insert(index);
    return beds_.emplace(index, std::move(bed)).first->second;
  }

  store::StoreWriter& w_;
  int rank_;
  std::map<std::string, const Task*> by_id_;
  std::map<int, Bed> beds_;
  std::set<int> held_;
};

// ---- master ----

struct Dispatcher {
  Plan& plan;
  Progress& progress;
  Outcome& out;
  // Units still to hand out, stored smallest first so that the head of the queue (the largest)
  // is at the back: taking it, or a unit a few places behind it, is O(1) instead of moving the
  // whole queue (16 us per assignment at 10^5 pending rows; bench/master_ceiling.sh).
  std::vector<WorkUnit> pending;
  // Handed out first: combines of tasks whose blocks are all stored, and the whole run of a
  // task one of whose blocks failed (once none of its blocks is in flight).
  std::vector<WorkUnit> urgent;
  std::vector<std::set<int>> beds_of_worker;
  std::vector<char> bed_claimed;
  std::vector<int> blocks_left;  // by row
  std::vector<char> started, finished;
  // 1: a block failed, the task runs whole once in_flight is 0; 2: that whole run is queued.
  std::vector<char> failing;
  std::vector<int> in_flight;                         // blocks handed out and not reported, by row
  std::vector<std::int64_t> trapped;                  // by row, summed over its blocks
  std::vector<std::int64_t> wall_us;                  // by row, summed over its blocks
  std::vector<std::int64_t> dem_lanes;                // by row, the most over its blocks
  std::vector<std::int64_t> units_of_worker;          // assignments per worker (not kStop)
  std::int64_t blocks = 0, combined = 0, wholes = 0;  // units handed out, by kind

  Dispatcher(Plan& p, int ranks, Progress& pr, Outcome& o)
      : plan(p),
        progress(pr),
        out(o),
        pending(),
        beds_of_worker(static_cast<std::size_t>(ranks)),
        bed_claimed(p.bed_written),
        blocks_left(p.blocks_of_row),
        started(p.cost.size(), 0),
        finished(p.cost.size(), 0),
        failing(p.cost.size(), 0),
        in_flight(p.cost.size(), 0),
        trapped(p.cost.size(), 0),
        wall_us(p.cost.size(), 0),
        dem_lanes(p.cost.size(), 0),
        units_of_worker(static_cast<std::size_t>(ranks), 0) {
    // Combines left by an interrupted run go first, like those that become ready.
    for (auto it = p.units.rbegin(); it != p.units.rend(); ++it)
      (it->unit == Unit::Combine ? urgent : pending).push_back(*it);
  }
  bool dropped(int row) const {
    return finished[static_cast<std::size_t>(row)] || failing[static_cast<std::size_t>(row)];
  }

  // Urgent units first (combines are cheap and finish tasks); then largest-first, but a unit
  // whose bed the worker already holds is preferred when it costs at least half as much as the
  // head of the queue (a bed costs seconds to build). The blocks still pending of a task one
  // of whose blocks failed are dropped.
  Assignment next(int worker) {
    Assignment a;
    WorkUnit u;
    auto& held = beds_of_worker[static_cast<std::size_t>(worker)];
    if (!urgent.empty()) {
      u = urgent.back();
      urgent.pop_back();
    } else {
      while (!pending.empty() && dropped(pending.back().row)) pending.pop_back();
      if (pending.empty()) return a;
      const std::size_t n = pending.size();
      std::size_t pick = n - 1;  // the head
      const std::int64_t head = pending[n - 1].cost;
      for (std::size_t k = 0; k < n; ++k) {  // k places behind the head
        const WorkUnit& c = pending[n - 1 - k];
        if (2 * c.cost < head) break;
        if (held.count(plan.bed_of_row[static_cast<std::size_t>(c.row)]) && !dropped(c.row)) {
          pick = n - 1 - k;
          break;
        }
      }
      u = pending[pick];
      pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(pick));
    }
    if (u.unit != Unit::Combine) {  // a combine needs no bed
      const int bed = plan.bed_of_row[static_cast<std::size_t>(u.row)];
      held.insert(bed);
      if (!bed_claimed[static_cast<std::size_t>(bed)]) {
        bed_claimed[static_cast<std::size_t>(bed)] = 1;
        a.write_bed = 1;
      }
    }
    if (u.unit == Unit::Block) ++in_flight[static_cast<std::size_t>(u.row)];
    a.row = u.row;
    a.unit = static_cast<std::int64_t>(u.unit);
    a.rod_begin = u.rod_begin;
    a.rod_end = u.rod_end;
    if (u.unit == Unit::Combine) {
      a.wall_us = wall_us[static_cast<std::size_t>(u.row)];
      a.dem_lanes = dem_lanes[static_cast<std::size_t>(u.row)];
    }
    ++units_of_worker[static_cast<std::size_t>(worker)];
    (u.unit == Unit::Block ? blocks : u.unit == Unit::Combine ? combined : wholes)++;
    if (!started[static_cast<std::size_t>(u.row)]) {
      started[static_cast<std::size_t>(u.row)] = 1;
      progress.started();
    }
    return a;
  }

  // A unit's report: a task finishes with its whole run or its combine; its last block queues
  // the combine. A failed block stores nothing: once no other block of its task is in flight
  // (none may write after the failure is recorded), the task runs whole, which records the
  // failure exactly as the unsplit run does.
  void report(const Report& rep) {
    const auto row = static_cast<std::size_t>(rep.row);
    const bool failed = static_cast<ReportKind>(rep.kind) == ReportKind::Failed;
    if (finished[row]) return;
    if (static_cast<Unit>(rep.unit) == Unit::Block) {
      --in_flight[row];
      if (failed) failing[row] = 1;
      if (failing[row]) {
        if (failing[row] == 1 && in_flight[row] == 0) {
          urgent.push_back({static_cast<int>(rep.row), Unit::Whole, 0, 0, plan.cost[row]});
          failing[row] = 2;  // the whole run is queued
        }
        return;
      }
      trapped[row] += rep.trapped;
      wall_us[row] += rep.wall_us;
      dem_lanes[row] = std::max(dem_lanes[row], rep.dem_lanes);
      if (--blocks_left[row] == 0)
        urgent.push_back({static_cast<int>(rep.row), Unit::Combine, 0, 0, 0});
      return;
    }
    finished[row] = 1;
    progress.finished(failed, plan.cost[row], rep.trapped);
    (failed ? out.failed : out.done)++;
    ++out.ran;
  }

  int unfinished() const {
    int n = 0;
    for (int row : plan.rows) n += finished[static_cast<std::size_t>(row)] ? 0 : 1;
    return n;
  }
  bool empty() {
    while (!pending.empty() && dropped(pending.back().row)) pending.pop_back();
    return pending.empty() && urgent.empty();
  }
};

double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// What the master's dispatch cost (bench/master_ceiling.sh reads it): assignments handed out,
// the loop's wall time and the master process's CPU time in it (Open MPI's threads included).
// The second half of the assignments is timed apart: by then every worker holds its bed, so
// that rate is the steady one. Then the units by kind and how many workers got any.
struct DispatchStats {
  std::int64_t assignments = 0, messages = 0;
  double wall_s = 0, cpu_s = 0;
  std::int64_t half_assignments = 0;
  double half_wall_s = 0, half_cpu_s = 0;
  std::int64_t wholes = 0, blocks = 0, combines = 0;
  int workers = 0, busy_workers = 0;
  std::int64_t min_units = 0, max_units = 0;
};

void master_loop(MPI_Comm comm, int size, Plan& plan, Progress& progress, Outcome& out,
                 DispatchStats& ds) {
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  Dispatcher d(plan, size, progress, out);
  const std::int64_t half = static_cast<std::int64_t>(plan.units.size() / 2);
  auto wh = w0;
  double ch = c0;
  int active = size - 1;
  bool store_failed = false;  // a worker could not write: stop as on a stop signal
  while (active > 0) {
    Report rep;
    MPI_Request req;
    MPI_Status st;
    MPI_Irecv(&rep, kReportInts, MPI_INT64_T, MPI_ANY_SOURCE, kTagReport, comm, &req);
    wait_sleeping(&req, &st, [&] { progress.tick(); });
    const int worker = st.MPI_SOURCE;
    const auto kind = static_cast<ReportKind>(rep.kind);
    if (kind == ReportKind::StoreFailed) {
      store_failed = true;
    } else if (kind != ReportKind::Ready) {
      d.report(rep);
    }
    Assignment a = g_stop_requested.load() || store_failed ? Assignment{} : d.next(worker);
    if (a.row == kStop) {
      --active;
    } else {
      if (++ds.assignments == half) {
        wh = std::chrono::steady_clock::now();
        ch = process_cpu_s();
      }
    }
    MPI_Send(&a, kAssignInts, MPI_INT64_T, worker, kTagAssign, comm);
    ds.messages += 2;
    progress.tick();
  }
  out.pending = d.unfinished();
  ds.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  ds.cpu_s = process_cpu_s() - c0;
  if (half > 0 && ds.assignments >= half) {
    ds.half_assignments = ds.assignments - half;
    ds.half_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wh).count();
    ds.half_cpu_s = process_cpu_s() - ch;
  }
  ds.wholes = d.wholes;
  ds.blocks = d.blocks;
  ds.combines = d.combined;
  ds.workers = size - 1;
  ds.min_units = ds.max_units = d.units_of_worker.size() > 1 ? d.units_of_worker[1] : 0;
  for (std::size_t k = 1; k < d.units_of_worker.size(); ++k) {
    ds.busy_workers += d.units_of_worker[k] > 0 ? 1 : 0;
    ds.min_units = std::min(ds.min_units, d.units_of_worker[k]);
    ds.max_units = std::max(ds.max_units, d.units_of_worker[k]);
  }
}

// Returns the store failure that ended this worker's part ("" if none).
std::string worker_loop(MPI_Comm comm, TaskRunner& runner) {
  Report rep;  // Ready
  std::string failure;
  for (;;) {
    MPI_Send(&rep, kReportInts, MPI_INT64_T, 0, kTagReport, comm);
    Assignment a;
    MPI_Request req;
    MPI_Irecv(&a, kAssignInts, MPI_INT64_T, 0, kTagAssign, comm, &req);
    wait_sleeping(&req, MPI_STATUS_IGNORE);
    if (a.row == kStop) return failure;
    try {
      rep = runner.run(a);
    } catch (const std::exception& e) {
      // The store (or the bed) could not be written: tell the master, which sends kStop.
      failure = e.what();
      rep = Report{};
      rep.kind = static_cast<std::int64_t>(ReportKind::StoreFailed);
      rep.row = a.row;
    }
  }
}

std::string serial_loop(TaskRunner& runner, Plan& plan, Progress& progress, Outcome& out) {
  Dispatcher d(plan, 1, progress, out);
  std::string failure;
  while (!d.empty() && !g_stop_requested.load()) {
    const Assignment a = d.next(0);
    try {
      d.report(runner.run(a));
    } catch (const std::exception& e) {
      failure = e.what();
      break;
    }
    progress.tick();
  }
  out.pending = d.unfinished();
  return failure;
}

}  // namespace

void install_stop_handlers() {
  // mpirun (Open MPI 4.1) forwards SIGUSR1 and SIGUSR2 to every rank; SIGTERM to mpirun is
  // not forwarded but turned into a kill of the job (docs/campaigns.md, "Stopping a sweep"). srun
  // and scancel deliver SIGTERM to every rank, where it is a clean stop like SIGUSR1.
  std::signal(SIGUSR1, on_stop_signal);
  std::signal(SIGUSR2, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

Outcome run_campaign(const SweepSpec& spec, const TaskTable& table, const Options& opt,
                     MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const std::string& path = opt.store_path;
  int exists = 0;
  int local_ranks = 1;  // ranks on rank 0's node share its memory
  {
    MPI_Comm node;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &local_ranks);
    MPI_Comm_free(&node);
  }
  // Rank 0 holds the store's lock until the store is closed (released on return or when the
  // process dies).
  store::StoreLock lock;
  on_root_agreed(comm, [&] {
    if (table.tasks.empty()) throw InputError("the sweep has no tasks");
    // More workers than tasks is fine (tasks are split into blocks of rods), more than rods
    // is not: a worker would never get any.
    std::int64_t rods = 0;
    for (const Task& t : table.tasks) rods += t.input.run.n_rods;
    if (size > 1 && size - 1 > rods)
      throw InputError(std::to_string(size) + " ranks for " + std::to_string(rods) +
                       " rods: use at most " + std::to_string(rods + 1) +
                       " ranks (one master + at most one worker per rod)");
    exists = std::filesystem::exists(path) ? 1 : 0;
    if (!exists && opt.must_exist) throw InputError("--resume " + path + ": no such store");
    if (std::filesystem::is_directory(path))
      throw InputError("--store " + path + " is a directory");
    if (!exists) {
      const auto parent = std::filesystem::absolute(path).parent_path();
      if (!std::filesystem::is_directory(parent))
        throw InputError("--store " + path + ": directory " + parent.string() + " does not exist");
    }
    lock = store::StoreLock::acquire(path, "sweep");
    // The lock is ours: the store may have appeared or gone since the first look.
    exists = std::filesystem::exists(path) ? 1 : 0;
    if (exists) {
      check_existing_store(path, spec, table, opt);
    }
    check_resources(spec, table, opt.manifest_text, path,
                    size > 1 ? std::max(local_ranks - 1, 1) : 1, exists != 0);
  });
  MPI_Bcast(&exists, 1, MPI_INT, 0, comm);

  std::unique_ptr<store::StoreWriter> w;
  if (!exists) {
    // Created under a temporary name and renamed once complete, so the store at `path` always
    // has its whole layout: a kill during creation leaves only the temporary file. Its blocks
    // are reserved before the rename: a store at `path` never runs out of disk.
    const std::string tmp = path + ".creating";
    std::string err;
    try {
      store::StoreWriter c =
          store::StoreWriter::create(tmp, layout_of(spec, table, opt.manifest_text), comm);
      c.close();
    } catch (const std::exception& e) {
      err = e.what();
    }
    agree_on_failure(comm, err);
    on_root_agreed(comm, [&] {
      try {
        store::reserve_file(tmp, std::filesystem::file_size(tmp), "store " + path);
      } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
      }
      std::filesystem::rename(tmp, path);
      lock.attach(path);  // the new store's inode: a hard link to it meets this lock too
    });
    MPI_Barrier(comm);
  }
  {
    std::string err;
    try {
      w = std::make_unique<store::StoreWriter>(store::StoreWriter::open(path, comm));
    } catch (const std::exception& e) {
      err = e.what();
    }
    agree_on_failure(comm, err);
  }

  Plan plan;
  Outcome out;
  std::unique_ptr<Progress> progress;
  {
    // Rank 0 verifies every row; a read error there must reach every rank (not an abort).
    std::string err;
    if (rank == 0) {
      try {
        plan = make_plan(*w, table, opt, size > 1 ? size - 1 : 1, spec.rods_per_block);
      } catch (const std::exception& e) {
        err = std::string("store ") + path + ": " + e.what();
      }
    }
    agree_on_failure(comm, err);
  }
  if (rank == 0) {
    out.total = plan.total;
    out.done = plan.done;
    out.failed = plan.failed;
    progress =
        std::make_unique<Progress>(plan.total, plan.total_cost, plan.done + plan.failed,
                                   plan.done_cost, opt.quiet ? 1e300 : opt.progress_interval_s,
                                   opt.progress_tty && !opt.quiet);  // --quiet: no progress lines
    if (!opt.quiet)
      std::fprintf(stderr, "rodperc sweep: %s: %d tasks, %d done, %d failed, %zu to run on %d %s\n",
                   path.c_str(), plan.total, plan.done, plan.failed, plan.rows.size(),
                   size > 1 ? size - 1 : 1, size > 1 ? "workers" : "rank");
    if (!opt.quiet && plan.split_tasks > 0)
      std::fprintf(stderr,
                   "rodperc sweep: %d tasks in blocks of rods (%zu units; %d rods stored before)\n",
                   plan.split_tasks, plan.units.size(), plan.rods_done_before);
  }
  TaskRunner runner(*w, table, rank);
  std::string failure;  // this rank's store failure
  DispatchStats ds;
  if (size == 1) {
    failure = serial_loop(runner, plan, *progress, out);
  } else if (rank == 0) {
    master_loop(comm, size, plan, *progress, out, ds);
  } else {
    failure = worker_loop(comm, runner);
  }
  barrier_sleeping(comm);  // workers done early wait here without spinning
  try {
    w->close();
  } catch (const std::exception& e) {
    if (failure.empty()) failure = e.what();
  }
  w.reset();
  if (rank == 0 && !opt.quiet) {
    progress->final_line();
    if (size > 1 && ds.assignments > 0)
      std::fprintf(
          stderr,
          "rodperc sweep: master: %lld assignments, %lld messages in %.3f s (%.3g assignments/s, "
          "as fast as the workers finish them), %.3f s CPU (%.3g us per assignment, the "
          "polling of an idle master included)\n",
          static_cast<long long>(ds.assignments), static_cast<long long>(ds.messages), ds.wall_s,
          static_cast<double>(ds.assignments) / ds.wall_s, ds.cpu_s,
          ds.cpu_s / static_cast<double>(ds.assignments) * 1e6);
    if (size > 1 && ds.assignments > 0)
      std::fprintf(stderr,
                   "rodperc sweep: master: units %lld whole, %lld blocks, %lld combines; workers "
                   "busy %d of %d (units per worker %lld to %lld)\n",
                   static_cast<long long>(ds.wholes), static_cast<long long>(ds.blocks),
                   static_cast<long long>(ds.combines), ds.busy_workers, ds.workers,
                   static_cast<long long>(ds.min_units), static_cast<long long>(ds.max_units));
    if (ds.half_assignments > 0)
      std::fprintf(
          stderr,
          "rodperc sweep: master, second half: %lld assignments in %.3f s (%.3g assignments/s), "
          "%.3f s CPU (%.3g us per assignment)\n",
          static_cast<long long>(ds.half_assignments), ds.half_wall_s,
          static_cast<double>(ds.half_assignments) / ds.half_wall_s, ds.half_cpu_s,
          ds.half_cpu_s / static_cast<double>(ds.half_assignments) * 1e6);
  }
  agree_on_failure(
      comm, failure.empty()
                ? failure
                : "store " + path + ": " + failure +
                      "; the sweep stopped (finished tasks are kept: fix the cause, then resume)");
  std::int64_t o[5] = {out.total, out.done, out.failed, out.pending, out.ran};
  MPI_Bcast(o, 5, MPI_INT64_T, 0, comm);
  return {static_cast<int>(o[0]), static_cast<int>(o[1]), static_cast<int>(o[2]),
          static_cast<int>(o[3]), static_cast<int>(o[4])};
}

}  // namespace rodperc::campaign
