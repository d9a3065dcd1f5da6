#include "app/store_summary.hpp"

#include <cmath>

#include "geometry/rod_geometry.hpp"
#include "index/percolation_velocity.hpp"

namespace rodperc::app {

namespace {

nlohmann::json num_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json task_summary_json(const store::TaskLayout& t, const store::TaskStatus& st,
                                 const TaskResult* r) {
  using nlohmann::json;
  json j;
  j["id"] = t.id;
  j["status"] = store::to_string(st.state);
  j["R"] = t.input.size_ratio;
  j["Lstar"] = Lstar_key(t.input.A, t.input.size_ratio);
  j["A"] = t.input.A;
  j["n"] = t.input.n;
  j["seed"] = t.input.seed;
  j["bed_id"] = t.bed_id;
  j["rods"] = t.n_rods;
  j["delta"] = t.geometry.delta_d_L;
  j["l"] = t.geometry.l_d_L;
  j["e"] = t.geometry.contact.e;
  j["t_c_s"] = t.geometry.contact.t_c_s;
  j["dt"] = t.geometry.dt_T;
  j["t_end"] = t.input.run.t_end_T;
  j["attempts"] = st.attempts;
  if (st.state == store::TaskState::Failed) j["failure_reason"] = st.detail;
  if (st.state == store::TaskState::Corrupt) j["corrupt_reason"] = st.detail;
  if (!r) return j;
  j["rods_done"] = r->rods.size();
  j["steps"] = r->steps;
  j["rod_steps"] = r->rod_steps;
  j["t_reached"] = r->t_reached_T;
  j["trapped"] = r->trapped_count();
  j["arrested"] = r->arrested_count();
  j["caged"] = r->caged_count();
  j["unpaused"] = r->unpaused_count();
  j["trapped_fraction"] =
      r->rods.empty() ? json(nullptr) : json(double(r->trapped_count()) / double(r->rods.size()));
  std::map<int, int> Z, distinct;
  int false_stops = 0, entered = 0;
  for (const RodResult& rr : r->rods) {
    if (rr.trapped) {
      ++Z[rr.Z_trap];
      ++distinct[rr.distinct_trap];
    }
    false_stops += rr.false_stops;
    entered += rr.entry_time_T >= 0 ? 1 : 0;
  }
  json jz = json::object(), jd = json::object();
  for (auto [k, v] : Z) jz[std::to_string(k)] = v;
  for (auto [k, v] : distinct) jd[std::to_string(k)] = v;
  j["Z_trapped"] = jz;
  j["distinct_trapped"] = jd;
  j["trap_depth_mean"] = num_or_null(r->trap_depth_mean_d_L());
  j["false_stops"] = false_stops;
  j["entered"] = entered;
  const PercolationVelocity vp = percolation_velocity(*r);
  j["vp"] = vp.ok ? num_or_null(vp.vp_V) : json(nullptr);
  j["vp_err"] = vp.ok ? num_or_null(vp.vp_err_V) : json(nullptr);
  j["vp_reason"] = vp.ok ? json(nullptr) : json(vp.reason);
  j["vp_points"] = vp.points;
  const double ns = static_cast<double>(r->perc.samples);
  j["percolating_samples"] = r->perc.samples;
  j["Z_mean_percolating"] = num_or_null(ns > 0 ? r->perc.Z_sum / ns : NAN);
  j["Z_mean_in_contact"] = num_or_null(
      r->perc.samples_in_contact > 0 ? r->perc.Z_sum / double(r->perc.samples_in_contact) : NAN);
  j["Krot_over_Ktra"] = num_or_null(r->Krot_over_Ktra());
  j["wall_s"] = r->wall_s;
  return j;
}

StoreSummary summarize_store(const std::string& path, bool all) {
  store::StoreReader rd(path);
  const store::StoreInfo& info = rd.info();
  StoreSummary s;
  s.kind = info.kind;
  s.code_version = info.code_version;
  s.format_version = info.format_version;
  s.material = info.material;
  s.total = info.tasks.size();
  s.counts = {{"done", 0}, {"failed", 0}, {"pending", 0}, {"corrupt", 0}};
  for (std::size_t row = 0; row < info.tasks.size(); ++row) {
    const store::TaskStatus st = rd.verify_task(static_cast<int>(row));
    ++s.counts[store::to_string(st.state)];
    const bool finished =
        st.state == store::TaskState::Done || st.state == store::TaskState::Failed;
    if (!finished && !all) continue;
    if (finished) {
      const TaskResult r = rd.read_task(static_cast<int>(row));
      s.tasks.push_back(task_summary_json(info.tasks[row], st, &r));
    } else {
      s.tasks.push_back(task_summary_json(info.tasks[row], st, nullptr));
    }
  }
  return s;
}

}  // namespace rodperc::app
