#include "dem/rod_block.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>

namespace rodperc {

namespace {
// Padding slots: so far away that the capsule clearance^2 overflows to +inf, never below zero
// and never the nearest.
constexpr double kFar_d_L = 1e160;
constexpr double kNeverFree = 1e18;  // free_steps of an empty lane: it never evaluates forces
// Below this many constituents a candidate in reach of the axis usually reaches them all.
constexpr int kMinConstituentsToSkip = 7;
constexpr double kSameImage_d_L = 1e-9;  // images are built as centre + box shifts
}  // namespace

LaneKernel best_lane_kernel() {
  const char* env = std::getenv("RODPERC_SIMD_ISA");
  const std::string cap = env ? env : "avx512";
  __builtin_cpu_init();
  if (cap == "avx512" && __builtin_cpu_supports("avx512f")) return lane_kernel_avx512();
  if ((cap == "avx512" || cap == "avx2") && __builtin_cpu_supports("avx2"))
    return lane_kernel_avx2();
  return lane_kernel_sse2();
}

LawKind law_kind(const DynamicsParams& dyn) {
  const bool hertz = dyn.contact == ContactModel::Hertz;
  if (dyn.friction()) return hertz ? LawKind::HertzFriction : LawKind::HookeFriction;
  return hertz ? LawKind::HertzFrictionless : LawKind::HookeFrictionless;
}

RodBlock::RodBlock(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& dyn,
                   LaneKernel kernel, int groups)
    : grid_(grid),
      kernel_(kernel),
      n_groups_(groups > 0 ? std::min(groups, kMaxGroups)
                           : std::clamp(kRodsInFlight / std::max(kernel.width, 1), 1, kMaxGroups)) {
  const LawKind law = law_kind(dyn);
  step_ = kernel_.step[static_cast<int>(law)];
  start_ = kernel_.start[static_cast<int>(law)];
  friction_ = dyn.friction();
  d_S_ = geom.d_S_d_L;
  LaneParams& p = params_;
  p.dt = dyn.dt_T;
  p.hm = 0.5 * p.dt * (1.0 / geom.M_m_L);
  p.hi = 0.5 * p.dt * (1.0 / geom.I_perp_m_L_d_L2);
  p.half_dt = 0.5 * p.dt;
  p.I_perp = geom.I_perp_m_L_d_L2;
  p.inv_I_perp = 1.0 / geom.I_perp_m_L_d_L2;
  p.I_par = geom.I_par_m_L_d_L2;
  p.inv_I_par = friction_ ? 1.0 / geom.I_par_m_L_d_L2 : 0.0;
  p.half_g_dt = 0.5 * dyn.gravity * p.dt;
  p.gravity_abs = std::fabs(dyn.gravity);
  p.half_axis = geom.half_axis_d_L;
  p.skin = dyn.skin_d_L;
  p.max_overlap = dyn.max_overlap_d_L;
  double max_d = 0;
  for (double d : grid.bed().d) max_d = std::max(max_d, d);
  p.max_reach = 0.5 * (geom.d_S_d_L + max_d);
  p.radius = 0.5 * geom.d_S_d_L;
  p.k_n = dyn.law.k_n;
  p.gamma_n = dyn.law.gamma_n;
  if (dyn.contact == ContactModel::Hertz) {
    // alpha R_eff / (alpha_ref R_ref) = hertz_c alpha (reach - r_S) / reach, R_ref the R_eff of
    // a bed sphere of d_L.
    const double R_ref = p.radius * 0.5 / (p.radius + 0.5);
    p.hertz_c = p.radius / (dyn.alpha_ref_d_L * R_ref);
  }
  p.k_t = dyn.tangential.k_t;
  p.gamma_t = dyn.tangential.gamma_t;
  p.mu = dyn.tangential.mu;
  p.inv_k_t = friction_ ? 1.0 / dyn.tangential.k_t : 0.0;
  p.clip_attractive = dyn.law.clip_attractive;
  p.skip_free_flight = dyn.skip_free_flight;
  p.n = geom.n;
  for (int k = 0; k < geom.n; ++k) p.s_k[k] = geom.offsets_d_L[k];
  // Skipping the constituents out of reach saves instructions in the free-flight plans at any
  // width, and time in the contact search with 1, 2 and 4 lanes; with 8 (AVX-512) it cost time
  // there, where the ranges of more touching lanes are merged (bench/RESULTS.md).
  if (geom.n >= kMinConstituentsToSkip) {
    const double pitch = (p.s_k[p.n - 1] - p.s_k[0]) / (p.n - 1);
    bool uniform = pitch > 0;
    for (int k = 1; k < p.n; ++k)
      uniform = uniform && std::fabs(p.s_k[k] - (p.s_k[0] + k * pitch)) < 1e-9 * pitch;
    p.pitch = uniform ? pitch : 0.0;
    p.inv_pitch = uniform ? 1.0 / pitch : 0.0;
    p.range_in_contact_search = uniform && kernel_.width <= 4;
  }
  p.rebuild = &RodBlock::rebuild;
  cand_.resize(holders());
  views_.reserve(holders());
  for (int h = 0; h < holders(); ++h) {
    cand_[h].x.reserve(64);
    views_.emplace_back(params_, law, geom.M_m_L, dyn.gravity);
  }
  saved_.reserve(4 * static_cast<std::size_t>(geom.n));
  for (int g = 0; g < n_groups_; ++g) {
    Group& G = groups_[g];
    G.lanes = std::make_unique<RodLanes>();  // value-initialised: zeros
    G.params = p;
    G.params.ctx = &G;
    G.block = this;
    G.g = g;
    reserve_slots(g, 32);
    for (int l = 0; l < kMaxLanes; ++l) {
      holder_[g][l] = l < kernel_.width ? g * kernel_.width + l : -1;
      clear(g, l);
    }
  }
}

void RodBlock::reserve_slots(int g, int slots) {
  Group& G = groups_[g];
  if (slots <= G.capacity) return;
  const int cap = std::max(slots, 2 * G.capacity);
  const std::size_t per = static_cast<std::size_t>(cap) * kMaxLanes;
  // Springs: n per slot (friction only).
  const std::size_t per_h = friction_ ? per * static_cast<std::size_t>(params_.n) : 0;
  std::vector<double> buf(5 * per + 4 * per_h + 8);
  double* base = buf.data();
  while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
  RodLanes& L = *G.lanes;
  const std::size_t old_per = static_cast<std::size_t>(G.capacity) * kMaxLanes;
  double* old[5] = {L.cx, L.cy, L.cz, L.reach, L.reach2};
  const double pad[5] = {kFar_d_L, kFar_d_L, kFar_d_L, 0.0, 0.0};
  double* arr[5];
  for (int a = 0; a < 5; ++a) {
    arr[a] = base + a * per;
    std::fill(arr[a], arr[a] + per, pad[a]);
    if (old[a]) std::copy(old[a], old[a] + old_per, arr[a]);
  }
  double* old_h[4] = {L.hx, L.hy, L.hz, L.hstamp};
  double* arr_h[4] = {nullptr, nullptr, nullptr, nullptr};
  for (int a = 0; a < 4 && per_h > 0; ++a) {
    arr_h[a] = base + 5 * per + a * per_h;
    std::fill(arr_h[a], arr_h[a] + per_h, a == 3 ? -1.0 : 0.0);
    if (old_h[a]) std::copy(old_h[a], old_h[a] + old_per * params_.n, arr_h[a]);
  }
  G.slot_buf.swap(buf);
  L.cx = arr[0];
  L.cy = arr[1];
  L.cz = arr[2];
  L.reach = arr[3];
  L.reach2 = arr[4];
  L.hx = arr_h[0];
  L.hy = arr_h[1];
  L.hz = arr_h[2];
  L.hstamp = arr_h[3];
  G.capacity = cap;
}

void RodBlock::update_slots(int g) {
  RodLanes& L = *groups_[g].lanes;
  int slots = 0;
  for (int l = 0; l < kernel_.width; ++l) slots = std::max(slots, static_cast<int>(L.n_cand[l]));
  L.slots = slots;
}

void RodBlock::gather(int g, int lane, bool keep_springs) {
  RodLanes& L = *groups_[g].lanes;
  CandidateList& c = cand_[holder_[g][lane]];
  const int n = params_.n;
  saved_.clear();
  if (friction_ && keep_springs) {
    // The springs of the pairs in contact at the last evaluation (the slots of the new list
    // differ).
    const int old = static_cast<int>(L.n_cand[lane]);
    for (int i = 0; i < old; ++i)
      for (int k = 0; k < n; ++k) {
        const std::size_t h = (static_cast<std::size_t>(i) * n + k) * kMaxLanes + lane;
        if (L.hstamp[h] != L.eval[lane]) continue;
        saved_.push_back({c.sphere[i], k, c.x[i], c.y[i], c.z[i], {L.hx[h], L.hy[h], L.hz[h]}});
      }
  }
  double r[3], u[3];
  for (int a = 0; a < 3; ++a) {
    r[a] = L.r[a][lane];
    u[a] = L.u[a][lane];
  }
  grid_.gather(r, u, params_.half_axis, d_S_, params_.skin, c);
  write_slots(g, lane);
}

void RodBlock::write_slots(int g, int lane) {
  RodLanes& L = *groups_[g].lanes;
  const int old = static_cast<int>(L.n_cand[lane]);
  if (lane >= kernel_.width) {
    L.n_cand[lane] = 0;
    return;
  }
  const CandidateList& c = cand_[holder_[g][lane]];
  const int n = params_.n;
  auto spring = [&](int i, int k) {
    return (static_cast<std::size_t>(i) * n + k) * kMaxLanes + lane;
  };
  const int nc = static_cast<int>(c.size());
  reserve_slots(g, nc);
  for (int i = 0; i < std::max(nc, old); ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * kMaxLanes + lane;
    const bool real = i < nc;
    L.cx[o] = real ? c.x[i] : kFar_d_L;
    L.cy[o] = real ? c.y[i] : kFar_d_L;
    L.cz[o] = real ? c.z[i] : kFar_d_L;
    L.reach[o] = real ? c.reach[i] : 0.0;
    L.reach2[o] = real ? c.reach2[i] : 0.0;
    if (!friction_) continue;
    for (int k = 0; k < n; ++k) {
      const std::size_t h = spring(i, k);
      L.hx[h] = L.hy[h] = L.hz[h] = 0.0;
      L.hstamp[h] = -1.0;
    }
  }
  for (const SavedSpring& sv : saved_) {
    for (int i = 0; i < nc; ++i) {
      if (c.sphere[i] != sv.sphere || std::fabs(c.x[i] - sv.x) > kSameImage_d_L ||
          std::fabs(c.y[i] - sv.y) > kSameImage_d_L || std::fabs(c.z[i] - sv.z) > kSameImage_d_L)
        continue;
      const std::size_t h = spring(i, sv.k);
      L.hx[h] = sv.xi[0];
      L.hy[h] = sv.xi[1];
      L.hz[h] = sv.xi[2];
      L.hstamp[h] = L.eval[lane];
      break;
    }
  }
  saved_.clear();
  L.n_cand[lane] = nc;
  for (int a = 0; a < 3; ++a) {
    L.r0[a][lane] = c.r0[a];
    L.u0[a][lane] = c.u0[a];
  }
  update_slots(g);
}

void RodBlock::rebuild(void* ctx, int lane) {
  auto* G = static_cast<Group*>(ctx);
  G->block->gather(G->g, lane, true);
}

void RodBlock::start(int g, int lane, const RodState& s) {
  RodLanes& L = *groups_[g].lanes;
  reset_lane(g, lane);
  for (int a = 0; a < 3; ++a) {
    L.r[a][lane] = s.r[a];
    L.u[a][lane] = s.u[a];
    L.v[a][lane] = s.v[a];
    L.w[a][lane] = s.w[a];
  }
  L.free_steps[lane] = 0.0;
  L.active[lane] = 1.0;
  gather(g, lane, false);
  start_(L, groups_[g].params, lane);
}

void RodBlock::clear(int g, int lane) {
  reset_lane(g, lane);
  if (lane < kernel_.width) cand_[holder_[g][lane]].clear();
  saved_.clear();
  write_slots(g, lane);
}

void RodBlock::reset_lane(int g, int lane) {
  RodLanes& L = *groups_[g].lanes;
  for (int a = 0; a < 3; ++a) {
    L.r[a][lane] = L.v[a][lane] = L.w[a][lane] = L.F[a][lane] = L.T[a][lane] = 0.0;
    L.Ft[a][lane] = 0.0;
    L.u[a][lane] = L.r0[a][lane] = L.u0[a][lane] = a == 2 ? 1.0 : 0.0;
  }
  for (int q = 0; q < kRotationSlots; ++q) L.rot[q][lane] = 0.0;
  L.rot[kRotC][lane] = 1.0;
  if (friction_) L.rot[kTopC][lane] = 1.0;
  L.sliding[lane] = L.eval[lane] = 0.0;
  L.contacts[lane] = L.max_alpha[lane] = 0.0;
  L.free_steps[lane] = kNeverFree;
  L.plan_wait[lane] = 0.0;
  L.contact_run[lane] = 0.0;
  L.active[lane] = 0.0;
  L.bin_sum[lane] = L.entered[lane] = 0.0;
  L.entry_iter[lane] = 0;
}

const RodView& RodBlock::sync(int g, int lane) {
  const int h = holder_[g][lane];
  views_[h].capture(*groups_[g].lanes, lane, cand_[h]);
  return views_[h];
}

void RodBlock::swap_lanes(int ga, int la, int gb, int lb) {
  // Every per-lane field of RodLanes: a rod carries its whole state (bin_sum, entered and
  // entry_iter are rewritten before each plain run, but travel too).
  using Vec3 = double(RodLanes::*)[3][kMaxLanes];
  using Lane = double(RodLanes::*)[kMaxLanes];
  using Slots = double* RodLanes::*;
  static constexpr Vec3 kVec3[] = {&RodLanes::r,  &RodLanes::u,  &RodLanes::v,
                                   &RodLanes::w,  &RodLanes::F,  &RodLanes::T,
                                   &RodLanes::Ft, &RodLanes::r0, &RodLanes::u0};
  static constexpr Lane kLane[] = {
      &RodLanes::sliding,    &RodLanes::eval,      &RodLanes::contacts,    &RodLanes::max_alpha,
      &RodLanes::free_steps, &RodLanes::plan_wait, &RodLanes::contact_run, &RodLanes::active,
      &RodLanes::bin_sum,    &RodLanes::entered,   &RodLanes::n_cand};
  static constexpr Slots kSlots[] = {&RodLanes::cx, &RodLanes::cy, &RodLanes::cz, &RodLanes::reach,
                                     &RodLanes::reach2};
  static constexpr Slots kSprings[] = {&RodLanes::hx, &RodLanes::hy, &RodLanes::hz,
                                       &RodLanes::hstamp};
  RodLanes& A = *groups_[ga].lanes;
  RodLanes& C = *groups_[gb].lanes;
  const int most = std::max(static_cast<int>(A.n_cand[la]), static_cast<int>(C.n_cand[lb]));
  reserve_slots(ga, most);
  reserve_slots(gb, most);
  for (const Vec3 f : kVec3)
    for (int a = 0; a < 3; ++a) std::swap((A.*f)[a][la], (C.*f)[a][lb]);
  for (const Lane f : kLane) std::swap((A.*f)[la], (C.*f)[lb]);
  for (int q = 0; q < kRotationSlots; ++q) std::swap(A.rot[q][la], C.rot[q][lb]);
  std::swap(A.entry_iter[la], C.entry_iter[lb]);
  for (int i = 0; i < most; ++i) {  // past a lane's own list both hold padding
    const std::size_t oa = static_cast<std::size_t>(i) * kMaxLanes + la;
    const std::size_t oc = static_cast<std::size_t>(i) * kMaxLanes + lb;
    for (const Slots f : kSlots) std::swap((A.*f)[oa], (C.*f)[oc]);
    if (!friction_) continue;
    for (int k = 0; k < params_.n; ++k) {
      const std::size_t ha = (static_cast<std::size_t>(i) * params_.n + k) * kMaxLanes + la;
      const std::size_t hc = (static_cast<std::size_t>(i) * params_.n + k) * kMaxLanes + lb;
      for (const Slots f : kSprings) std::swap((A.*f)[ha], (C.*f)[hc]);
    }
  }
  std::swap(holder_[ga][la], holder_[gb][lb]);
  update_slots(ga);
  update_slots(gb);
}

namespace {
// Lane m of a group can take a resting rod's place: empty, or its rod not resting.
bool takes_a_resting_rod(const RodLanes& H, int m) {
  return H.active[m] == 0.0 || H.contact_run[m] < RodBlock::kRestingEvaluations;
}
}  // namespace

bool RodBlock::room_below(int g) const {
  for (int h = 0; h < g; ++h)
    for (int m = 0; m < kernel_.width; ++m)
      if (takes_a_resting_rod(*groups_[h].lanes, m)) return true;
  return false;
}

void RodBlock::sink_resting(int g) {
  const RodLanes& C = *groups_[g].lanes;
  for (int l = 0; l < kernel_.width; ++l) {
    if (takes_a_resting_rod(C, l)) continue;  // not resting itself
    // The lowest group with a lane not resting (empty or in free flight first).
    for (int h = 0; h < g; ++h) {
      const RodLanes& H = *groups_[h].lanes;
      int best = -1;
      for (int m = 0; m < kernel_.width; ++m)
        if (takes_a_resting_rod(H, m) && (best < 0 || H.contact_run[m] < H.contact_run[best]))
          best = m;
      if (best >= 0) {
        swap_lanes(h, best, g, l);
        break;
      }
    }
  }
}

bool run_rods_block(const BedImageGrid& grid, const DynamicsParams& dyn, const RodRunTask& task,
                    const std::function<RodState(std::int64_t)>& start, const RodProgress& progress,
                    LaneKernel kernel, bool exact_failures) {
  TaskResult& res = *task.res;
  const int n_rods = static_cast<int>(res.rods.size());
  RodBlock block(grid, *task.g, dyn, kernel, exact_failures ? 1 : 0);
  const int W = block.width();
  res.dem_lanes = W > 1 ? W : 0;  // 0: the scalar path
  // Per holder: its rod's bookkeeping (the holder moves between lanes with its rod).
  std::vector<RodRun> runs;
  runs.reserve(block.holders());
  for (int h = 0; h < block.holders(); ++h) runs.emplace_back(task);
  std::vector<bool> busy(block.holders(), false);
  // Percolating samples are summed into the task in rod order: a rod that ends before an
  // earlier one waits here.
  struct Waiting {
    double t_arrest_T;
    std::int64_t rod;
    PercolatingSampler perc;
  };
  std::map<int, Waiting> waiting;
  int next_rod = 0, next_commit = 0;

  auto start_lane = [&](int g, int l) {
    const int h = block.holder(g, l);
    if (next_rod >= n_rods) {
      busy[h] = false;
      block.clear(g, l);
      return;
    }
    const int ir = next_rod++;
    block.start(g, l, start(task.rod_begin + ir));
    runs[h].begin(ir, block.sync(g, l));
    busy[h] = true;
  };
  auto finish_lane = [&](int g, int l) {
    RodRun& run = runs[block.holder(g, l)];
    const double t_arrest = run.finish(block.sync(g, l));
    if (run.index() == next_commit) {
      run.commit(t_arrest);
      ++next_commit;
    } else {
      waiting.emplace(run.index(), Waiting{t_arrest, run.rod(), std::move(run.sampler())});
    }
    for (auto it = waiting.find(next_commit); it != waiting.end(); it = waiting.find(next_commit)) {
      commit_rod(it->second.perc, it->second.t_arrest_T, task, it->second.rod, it->first);
      waiting.erase(it);
      ++next_commit;
    }
    if (progress) progress(next_commit);
  };
  // The task's failure, with rods 0..ir of the range (one group, rods in order: every earlier
  // rod is committed).
  auto fail = [&](const RodRun& run) {
    res.status = "failed";
    res.failure_reason = run.failure_reason();
    res.rods.resize(run.index() + 1);
    return true;
  };

  for (int g = 0; g < block.groups(); ++g)
    for (int l = 0; l < W; ++l) start_lane(g, l);
  // Each group to its next event in turn (rods of different groups need not be in step).
  for (bool any = true; any;) {
    any = false;
    for (int g = 0; g < block.groups(); ++g) {
      RodLanes& L = block.lanes(g);
      std::int64_t k = std::numeric_limits<std::int64_t>::max();
      bool group_busy = false;
      for (int l = 0; l < W; ++l)
        if (busy[block.holder(g, l)]) {
          group_busy = true;
          k = std::min(k, runs[block.holder(g, l)].plain_steps());
        }
      if (!group_busy) continue;
      any = true;
      if (k > 0) {
        for (int l = 0; l < W; ++l) {
          RodRun& run = runs[block.holder(g, l)];
          if (!busy[block.holder(g, l)]) continue;
          L.bin_sum[l] = run.trap_detector().bin_sum();
          L.entered[l] = run.entered() ? 1.0 : 0.0;
          L.entry_iter[l] = 0;
        }
        // A rod settling into a contact leaves for a lower group at once, if one has room.
        const std::int64_t done = block.step(g, k, true, g > 0 && block.room_below(g));
        if (L.failed) {
          if (!exact_failures) return false;
          // The failing step is the last one done: the steps before it were plain.
          const int l = __builtin_ctz(L.failed);
          RodRun& run = runs[block.holder(g, l)];
          run.advance_plain(done - 1, 0);
          run.after_step(block.sync(g, l), false);
          return fail(run);
        }
        for (int l = 0; l < W; ++l) {
          RodRun& run = runs[block.holder(g, l)];
          if (!busy[block.holder(g, l)]) continue;
          run.trap_detector().bin_sum() = L.bin_sum[l];
          run.advance_plain(done, L.entry_iter[l]);
        }
        if (done < k) {
          block.sink_resting(g);
          continue;
        }
      }
      // A step with an event for some lane: every lane's bookkeeping.
      block.step(g, 1, false, false);
      const std::uint32_t failed = L.failed;
      if (failed && !exact_failures) return false;
      for (int l = 0; l < W; ++l) {
        const int h = block.holder(g, l);
        if (!busy[h]) continue;
        runs[h].after_step(block.sync(g, l), !(failed >> l & 1u));
        if (runs[h].failed()) {
          if (!exact_failures) return false;
          return fail(runs[h]);
        }
        if (runs[h].running()) continue;
        finish_lane(g, l);
        start_lane(g, l);
      }
      block.sink_resting(g);  // between kernel calls: every group is between two steps
    }
  }
  return true;
}

}  // namespace rodperc
