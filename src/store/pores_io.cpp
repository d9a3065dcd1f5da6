#include "store/pores_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/version.hpp"
#include "pores/pore_geometry.hpp"
#include "store/h5.hpp"
#include "store/layout.hpp"
#include "store/update_in_place.hpp"

namespace rodperc::store {

namespace {

using h5::Hid;

constexpr const char* kPoresGroup = "pores";
constexpr const char* kPoresTmp = "pores.tmp";

Hid open_beds_file(const std::string& path, bool write) {
  h5::init();
  if (!h5::is_hdf5_file(path)) {
    if (::access(path.c_str(), R_OK) != 0)
      throw RuntimeFailure("cannot open '" + path + "': " + std::strerror(errno));
    throw InputError("'" + path + "' is not an HDF5 file");
  }
  Hid fapl = h5::file_access(false, MPI_COMM_SELF, path);
  Hid f(H5Fopen(path.c_str(), write ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl));
  if (!f.valid()) h5::fail(write ? "opening for writing its pore network" : "opening", path);
  std::string fmt;
  try {
    if (h5::has_attr(f, "format")) fmt = h5::attr_string(f, "format", path);
  } catch (const std::exception&) {
    fmt = "(not a string)";  // a foreign file's attribute of another type
  }
  if (fmt != "rodperc-bed" && fmt != kStoreFormat)
    throw InputError("'" + path + "' is not a rodperc bed or store" +
                     (fmt.empty() ? "" : " (its format attribute is '" + fmt + "')"));
  return f;
}

void dataset(hid_t g, const std::string& name, const std::vector<double>& v, const char* units,
             const char* desc, const std::string& F) {
  Hid d = h5::create_dataset(g, name, h5::file_type<double>(), {static_cast<hsize_t>(v.size())},
                             units, desc, F);
  if (!v.empty()) h5::write_whole(d, h5::mem_type<double>(), v.data(), F);
}

void dataset(hid_t g, const std::string& name, const std::vector<long>& v, const char* desc,
             const std::string& F) {
  const std::vector<std::int64_t> w(v.begin(), v.end());
  Hid d = h5::create_dataset(g, name, h5::file_type<std::int64_t>(),
                             {static_cast<hsize_t>(w.size())}, "1", desc, F);
  if (!w.empty()) h5::write_whole(d, h5::mem_type<std::int64_t>(), w.data(), F);
}

void distribution(hid_t g, const std::string& what, const pores::SizeDistribution& s,
                  const std::string& F) {
  h5::attr(g, what + "_mean_d_L", s.mean_d_L, F);
  h5::attr(g, what + "_min_d_L", s.min_d_L, F);
  h5::attr(g, what + "_max_d_L", s.max_d_L, F);
  h5::attr(g, what + "_hist_lo_d_L", s.hist_lo_d_L, F);
  h5::attr(g, what + "_hist_width_d_L", s.hist_width_d_L, F);
  dataset(g, what + "_quantiles_d_L", s.quantiles_d_L, "d_L",
          "sizes at the levels of quantile_levels", F);
  dataset(g, what + "_hist", s.hist,
          "histogram: bin k covers hist_lo + [k, k+1) hist_width (end bins hold the outliers)", F);
  h5::attr(g, what + "_mean_size_ratio", s.mean_size_ratio, F);
  h5::attr(g, what + "_ratio_hist_lo", s.ratio_hist_lo, F);
  h5::attr(g, what + "_ratio_hist_width", s.ratio_hist_width, F);
  dataset(g, what + "_ratio_hist", s.ratio_hist,
          "histogram of d_L / size: bin k covers ratio_hist_lo + [k, k+1) ratio_hist_width (the "
          "last bin holds larger ratios and closed gaps)",
          F);
}

}  // namespace

std::vector<std::string> bed_ids_h5(const std::string& path) {
  Hid f = open_beds_file(path, false);
  Hid beds = h5::open_group(f, "beds", path);
  return h5::read_strings(beds, "ids", path);
}

namespace {

// Bytes the new group takes: its per-throat and per-pore data, the small datasets, and about
// 2 KB of metadata per dataset, doubled for the heap and B-tree growth (this only sizes a
// reservation).
std::uint64_t pores_bytes(const PoresRecord& rec) {
  const pores::PoreNetwork& net = *rec.network;
  std::uint64_t b = 256 * 1024 + 40 * 2048;
  b += 8 * static_cast<std::uint64_t>(net.throats.size() + net.pore_diameter_d_L.size());
  b += 8 * 8 * static_cast<std::uint64_t>(rec.trapping.size() + 64);
  return 2 * b;
}

}  // namespace

void write_pores_group(const std::string& path, const std::string& bed_id, const PoresRecord& rec) {
  if (!rec.network) throw RuntimeFailure("write_pores_group: no network");
  update_in_place(
      path, "pores --write", pores_bytes(rec),
      [&] {
        Hid f = open_beds_file(path, false);  // InputError for a foreign file
        Hid beds = h5::open_group(f, "beds", path);
        const auto ids = h5::read_strings(beds, "ids", path);
        if (std::find(ids.begin(), ids.end(), bed_id) == ids.end())
          throw InputError("'" + path + "' has no bed '" + bed_id + "'");
      },
      [&] { add_pores_group(path, bed_id, rec); });
}

void add_pores_group(const std::string& path, const std::string& bed_id, const PoresRecord& rec) {
  if (!rec.network) throw RuntimeFailure("add_pores_group: no network");
  const pores::PoreNetwork& net = *rec.network;
  Hid f = open_beds_file(path, true);
  const std::string& F = path;
  Hid beds = h5::open_group(f, "beds", F);
  const auto ids = h5::read_strings(beds, "ids", F);
  if (std::find(ids.begin(), ids.end(), bed_id) == ids.end())
    throw InputError("'" + path + "' has no bed '" + bed_id + "'");
  Hid bed = h5::open_group(beds, bed_id, F);
  if (h5::exists(bed, kPoresTmp))
    h5::check_status(H5Ldelete(bed, kPoresTmp, H5P_DEFAULT), "removing a leftover pores.tmp", F);
  {
    Hid g = h5::create_group(bed, kPoresTmp, F);
    h5::attr(g, "format", "rodperc-pores", F);
    h5::attr(g, "code_version", std::string(kCodeVersion), F);
    h5::attr(g, "layout_doc", "docs/store_layout.md (Pore network) and docs/PORES.md", F);
    h5::attr(g, "construction",
             net.polydisperse ? "regular (power) tetrahedralisation, weights r^2"
                              : "Delaunay tetrahedralisation (equal weights)",
             F);
    h5::attr(g, "n_pores", static_cast<std::int64_t>(net.pores()), F);
    h5::attr(g, "n_throats", static_cast<std::int64_t>(net.throats.size()), F);
    h5::attr(g, "hidden_spheres", static_cast<std::int64_t>(net.hidden_spheres), F);
    h5::attr(g, "pores_not_empty", static_cast<std::int64_t>(net.pores_not_empty), F);
    h5::attr(g, "image_margin_d_L", net.margin_d_L, F);
    h5::attr(g, "max_overlap_d_L", rec.max_overlap_d_L, F);
    h5::attr(g, "overlap_tolerance_d_L", rec.overlap_tolerance_d_L, F);
    const pores::PoreSummary& s = rec.summary;
    h5::attr(g, "R_t", pores::kR_t, F);
    h5::attr(g, "R_p", pores::kR_p, F);
    h5::attr(g, "three_sphere_throat_d_L", pores::kThreeSphereThroat_d_L, F);
    h5::attr(g, "narrow_throats", static_cast<std::int64_t>(s.narrow_throats), F);
    h5::attr(g, "narrow_throat_fraction", s.narrow_throat_fraction, F);
    h5::attr(g, "narrow_throat_tolerance_d_L", s.narrow_throat_tolerance_d_L, F);
    h5::attr(g, "mean_pore_size_ratio", s.mean_pore_size_ratio, F);
    h5::attr(g, "median_pore_size_ratio", s.median_pore_size_ratio, F);
    h5::attr(g, "median_throat_size_ratio", s.throat_size_ratio_median, F);
    h5::attr(g, "percolates", static_cast<std::int64_t>(rec.bottleneck.percolates ? 1 : 0), F);
    h5::attr(g, "d_max_d_L", rec.bottleneck.d_max_d_L, F);
    h5::attr(g, "R_perc", rec.bottleneck.R_perc, F);
    dataset(g, "quantile_levels", s.throats.quantile_levels, "1",
            "levels of the *_quantiles_d_L datasets", F);
    distribution(g, "throat", s.throats, F);
    distribution(g, "pore", s.pores, F);
    std::vector<double> t, top;
    for (const pores::Throat& th : net.throats) t.push_back(th.diameter_d_L);
    dataset(g, "throat_diameters_d_L", t, "d_L",
            "per throat (facet): diameter of the largest sphere that passes", F);
    dataset(g, "pore_diameters_d_L", net.pore_diameter_d_L, "d_L",
            "per pore (tetrahedron): diameter of the sphere tangent to its four", F);
    // The downward-walk prediction, one row per R.
    std::vector<double> R, frac, lam, mean, med;
    for (const pores::TrapDepthPrediction& p : rec.trapping) {
      R.push_back(p.R);
      frac.push_back(p.stopped_fraction);
      lam.push_back(p.lambda_ml_d_L);
      mean.push_back(p.mean_stop_depth_d_L);
      std::vector<double> d = p.stop_depths_d_L;
      std::sort(d.begin(), d.end());
      med.push_back(d.empty() ? std::nan("") : d[d.size() / 2]);
    }
    h5::attr(g, "walkers",
             static_cast<std::int64_t>(rec.trapping.empty() ? 0 : rec.trapping[0].walkers), F);
    h5::attr(g, "depth_cap_d_L", rec.trapping.empty() ? 0.0 : rec.trapping[0].depth_cap_d_L, F);
    h5::attr_u64(g, "walk_seed", rec.walk_seed, F);
    dataset(g, "trap_R", R, "1", "size ratios of the downward-walk prediction", F);
    dataset(g, "trap_stopped_fraction", frac, "1",
            "fraction of walkers stopped above the depth cap", F);
    dataset(g, "trap_lambda_ml_d_L", lam, "d_L",
            "exponential ML trap length, passing walkers censored at the cap (inf: none stopped)",
            F);
    dataset(g, "trap_mean_depth_d_L", mean, "d_L", "mean depth of the stopped walkers (NaN: none)",
            F);
    dataset(g, "trap_median_depth_d_L", med, "d_L",
            "median depth of the stopped walkers (NaN: none)", F);
    h5::attr(g, "complete", static_cast<std::int64_t>(1), F);
  }
  h5::check_status(H5Fflush(f, H5F_SCOPE_GLOBAL), "flushing the pore network", F);
  if (h5::exists(bed, kPoresGroup))
    h5::check_status(H5Ldelete(bed, kPoresGroup, H5P_DEFAULT), "removing the previous pores group",
                     F);
  h5::check_status(H5Lmove(bed, kPoresTmp, bed, kPoresGroup, H5P_DEFAULT, H5P_DEFAULT),
                   "renaming pores.tmp to pores", F);
  h5::check_status(H5Fflush(f, H5F_SCOPE_GLOBAL), "flushing", F);
}

double read_pores_R_perc(const std::string& path, const std::string& bed_id) {
  Hid f = open_beds_file(path, false);
  Hid beds = h5::open_group(f, "beds", path);
  if (!h5::exists(beds, bed_id + "/" + kPoresGroup)) return std::nan("");
  Hid g = h5::open_group(beds, bed_id + "/" + kPoresGroup, path);
  return h5::attr_double(g, "R_perc", path);
}

}  // namespace rodperc::store
