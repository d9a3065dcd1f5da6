#include "app/pore_analysis.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "pores/percolation.hpp"
#include "pores/pore_geometry.hpp"
#include "pores/pore_stats.hpp"
#include "store/bed_file.hpp"
#include "store/pores_io.hpp"

namespace rodperc::app {

namespace {

using nlohmann::json;

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json distribution_json(const pores::SizeDistribution& s) {
  json j;
  j["count"] = s.count;
  j["mean_d_L"] = num(s.mean_d_L);
  j["min_d_L"] = num(s.min_d_L);
  j["max_d_L"] = num(s.max_d_L);
  j["quantile_levels"] = s.quantile_levels;
  json q = json::array(), r = json::array();
  for (double v : s.quantiles_d_L) {
    q.push_back(num(v));
    r.push_back(num(1 / v));
  }
  j["quantiles_d_L"] = q;
  j["quantiles_size_ratio"] = r;  // d_L / size at the same levels (decreasing)
  j["hist_lo_d_L"] = s.hist_lo_d_L;
  j["hist_width_d_L"] = s.hist_width_d_L;
  j["hist"] = s.hist;
  j["mean_size_ratio"] = num(s.mean_size_ratio);
  j["ratio_hist_lo"] = s.ratio_hist_lo;
  j["ratio_hist_width"] = s.ratio_hist_width;
  j["ratio_hist"] = s.ratio_hist;
  return j;
}

json analyse(const Bed& bed, const std::string& input, const PoresRequest& o,
             store::PoresRecord& rec, pores::PoreNetwork& net, const pores::Progress& progress) {
  // The largest overlap and the overlapping pairs, as compute_bed_stats gives them, from the
  // O(N) grid: the statistics' g(r) out to 4 d_L took 35 s of a 10^6-sphere bed.
  struct {
    double max_overlap;
    long overlapping_pairs;
  } st;
  {
    BedCheck any;
    any.allow_overlap_d_L = 0;
    const OverlapFinding f = find_overlaps(bed, any);
    st.max_overlap = f.pairs_beyond > 0 ? f.overlap_d_L : 0.0;
    st.overlapping_pairs = f.pairs_beyond;
  }
  if (st.max_overlap > o.overlap_tol_d_L) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "pores: bed '%s' (%s): spheres overlap by up to %.4g d_L (%ld pairs), beyond the "
                  "tolerance --overlap-tol %.4g d_L; throats are not defined between "
                  "interpenetrating spheres",
                  input.c_str(), bed.id.c_str(), st.max_overlap, st.overlapping_pairs,
                  o.overlap_tol_d_L);
    throw InputError(buf);
  }
  net = pores::build_pore_network(bed, progress);
  rec.network = &net;
  progress("size distributions", 0);
  rec.summary = pores::summarise(net);
  progress("bottleneck path", 0);
  rec.bottleneck = pores::bottleneck_threshold(net);
  rec.max_overlap_d_L = st.max_overlap;
  rec.overlap_tolerance_d_L = o.overlap_tol_d_L;
  rec.walk_seed = o.seed;
  rec.trapping.clear();
  for (std::size_t k = 0; k < o.trap_R.size(); ++k) {
    progress("downward walks", double(k) / double(o.trap_R.size()));
    rec.trapping.push_back(
        pores::predict_trap_depths(net, o.trap_R[k], o.walkers, o.seed + k, o.depth_cap_d_L));
  }

  const pores::PoreSummary& s = rec.summary;
  json j;
  j["input"] = input;
  j["bed_id"] = bed.id;
  j["spheres"] = bed.size();
  j["phi"] = bed.packing_fraction();
  j["box_d_L"] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  j["construction"] = net.polydisperse ? "regular" : "delaunay";
  j["pores"] = s.n_pores;
  j["throats"] = s.n_throats;
  j["hidden_spheres"] = net.hidden_spheres;
  j["pores_not_empty"] = net.pores_not_empty;
  j["max_overlap_d_L"] = st.max_overlap;
  j["overlapping_pairs"] = st.overlapping_pairs;
  j["throat"] = distribution_json(s.throats);
  j["pore"] = distribution_json(s.pores);
  j["R_t"] = pores::kR_t;
  j["R_p"] = pores::kR_p;
  j["narrow_throats"] = s.narrow_throats;
  j["narrow_throat_fraction"] = s.narrow_throat_fraction;
  j["narrowest_throat_d_L"] = num(s.narrowest_throat_d_L);
  j["median_throat_size_ratio"] = num(s.throat_size_ratio_median);
  j["mean_pore_size_ratio"] = num(s.mean_pore_size_ratio);
  j["median_pore_size_ratio"] = num(s.median_pore_size_ratio);
  j["percolates"] = rec.bottleneck.percolates;
  j["d_max_d_L"] = num(rec.bottleneck.d_max_d_L);
  j["R_perc"] = num(rec.bottleneck.R_perc);
  json t = json::array();
  for (const pores::TrapDepthPrediction& p : rec.trapping) {
    json e;
    e["R"] = p.R;
    e["walkers"] = p.walkers;
    e["stopped"] = p.stopped;
    e["stopped_fraction"] = p.stopped_fraction;
    e["mean_stop_depth_d_L"] = num(p.mean_stop_depth_d_L);
    e["lambda_ml_d_L"] = num(p.lambda_ml_d_L);
    t.push_back(e);
  }
  j["trapping"] = {{"depth_cap_d_L", o.depth_cap_d_L}, {"seed", o.seed}, {"by_R", t}};
  return j;
}

}  // namespace

void analyse_pores(const PoresRequest& req, const PoresObserver& observer) {
  const std::string& in = req.input;
  for (const std::string& id : req.bed_ids) {
    const Bed bed = store::load_bed_file(in, id, req.check);
    // The network's refusals name the bed by id; the user needs the file too.
    const auto named = [&](const InputError& e) {
      std::string w = e.what();
      if (w.rfind("pores: ", 0) == 0) w.erase(0, 7);
      return InputError("pores: '" + in + "': " + w);
    };
    try {
      pores::check_tetrahedralisable(bed);
    } catch (const InputError& e) {
      throw named(e);
    }
    const pores::Progress progress = observer.starting(
        bed,
        pores::estimate_pores_cost(bed.size(), double(req.walkers) * double(req.trap_R.size())));
    store::PoresRecord rec;
    pores::PoreNetwork net;
    json j;
    try {
      j = analyse(bed, in, req, rec, net, progress);
    } catch (const InputError& e) {
      if (std::string(e.what()).find("'" + in + "'") != std::string::npos) throw;
      throw named(e);
    }
    if (req.write_in_place) store::write_pores_group(in, bed.id, rec);
    if (!req.out.path.empty())
      store::write_bed_h5(bed, req.out, nullptr, [&](const std::string& tmp) {
        store::add_pores_group(tmp, bed.id, rec);
      });
    observer.done(j);
  }
}

}  // namespace rodperc::app
