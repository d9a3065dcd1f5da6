#include "store/store.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <type_traits>
#include <unordered_set>

#include "bed/bed_stats.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "index/percolation_velocity.hpp"
#include "store/bed_group.hpp"
#include "store/h5.hpp"
#include "store/hash64.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc::store {

using h5::Hid;

const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::Pending: return "pending";
    case TaskState::Done: return "done";
    case TaskState::Failed: return "failed";
    case TaskState::Corrupt: return "corrupt";
  }
  return "?";
}

BedSlot bed_slot(const Bed& bed) {
  BedSlot s;
  s.id = bed.id;
  s.n_spheres = static_cast<std::int64_t>(bed.size());
  s.origin = bed.origin.empty() ? "protocol" : bed.origin;
  s.protocol = bed.protocol;
  return s;
}

int StoreInfo::task_row(const std::string& id) const {
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].id == id) return static_cast<int>(i);
  return -1;
}

int StoreInfo::bed_index(const std::string& id) const {
  for (std::size_t i = 0; i < beds.size(); ++i)
    if (beds[i].id == id) return static_cast<int>(i);
  return -1;
}

namespace {

constexpr const char* kFormat = "rodperc-store";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same_material(const Material& a, const Material& b) {
  return a.d_L_cm == b.d_L_cm && a.rho_g_cm3 == b.rho_g_cm3 && a.k_n_dyn_cm == b.k_n_dyn_cm &&
         a.gamma_n_g_s == b.gamma_n_g_s && a.g_cm_s2 == b.g_cm_s2;
}

// ---------------------------------------------------------------------------------------
// Element types of the datasets.
enum class Ty { F64, F32, I64, U64, I32, U8, I8, Str };

std::size_t elem_size(Ty t, std::size_t strw) {
  switch (t) {
    case Ty::F64: case Ty::I64: case Ty::U64: return 8;
    case Ty::F32: case Ty::I32: return 4;
    case Ty::U8: case Ty::I8: return 1;
    case Ty::Str: return strw;
  }
  return 0;
}

// A type id valid while the returned holder lives (string types are created on demand).
struct TypePair {
  Hid owned;
  hid_t file = -1, mem = -1;
};
TypePair types_of(Ty t, std::size_t strw) {
  TypePair p;
  switch (t) {
    case Ty::F64: p.file = H5T_IEEE_F64LE; p.mem = H5T_NATIVE_DOUBLE; break;
    case Ty::F32: p.file = H5T_IEEE_F32LE; p.mem = H5T_NATIVE_FLOAT; break;
    case Ty::I64: p.file = H5T_STD_I64LE; p.mem = H5T_NATIVE_INT64; break;
    case Ty::U64: p.file = H5T_STD_U64LE; p.mem = H5T_NATIVE_UINT64; break;
    case Ty::I32: p.file = H5T_STD_I32LE; p.mem = H5T_NATIVE_INT32; break;
    case Ty::U8: p.file = H5T_STD_U8LE; p.mem = H5T_NATIVE_UINT8; break;
    case Ty::I8: p.file = H5T_STD_I8LE; p.mem = H5T_NATIVE_INT8; break;
    case Ty::Str:
      p.owned = h5::string_type(strw);
      p.file = p.mem = p.owned.get();
      break;
  }
  return p;
}

template <class T> constexpr Ty ty_of() {
  if constexpr (std::is_same_v<T, double>) return Ty::F64;
  else if constexpr (std::is_same_v<T, float>) return Ty::F32;
  else if constexpr (std::is_same_v<T, std::int64_t>) return Ty::I64;
  else if constexpr (std::is_same_v<T, std::uint64_t>) return Ty::U64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return Ty::I32;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return Ty::U8;
  else if constexpr (std::is_same_v<T, std::int8_t>) return Ty::I8;
  else static_assert(sizeof(T) == 0, "unsupported element type");
}

void put_string(unsigned char* dst, const std::string& s, std::size_t w) {
  std::memset(dst, 0, w);
  std::memcpy(dst, s.data(), std::min(s.size(), w));
}
std::string get_string(const unsigned char* src, std::size_t w) {
  return h5::unpack_string(reinterpret_cast<const char*>(src), w);
}

// ---------------------------------------------------------------------------------------
// The task table: one column per input, geometry and layout quantity, written at creation.
struct Column {
  std::string name;  // under /tasks
  Ty ty;
  std::size_t strw = 0;
  std::string units, desc;
  std::function<void(const TaskLayout&, unsigned char*)> get;
  std::function<void(TaskLayout&, const unsigned char*)> set;
};

template <class T, class G, class S>
Column column(const char* name, const char* units, const char* desc, G g, S s) {
  Column c{name, ty_of<T>(), 0, units, desc, {}, {}};
  c.get = [g](const TaskLayout& t, unsigned char* d) {
    const T v = static_cast<T>(g(t));
    std::memcpy(d, &v, sizeof(T));
  };
  c.set = [s](TaskLayout& t, const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    s(t, v);
  };
  return c;
}

#define RP_COL(T, name, units, desc, member)                                          \
  column<T>(name, units, desc, [](const TaskLayout& t) { return t.member; },          \
            [](TaskLayout& t, T v) { t.member = static_cast<decltype(t.member)>(v); })

Column string_column(const char* name, std::size_t w, const char* desc,
                     std::string TaskLayout::*member) {
  Column c{name, Ty::Str, w, "", desc, {}, {}};
  c.get = [w, member](const TaskLayout& t, unsigned char* d) { put_string(d, t.*member, w); };
  c.set = [w, member](TaskLayout& t, const unsigned char* p) { t.*member = get_string(p, w); };
  return c;
}

const std::vector<Column>& table_columns() {
  static const std::vector<Column> cols = [] {
    std::vector<Column> c;
    c.push_back(string_column("id", kIdWidth, "stable task id (hash of the canonical inputs)", &TaskLayout::id));
    c.push_back(RP_COL(double, "R", "1", "size ratio R = d_L / d_S", input.size_ratio));
    c.push_back(RP_COL(double, "A", "1", "aspect ratio A = l / d_S", input.A));
    c.push_back(column<double>("Lstar", "1", "scaled length L* = l / d_L = A / R (rounded to 12 digits)",
                               [](const TaskLayout& t) { return round12(t.input.A / t.input.size_ratio); },
                               [](TaskLayout&, double) {}));
    c.push_back(RP_COL(std::int32_t, "n", "1", "constituent spheres (resolved, never auto)", input.n));
    c.push_back(RP_COL(std::uint64_t, "seed", "1", "seed of the rods' initial conditions (and of the default bed)", input.seed));
    c.push_back(RP_COL(std::int32_t, "bed_index", "1", "row of /beds/ids", bed_index));
    c.push_back(string_column("bed_id", kIdWidth, "id of the bed (group /beds/<bed_id>)", &TaskLayout::bed_id));
    // Run parameters.
    c.push_back(RP_COL(std::int32_t, "n_rods", "1", "rods of the task", input.run.n_rods));
    c.push_back(RP_COL(double, "t_end_T", "T", "end of the run", input.run.t_end_T));
    c.push_back(RP_COL(double, "sample_dt_T", "T", "requested trajectory sample interval", input.run.sample_dt_T));
    c.push_back(RP_COL(double, "dt_fraction", "1", "dt = t_c * dt_fraction", input.run.dt_fraction));
    c.push_back(RP_COL(double, "trap_window_T", "T", "window of the mean |v_z| trap criterion", input.run.trap_window_T));
    c.push_back(RP_COL(double, "trap_threshold_V", "V", "|v_z| trap threshold", input.run.trap_threshold_V));
    c.push_back(RP_COL(double, "confirm_window_T", "T", "whole-motion confirmation window before freezing", input.run.confirm_window_T));
    c.push_back(RP_COL(double, "percolating_vz_V", "V", "|v_z| above which a rod in the bed is percolating", input.run.percolating_vz_V));
    c.push_back(RP_COL(double, "percolating_depth_d_L", "d_L", "percolating: centre below z = -this", input.run.percolating_depth_d_L));
    c.push_back(RP_COL(std::uint8_t, "clip_attractive", "1", "1: spring-dashpot force clipped at zero", input.run.clip_attractive));
    c.push_back(RP_COL(double, "skin_d_L", "d_L", "candidate-list skin", input.run.skin_d_L));
    c.push_back(RP_COL(std::int32_t, "contact_sample_per_rod", "1", "bounded sample of contact points per rod", input.run.contact_sample_per_rod));
    c.push_back(RP_COL(double, "max_overlap_fraction", "1", "overlap / d_S beyond which the task fails", input.run.max_overlap_fraction));
    c.push_back(RP_COL(double, "drop_gap_d_L", "d_L", "initial centre height z = drop_gap + l/2", input.run.drop_gap_d_L));
    c.push_back(RP_COL(double, "eps_arrest_d_L", "d_L", "arrest: the centre stays within this of its final position", input.run.eps_arrest_d_L));
    c.push_back(RP_COL(double, "rest_time_T", "T", "caged: at rest (within eps_arrest) this long at the end of the run", input.run.rest_time_T));
    c.push_back(RP_COL(double, "arrest_resolution_T", "T", "interval of the centre positions the arrest time is computed from", input.run.arrest_resolution_T));
    c.push_back(RP_COL(double, "unpause_descent_d_L", "d_L", "unpaused: descent after a rest of rest_time", input.run.unpause_descent_d_L));
    c.push_back(RP_COL(std::uint8_t, "mass_sum_of_spheres", "1", "1: M = n m_S (MercuryDPM clump tool); 0: uniform cylinder", input.run.mass_sum_of_spheres));
    c.push_back(RP_COL(std::uint8_t, "inertia_sum_of_spheres", "1", "1: I_perp = m_S (sum s_k^2 + n d_S^2/10); 0: uniform cylinder", input.run.inertia_sum_of_spheres));
    c.push_back(RP_COL(std::int32_t, "trace_rods", "1", "rods with index < this store their full trajectory in /trace/*", input.run.trace_rods));
    c.push_back(RP_COL(double, "mu", "1", "sliding friction coefficient (0: frictionless)", input.run.mu));
    c.push_back(RP_COL(double, "kt_ratio", "1", "tangential stiffness k_t / k_n (used when mu > 0)", input.run.kt_ratio));
    c.push_back(RP_COL(double, "gammat_ratio", "1", "tangential damping gamma_t / gamma_n (used when mu > 0)", input.run.gammat_ratio));
    // Geometry and contact timing.
    c.push_back(RP_COL(double, "d_S_d_L", "d_L", "constituent diameter d_S", geometry.d_S_d_L));
    c.push_back(RP_COL(double, "l_d_L", "d_L", "rod length l (end to end)", geometry.l_d_L));
    c.push_back(RP_COL(double, "delta_d_L", "d_L", "overlap of neighbouring constituents", geometry.delta_d_L));
    c.push_back(RP_COL(double, "half_axis_d_L", "d_L", "centre to outermost constituent centre", geometry.half_axis_d_L));
    c.push_back(RP_COL(double, "M_g", "g", "rod mass M", geometry.M_g));
    c.push_back(RP_COL(double, "I_perp_g_cm2", "g cm^2", "inertia about a perpendicular axis through the centre", geometry.I_perp_g_cm2));
    c.push_back(RP_COL(double, "M_m_L", "m_L", "rod mass in bed-sphere masses", geometry.M_m_L));
    c.push_back(RP_COL(double, "I_perp_m_L_d_L2", "m_L d_L^2", "I_perp in reduced units", geometry.I_perp_m_L_d_L2));
    c.push_back(RP_COL(double, "I_par_g_cm2", "g cm^2", "inertia about the axis (used when mu > 0)", geometry.I_par_g_cm2));
    c.push_back(RP_COL(double, "I_par_m_L_d_L2", "m_L d_L^2", "I_par in reduced units", geometry.I_par_m_L_d_L2));
    c.push_back(RP_COL(double, "m_eff_g", "g", "effective mass of a constituent-bed contact", geometry.contact.m_eff_g));
    c.push_back(RP_COL(double, "t_c_s", "s", "contact duration t_c", geometry.contact.t_c_s));
    c.push_back(RP_COL(double, "e", "1", "normal restitution e = exp(-gamma_n t_c / (2 m_eff))", geometry.contact.e));
    c.push_back(RP_COL(double, "dt_s", "s", "time step", geometry.dt_s));
    c.push_back(RP_COL(double, "dt_T", "T", "time step", geometry.dt_T));
    // Layout.
    c.push_back(RP_COL(std::int64_t, "rod_offset", "1", "first row of the task in /rods/* and /traj/*", rod_offset));
    c.push_back(RP_COL(std::int32_t, "n_samples", "1", "trajectory samples per rod (columns of /traj/* in use)", n_samples));
    c.push_back(RP_COL(double, "sample_interval_T", "T", "time between trajectory samples (sample j at t = j * this)", sample_interval_T));
    c.push_back(RP_COL(std::int64_t, "contact_offset", "1", "first row of the task in /contacts/points", contact_offset));
    c.push_back(RP_COL(std::int64_t, "contact_capacity", "1", "rows of /contacts/points reserved for the task", contact_capacity));
    c.push_back(RP_COL(std::int64_t, "trace_offset", "1", "first row of the task in /trace/* (its rod k < n_trace is row trace_offset + k)", trace_offset));
    c.push_back(RP_COL(std::int32_t, "n_trace", "1", "traced rods of the task: min(trace_rods, n_rods)", n_trace));
    return c;
  }();
  return cols;
}

// ---------------------------------------------------------------------------------------
// Result fields: what write_task writes for a row. Span: one row per task (Task), one row per
// rod of the task (Rod), trajectory rows (Traj: n_rods x max_samples), contact rows (Contact),
// full-trajectory rows of the traced rods (Trace: n_trace x max_samples).
enum class Span { Task, Rod, Traj, Contact, Trace };

struct Field {
  std::string path;
  Span span;
  int width;  // elements per row (Traj: set from max_samples)
  Ty ty;
  std::size_t strw = 0;
  std::string units, desc;
  bool hashed = true;
  std::function<void(const TaskResult&, unsigned char*)> get_task;  // Span::Task
  std::function<void(TaskResult&, const unsigned char*)> set_task;  // Span::Task (may be empty)
  std::function<void(const RodResult&, unsigned char*)> get_rod;    // Span::Rod
  std::function<void(RodResult&, const unsigned char*)> set_rod;    // Span::Rod
  int traj = -1;  // Traj: 0 z, 1 theta, 2 v_z; Trace: 0 x, 1 y, 2 u_x, 3 u_y, 4 u_z
};

// The TaskResult array behind a Traj or Trace field.
template <class R>
auto& sample_array(R& r, const Field& f) {
  if (f.span == Span::Trace) {
    switch (f.traj) {
      case 0: return r.trace_x_d_L;
      case 1: return r.trace_y_d_L;
      case 2: return r.trace_ux;
      case 3: return r.trace_uy;
      default: return r.trace_uz;
    }
  }
  return f.traj == 0 ? r.traj_z_d_L : f.traj == 1 ? r.traj_theta_deg : r.traj_vz_V;
}
bool per_sample(const Field& f) { return f.span == Span::Traj || f.span == Span::Trace; }

template <class T, class G, class S>
Field task_field(const char* path, int width, const char* units, const char* desc, G g, S s,
                 bool hashed = true) {
  Field f{path, Span::Task, width, ty_of<T>(), 0, units, desc, hashed, g, s, {}, {}, -1};
  return f;
}

template <class T, class G, class S>
Field rod_field(const char* path, int width, const char* units, const char* desc, G g, S s) {
  Field f{path, Span::Rod, width, ty_of<T>(), 0, units, desc, true, {}, {}, g, s, -1};
  return f;
}

template <class T, class M>
constexpr void check_member() {
  static_assert(std::is_same_v<std::remove_cv_t<std::remove_all_extents_t<M>>, T>,
                "store field type differs from the TaskResult member");
}

// A TaskResult member stored as is (scalar or fixed array).
#define RP_TASK(T, path, W, units, desc, member)                                        \
  task_field<T>(                                                                         \
      path, W, units, desc,                                                              \
      [](const TaskResult& r, unsigned char* d) {                                        \
        check_member<T, decltype(r.member)>();                                           \
        static_assert(sizeof(r.member) == sizeof(T) * (W));                              \
        std::memcpy(d, &r.member, sizeof(r.member));                                     \
      },                                                                                 \
      [](TaskResult& r, const unsigned char* s) { std::memcpy(&r.member, s, sizeof(r.member)); })

// A derived per-task value (written, never read back into the TaskResult).
#define RP_DERIVED(path, units, desc, expr)                                              \
  task_field<double>(                                                                    \
      path, 1, units, desc,                                                              \
      [](const TaskResult& r, unsigned char* d) {                                        \
        const double v = (expr);                                                         \
        std::memcpy(d, &v, 8);                                                           \
      },                                                                                 \
      std::function<void(TaskResult&, const unsigned char*)>{})

#define RP_ROD(T, path, W, units, desc, member)                                          \
  rod_field<T>(                                                                          \
      path, W, units, desc,                                                              \
      [](const RodResult& r, unsigned char* d) {                                         \
        check_member<T, decltype(r.member)>();                                           \
        static_assert(sizeof(r.member) == sizeof(T) * (W));                              \
        std::memcpy(d, &r.member, sizeof(r.member));                                     \
      },                                                                                 \
      [](RodResult& r, const unsigned char* s) { std::memcpy(&r.member, s, sizeof(r.member)); })

double ratio(double a, std::int64_t b) { return b > 0 ? a / static_cast<double>(b) : kNaN; }

const std::vector<Field>& result_fields() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    // Per-task scalars.
    f.push_back(task_field<std::int8_t>(
        "tasks/status", 1, "1", "0 pending, 1 done, 2 failed (trust /tasks/completion, not this)",
        [](const TaskResult& r, unsigned char* d) { d[0] = r.status == "done" ? 1 : 2; },
        [](TaskResult& r, const unsigned char* s) { r.status = s[0] == 1 ? "done" : "failed"; }));
    {
      Field fr{"tasks/failure_reason", Span::Task, 1, Ty::Str, kReasonWidth, "", "why the task failed (empty when done)", true,
               [](const TaskResult& r, unsigned char* d) { put_string(d, r.failure_reason, kReasonWidth); },
               [](TaskResult& r, const unsigned char* s) { r.failure_reason = get_string(s, kReasonWidth); },
               {}, {}, -1};
      f.push_back(fr);
      Field fv{"tasks/code_version", Span::Task, 1, Ty::Str, kVersionWidth, "", "rodperc version that computed the task", true,
               [](const TaskResult&, unsigned char* d) { put_string(d, kCodeVersion, kVersionWidth); },
               {}, {}, {}, -1};
      f.push_back(fv);
    }
    f.push_back(task_field<std::int32_t>(
        "tasks/rods_done", 1, "1", "rods with results (n_rods unless the task failed)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = static_cast<std::int32_t>(r.rods.size());
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(RP_TASK(std::int64_t, "tasks/steps", 1, "1", "time steps taken (the longest rod)", steps));
    f.push_back(RP_TASK(std::int64_t, "tasks/rod_steps", 1, "1", "rod-steps integrated (frozen rods excluded)", rod_steps));
    f.push_back(RP_TASK(double, "tasks/t_reached_T", 1, "T", "time reached", t_reached_T));
    f.push_back(RP_TASK(std::int64_t, "tasks/kinetic_stats_samples", 1, "1", "samples in the kinetic statistics", kinetic_stats_samples));
    f.push_back(task_field<std::int64_t>(
        "tasks/contact_count", 1, "1", "rows of /contacts/points holding this task's contact points",
        [](const TaskResult& r, unsigned char* d) {
          const std::int64_t v = static_cast<std::int64_t>(r.contact_points.size() / 3);
          std::memcpy(d, &v, 8);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(task_field<std::int32_t>(
        "tasks/trapped", 1, "1", "rods trapped (derived from /rods/trapped)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = r.trapped_count();
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(task_field<std::int32_t>(
        "tasks/arrested", 1, "1", "rods arrested: trapped or caged (derived from /rods/arrested)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = r.arrested_count();
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(task_field<std::int32_t>(
        "tasks/caged", 1, "1", "rods caged (derived from /rods/caged)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = r.caged_count();
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(task_field<std::int32_t>(
        "tasks/unpaused", 1, "1", "rods unpaused (derived from /rods/unpaused)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = r.unpaused_count();
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(RP_DERIVED("tasks/trap_depth_mean_d_L", "d_L", "mean trap depth (NaN if none trapped; derived)", r.trap_depth_mean_d_L()));
    f.push_back(task_field<double>("tasks/wall_s", 1, "s", "wall time of the task (not covered by the checksum)",
                                   [](const TaskResult& r, unsigned char* d) { std::memcpy(d, &r.wall_s, 8); },
                                   [](TaskResult& r, const unsigned char* s) { std::memcpy(&r.wall_s, s, 8); }, false));
    // (tasks/rank is written by write_task from its argument: not a TaskResult member.)
    // Percolating statistics.
    f.push_back(RP_TASK(std::int64_t, "perc/samples", 1, "1", "percolating samples", perc.samples));
    f.push_back(RP_TASK(std::int64_t, "perc/samples_in_contact", 1, "1", "percolating samples with at least one contact", perc.samples_in_contact));
    f.push_back(RP_TASK(std::int64_t, "perc/theta_hist", kThetaBins, "1", "histogram of the rod polar angle theta, 0..90 deg (attribute bin_edges_deg)", perc.theta_hist));
    f.push_back(RP_TASK(double, "perc/vz_sum_by_theta_V", kThetaBins, "V", "sum of v_z per theta bin (mean = this / theta_hist)", perc.vz_sum_by_theta_V));
    f.push_back(RP_TASK(std::int64_t, "perc/contact_angle_hist", kContactAngleBins, "1", "histogram of the contact polar angle on the bed sphere, 0..180 deg from +z (attribute bin_edges_deg)", perc.contact_angle_hist));
    f.push_back(RP_TASK(double, "perc/Z_sum", 1, "1", "sum of the contact number Z over percolating samples", perc.Z_sum));
    f.push_back(RP_TASK(double, "perc/v_sum_V", 3, "V", "sum of v (x, y, z)", perc.v_sum));
    f.push_back(RP_TASK(double, "perc/vv_sum_V2", 6, "V^2", "sum of v v^T (xx, yy, zz, xy, xz, yz)", perc.vv_sum));
    f.push_back(RP_TASK(double, "perc/v2v_sum_V3", 3, "V^3", "sum of |v|^2 v", perc.v2v_sum));
    f.push_back(RP_TASK(double, "perc/v4_sum_V4", 1, "V^4", "sum of |v|^4", perc.v4_sum));
    f.push_back(RP_TASK(double, "perc/omega2_sum_T2", 1, "1/T^2", "sum of |omega|^2", perc.omega2_sum));
    f.push_back(RP_TASK(double, "perc/Erot2_sum", 1, "(m_L g d_L)^2", "sum of (I_perp omega^2 / 2)^2", perc.Erot2_sum));
    f.push_back(RP_DERIVED("perc/Z_mean", "1", "<Z> over all percolating samples (derived)", ratio(r.perc.Z_sum, r.perc.samples)));
    f.push_back(RP_DERIVED("perc/Z_mean_in_contact", "1", "<Z> over percolating samples in contact (derived)", ratio(r.perc.Z_sum, r.perc.samples_in_contact)));
    f.push_back(RP_DERIVED("perc/Krot_over_Ktra", "1", "RMS rotational / RMS translational kinetic energy about the mean velocity (derived)", r.Krot_over_Ktra()));
    f.push_back(RP_DERIVED("perc/v_rms_V", "V", "RMS of |v - <v>| (derived)", r.v_rms_V()));
    f.push_back(RP_DERIVED("perc/omega_rms_T", "1/T", "RMS of |omega| (derived)", r.omega_rms_T()));
    // Per rod.
    f.push_back(RP_ROD(std::uint8_t, "rods/trapped", 1, "1", "1: trapped (confirmed, or still stopped at the end)", trapped));
    f.push_back(RP_ROD(double, "rods/trap_time_T", 1, "T", "start of the trap window (-1: not trapped)", trap_time_T));
    f.push_back(RP_ROD(double, "rods/trap_depth_d_L", 1, "d_L", "-z at the start of the trap window", trap_depth_d_L));
    f.push_back(RP_ROD(std::int32_t, "rods/Z_trap", 1, "1", "constituent-bed-sphere contacts at trap", Z_trap));
    f.push_back(RP_ROD(std::int32_t, "rods/distinct_trap", 1, "1", "distinct bed spheres touched at trap", distinct_trap));
    f.push_back(RP_ROD(double, "rods/theta_trap_deg", 1, "deg", "polar angle of the axis at trap, folded to [0, 90]", theta_trap_deg));
    f.push_back(RP_ROD(double, "rods/psi_trap_deg", 1, "deg", "azimuth of the axis at trap, [-180, 180]", psi_trap_deg));
    f.push_back(RP_ROD(double, "rods/contact_polar_trap_deg", kTrapContactSlots, "deg", "polar angle on the bed sphere of each contact at trap (first Z_trap valid, NaN padded)", contact_polar_trap_deg));
    f.push_back(RP_ROD(double, "rods/entry_time_T", 1, "T", "centre of mass first crosses z = 0 (-1: never)", entry_time_T));
    f.push_back(RP_ROD(double, "rods/inst_trap_time_T", 1, "T", "paper's instantaneous criterion: first sample in the bed with |v_z| below threshold (-1: never)", inst_trap_time_T));
    f.push_back(RP_ROD(double, "rods/inst_trap_depth_d_L", 1, "d_L", "depth at the instantaneous criterion", inst_trap_depth_d_L));
    f.push_back(RP_ROD(std::int32_t, "rods/false_stops", 1, "1", "window criterion met, then moved on", false_stops));
    f.push_back(RP_ROD(double, "rods/final_z_d_L", 1, "d_L", "z of the centre at the end (unwrapped)", final_z_d_L));
    f.push_back(RP_ROD(std::uint8_t, "rods/frozen", 1, "1", "1: confirmed and no longer integrated", frozen));
    f.push_back(RP_ROD(double, "rods/arrest_time_T", 1, "T", "earliest time after which the centre stays within eps_arrest of its final position", arrest_time_T));
    f.push_back(RP_ROD(double, "rods/arrest_depth_d_L", 1, "d_L", "-z at arrest_time", arrest_depth_d_L));
    f.push_back(RP_ROD(std::uint8_t, "rods/arrested", 1, "1", "1: trapped or caged", arrested));
    f.push_back(RP_ROD(std::uint8_t, "rods/caged", 1, "1", "1: not trapped, at rest for at least rest_time at the end of the run", caged));
    f.push_back(RP_ROD(std::uint8_t, "rods/unpaused", 1, "1", "1: rested for rest_time, then descended more than unpause_descent", unpaused));
    f.push_back(RP_ROD(std::int32_t, "rods/Z_end", 1, "1", "contacts at the end of integration (run end or freeze)", Z_end));
    f.push_back(RP_ROD(std::int32_t, "rods/distinct_end", 1, "1", "distinct bed spheres touched at the end of integration", distinct_end));
    f.push_back(RP_ROD(double, "rods/theta_end_deg", 1, "deg", "axis polar angle at the end of integration, folded to [0, 90]", theta_end_deg));
    // Trajectories and contact points.
    Field tz{"traj/z_d_L", Span::Traj, 0, Ty::F32, 0, "d_L", "centre height z per rod per sample (unwrapped; NaN past n_samples)", true, {}, {}, {}, {}, 0};
    Field tt{"traj/theta_deg", Span::Traj, 0, Ty::F32, 0, "deg", "axis polar angle folded to [0, 90] per rod per sample", true, {}, {}, {}, {}, 1};
    Field tv{"traj/vz_V", Span::Traj, 0, Ty::F32, 0, "V", "v_z per rod per sample", true, {}, {}, {}, {}, 2};
    f.push_back(tz);
    f.push_back(tt);
    f.push_back(tv);
    Field cp{"contacts/points", Span::Contact, 3, Ty::F32, 0, "1", "contact points of percolating samples: unit vectors from the bed sphere centre (x, y, z); NaN past contact_count", true, {}, {}, {}, {}, -1};
    f.push_back(cp);
    // Full trajectories of the traced rods (RunParams::trace_rods): 20 bytes per rod-sample.
    const char* tnames[5] = {"trace/x_d_L", "trace/y_d_L", "trace/ux", "trace/uy", "trace/uz"};
    const char* tunits[5] = {"d_L", "d_L", "1", "1", "1"};
    const char* tdesc[5] = {
        "centre x per traced rod per sample (unwrapped: the bed repeats with period Lx; NaN past n_samples)",
        "centre y per traced rod per sample (unwrapped: the bed repeats with period Ly; NaN past n_samples)",
        "axis u_x per traced rod per sample (unit vector, not folded; theta = acos|u_z|)",
        "axis u_y per traced rod per sample", "axis u_z per traced rod per sample"};
    for (int k = 0; k < 5; ++k) {
      Field tr{tnames[k], Span::Trace, 0, Ty::F32, 0, tunits[k], tdesc[k], true, {}, {}, {}, {}, k};
      f.push_back(tr);
    }
    return f;
  }();
  return fields;
}

// Unused buffers of a Rod or Traj span (rows of rods that never ran, samples past n_samples)
// are NaN for floating types and 0 otherwise.
void pad(unsigned char* p, std::size_t n_elems, Ty ty) {
  if (ty == Ty::F64) {
    for (std::size_t i = 0; i < n_elems; ++i) std::memcpy(p + 8 * i, &kNaN, 8);
  } else if (ty == Ty::F32) {
    const float nf = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < n_elems; ++i) std::memcpy(p + 4 * i, &nf, 4);
  } else {
    std::memset(p, 0, n_elems * elem_size(ty, 0));
  }
}

}  // namespace

// =========================================================================================
class StoreFile {
 public:
  std::string path;
  Hid file;
  bool parallel = false;
  int rank = 0;
  bool writable = false;
  StoreInfo info;
  std::vector<Hid> field_dsets;  // parallel to result_fields()
  Hid completion, attempts, rank_dset, beds_group;

  ~StoreFile() {
    try {
      close();
    } catch (...) {
    }
  }

  // Closes every handle, even after a failure, then reports the first failure: a write that
  // HDF5 still held (a full disk) must not pass as a clean close.
  void close() {
    if (!file.valid()) return;
    herr_t bad = 0;
    std::string first = "";
    auto note = [&](herr_t st, const char* what) {
      if (st < 0 && bad == 0) {
        bad = st;
        first = what;
      }
    };
    if (writable && !parallel) note(H5Fflush(file, H5F_SCOPE_LOCAL), "flushing");
    for (Hid& d : field_dsets) note(H5Dclose(d.release()), "closing a dataset");
    field_dsets.clear();
    for (Hid* d : {&completion, &attempts, &rank_dset})
      if (d->valid()) note(H5Dclose(d->release()), "closing a dataset");
    if (beds_group.valid()) note(H5Gclose(beds_group.release()), "closing /beds");
    note(H5Fclose(file.release()), "closing the file");
    if (bad < 0) h5::fail(first, path);
  }

  // Row geometry of a span for the task `row`.
  hsize_t rows(const Field& f, const TaskLayout& t) const {
    switch (f.span) {
      case Span::Task: return 1;
      case Span::Rod: case Span::Traj: return static_cast<hsize_t>(t.n_rods);
      case Span::Contact: return static_cast<hsize_t>(t.contact_capacity);
      case Span::Trace: return static_cast<hsize_t>(t.n_trace);
    }
    return 0;
  }
  hsize_t width(const Field& f) const {
    return per_sample(f) ? static_cast<hsize_t>(info.max_samples) : static_cast<hsize_t>(f.width);
  }
  hsize_t first(const Field& f, int row, const TaskLayout& t) const {
    switch (f.span) {
      case Span::Task: return static_cast<hsize_t>(row);
      case Span::Rod: case Span::Traj: return static_cast<hsize_t>(t.rod_offset);
      case Span::Contact: return static_cast<hsize_t>(t.contact_offset);
      case Span::Trace: return static_cast<hsize_t>(t.trace_offset);
    }
    return 0;
  }
  bool two_d(const Field& f) const { return per_sample(f) || f.width > 1 || f.span == Span::Contact; }

  void slab(bool write, std::size_t fi, int row, void* buf) {
    const Field& f = result_fields()[fi];
    const TaskLayout& t = info.tasks[row];
    const TypePair tp = types_of(f.ty, f.strw);
    std::vector<hsize_t> start{first(f, row, t)}, count{rows(f, t)};
    if (two_d(f)) {
      start.push_back(0);
      count.push_back(width(f));
    }
    if (write)
      h5::write_slab(field_dsets[fi], tp.mem, start, count, buf, path);
    else
      h5::read_slab(field_dsets[fi], tp.mem, start, count, buf, path);
  }

  std::size_t buffer_bytes(std::size_t fi, const TaskLayout& t) const {
    const Field& f = result_fields()[fi];
    return static_cast<std::size_t>(rows(f, t) * width(f)) * elem_size(f.ty, f.strw);
  }

  std::array<std::uint64_t, 4> read_record(hid_t dset, hsize_t row) {
    std::array<std::uint64_t, 4> r{};
    h5::read_slab(dset, H5T_NATIVE_UINT64, {row, 0}, {1, 4}, r.data(), path);
    return r;
  }
  void write_record(hid_t dset, hsize_t row, const std::array<std::uint64_t, 4>& r) {
    h5::write_slab(dset, H5T_NATIVE_UINT64, {row, 0}, {1, 4}, r.data(), path);
  }

  void require_row(int row) const {
    if (row < 0 || row >= static_cast<int>(info.tasks.size()))
      throw InputError("task row " + std::to_string(row) + " is outside the store's " +
                       std::to_string(info.tasks.size()) + " tasks ('" + path + "')");
  }
  void require_writable() const {
    if (!writable) throw RuntimeFailure("store '" + path + "' is open read-only");
  }

  // Packs a result into one buffer per field.
  std::vector<std::vector<unsigned char>> pack(int row, const TaskResult& r) const {
    const TaskLayout& t = info.tasks[row];
    const auto& fields = result_fields();
    std::vector<std::vector<unsigned char>> bufs(fields.size());
    const int rods_done = static_cast<int>(r.rods.size());
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      const Field& f = fields[fi];
      auto& b = bufs[fi];
      b.assign(buffer_bytes(fi, t), 0);
      const std::size_t es = elem_size(f.ty, f.strw);
      switch (f.span) {
        case Span::Task:
          f.get_task(r, b.data());
          break;
        case Span::Rod: {
          const std::size_t rowb = es * static_cast<std::size_t>(f.width);
          for (int i = 0; i < t.n_rods; ++i) {
            if (i < rods_done)
              f.get_rod(r.rods[i], b.data() + rowb * i);
            else
              pad(b.data() + rowb * i, static_cast<std::size_t>(f.width), f.ty);
          }
          break;
        }
        case Span::Traj:
        case Span::Trace: {
          const std::vector<float>& src = sample_array(r, f);
          const std::size_t w = static_cast<std::size_t>(info.max_samples), ns = static_cast<std::size_t>(t.n_samples);
          for (std::size_t i = 0; i < static_cast<std::size_t>(rows(f, t)); ++i) {
            unsigned char* dst = b.data() + 4 * w * i;
            std::memcpy(dst, src.data() + ns * i, 4 * ns);
            pad(dst + 4 * ns, w - ns, Ty::F32);
          }
          break;
        }
        case Span::Contact: {
          const std::size_t n = r.contact_points.size();
          std::memcpy(b.data(), r.contact_points.data(), 4 * n);
          pad(b.data() + 4 * n, static_cast<std::size_t>(t.contact_capacity) * 3 - n, Ty::F32);
          break;
        }
      }
    }
    return bufs;
  }

  void check_result(int row, const TaskResult& r) const {
    const TaskLayout& t = info.tasks[row];
    auto bad = [&](const std::string& what) {
      throw RuntimeFailure("store '" + path + "', task row " + std::to_string(row) + " (id " + t.id +
                           "): " + what);
    };
    if (r.status != "done" && r.status != "failed") bad("result status '" + r.status + "' is neither done nor failed");
    if (r.input.size_ratio != t.input.size_ratio || r.input.A != t.input.A || r.input.seed != t.input.seed ||
        r.input.n != t.input.n || r.input.run.n_rods != t.input.run.n_rods)
      bad("the result is for another task (R, A, n, seed or rods differ)");
    if (static_cast<int>(r.rods.size()) > t.n_rods) bad("more rods in the result than the layout holds");
    if (r.n_samples != t.n_samples)
      bad("the result has " + std::to_string(r.n_samples) + " samples per rod, the layout " +
          std::to_string(t.n_samples));
    const std::size_t want = static_cast<std::size_t>(t.n_rods) * static_cast<std::size_t>(t.n_samples);
    if (r.traj_z_d_L.size() != want || r.traj_theta_deg.size() != want || r.traj_vz_V.size() != want)
      bad("trajectory arrays are not rods x samples (a partial rod range cannot be stored)");
    if (r.n_trace != t.n_trace)
      bad("the result traces " + std::to_string(r.n_trace) + " rods, the layout " + std::to_string(t.n_trace));
    const std::size_t want_trace = static_cast<std::size_t>(t.n_trace) * static_cast<std::size_t>(t.n_samples);
    for (const auto* v : {&r.trace_x_d_L, &r.trace_y_d_L, &r.trace_ux, &r.trace_uy, &r.trace_uz})
      if (v->size() != want_trace) bad("full-trajectory arrays are not traced rods x samples");
    if (r.contact_points.size() % 3 != 0 ||
        r.contact_points.size() / 3 > static_cast<std::size_t>(t.contact_capacity))
      bad("contact points exceed the capacity of the row");
  }

  // Hash of the hashed buffers.
  std::uint64_t digest(int row, std::uint64_t state, const std::vector<std::vector<unsigned char>>& bufs,
                       const std::vector<bool>& use, std::uint64_t& bytes) const {
    Hash64 h;
    h.add(info.tasks[row].id.data(), info.tasks[row].id.size());
    h.add_u64(state);
    bytes = 0;
    const auto& fields = result_fields();
    const TaskLayout& t = info.tasks[row];
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      if (!fields[fi].hashed || !use[fi]) continue;
      if (per_sample(fields[fi])) {
        // The samples of each rod, not the padding up to the store's max_samples: the
        // checksum is then the same in every store holding the task.
        const std::size_t w = 4 * static_cast<std::size_t>(info.max_samples), k = 4 * static_cast<std::size_t>(t.n_samples);
        const std::size_t nrow = static_cast<std::size_t>(rows(fields[fi], t));
        for (std::size_t i = 0; i < nrow; ++i) h.add(bufs[fi].data() + w * i, k);
        bytes += k * nrow;
        continue;
      }
      h.add(bufs[fi].data(), bufs[fi].size());
      bytes += bufs[fi].size();
    }
    return h.digest();
  }

  static std::vector<bool> no_data_fields() {
    const auto& fields = result_fields();
    std::vector<bool> use(fields.size(), false);
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      const std::string& p = fields[fi].path;
      use[fi] = p == "tasks/status" || p == "tasks/failure_reason" || p == "tasks/code_version";
    }
    return use;
  }

  void write_rank(int row, int r) {
    const std::int32_t v = r;
    h5::write_slab(rank_dset, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &v, path);
  }

  void write_task(int row, const TaskResult& r, int rk) {
    require_writable();
    require_row(row);
    check_result(row, r);
    auto bufs = pack(row, r);
    const std::uint64_t state = r.status == "done" ? detail::kRecDone : detail::kRecFailedWithData;
    const std::vector<bool> all(bufs.size(), true);
    std::uint64_t bytes = 0;
    const std::uint64_t hash = digest(row, state, bufs, all, bytes);
    // 1. invalidate, 2. data, 3. record.
    write_record(completion, static_cast<hsize_t>(row), {0, 0, 0, 0});
    write_rank(row, rk);
    for (std::size_t fi = 0; fi < bufs.size(); ++fi) slab(true, fi, row, bufs[fi].data());
    write_record(completion, static_cast<hsize_t>(row), {detail::kRecordMagic, hash, state, bytes});
  }

  void mark_failed(int row, const std::string& reason, int rk) {
    require_writable();
    require_row(row);
    TaskResult r;
    r.status = "failed";
    r.failure_reason = reason.substr(0, kReasonWidth);
    const auto use = no_data_fields();
    const auto& fields = result_fields();
    std::vector<std::vector<unsigned char>> bufs(fields.size());
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      if (!use[fi]) continue;
      bufs[fi].assign(buffer_bytes(fi, info.tasks[row]), 0);
      fields[fi].get_task(r, bufs[fi].data());
    }
    std::uint64_t bytes = 0;
    const std::uint64_t hash = digest(row, detail::kRecFailedNoData, bufs, use, bytes);
    write_record(completion, static_cast<hsize_t>(row), {0, 0, 0, 0});
    write_rank(row, rk);
    for (std::size_t fi = 0; fi < fields.size(); ++fi)
      if (use[fi]) slab(true, fi, row, bufs[fi].data());
    write_record(completion, static_cast<hsize_t>(row), {detail::kRecordMagic, hash, detail::kRecFailedNoData, bytes});
  }

  void begin_task(int row) {
    require_writable();
    require_row(row);
    std::int32_t a = 0;
    h5::read_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
    ++a;
    h5::write_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
  }

  // Reads the buffers a record covers; returns the verified status.
  TaskStatus verify(int row, std::vector<std::vector<unsigned char>>* out = nullptr) {
    require_row(row);
    TaskStatus st;
    {
      std::int32_t a = 0;
      h5::read_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
      st.attempts = a;
    }
    const auto rec = read_record(completion, static_cast<hsize_t>(row));
    if (rec[0] == 0 && rec[1] == 0 && rec[2] == 0 && rec[3] == 0) return st;  // pending
    if (rec[0] != detail::kRecordMagic || rec[2] < detail::kRecDone || rec[2] > detail::kRecFailedNoData) {
      st.state = TaskState::Corrupt;
      st.detail = "completion record is garbled";
      return st;
    }
    const auto& fields = result_fields();
    std::vector<bool> use = rec[2] == detail::kRecFailedNoData ? no_data_fields() : std::vector<bool>(fields.size(), true);
    std::vector<std::vector<unsigned char>> bufs(fields.size());
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      if (!use[fi]) continue;
      if (!fields[fi].hashed && !out) continue;
      bufs[fi].assign(buffer_bytes(fi, info.tasks[row]), 0);
      slab(false, fi, row, bufs[fi].data());
    }
    std::uint64_t bytes = 0;
    const std::uint64_t hash = digest(row, rec[2], bufs, use, bytes);
    if (hash != rec[1] || bytes != rec[3]) {
      st.state = TaskState::Corrupt;
      st.detail = "checksum mismatch: the task's data are incomplete or were overwritten after completion";
      return st;
    }
    st.checksum = hash;
    if (rec[2] == detail::kRecDone) {
      st.state = TaskState::Done;
    } else {
      st.state = TaskState::Failed;
      for (std::size_t fi = 0; fi < fields.size(); ++fi)
        if (fields[fi].path == "tasks/failure_reason") st.detail = get_string(bufs[fi].data(), kReasonWidth);
    }
    if (out) *out = std::move(bufs);
    return st;
  }

  TaskResult read_task(int row) {
    std::vector<std::vector<unsigned char>> bufs;
    const TaskStatus st = verify(row, &bufs);
    const TaskLayout& t = info.tasks[row];
    if (st.state == TaskState::Pending || st.state == TaskState::Corrupt)
      throw RuntimeFailure("store '" + path + "': task row " + std::to_string(row) + " (id " + t.id + ") is " +
                           to_string(st.state) + (st.detail.empty() ? "" : ": " + st.detail));
    TaskResult r;
    r.input = t.input;
    r.geometry = t.geometry;
    r.bed_id = t.bed_id;
    const auto& fields = result_fields();
    auto idx = [&](const char* p) {
      for (std::size_t fi = 0; fi < fields.size(); ++fi)
        if (fields[fi].path == p) return fi;
      throw std::logic_error(p);
    };
    for (std::size_t fi = 0; fi < fields.size(); ++fi)
      if (fields[fi].span == Span::Task && fields[fi].set_task && !bufs[fi].empty()) fields[fi].set_task(r, bufs[fi].data());
    if (bufs[idx("rods/trapped")].empty()) return r;  // failed without data
    std::int32_t rods_done = 0;
    std::memcpy(&rods_done, bufs[idx("tasks/rods_done")].data(), 4);
    std::int64_t ncp = 0;
    std::memcpy(&ncp, bufs[idx("tasks/contact_count")].data(), 8);
    r.rods.resize(static_cast<std::size_t>(rods_done));
    r.n_samples = t.n_samples;
    r.n_trace = t.n_trace;
    const std::size_t ns = static_cast<std::size_t>(t.n_samples), w = static_cast<std::size_t>(info.max_samples);
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      const Field& f = fields[fi];
      const std::size_t es = elem_size(f.ty, f.strw);
      if (f.span == Span::Rod) {
        for (int i = 0; i < rods_done; ++i) f.set_rod(r.rods[i], bufs[fi].data() + es * f.width * i);
      } else if (per_sample(f)) {
        std::vector<float>& dst = sample_array(r, f);
        const std::size_t nrow = static_cast<std::size_t>(rows(f, t));
        dst.resize(ns * nrow);
        for (std::size_t i = 0; i < nrow; ++i)
          std::memcpy(dst.data() + ns * i, bufs[fi].data() + 4 * w * i, 4 * ns);
      } else if (f.span == Span::Contact) {
        r.contact_points.resize(static_cast<std::size_t>(ncp) * 3);
        std::memcpy(r.contact_points.data(), bufs[fi].data(), 4 * r.contact_points.size());
      }
    }
    return r;
  }

  // ---- creation ----
  void create(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm);
  void open(const std::string& p, bool write, MPI_Comm comm);
  void open_datasets();
  void read_info();
};

StoreInfo plan_layout(const StoreLayoutSpec& spec) {
  StoreInfo info;
  info.format = kFormat;
  info.format_version = kStoreFormatVersion;
  info.code_version = kCodeVersion;
  info.kind = spec.kind;
  info.material = spec.material;
  info.beds = spec.beds;
  for (std::size_t b = 0; b < spec.beds.size(); ++b) {
    const BedSlot& s = spec.beds[b];
    if (s.id.empty() || s.id.size() > kIdWidth || s.id.find('/') != std::string::npos || s.id == "." || s.id == "..")
      throw InputError("bed " + std::to_string(b) + ": id '" + s.id + "' must be 1 to " + std::to_string(kIdWidth) +
                       " characters without '/'");
    if (s.n_spheres < 1) throw InputError("bed '" + s.id + "': needs at least one sphere");
    for (std::size_t c = 0; c < b; ++c)
      if (spec.beds[c].id == s.id) throw InputError("bed id '" + s.id + "' appears twice");
  }
  std::int64_t rod_off = 0, cont_off = 0, trace_off = 0;
  int max_samples = 0;
  std::unordered_set<std::string> ids;
  for (std::size_t i = 0; i < spec.tasks.size(); ++i) {
    const TaskSlot& s = spec.tasks[i];
    const std::string who = "task " + std::to_string(i) + " (id " + s.id + ")";
    if (s.id.empty() || s.id.size() > kIdWidth)
      throw InputError(who + ": the id must be 1 to " + std::to_string(kIdWidth) + " characters");
    if (s.bed_index < 0 || s.bed_index >= static_cast<int>(spec.beds.size()))
      throw InputError(who + ": bed_index " + std::to_string(s.bed_index) + " is outside the store's " +
                       std::to_string(spec.beds.size()) + " beds");
    if (!same_material(s.input.material, spec.material))
      throw InputError(who + ": its material differs from the store's (one material per store)");
    TaskLayout t;
    t.id = s.id;
    t.input = s.input;
    t.bed_index = s.bed_index;
    t.bed_id = spec.beds[s.bed_index].id;
    try {
      t.geometry = task_geometry(s.input);
    } catch (const InputError& e) {
      throw InputError(who + ": " + e.what());
    }
    t.input.n = t.geometry.n;
    const TaskSampling smp = task_sampling(s.input.run, t.geometry);
    // In doubles first: n_samples is an int and overflows before it can be compared.
    const double approx_samples = s.input.run.t_end_T / std::max(s.input.run.sample_dt_T, t.geometry.dt_T);
    if (smp.n_samples > 100000000 || smp.n_samples < 1 || approx_samples > 1e8)
      throw InputError(who + ": t_end_T = " + std::to_string(s.input.run.t_end_T) + " with sample_dt_T = " +
                       std::to_string(s.input.run.sample_dt_T) + " gives about " +
                       std::to_string(static_cast<long long>(approx_samples)) + " trajectory samples per rod: at most 100000000 (lower t_end_T or raise sample_dt_T)");
    t.n_rods = s.input.run.n_rods;
    t.n_samples = smp.n_samples;
    t.sample_interval_T = smp.interval_T;
    t.rod_offset = rod_off;
    t.contact_offset = cont_off;
    t.contact_capacity = static_cast<std::int64_t>(t.n_rods) * s.input.run.contact_sample_per_rod;
    t.trace_offset = trace_off;
    t.n_trace = std::min(t.n_rods, s.input.run.trace_rods);
    rod_off += t.n_rods;
    cont_off += t.contact_capacity;
    trace_off += t.n_trace;
    max_samples = std::max(max_samples, t.n_samples);
    // A set, not a scan of the rows before: a large task table must not take O(n^2).
    if (!ids.insert(s.id).second) throw InputError(who + ": the id appears twice in the task table");
    info.tasks.push_back(std::move(t));
  }
  info.n_rods_total = rod_off;
  info.contact_capacity_total = cont_off;
  info.n_trace_total = trace_off;
  info.max_samples = max_samples;
  return info;
}

namespace {

bool use_parallel(MPI_Comm comm) {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  if (!init || fin) return false;
  if (comm == MPI_COMM_NULL) return false;
  int size = 1;
  MPI_Comm_size(comm, &size);
  return size > 1;
}

int rank_of(MPI_Comm comm, bool parallel) {
  if (!parallel) return 0;
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

}  // namespace

void StoreFile::create(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm) {
  h5::init();
  path = p;
  info = plan_layout(spec);
  info.path = p;
  parallel = use_parallel(comm);
  rank = rank_of(comm, parallel);
  writable = true;
  Hid fapl = h5::file_access(parallel, comm, path);
  file = Hid(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  if (!file.valid()) {
    const std::string why = h5::last_error();
    throw InputError("cannot create store '" + path + "'" + (why.empty() ? "" : ": " + why) +
                     " (is the directory writable?)");
  }
  const std::string& F = path;
  const std::size_t nt = info.tasks.size();
  const hsize_t ntasks = nt;

  // Root attributes.
  h5::attr(file, "format", kFormat, F);
  h5::attr(file, "format_version", kStoreFormatVersion, F);
  h5::attr(file, "code_version", kCodeVersion, F);
  h5::attr(file, "kind", info.kind, F);
  h5::attr(file, "n_tasks", static_cast<std::int64_t>(nt), F);
  h5::attr(file, "n_beds", static_cast<std::int64_t>(info.beds.size()), F);
  h5::attr(file, "n_rods_total", info.n_rods_total, F);
  h5::attr(file, "max_samples", info.max_samples, F);
  h5::attr(file, "contact_capacity_total", info.contact_capacity_total, F);
  h5::attr(file, "n_trace_total", info.n_trace_total, F);
  detail::write_material_attrs(file, info.material, F);
  h5::attr(file, "unit_length", "d_L (bed sphere diameter, attribute d_L_cm)", F);
  h5::attr(file, "unit_time", "T = sqrt(d_L / g) (attribute T_s)", F);
  h5::attr(file, "unit_velocity", "V = sqrt(g d_L) (attribute V_cm_s)", F);
  h5::attr(file, "unit_mass", "m_L = rho pi d_L^3 / 6 (attribute m_L_g)", F);
  h5::attr(file, "unit_angle", "deg", F);
  h5::attr(file, "completion_magic", static_cast<std::int64_t>(detail::kRecordMagic), F);
  h5::attr(file, "checksum", "XXH64 (seed 0) of the task id, the record state (u64 LE) and the bytes of every hashed dataset slice of the task, in the order of docs/store_layout.md", F);
  h5::attr(file, "layout_doc", "docs/store_layout.md of rodperc", F);

  Hid g_tasks = h5::create_group(file, "tasks", F);
  Hid g_rods = h5::create_group(file, "rods", F);
  Hid g_traj = h5::create_group(file, "traj", F);
  Hid g_perc = h5::create_group(file, "perc", F);
  Hid g_cont = h5::create_group(file, "contacts", F);
  Hid g_trace = h5::create_group(file, "trace", F);
  beds_group = h5::create_group(file, "beds", F);
  Hid g_meta = h5::create_group(file, "meta", F);

  // Task table columns.
  const auto& cols = table_columns();
  std::vector<Hid> col_dsets;
  for (const Column& c : cols) {
    TypePair tp = types_of(c.ty, c.strw);
    col_dsets.push_back(h5::create_dataset(g_tasks, c.name, tp.file, {ntasks}, c.units, c.desc, F));
  }
  attempts = h5::create_dataset(g_tasks, "attempts", H5T_STD_I32LE, {ntasks}, "1",
                                "times a worker started the task (not covered by the checksum)", F);
  rank_dset = h5::create_dataset(g_tasks, "rank", H5T_STD_I32LE, {ntasks}, "1",
                                 "MPI rank that wrote the result (not covered by the checksum)", F);
  completion = h5::create_dataset(g_tasks, "completion", H5T_STD_U64LE, {ntasks, 4}, "1",
                                  "completion record [magic, checksum, state (1 done, 2 failed with data, 3 failed without data), bytes hashed]; all 0: pending", F);
  // Result datasets.
  for (const Field& f : result_fields()) {
    TypePair tp = types_of(f.ty, f.strw);
    std::vector<hsize_t> dims;
    switch (f.span) {
      case Span::Task: dims = {ntasks}; break;
      case Span::Rod: case Span::Traj: dims = {static_cast<hsize_t>(info.n_rods_total)}; break;
      case Span::Contact: dims = {static_cast<hsize_t>(info.contact_capacity_total)}; break;
      case Span::Trace: dims = {static_cast<hsize_t>(info.n_trace_total)}; break;
    }
    if (two_d(f)) dims.push_back(width(f));
    Hid d = h5::create_dataset(file, f.path, tp.file, dims, f.units, f.desc, F);
    if (f.path == "perc/theta_hist" || f.path == "perc/vz_sum_by_theta_V") {
      std::vector<double> e;
      for (int i = 0; i <= kThetaBins; ++i) e.push_back(90.0 * i / kThetaBins);
      h5::attr(d, "bin_edges_deg", e, F);
    } else if (f.path == "perc/contact_angle_hist") {
      std::vector<double> e;
      for (int i = 0; i <= kContactAngleBins; ++i) e.push_back(180.0 * i / kContactAngleBins);
      h5::attr(d, "bin_edges_deg", e, F);
    }
    field_dsets.push_back(std::move(d));
  }
  Hid rod_task = h5::create_dataset(g_rods, "task_row", H5T_STD_I32LE, {static_cast<hsize_t>(info.n_rods_total)}, "1",
                                    "row of /tasks of each rod", F);
  Hid rod_index = h5::create_dataset(g_rods, "rod", H5T_STD_I32LE, {static_cast<hsize_t>(info.n_rods_total)}, "1",
                                     "index of the rod within its task (its random stream)", F);
  // Beds.
  std::vector<std::string> bed_ids;
  for (const BedSlot& b : info.beds) bed_ids.push_back(b.id);
  Hid ids_type = h5::string_type(kIdWidth);
  Hid bed_ids_d = h5::create_dataset(beds_group, "ids", ids_type, {static_cast<hsize_t>(bed_ids.size())}, "",
                                     "bed ids; bed b lives in /beds/<ids[b]>", F);
  for (const BedSlot& b : info.beds) detail::create_bed_group(beds_group, b, F);
  // Meta text.
  std::vector<std::pair<Hid, std::string>> metas;
  for (const auto& [name, text] : spec.meta) {
    if (name.empty() || name.find('/') != std::string::npos) throw InputError("meta name '" + name + "' is invalid");
    Hid st = h5::string_type(text.size());
    Hid space(h5::check(H5Screate(H5S_SCALAR), "H5Screate", F));
    Hid dcpl = h5::dataset_create_plist(F);
    Hid d(h5::check(H5Dcreate2(g_meta, name.c_str(), st, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "creating /meta/" + name, F));
    metas.emplace_back(std::move(d), text);
  }

  // Rank 0 writes the static content.
  if (rank == 0) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const std::size_t es = elem_size(cols[c].ty, cols[c].strw);
      std::vector<unsigned char> buf(es * nt, 0);
      for (std::size_t i = 0; i < nt; ++i) cols[c].get(info.tasks[i], buf.data() + es * i);
      TypePair tp = types_of(cols[c].ty, cols[c].strw);
      if (nt) h5::check_status(H5Dwrite(col_dsets[c], tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "writing /tasks/" + cols[c].name, F);
    }
    if (nt) {
      std::vector<std::int32_t> zeros(nt, 0);
      std::vector<std::uint64_t> rec(4 * nt, 0);
      h5::check_status(H5Dwrite(attempts, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data()), "writing /tasks/attempts", F);
      std::vector<std::int32_t> minus(nt, -1);
      h5::check_status(H5Dwrite(rank_dset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, minus.data()), "writing /tasks/rank", F);
      h5::check_status(H5Dwrite(completion, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data()), "writing /tasks/completion", F);
      // Per-task result columns start as zeros (status 0 = pending).
      const auto& fields = result_fields();
      for (std::size_t fi = 0; fi < fields.size(); ++fi) {
        if (fields[fi].span != Span::Task) continue;
        const std::size_t es = elem_size(fields[fi].ty, fields[fi].strw);
        std::vector<unsigned char> buf(es * nt * static_cast<std::size_t>(fields[fi].width), 0);
        TypePair tp = types_of(fields[fi].ty, fields[fi].strw);
        h5::check_status(H5Dwrite(field_dsets[fi], tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "writing /" + fields[fi].path, F);
      }
    }
    if (info.n_rods_total > 0) {
      std::vector<std::int32_t> tr, ri;
      tr.reserve(static_cast<std::size_t>(info.n_rods_total));
      ri.reserve(static_cast<std::size_t>(info.n_rods_total));
      for (std::size_t i = 0; i < nt; ++i)
        for (int k = 0; k < info.tasks[i].n_rods; ++k) {
          tr.push_back(static_cast<std::int32_t>(i));
          ri.push_back(k);
        }
      h5::check_status(H5Dwrite(rod_task, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, tr.data()), "writing /rods/task_row", F);
      h5::check_status(H5Dwrite(rod_index, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ri.data()), "writing /rods/rod", F);
    }
    if (!bed_ids.empty()) {
      auto buf = h5::pack_strings(bed_ids, kIdWidth, "bed id");
      h5::check_status(H5Dwrite(bed_ids_d, ids_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "writing /beds/ids", F);
    }
    for (const BedSlot& b : info.beds) {
      Hid g = h5::open_group(beds_group, b.id, F);
      Hid rec = h5::open_dataset(g, "completion", F);
      const std::uint64_t z[4] = {0, 0, 0, 0};
      h5::write_slab(rec, H5T_NATIVE_UINT64, {0}, {4}, z, F);
    }
    for (auto& [d, text] : metas) {
      Hid st = h5::string_type(text.size());
      std::string buf = text.empty() ? std::string(1, '\0') : text;
      h5::check_status(H5Dwrite(d, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "writing /meta", F);
    }
  }
  col_dsets.clear();
  metas.clear();
  h5::check_status(H5Fflush(file, H5F_SCOPE_GLOBAL), "flushing after creation", F);
}

void StoreFile::open(const std::string& p, bool write, MPI_Comm comm) {
  h5::init();
  path = p;
  info.path = p;
  parallel = write && use_parallel(comm);
  rank = rank_of(comm, parallel);
  writable = write;
  {
    // Refuse anything that is not HDF5 with a clear message before HDF5 tries.
    // A missing store (or a directory) is bad input, exit 2; an unreadable one a failure.
    struct stat sb {};
    if (::stat(path.c_str(), &sb) != 0 && errno == ENOENT) throw InputError("store '" + path + "' does not exist");
    if (S_ISDIR(sb.st_mode)) throw InputError("store '" + path + "' is a directory, not a store file");
    FILE* fp = std::fopen(path.c_str(), "rb");
    if (!fp) throw RuntimeFailure("cannot open store '" + path + "': " + std::strerror(errno));
    std::fclose(fp);
  }
  if (!is_hdf5_file(path)) throw InputError("'" + path + "' is not an HDF5 file (not a rodperc store)");
  Hid fapl = h5::file_access(parallel, comm, path);
  file = Hid(H5Fopen(path.c_str(), write ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl));
  if (!file.valid()) h5::fail(std::string("opening the store") + (write ? " for writing" : ""), path);
  read_info();
  open_datasets();
}

void StoreFile::read_info() {
  const std::string& F = path;
  {
    // Any other file, including one whose `format` attribute is not a string (h5py writes
    // numbers and arrays as readily as text), is simply not a store.
    std::string fmt;
    try {
      if (h5::has_attr(file, "format")) fmt = h5::attr_string(file, "format", F);
    } catch (const std::exception&) {
      fmt = "(not a string)";
    }
    if (fmt != kFormat)
      throw InputError("'" + path + "' is not a rodperc store" + (fmt.empty() ? "" : " (its format attribute is '" + fmt + "')"));
  }
  info.format = kFormat;
  info.format_version = static_cast<int>(h5::attr_int(file, "format_version", F));
  info.code_version = h5::attr_string(file, "code_version", F);
  if (info.format_version != kStoreFormatVersion)
    throw InputError("store '" + path + "' has format version " + std::to_string(info.format_version) +
                     " (written by rodperc " + info.code_version + "); this rodperc reads version " +
                     std::to_string(kStoreFormatVersion));
  info.kind = h5::attr_string(file, "kind", F);
  info.material = detail::read_material_attrs(file, F);
  info.n_rods_total = h5::attr_int(file, "n_rods_total", F);
  info.max_samples = static_cast<int>(h5::attr_int(file, "max_samples", F));
  info.contact_capacity_total = h5::attr_int(file, "contact_capacity_total", F);
  info.n_trace_total = h5::attr_int(file, "n_trace_total", F);
  const std::int64_t nt = h5::attr_int(file, "n_tasks", F);
  Hid g_tasks = h5::open_group(file, "tasks", F);
  info.tasks.assign(static_cast<std::size_t>(nt), TaskLayout{});
  for (TaskLayout& t : info.tasks) t.input.material = info.material;
  for (const Column& c : table_columns()) {
    Hid d = h5::open_dataset(g_tasks, c.name, F);
    const std::size_t es = elem_size(c.ty, c.strw);
    std::vector<unsigned char> buf(es * static_cast<std::size_t>(nt));
    TypePair tp = types_of(c.ty, c.strw);
    if (nt) h5::check_status(H5Dread(d, tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "reading /tasks/" + c.name, F);
    for (std::size_t i = 0; i < static_cast<std::size_t>(nt); ++i) c.set(info.tasks[i], buf.data() + es * i);
  }
  for (TaskLayout& t : info.tasks) {
    // Scalars as stored; the constituent offsets follow from (R, A, n).
    const RodGeometry g = RodGeometry::from_A(t.input.size_ratio, t.input.A, t.input.n, info.material, t.input.run.dt_fraction, t.input.run.mass_model());
    t.geometry.size_ratio = g.size_ratio;
    t.geometry.A = g.A;
    t.geometry.n = g.n;
    t.geometry.Lstar = g.Lstar;
    t.geometry.offsets_d_L = g.offsets_d_L;
    t.n_rods = t.input.run.n_rods;
  }
  beds_group = h5::open_group(file, "beds", F);
  for (const std::string& id : h5::read_strings(beds_group, "ids", F))
    info.beds.push_back(detail::read_bed_slot(beds_group, id, F));
}

void StoreFile::open_datasets() {
  for (const Field& f : result_fields()) field_dsets.push_back(h5::open_dataset(file, f.path, path));
  completion = h5::open_dataset(file, "tasks/completion", path);
  attempts = h5::open_dataset(file, "tasks/attempts", path);
  rank_dset = h5::open_dataset(file, "tasks/rank", path);
}

// ---- StoreWriter ----
StoreWriter::StoreWriter(std::unique_ptr<StoreFile> f) : f_(std::move(f)) {}
StoreWriter::StoreWriter(StoreWriter&&) noexcept = default;
StoreWriter& StoreWriter::operator=(StoreWriter&&) noexcept = default;
StoreWriter::~StoreWriter() = default;

StoreWriter StoreWriter::create(const std::string& path, const StoreLayoutSpec& spec, MPI_Comm comm) {
  auto f = std::make_unique<StoreFile>();
  f->create(path, spec, comm);
  return StoreWriter(std::move(f));
}

StoreWriter StoreWriter::open(const std::string& path, MPI_Comm comm) {
  auto f = std::make_unique<StoreFile>();
  f->open(path, true, comm);
  return StoreWriter(std::move(f));
}

const StoreInfo& StoreWriter::info() const { return f_->info; }
void StoreWriter::begin_task(int row) { f_->begin_task(row); }
void StoreWriter::write_task(int row, const TaskResult& r, int rank) { f_->write_task(row, r, rank); }
void StoreWriter::mark_failed(int row, const std::string& reason, int rank) { f_->mark_failed(row, reason, rank); }
TaskStatus StoreWriter::verify_task(int row) { return f_->verify(row); }

void StoreWriter::write_bed(int b, const Bed& bed, const BedStats& stats) {
  f_->require_writable();
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index " + std::to_string(b) + " is outside the store's beds");
  detail::write_bed_group(f_->beds_group, f_->info.beds[b], bed, stats, f_->path);
}
TaskStatus StoreWriter::verify_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size())) throw InputError("bed index out of range");
  return detail::verify_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}

void StoreWriter::flush() {
  h5::check_status(H5Fflush(f_->file, H5F_SCOPE_GLOBAL), "flushing", f_->path);
}
void StoreWriter::close() { f_->close(); }

// ---- StoreReader ----
StoreReader::StoreReader(const std::string& path) : f_(std::make_unique<StoreFile>()) {
  f_->open(path, false, MPI_COMM_SELF);
}
StoreReader::StoreReader(StoreReader&&) noexcept = default;
StoreReader::~StoreReader() = default;
const StoreInfo& StoreReader::info() const { return f_->info; }
TaskStatus StoreReader::verify_task(int row) { return f_->verify(row); }
std::vector<TaskStatus> StoreReader::verify_all() {
  std::vector<TaskStatus> v;
  for (std::size_t i = 0; i < f_->info.tasks.size(); ++i) v.push_back(f_->verify(static_cast<int>(i)));
  return v;
}
TaskResult StoreReader::read_task(int row) { return f_->read_task(row); }
std::vector<std::int32_t> StoreReader::attempts() { return h5::read_all<std::int32_t>(f_->file, "tasks/attempts", f_->path); }
std::vector<std::int32_t> StoreReader::ranks() { return h5::read_all<std::int32_t>(f_->file, "tasks/rank", f_->path); }

TaskStatus StoreReader::verify_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size())) throw InputError("bed index out of range");
  return detail::verify_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
Bed StoreReader::read_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size())) throw InputError("bed index out of range");
  return detail::read_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
BedStats StoreReader::read_bed_stats(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size())) throw InputError("bed index out of range");
  return detail::read_bed_stats_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
std::string StoreReader::meta(const std::string& name) {
  if (!h5::exists(f_->file, "meta/" + name)) return "";
  Hid d = h5::open_dataset(f_->file, "meta/" + name, f_->path);
  Hid t(h5::check(H5Dget_type(d), "H5Dget_type", f_->path));
  const std::size_t w = H5Tget_size(t);
  std::vector<char> buf(w, '\0');
  Hid mt = h5::string_type(w);
  h5::check_status(H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "reading /meta/" + name, f_->path);
  return h5::unpack_string(buf.data(), w);
}

StoreSize estimate_store_size(const StoreLayoutSpec& spec) {
  const StoreInfo info = plan_layout(spec);
  StoreSize z;
  const auto nt = static_cast<std::uint64_t>(info.tasks.size());
  const auto rods = static_cast<std::uint64_t>(info.n_rods_total);
  const auto contacts = static_cast<std::uint64_t>(info.contact_capacity_total);
  std::uint64_t datasets = 0;
  for (const Column& c : table_columns()) {
    z.data_bytes += nt * elem_size(c.ty, c.strw);
    ++datasets;
  }
  z.data_bytes += nt * (4 + 4 + 32);   // attempts, rank, completion
  z.data_bytes += rods * (4 + 4);      // rods/task_row, rods/rod
  datasets += 5;
  for (const Field& f : result_fields()) {
    const std::uint64_t es = elem_size(f.ty, f.strw);
    const std::uint64_t w = per_sample(f) ? static_cast<std::uint64_t>(info.max_samples)
                                          : static_cast<std::uint64_t>(std::max(f.width, 1));
    const auto traced = static_cast<std::uint64_t>(info.n_trace_total);
    switch (f.span) {
      case Span::Task: z.data_bytes += nt * w * es; break;
      case Span::Rod: z.data_bytes += rods * w * es; break;
      case Span::Traj: z.data_bytes += rods * w * es; z.traj_bytes += rods * w * es; break;
      case Span::Trace: z.data_bytes += traced * w * es; z.traj_bytes += traced * w * es; break;
      case Span::Contact: z.data_bytes += contacts * w * es; break;
    }
    ++datasets;
  }
  for (const BedSlot& b : info.beds) {
    z.data_bytes += detail::bed_group_bytes(b) + kIdWidth;
    datasets += 24;
  }
  for (const auto& [name, text] : spec.meta) {
    z.data_bytes += text.size() + 1;
    ++datasets;
  }
  // HDF5 metadata: object headers with their units/description attributes (about 500 bytes
  // per dataset, measured on the tiny and single-task stores), the root attributes and the
  // superblock. Rounded up: the estimate should not fall below the real file.
  z.metadata_bytes = 8 * 1024 + datasets * 512;
  z.total_bytes = z.data_bytes + z.metadata_bytes;
  z.max_rods_per_task = 0;
  z.max_samples = info.max_samples;
  for (const TaskLayout& t : info.tasks) z.max_rods_per_task = std::max<std::int64_t>(z.max_rods_per_task, t.n_rods);
  return z;
}

bool is_hdf5_file(const std::string& path) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) return false;
  unsigned char sig[8] = {};
  const std::size_t n = std::fread(sig, 1, 8, fp);
  std::fclose(fp);
  static const unsigned char want[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  return n == 8 && std::memcmp(sig, want, 8) == 0;
}

}  // namespace rodperc::store
