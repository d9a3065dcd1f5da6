#include "pores/percolation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "core/error.hpp"

namespace rodperc::pores {

namespace {

// Union-find with the z image of each pore relative to its parent (path compression keeps
// the sums right).
struct WindingUnionFind {
  std::vector<int> parent, rank;
  std::vector<long> dz;  // image of the pore relative to its parent

  explicit WindingUnionFind(std::size_t n) : parent(n), rank(n, 0), dz(n, 0) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  std::pair<int, long> find(int x) {
    long off = 0;
    int r = x;
    while (parent[r] != r) {
      off += dz[r];
      r = parent[r];
    }
    // Compress: every node on the path points at the root with its total offset.
    long rest = off;
    while (parent[x] != x) {
      const int next = parent[x];
      const long step = dz[x];
      parent[x] = r;
      dz[x] = rest;
      rest -= step;
      x = next;
    }
    return {r, off};
  }
  // Joins a and b where b's image is a's + shift; true when this closes a z-winding loop.
  bool unite(int a, int b, long shift) {
    auto [ra, oa] = find(a);
    auto [rb, ob] = find(b);
    if (ra == rb) return oa + shift != ob;
    // Image of rb relative to ra: b = rb + ob and b = a + shift = ra + oa + shift.
    long rel = oa + shift - ob;
    if (rank[ra] < rank[rb]) {
      std::swap(ra, rb);
      rel = -rel;
    }
    parent[rb] = ra;
    dz[rb] = rel;
    if (rank[ra] == rank[rb]) ++rank[ra];
    return false;
  }
};

}  // namespace

Bottleneck bottleneck_threshold(const PoreNetwork& net) {
  std::vector<int> order(net.throats.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return net.throats[a].diameter_d_L > net.throats[b].diameter_d_L;
  });
  WindingUnionFind uf(net.pores());
  Bottleneck out;
  for (int t : order) {
    const Throat& th = net.throats[static_cast<std::size_t>(t)];
    if (uf.unite(th.pore_a, th.pore_b, th.shift[2])) {
      out.percolates = true;
      out.d_max_d_L = th.diameter_d_L;
      out.R_perc = 1.0 / th.diameter_d_L;
      out.throat = t;
      return out;
    }
  }
  return out;
}

std::vector<TopPore> top_pores(const PoreNetwork& net) {
  const double Lz = net.box.Lz_d_L;
  std::vector<TopPore> top;
  for (std::size_t p = 0; p < net.pores(); ++p)
    for (int k = -2; k <= 2; ++k)
      if (net.pore_bottom_z_d_L[p] + k * Lz < 0 && net.pore_top_z_d_L[p] + k * Lz > 0)
        top.push_back({static_cast<int>(p), k});
  return top;
}

TrapDepthPrediction predict_trap_depths(const PoreNetwork& net, double R, int walkers,
                                        std::uint64_t seed, double depth_cap_d_L) {
  if (!(R > 1)) throw InputError("pores: size ratio R must be > 1, got " + std::to_string(R));
  if (walkers < 1) throw InputError("pores: walkers must be >= 1");
  if (!(depth_cap_d_L > 0)) throw InputError("pores: depth cap must be > 0 d_L");
  const double d_S = 1.0 / R, Lz = net.box.Lz_d_L;
  const std::vector<TopPore> top = top_pores(net);
  if (top.empty()) throw RuntimeFailure("pores: no pore straddles the top face");
  TrapDepthPrediction out;
  out.R = R;
  out.walkers = walkers;
  out.depth_cap_d_L = depth_cap_d_L;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick_top(0, top.size() - 1);
  double sum_depth = 0;
  // The walk cannot revisit a pore (acyclicity, pore_network.hpp), so it takes at most one step
  // per pore image above the cap; more means round-off broke the order: say so, do not hang.
  const double max_steps = double(net.pores()) * (depth_cap_d_L / Lz + 3);
  for (int w = 0; w < walkers; ++w) {
    const TopPore start = top[pick_top(rng)];
    int pore = start.pore;
    long image = start.image_z;
    for (double steps = 0;; ++steps) {
      if (steps > max_steps)
        throw RuntimeFailure("pores: a downward walk revisited pores (degenerate facets?) at R = " +
                             std::to_string(R));
      const double z = net.pore_centroid_z_d_L[static_cast<std::size_t>(pore)] + double(image) * Lz;
      if (-z >= depth_cap_d_L) break;  // passing
      int next_pore[4];
      long next_image[4];
      int m = 0;
      for (int k = 0; k < 4; ++k) {
        const int t = net.throat_of[static_cast<std::size_t>(pore)][k];
        const Throat& th = net.throats[static_cast<std::size_t>(t)];
        if (!(th.diameter_d_L > d_S)) continue;
        if (!net.facet_down[static_cast<std::size_t>(pore)][k]) continue;
        const bool a = net.is_side_a[static_cast<std::size_t>(pore)][k];
        next_pore[m] = a ? th.pore_b : th.pore_a;
        next_image[m] = image + (a ? th.shift[2] : -th.shift[2]);
        ++m;
      }
      if (m == 0) {
        const double depth = std::max(0.0, -z);
        out.stop_depths_d_L.push_back(depth);
        sum_depth += depth;
        break;
      }
      const int choice =
          (m == 1) ? 0 : static_cast<int>(std::uniform_int_distribution<int>(0, m - 1)(rng));
      pore = next_pore[choice];
      image = next_image[choice];
    }
  }
  out.stopped = static_cast<int>(out.stop_depths_d_L.size());
  out.stopped_fraction = double(out.stopped) / double(walkers);
  out.mean_stop_depth_d_L = out.stopped ? sum_depth / out.stopped : std::nan("");
  out.lambda_ml_d_L =
      out.stopped ? (sum_depth + double(walkers - out.stopped) * depth_cap_d_L) / out.stopped
                  : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace rodperc::pores
