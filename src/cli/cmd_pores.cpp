// rodperc pores: the pore network of a bed (src/pores, docs/PORES.md): throat and
// pore sizes, the percolation threshold R_perc from the bottleneck path, and the trap depths
// of the downward walk, computed by app::analyse_pores (src/app/pore_analysis.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/pore_analysis.hpp"
#include "cli/args.hpp"
#include "cli/bed_check_option.hpp"
#include "cli/commands.hpp"
#include "core/error.hpp"
#include "pores/pore_network.hpp"
#include "store/h5.hpp"
#include "store/hdf5_output.hpp"
#include "store/pores_io.hpp"
#include "sweep/grid_axis.hpp"

namespace rodperc::cli {

namespace {

using nlohmann::json;

// A number of the JSON summary for the text output: null (a NaN or infinite quantity, such as
// the quantiles of an empty or degenerate distribution) prints as "nan" in the field's width.
std::string fmt(const json& v, const char* f) {
  char buf[64];
  if (!v.is_number()) {
    std::snprintf(buf, sizeof buf, "%s", "nan");
    return buf;
  }
  std::snprintf(buf, sizeof buf, f, v.get<double>());
  return buf;
}

// Progress of one bed on stderr (also when it is not a terminal: a batch job's log), at most
// every RODPERC_PROGRESS_INTERVAL_S seconds (default 10): a large bed takes minutes.
class ProgressLine {
 public:
  explicit ProgressLine(std::string what) : what_(std::move(what)) {
    if (const char* e = std::getenv("RODPERC_PROGRESS_INTERVAL_S")) {
      char* end = nullptr;
      const double v = std::strtod(e, &end);
      if (end != e && v >= 0) interval_s_ = v;
    }
    start_ = last_ = Clock::now();
  }
  void operator()(const char* stage, double fraction) {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_s_) return;
    last_ = now;
    std::fprintf(stderr, "rodperc pores: %s: %s, %.0f%% (%.0f s so far)\n", what_.c_str(), stage,
                 100 * fraction, std::chrono::duration<double>(now - start_).count());
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string what_;
  double interval_s_ = 10;
  Clock::time_point start_, last_;
};

// "a:b:h" (a, a + h, ... up to b) or "x,y,z".
std::vector<double> parse_R_list(const Args& a, const std::string& text) {
  std::vector<double> out;
  if (text.find(':') != std::string::npos) {
    std::vector<double> p;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ':')) p.push_back(parse_double("--trap-R", item));
    if (p.size() != 3 || !(p[2] > 0) || p[1] < p[0])
      a.fail("--trap-R range must be FROM:TO:STEP with STEP > 0 and TO >= FROM, got '" + text +
             "'");
    const long n = std::lround(std::floor((p[1] - p[0]) / p[2] + 1e-9));
    if (n > 1000) a.fail("--trap-R gives more than 1000 values");
    // The sweep's rule for a range, so that the R of a prediction are those a sweep's
    // {"from", "to", "step"} gives its tasks.
    out = expand_range(p[0], p[1], p[2]);
  } else {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(parse_double("--trap-R", item));
  }
  for (double R : out)
    if (!(R > 1))
      a.fail("--trap-R values must be > 1 (size ratios d_L / d_S), got " + std::to_string(R));
  return out;
}

void print_text(const json& j) {
  auto q = [](const json& d, int k) { return fmt(d["quantiles_d_L"][k], "%.4f"); };
  std::printf("bed %s (%s): %zu spheres, phi %.4f, %s, %zu pores, %zu throats\n",
              j["bed_id"].get<std::string>().c_str(), j["input"].get<std::string>().c_str(),
              j["spheres"].get<std::size_t>(), j["phi"].get<double>(),
              j["construction"].get<std::string>().c_str(), j["pores"].get<std::size_t>(),
              j["throats"].get<std::size_t>());
  for (const char* what : {"throat", "pore"}) {
    const json& d = j[what];
    std::printf(
        "  %-6s d/d_L: mean %s  q05 %s  q25 %s  median %s  q75 %s  q95 %s  (min %s, max %s)\n",
        what, fmt(d["mean_d_L"], "%.4f").c_str(), q(d, 0).c_str(), q(d, 1).c_str(), q(d, 2).c_str(),
        q(d, 3).c_str(), q(d, 4).c_str(), fmt(d["min_d_L"], "%.4f").c_str(),
        fmt(d["max_d_L"], "%.4f").c_str());
  }
  std::printf(
      "  throats narrower than three touching spheres (R_t = %.3f): %zu (%.3g; largest overlap "
      "%.3g d_L)\n",
      j["R_t"].get<double>(), j["narrow_throats"].get<std::size_t>(),
      j["narrow_throat_fraction"].get<double>(), j["max_overlap_d_L"].get<double>());
  if (j["pores_not_empty"].get<std::size_t>() > 0 || j["construction"] == "regular")
    std::printf(
        "  pores whose tangent sphere overlaps a neighbour (power vs additively weighted "
        "construction): %zu\n",
        j["pores_not_empty"].get<std::size_t>());
  std::printf(
      "  size ratios: median throat %s, mean pore %s (paper's R_p = %.1f), median pore %s\n",
      fmt(j["median_throat_size_ratio"], "%.3f").c_str(),
      fmt(j["mean_pore_size_ratio"], "%.3f").c_str(), j["R_p"].get<double>(),
      fmt(j["median_pore_size_ratio"], "%.3f").c_str());
  if (j["percolates"].get<bool>())
    std::printf(
        "  bottleneck throat d_max = %s d_L: R_perc = %s (spheres with R > R_perc can pass for "
        "ever)\n",
        fmt(j["d_max_d_L"], "%.4f").c_str(), fmt(j["R_perc"], "%.3f").c_str());
  else
    std::printf("  the network never winds in z: no sphere percolates\n");
  const json& t = j["trapping"]["by_R"];
  if (!t.empty()) {
    std::printf(
        "  downward walk (%d walkers per R, cap %.3g d_L): R, stopped fraction, mean stop depth, "
        "lambda_ml [d_L]\n",
        t[0]["walkers"].get<int>(), j["trapping"]["depth_cap_d_L"].get<double>());
    for (const json& e : t)
      std::printf("    %6.3f  %6.4f  %8s  %8s\n", e["R"].get<double>(),
                  e["stopped_fraction"].get<double>(),
                  fmt(e["mean_stop_depth_d_L"], "%8.3f").c_str(),
                  e["lambda_ml_d_L"].is_null() ? "inf" : fmt(e["lambda_ml_d_L"], "%8.3f").c_str());
  }
}

}  // namespace

int cmd_pores(const std::vector<std::string>& argv) {
  Args a(
      "pores", "rodperc pores BED [--bed-id ID] [--out FILE] [--write] [--json] [options]",
      "The pore network of a bed (docs/PORES.md): the periodic Delaunay tetrahedralisation of\n"
      "the sphere centres (the regular, power-weighted one for polydisperse beds), every\n"
      "tetrahedron a pore and every face a throat. Prints the throat and pore size distributions\n"
      "(in d_L and as size ratios d_L / size), the throats narrower than three touching spheres\n"
      "(R_t = 6.464), the mean-pore size ratio (paper: R_p = 4.5), the percolation threshold\n"
      "R_perc = d_L / d_max of the bottleneck (maximin) path down through the periodic bed, and\n"
      "the trap depths of spheres walking down from random top pores. BED is a text bed, a bed\n"
      "file or a store (every bed of it, or --bed-id).");
  a.positional("BED", "text bed, bed file (.h5) or campaign store")
      .option("--bed-id", "ID", "only this bed of a store")
      .option("--out", "FILE",
              "write a bed file holding the bed and its pore network (/beds/<id>/pores)")
      .flag(
          "--write",
          "add /beds/<id>/pores to the HDF5 input itself (bed file, or a store no sweep has open)")
      .flag("--force", "replace an existing --out file (never a campaign store, nor BED itself)")
      .flag("--json", "print JSON (one object per bed, in an array) instead of the text summary")
      .option("--overlap-tol", "D",
              "largest sphere overlap accepted [d_L] (a bed read from a file also needs "
              "--allow-overlap, which this sets when it is not given)",
              "0.01")
      .option("--trap-R", "FROM:TO:STEP|R1,R2,...", "size ratios of the downward-walk prediction",
              "5:7:0.1")
      .option("--walkers", "N", "walkers per R", "2000")
      .option("--depth-cap", "D", "depth at which a walker counts as passing [d_L]", "50")
      .option("--seed", "S", "seed of the walks", "1");
  add_allow_overlap_option(a);
  if (!a.parse(argv)) return 0;
  const std::string in = a.str("BED");
  app::PoresRequest o;
  // One stated tolerance serves both checks: the bed's on reading and the pores' own.
  BedCheck check = bed_check_option(a);
  o.overlap_tol_d_L = a.number(
      "--overlap-tol", a.has("--allow-overlap") ? std::max(0.01, check.allow_overlap_d_L) : 0.01);
  if (!a.has("--allow-overlap") && a.has("--overlap-tol")) {
    check.allow_overlap_d_L = o.overlap_tol_d_L;
    check.option = "--overlap-tol";
  }
  if (!(o.overlap_tol_d_L >= 0)) a.fail("--overlap-tol must be >= 0 d_L");
  o.trap_R = parse_R_list(a, a.str("--trap-R", "5:7:0.1"));
  o.walkers = static_cast<int>(a.integer("--walkers", 2000, 1, 10000000));
  o.depth_cap_d_L = a.number("--depth-cap", 50);
  if (!(o.depth_cap_d_L > 0)) a.fail("--depth-cap must be > 0 d_L");
  o.seed = a.u64("--seed", 1);

  const bool h5in = h5::is_hdf5_file(in);
  if (a.has("--write") && !h5in)
    a.fail("--write needs an HDF5 bed file or store; '" + in + "' is a text bed");
  std::vector<std::string> ids{a.str("--bed-id", "")};
  if (h5in && !a.has("--bed-id")) ids = store::bed_ids_h5(in);
  if (!h5in && a.has("--bed-id"))
    a.fail("--bed-id applies to HDF5 files; '" + in + "' is a text bed");
  if (a.has("--out") && ids.size() != 1)
    a.fail("--out writes one bed; '" + in + "' holds " + std::to_string(ids.size()) +
           " (choose one with --bed-id)");
  if (a.has("--force") && !a.has("--out")) a.fail("--force applies to --out only");
  const OutputRequest out_req{a.str("--out", ""), "pores", "--out", a.has("--force"), {in}, {}};
  // The rules of --out checked before the tetrahedralisation (minutes on a large bed).
  if (a.has("--out")) store::Hdf5Output probe(out_req);

  o.input = in;
  o.bed_ids = ids;
  o.check = check;
  o.write_in_place = a.has("--write");
  o.out = out_req;
  json all = json::array();
  app::PoresObserver observer;
  std::unique_ptr<ProgressLine> progress;
  observer.starting = [&](const Bed& bed, const pores::PoresCost& c) -> pores::Progress {
    std::fprintf(stderr,
                 "rodperc pores: %s (bed %s): %zu spheres, about %.0f s and %.0f MB "
                 "(estimated)\n",
                 in.c_str(), bed.id.c_str(), bed.size(), std::ceil(c.seconds),
                 std::ceil(c.megabytes));
    std::fflush(stderr);
    progress = std::make_unique<ProgressLine>(in + " (bed " + bed.id + ")");
    return std::ref(*progress);
  };
  observer.done = [&](const json& j) {
    if (a.has("--json"))
      all.push_back(j);
    else
      print_text(j);
  };
  app::analyse_pores(o, observer);
  if (a.has("--json")) std::cout << all.dump(1) << "\n";
  return 0;
}

}  // namespace rodperc::cli
