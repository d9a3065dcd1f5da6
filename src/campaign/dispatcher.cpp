#include "campaign/dispatcher.hpp"

#include <algorithm>
#include <cstddef>

namespace rodperc::campaign {

Dispatcher::Dispatcher(Plan& p, int ranks, Progress& pr, Outcome& o)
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

bool Dispatcher::dropped(int row) const {
  return finished[static_cast<std::size_t>(row)] || failing[static_cast<std::size_t>(row)];
}

Assignment Dispatcher::next(int worker) {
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

void Dispatcher::report(const Report& rep) {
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

int Dispatcher::unfinished() const {
  int n = 0;
  for (int row : plan.rows) n += finished[static_cast<std::size_t>(row)] ? 0 : 1;
  return n;
}

bool Dispatcher::empty() {
  while (!pending.empty() && dropped(pending.back().row)) pending.pop_back();
  return pending.empty() && urgent.empty();
}

}  // namespace rodperc::campaign
