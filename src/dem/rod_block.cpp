#include "dem/rod_block.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>

namespace rodperc {

namespace {
// Padding slots: so far away that the capsule clearance^2 overflows to +inf, never below zero
// and never the nearest.
constexpr double kFar_d_L = 1e160;
constexpr double kNeverFree = 1e18;  // free_steps of an empty lane: it never evaluates forces
// Below this many constituents a candidate in reach of the axis usually reaches them all.
constexpr int kMinConstituentsToSkip = 7;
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

RodBlock::RodBlock(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& dyn,
                   LaneKernel kernel)
    : kernel_(kernel),
      n_groups_(std::clamp(kRodsInFlight / std::max(kernel.width, 1), 1, kMaxGroups)) {
  integ_.reserve(holders());
  for (int h = 0; h < holders(); ++h) integ_.emplace_back(grid, geom, dyn);
  // The constants exactly as RodIntegrator computes them in its steps.
  const RodIntegrator& ri = integ_[0];
  LaneParams p;
  p.dt = ri.p_.dt_T;
  p.hm = 0.5 * p.dt * ri.inv_M_;
  p.hi = 0.5 * p.dt * ri.inv_I_;
  p.half_g_dt = ri.half_g_dt_;
  p.gravity_abs = std::fabs(ri.p_.gravity);
  p.half_axis = ri.half_axis_;
  p.skin = ri.p_.skin_d_L;
  p.max_overlap = ri.p_.max_overlap_d_L;
  double max_d = 0;
  for (double d : grid.bed().d) max_d = std::max(max_d, d);
  p.max_reach = 0.5 * (ri.d_S_ + max_d);
  p.k_n = ri.p_.law.k_n;
  p.gamma_n = ri.p_.law.gamma_n;
  p.clip_attractive = ri.p_.law.clip_attractive;
  p.skip_free_flight = ri.p_.skip_free_flight;
  p.n = ri.n_;
  for (int k = 0; k < ri.n_; ++k) p.s_k[k] = ri.s_k_[k];
  // Measured (bench/RESULTS.md, n = 11): skipping the constituents out of reach saves
  // instructions in the free-flight plans (scalar, lane by lane) at any width, and time in the
  // contact search with 2 and 4 lanes; with 8 (AVX-512) it cost time there, where the ranges of
  // more touching lanes are merged (measured before the range was a vector square root with a
  // 1e-6 d_L margin; not measured since, no AVX-512 machine at hand).
  if (ri.n_ >= kMinConstituentsToSkip) {
    const double pitch = (p.s_k[p.n - 1] - p.s_k[0]) / (p.n - 1);
    bool uniform = pitch > 0;
    for (int k = 1; k < p.n; ++k)
      uniform = uniform && std::fabs(p.s_k[k] - (p.s_k[0] + k * pitch)) < 1e-9 * pitch;
    p.pitch = uniform ? pitch : 0.0;
    p.inv_pitch = uniform ? 1.0 / pitch : 0.0;
    p.range_in_contact_search = uniform && kernel_.width <= 4;
  }
  p.rebuild = &RodBlock::rebuild;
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
  std::vector<double> buf(5 * per + 8);
  double* base = buf.data();
  while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
  RodLanes& L = *G.lanes;
  double* old[5] = {L.cx, L.cy, L.cz, L.reach, L.reach2};
  const double pad[5] = {kFar_d_L, kFar_d_L, kFar_d_L, 0.0, 0.0};
  for (int a = 0; a < 5; ++a) {
    double* dst = base + a * per;
    std::fill(dst, dst + per, pad[a]);
    if (old[a]) std::copy(old[a], old[a] + static_cast<std::size_t>(G.capacity) * kMaxLanes, dst);
  }
  G.slot_buf.swap(buf);
  L.cx = base;
  L.cy = base + per;
  L.cz = base + 2 * per;
  L.reach = base + 3 * per;
  L.reach2 = base + 4 * per;
  G.capacity = cap;
}

void RodBlock::update_slots(int g) {
  RodLanes& L = *groups_[g].lanes;
  int slots = 0;
  for (int l = 0; l < kernel_.width; ++l) slots = std::max(slots, static_cast<int>(L.n_cand[l]));
  L.slots = slots;
}

void RodBlock::copy_candidates(int g, int lane) {
  RodLanes& L = *groups_[g].lanes;
  const int old = static_cast<int>(L.n_cand[lane]);
  if (lane >= kernel_.width) {
    L.n_cand[lane] = 0;
    return;
  }
  const CandidateList& c = integrator(g, lane).cand_;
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
  }
  L.n_cand[lane] = nc;
  for (int a = 0; a < 3; ++a) {
    L.r0[a][lane] = c.r0[a];
    L.u0[a][lane] = c.u0[a];
  }
  update_slots(g);
}

void RodBlock::rebuild(void* ctx, int lane) {
  auto* G = static_cast<Group*>(ctx);
  RodBlock* b = G->block;
  RodIntegrator& ri = b->integrator(G->g, lane);
  const RodLanes& L = *G->lanes;
  for (int a = 0; a < 3; ++a) {
    ri.s_.r[a] = L.r[a][lane];
    ri.s_.u[a] = L.u[a][lane];
  }
  ri.grid_.gather(ri.s_.r, ri.s_.u, ri.half_axis_, ri.d_S_, ri.p_.skin_d_L, ri.cand_);
  b->copy_candidates(G->g, lane);
}

void RodBlock::load(int g, int lane) {
  const RodIntegrator& ri = integrator(g, lane);
  RodLanes& L = *groups_[g].lanes;
  for (int a = 0; a < 3; ++a) {
    L.r[a][lane] = ri.s_.r[a];
    L.u[a][lane] = ri.s_.u[a];
    L.v[a][lane] = ri.s_.v[a];
    L.w[a][lane] = ri.s_.w[a];
    L.F[a][lane] = ri.F_[a];
    L.T[a][lane] = ri.T_[a];
  }
  L.rot_w2[lane] = ri.rot_w2_;
  L.rot_c[lane] = ri.rot_c_;
  L.rot_s[lane] = ri.rot_s_;
  L.contacts[lane] = ri.contacts_;
  L.max_alpha[lane] = ri.max_alpha_;
  L.free_steps[lane] = static_cast<double>(ri.free_steps_);
  L.plan_wait[lane] = 0.0;
  L.contact_run[lane] = 0.0;
  L.active[lane] = 1.0;
  copy_candidates(g, lane);
}

void RodBlock::clear(int g, int lane) {
  RodLanes& L = *groups_[g].lanes;
  for (int a = 0; a < 3; ++a) {
    L.r[a][lane] = L.v[a][lane] = L.w[a][lane] = L.F[a][lane] = L.T[a][lane] = 0.0;
    L.u[a][lane] = L.r0[a][lane] = L.u0[a][lane] = a == 2 ? 1.0 : 0.0;
  }
  L.rot_w2[lane] = 0.0;
  L.rot_c[lane] = 1.0;
  L.rot_s[lane] = 0.0;
  L.contacts[lane] = L.max_alpha[lane] = 0.0;
  L.free_steps[lane] = kNeverFree;
  L.plan_wait[lane] = 0.0;
  L.contact_run[lane] = 0.0;
  L.active[lane] = 0.0;
  L.bin_sum[lane] = L.entered[lane] = 0.0;
  if (lane < kernel_.width) integrator(g, lane).cand_.clear();
  copy_candidates(g, lane);
}

void RodBlock::sync(int g, int lane) {
  RodIntegrator& ri = integrator(g, lane);
  const RodLanes& L = *groups_[g].lanes;
  for (int a = 0; a < 3; ++a) {
    ri.s_.r[a] = L.r[a][lane];
    ri.s_.u[a] = L.u[a][lane];
    ri.s_.v[a] = L.v[a][lane];
    ri.s_.w[a] = L.w[a][lane];
  }
  ri.contacts_ = static_cast<int>(L.contacts[lane]);
  ri.max_alpha_ = L.max_alpha[lane];
}

void RodBlock::swap_lanes(int ga, int la, int gb, int lb) {
  // Every per-lane field of RodLanes: a rod carries its whole state (bin_sum, entered and
  // entry_iter are rewritten before each plain run, but travel too).
  using Vec3 = double(RodLanes::*)[3][kMaxLanes];
  using Lane = double(RodLanes::*)[kMaxLanes];
  using Slots = double* RodLanes::*;
  static constexpr Vec3 kVec3[] = {&RodLanes::r, &RodLanes::u, &RodLanes::v,  &RodLanes::w,
                                   &RodLanes::F, &RodLanes::T, &RodLanes::r0, &RodLanes::u0};
  static constexpr Lane kLane[] = {
      &RodLanes::rot_w2,    &RodLanes::rot_c,      &RodLanes::rot_s,     &RodLanes::contacts,
      &RodLanes::max_alpha, &RodLanes::free_steps, &RodLanes::plan_wait, &RodLanes::contact_run,
      &RodLanes::active,    &RodLanes::bin_sum,    &RodLanes::entered,   &RodLanes::n_cand};
  static constexpr Slots kSlots[] = {&RodLanes::cx, &RodLanes::cy, &RodLanes::cz, &RodLanes::reach,
                                     &RodLanes::reach2};
  RodLanes& A = *groups_[ga].lanes;
  RodLanes& C = *groups_[gb].lanes;
  const int most = std::max(static_cast<int>(A.n_cand[la]), static_cast<int>(C.n_cand[lb]));
  reserve_slots(ga, most);
  reserve_slots(gb, most);
  for (const Vec3 f : kVec3)
    for (int a = 0; a < 3; ++a) std::swap((A.*f)[a][la], (C.*f)[a][lb]);
  for (const Lane f : kLane) std::swap((A.*f)[la], (C.*f)[lb]);
  std::swap(A.entry_iter[la], C.entry_iter[lb]);
  for (int i = 0; i < most; ++i) {  // past a lane's own list both hold padding
    const std::size_t oa = static_cast<std::size_t>(i) * kMaxLanes + la;
    const std::size_t oc = static_cast<std::size_t>(i) * kMaxLanes + lb;
    for (const Slots f : kSlots) std::swap((A.*f)[oa], (C.*f)[oc]);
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
                    const std::function<RodState(std::int64_t)>& start,
                    const RodProgress& progress) {
  TaskResult& res = *task.res;
  const int n_rods = static_cast<int>(res.rods.size());
  RodBlock block(grid, *task.g, dyn, best_lane_kernel());
  const int W = block.width();
  res.dem_lanes = W;
  // Per holder: its rod's bookkeeping (the holder moves between lanes with its rod).
  std::vector<RodRun> runs;
  runs.reserve(block.holders());
  for (int h = 0; h < block.holders(); ++h) runs.emplace_back(task);
  std::vector<bool> busy(block.holders(), false);
  // Percolating samples are summed into the task in rod order, as the scalar path does: a rod
  // that ends before an earlier one waits here.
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
    RodIntegrator& ri = block.integrator(g, l);
    ri.reset(start(task.rod_begin + ir));
    runs[h].begin(ir, ri);
    block.load(g, l);
    busy[h] = true;
  };
  auto finish_lane = [&](int g, int l) {
    RodRun& run = runs[block.holder(g, l)];
    const double t_arrest = run.finish(block.integrator(g, l));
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
        if (L.failed) return false;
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
      // A step with an event for some lane: every lane's bookkeeping as in the scalar loop.
      block.step(g, 1, false, false);
      if (L.failed) return false;
      for (int l = 0; l < W; ++l) {
        const int h = block.holder(g, l);
        if (!busy[h]) continue;
        block.sync(g, l);
        runs[h].after_step(block.integrator(g, l), true);
        if (runs[h].failed()) return false;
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
