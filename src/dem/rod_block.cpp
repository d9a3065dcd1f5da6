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
    : kernel_(kernel), lanes_(std::make_unique<RodLanes>()) {  // value-initialised: zeros
  lanes_integ_.reserve(kernel_.width);
  for (int l = 0; l < kernel_.width; ++l) lanes_integ_.emplace_back(grid, geom, dyn);
  // The constants exactly as RodIntegrator computes them in its steps.
  const RodIntegrator& ri = lanes_integ_[0];
  LaneParams& p = params_;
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
  p.ctx = this;
  reserve_slots(32);
  for (int l = 0; l < kMaxLanes; ++l) clear(l);
}

void RodBlock::reserve_slots(int slots) {
  if (slots <= capacity_) return;
  const int cap = std::max(slots, 2 * capacity_);
  const std::size_t per = static_cast<std::size_t>(cap) * kMaxLanes;
  std::vector<double> buf(5 * per + 8);
  double* base = buf.data();
  while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
  RodLanes& L = *lanes_;
  double* old[5] = {L.cx, L.cy, L.cz, L.reach, L.reach2};
  const double pad[5] = {kFar_d_L, kFar_d_L, kFar_d_L, 0.0, 0.0};
  for (int a = 0; a < 5; ++a) {
    double* dst = base + a * per;
    std::fill(dst, dst + per, pad[a]);
    if (old[a]) std::copy(old[a], old[a] + static_cast<std::size_t>(capacity_) * kMaxLanes, dst);
  }
  slot_buf_.swap(buf);
  L.cx = base;
  L.cy = base + per;
  L.cz = base + 2 * per;
  L.reach = base + 3 * per;
  L.reach2 = base + 4 * per;
  capacity_ = cap;
}

void RodBlock::copy_candidates(int lane) {
  const CandidateList& c = lanes_integ_[lane].cand_;
  const int nc = static_cast<int>(c.size());
  reserve_slots(nc);
  RodLanes& L = *lanes_;
  const int old = static_cast<int>(L.n_cand[lane]);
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
  int slots = 0;
  for (int l = 0; l < kernel_.width; ++l) slots = std::max(slots, static_cast<int>(L.n_cand[l]));
  L.slots = slots;
}

void RodBlock::rebuild(void* ctx, int lane) {
  auto* b = static_cast<RodBlock*>(ctx);
  RodIntegrator& ri = b->lanes_integ_[lane];
  const RodLanes& L = *b->lanes_;
  for (int a = 0; a < 3; ++a) {
    ri.s_.r[a] = L.r[a][lane];
    ri.s_.u[a] = L.u[a][lane];
  }
  ri.grid_.gather(ri.s_.r, ri.s_.u, ri.half_axis_, ri.d_S_, ri.p_.skin_d_L, ri.cand_);
  b->copy_candidates(lane);
}

void RodBlock::load(int lane) {
  const RodIntegrator& ri = lanes_integ_[lane];
  RodLanes& L = *lanes_;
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
  L.active[lane] = 1.0;
  copy_candidates(lane);
}

void RodBlock::clear(int lane) {
  RodLanes& L = *lanes_;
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
  L.active[lane] = 0.0;
  L.bin_sum[lane] = L.entered[lane] = 0.0;
  if (lane < kernel_.width) {
    lanes_integ_[lane].cand_.clear();
    copy_candidates(lane);
  }
}

void RodBlock::sync(int lane) {
  RodIntegrator& ri = lanes_integ_[lane];
  const RodLanes& L = *lanes_;
  for (int a = 0; a < 3; ++a) {
    ri.s_.r[a] = L.r[a][lane];
    ri.s_.u[a] = L.u[a][lane];
    ri.s_.v[a] = L.v[a][lane];
    ri.s_.w[a] = L.w[a][lane];
  }
  ri.contacts_ = static_cast<int>(L.contacts[lane]);
  ri.max_alpha_ = L.max_alpha[lane];
}

bool run_rods_block(const BedImageGrid& grid, const DynamicsParams& dyn, const RodRunTask& task,
                    const std::function<RodState(std::int64_t)>& start,
                    const RodProgress& progress) {
  TaskResult& res = *task.res;
  const int n_rods = static_cast<int>(res.rods.size());
  RodBlock block(grid, *task.g, dyn, best_lane_kernel());
  const int W = block.width();
  res.dem_lanes = W;
  RodLanes& L = block.lanes();
  std::vector<RodRun> runs;
  runs.reserve(W);
  for (int l = 0; l < W; ++l) runs.emplace_back(task);
  std::vector<bool> busy(W, false);
  // Percolating samples are summed into the task in rod order, as the scalar path does: a rod
  // that ends before an earlier one waits here.
  struct Waiting {
    double t_arrest_T;
    std::int64_t rod;
    PercolatingSampler perc;
  };
  std::map<int, Waiting> waiting;
  int next_rod = 0, next_commit = 0;

  auto start_lane = [&](int l) {
    if (next_rod >= n_rods) {
      busy[l] = false;
      block.clear(l);
      return;
    }
    const int ir = next_rod++;
    RodIntegrator& ri = block.integrator(l);
    ri.reset(start(task.rod_begin + ir));
    runs[l].begin(ir, ri);
    block.load(l);
    busy[l] = true;
  };
  auto finish_lane = [&](int l) {
    RodRun& run = runs[l];
    const double t_arrest = run.finish(block.integrator(l));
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

  for (int l = 0; l < W; ++l) start_lane(l);
  for (;;) {
    std::int64_t k = std::numeric_limits<std::int64_t>::max();
    bool any = false;
    for (int l = 0; l < W; ++l)
      if (busy[l]) {
        any = true;
        k = std::min(k, runs[l].plain_steps());
      }
    if (!any) break;
    if (k > 0) {
      for (int l = 0; l < W; ++l) {
        if (!busy[l]) continue;
        L.bin_sum[l] = runs[l].trap_detector().bin_sum();
        L.entered[l] = runs[l].entered() ? 1.0 : 0.0;
        L.entry_iter[l] = 0;
      }
      if (!block.step(k, true)) return false;
      for (int l = 0; l < W; ++l) {
        if (!busy[l]) continue;
        runs[l].trap_detector().bin_sum() = L.bin_sum[l];
        runs[l].advance_plain(k, L.entry_iter[l]);
      }
    }
    // A step with an event for some lane: every lane's bookkeeping as in the scalar loop.
    if (!block.step(1, false)) return false;
    for (int l = 0; l < W; ++l) {
      if (!busy[l]) continue;
      block.sync(l);
      runs[l].after_step(block.integrator(l), true);
      if (runs[l].failed()) return false;
      if (runs[l].running()) continue;
      finish_lane(l);
      start_lane(l);
    }
  }
  return true;
}

}  // namespace rodperc
