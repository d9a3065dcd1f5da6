// The two tables of the store's schema (schema.hpp). One line per task-table column or result
// dataset; docs/store_layout.md lists the same names (checked by the StoreDocs test).
#include "store/schema.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "dem/run_parameters.hpp"
#include "geometry/rod_geometry.hpp"
#include "store/h5.hpp"

namespace rodperc::store::schema {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::size_t elem_size(Ty t, std::size_t strw) {
  switch (t) {
    case Ty::F64:
    case Ty::I64:
    case Ty::U64:
      return 8;
    case Ty::F32:
    case Ty::I32:
      return 4;
    case Ty::U8:
    case Ty::I8:
      return 1;
    case Ty::Str:
      return strw;
  }
  return 0;
}

void put_string(unsigned char* dst, const std::string& s, std::size_t w) {
  std::memset(dst, 0, w);
  std::memcpy(dst, s.data(), std::min(s.size(), w));
}
std::string get_string(const unsigned char* src, std::size_t w) {
  return h5::unpack_string(reinterpret_cast<const char*>(src), w);
}

namespace {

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

#define RP_COL(T, name, units, desc, member)                           \
  column<T>(                                                           \
      name, units, desc, [](const TaskLayout& t) { return t.member; }, \
      [](TaskLayout& t, T v) { t.member = static_cast<decltype(t.member)>(v); })

// A run parameter's column: f64 for a number, i32 for an integer, u8 for a boolean (0/1) or an
// enumeration (the value of its enumerator, e.g. contact: 0 hooke, 1 hertz). A parameter that
// enters the task id only when not at its default came after stores existed: its column may
// be absent from an older store, whose tasks then all had the default.
Column run_column(const Parameter<RunParams>& p) {
  const Parameter<RunParams>* pp = &p;  // the table is static
  const ParamKind k = kind_of(p);
  const Ty ty = k == ParamKind::Real ? Ty::F64 : k == ParamKind::Integer ? Ty::I32 : Ty::U8;
  Column c{p.name, ty, 0, p.unit, p.help, {}, {}};
  c.absent_is_default = p.id == IdRule::UnlessDefault;
  c.get = [pp, ty](const TaskLayout& t, unsigned char* d) {
    const double v = param_value(*pp, t.input.run);
    if (ty == Ty::F64) {
      std::memcpy(d, &v, sizeof v);
    } else if (ty == Ty::I32) {
      const auto i = static_cast<std::int32_t>(v);
      std::memcpy(d, &i, sizeof i);
    } else {
      const auto u = static_cast<std::uint8_t>(v);
      std::memcpy(d, &u, sizeof u);
    }
  };
  c.set = [pp, ty](TaskLayout& t, const unsigned char* d) {
    double v = 0;
    if (ty == Ty::F64) {
      std::memcpy(&v, d, sizeof v);
    } else if (ty == Ty::I32) {
      std::int32_t i = 0;
      std::memcpy(&i, d, sizeof i);
      v = i;
    } else {
      std::uint8_t u = 0;
      std::memcpy(&u, d, sizeof u);
      v = u;
    }
    set_param(*pp, t.input.run, v);
  };
  return c;
}

Column string_column(const char* name, std::size_t w, const char* desc,
                     std::string TaskLayout::*member) {
  Column c{name, Ty::Str, w, "", desc, {}, {}};
  c.get = [w, member](const TaskLayout& t, unsigned char* d) { put_string(d, t.*member, w); };
  c.set = [w, member](TaskLayout& t, const unsigned char* p) { t.*member = get_string(p, w); };
  return c;
}

}  // namespace

const std::vector<Column>& table_columns() {
  static const std::vector<Column> cols = [] {
    std::vector<Column> c;
    c.push_back(string_column("id", kIdWidth, "stable task id (hash of the canonical inputs)",
                              &TaskLayout::id));
    c.push_back(RP_COL(double, "R", "1", "size ratio R = d_L / d_S", input.size_ratio));
    c.push_back(RP_COL(double, "A", "1", "aspect ratio A = l / d_S", input.A));
    c.push_back(RP_COL(double, "Lstar", "1",
                       "scaled length L* = l / d_L = A / R (rounded to 12 digits)", Lstar));
    c.push_back(
        RP_COL(std::int32_t, "n", "1", "constituent spheres (resolved, never auto)", input.n));
    c.push_back(RP_COL(std::uint64_t, "seed", "1",
                       "seed of the rods' initial conditions (and of the default bed)",
                       input.seed));
    c.push_back(RP_COL(std::int32_t, "bed_index", "1", "row of /beds/ids", bed_index));
    c.push_back(string_column("bed_id", kIdWidth, "id of the bed (group /beds/<bed_id>)",
                              &TaskLayout::bed_id));
    // Run parameters: one column per line of the parameter table (dem/run_parameters.hpp).
    for (const Parameter<RunParams>& p : run_parameters()) c.push_back(run_column(p));
    // Geometry and contact timing.
    c.push_back(RP_COL(double, "d_S_d_L", "d_L", "constituent diameter d_S", geometry.d_S_d_L));
    c.push_back(RP_COL(double, "l_d_L", "d_L", "rod length l (end to end)", geometry.l_d_L));
    c.push_back(RP_COL(double, "delta_d_L", "d_L", "overlap of neighbouring constituents",
                       geometry.delta_d_L));
    c.push_back(RP_COL(double, "half_axis_d_L", "d_L", "centre to outermost constituent centre",
                       geometry.half_axis_d_L));
    c.push_back(RP_COL(double, "M_g", "g", "rod mass M", geometry.M_g));
    c.push_back(RP_COL(double, "I_perp_g_cm2", "g cm^2",
                       "inertia about a perpendicular axis through the centre",
                       geometry.I_perp_g_cm2));
    c.push_back(RP_COL(double, "M_m_L", "m_L", "rod mass in bed-sphere masses", geometry.M_m_L));
    c.push_back(RP_COL(double, "I_perp_m_L_d_L2", "m_L d_L^2", "I_perp in reduced units",
                       geometry.I_perp_m_L_d_L2));
    c.push_back(RP_COL(double, "I_par_g_cm2", "g cm^2", "inertia about the axis (used when mu > 0)",
                       geometry.I_par_g_cm2));
    c.push_back(RP_COL(double, "I_par_m_L_d_L2", "m_L d_L^2", "I_par in reduced units",
                       geometry.I_par_m_L_d_L2));
    c.push_back(RP_COL(double, "m_eff_g", "g", "effective mass of a constituent-bed contact",
                       geometry.contact.m_eff_g));
    c.push_back(RP_COL(double, "t_c_s", "s", "contact duration t_c", geometry.contact.t_c_s));
    c.push_back(RP_COL(double, "e", "1", "normal restitution e = exp(-gamma_n t_c / (2 m_eff))",
                       geometry.contact.e));
    c.push_back(RP_COL(double, "dt_s", "s", "time step", geometry.dt_s));
    c.push_back(RP_COL(double, "dt_T", "T", "time step", geometry.dt_T));
    // Layout.
    c.push_back(RP_COL(std::int64_t, "rod_offset", "1",
                       "first row of the task in /rods/* and /traj/*", rod_offset));
    c.push_back(RP_COL(std::int32_t, "n_samples", "1",
                       "trajectory samples per rod (columns of /traj/* in use)", n_samples));
    c.push_back(RP_COL(double, "sample_interval_T", "T",
                       "time between trajectory samples (sample j at t = j * this)",
                       sample_interval_T));
    c.push_back(RP_COL(std::int64_t, "contact_offset", "1",
                       "first row of the task in /contacts/points", contact_offset));
    c.push_back(RP_COL(std::int64_t, "contact_capacity", "1",
                       "rows of /contacts/points reserved for the task", contact_capacity));
    c.push_back(
        RP_COL(std::int64_t, "trace_offset", "1",
               "first row of the task in /trace/* (its rod k < n_trace is row trace_offset + k)",
               trace_offset));
    c.push_back(RP_COL(std::int32_t, "n_trace", "1",
                       "traced rods of the task: min(trace_rods, n_rods)", n_trace));
    return c;
  }();
  return cols;
}

namespace {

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
#define RP_TASK(T, path, W, units, desc, member)            \
  task_field<T>(                                            \
      path, W, units, desc,                                 \
      [](const TaskResult& r, unsigned char* d) {           \
        check_member<T, decltype(r.member)>();              \
        static_assert(sizeof(r.member) == sizeof(T) * (W)); \
        std::memcpy(d, &r.member, sizeof(r.member));        \
      },                                                    \
      [](TaskResult& r, const unsigned char* s) { std::memcpy(&r.member, s, sizeof(r.member)); })

// A derived per-task value (written, never read back into the TaskResult).
#define RP_DERIVED(path, units, desc, expr)       \
  task_field<double>(                             \
      path, 1, units, desc,                       \
      [](const TaskResult& r, unsigned char* d) { \
        const double v = (expr);                  \
        std::memcpy(d, &v, 8);                    \
      },                                          \
      std::function<void(TaskResult&, const unsigned char*)>{})

#define RP_ROD(T, path, W, units, desc, member)             \
  rod_field<T>(                                             \
      path, W, units, desc,                                 \
      [](const RodResult& r, unsigned char* d) {            \
        check_member<T, decltype(r.member)>();              \
        static_assert(sizeof(r.member) == sizeof(T) * (W)); \
        std::memcpy(d, &r.member, sizeof(r.member));        \
      },                                                    \
      [](RodResult& r, const unsigned char* s) { std::memcpy(&r.member, s, sizeof(r.member)); })

double ratio(double a, std::int64_t b) { return b > 0 ? a / static_cast<double>(b) : kNaN; }

}  // namespace

const std::vector<Field>& result_fields() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    // Per-task scalars.
    f.push_back(task_field<std::int8_t>(
        "tasks/status", 1, "1", "0 pending, 1 done, 2 failed (trust /tasks/completion, not this)",
        [](const TaskResult& r, unsigned char* d) { d[0] = r.status == "done" ? 1 : 2; },
        [](TaskResult& r, const unsigned char* s) { r.status = s[0] == 1 ? "done" : "failed"; }));
    {
      Field fr{"tasks/failure_reason",
               Span::Task,
               1,
               Ty::Str,
               kReasonWidth,
               "",
               "why the task failed (empty when done)",
               true,
               [](const TaskResult& r, unsigned char* d) {
                 put_string(d, r.failure_reason, kReasonWidth);
               },
               [](TaskResult& r, const unsigned char* s) {
                 r.failure_reason = get_string(s, kReasonWidth);
               },
               {},
               {},
               -1};
      f.push_back(fr);
      Field fv{
          "tasks/code_version",
          Span::Task,
          1,
          Ty::Str,
          kVersionWidth,
          "",
          "rodperc version that computed the task",
          true,
          [](const TaskResult&, unsigned char* d) { put_string(d, kCodeVersion, kVersionWidth); },
          {},
          {},
          {},
          -1};
      f.push_back(fv);
    }
    f.push_back(task_field<std::int32_t>(
        "tasks/rods_done", 1, "1", "rods with results (n_rods unless the task failed)",
        [](const TaskResult& r, unsigned char* d) {
          const std::int32_t v = static_cast<std::int32_t>(r.rods.size());
          std::memcpy(d, &v, 4);
        },
        std::function<void(TaskResult&, const unsigned char*)>{}));
    f.push_back(
        RP_TASK(std::int64_t, "tasks/steps", 1, "1", "time steps taken (the longest rod)", steps));
    f.push_back(RP_TASK(std::int64_t, "tasks/rod_steps", 1, "1",
                        "rod-steps integrated (frozen rods excluded)", rod_steps));
    f.push_back(RP_TASK(double, "tasks/t_reached_T", 1, "T", "time reached", t_reached_T));
    f.push_back(RP_TASK(std::int64_t, "tasks/kinetic_stats_samples", 1, "1",
                        "samples in the kinetic statistics", kinetic_stats_samples));
    f.push_back(task_field<std::int64_t>(
        "tasks/contact_count", 1, "1",
        "rows of /contacts/points holding this task's contact points",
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
    f.push_back(RP_DERIVED("tasks/trap_depth_mean_d_L", "d_L",
                           "mean trap depth (NaN if none trapped; derived)",
                           r.trap_depth_mean_d_L()));
    f.push_back(task_field<double>(
        "tasks/wall_s", 1, "s", "wall time of the task (not covered by the checksum)",
        [](const TaskResult& r, unsigned char* d) { std::memcpy(d, &r.wall_s, 8); },
        [](TaskResult& r, const unsigned char* s) { std::memcpy(&r.wall_s, s, 8); }, false));
    f.push_back(task_field<std::int32_t>(
        "tasks/dem_lanes", 1, "1",
        "rods per vector register of the SIMD DEM path that ran the task, 0: scalar path "
        "(either gives bitwise the same results; not covered by the checksum)",
        [](const TaskResult& r, unsigned char* d) { std::memcpy(d, &r.dem_lanes, 4); },
        [](TaskResult& r, const unsigned char* s) { std::memcpy(&r.dem_lanes, s, 4); }, false));
    // (tasks/rank is written by write_task from its argument: not a TaskResult member.)
    // Percolating statistics.
    f.push_back(RP_TASK(std::int64_t, "perc/samples", 1, "1", "percolating samples", perc.samples));
    f.push_back(RP_TASK(std::int64_t, "perc/samples_in_contact", 1, "1",
                        "percolating samples with at least one contact", perc.samples_in_contact));
    f.push_back(
        RP_TASK(std::int64_t, "perc/theta_hist", kThetaBins, "1",
                "histogram of the rod polar angle theta, 0..90 deg (attribute bin_edges_deg)",
                perc.theta_hist));
    f.push_back(RP_TASK(double, "perc/vz_sum_by_theta_V", kThetaBins, "V",
                        "sum of v_z per theta bin (mean = this / theta_hist)",
                        perc.vz_sum_by_theta_V));
    f.push_back(RP_TASK(std::int64_t, "perc/contact_angle_hist", kContactAngleBins, "1",
                        "histogram of the contact polar angle on the bed sphere, 0..180 deg from "
                        "+z (attribute bin_edges_deg)",
                        perc.contact_angle_hist));
    f.push_back(RP_TASK(double, "perc/Z_sum", 1, "1",
                        "sum of the contact number Z over percolating samples", perc.Z_sum));
    f.push_back(RP_TASK(double, "perc/v_sum_V", 3, "V", "sum of v (x, y, z)", perc.v_sum));
    f.push_back(RP_TASK(double, "perc/vv_sum_V2", 6, "V^2", "sum of v v^T (xx, yy, zz, xy, xz, yz)",
                        perc.vv_sum));
    f.push_back(RP_TASK(double, "perc/v2v_sum_V3", 3, "V^3", "sum of |v|^2 v", perc.v2v_sum));
    f.push_back(RP_TASK(double, "perc/v4_sum_V4", 1, "V^4", "sum of |v|^4", perc.v4_sum));
    f.push_back(
        RP_TASK(double, "perc/omega2_sum_T2", 1, "1/T^2", "sum of |omega|^2", perc.omega2_sum));
    f.push_back(RP_TASK(double, "perc/Erot2_sum", 1, "(m_L g d_L)^2",
                        "sum of (I_perp omega^2 / 2)^2", perc.Erot2_sum));
    f.push_back(RP_DERIVED("perc/Z_mean", "1", "<Z> over all percolating samples (derived)",
                           ratio(r.perc.Z_sum, r.perc.samples)));
    f.push_back(RP_DERIVED("perc/Z_mean_in_contact", "1",
                           "<Z> over percolating samples in contact (derived)",
                           ratio(r.perc.Z_sum, r.perc.samples_in_contact)));
    f.push_back(RP_DERIVED(
        "perc/Krot_over_Ktra", "1",
        "RMS rotational / RMS translational kinetic energy about the mean velocity (derived)",
        r.Krot_over_Ktra()));
    f.push_back(RP_DERIVED("perc/v_rms_V", "V", "RMS of |v - <v>| (derived)", r.v_rms_V()));
    f.push_back(RP_DERIVED("perc/omega_rms_T", "1/T", "RMS of |omega| (derived)", r.omega_rms_T()));
    // Per rod.
    f.push_back(RP_ROD(std::uint8_t, "rods/trapped", 1, "1",
                       "1: trapped (confirmed, or still stopped at the end)", trapped));
    f.push_back(RP_ROD(double, "rods/trap_time_T", 1, "T",
                       "start of the trap window (-1: not trapped)", trap_time_T));
    f.push_back(RP_ROD(double, "rods/trap_depth_d_L", 1, "d_L",
                       "-z at the start of the trap window", trap_depth_d_L));
    f.push_back(RP_ROD(std::int32_t, "rods/Z_trap", 1, "1",
                       "constituent-bed-sphere contacts at trap", Z_trap));
    f.push_back(RP_ROD(std::int32_t, "rods/distinct_trap", 1, "1",
                       "distinct bed spheres touched at trap", distinct_trap));
    f.push_back(RP_ROD(double, "rods/theta_trap_deg", 1, "deg",
                       "polar angle of the axis at trap, folded to [0, 90]", theta_trap_deg));
    f.push_back(RP_ROD(double, "rods/psi_trap_deg", 1, "deg",
                       "azimuth of the axis at trap, [-180, 180]", psi_trap_deg));
    f.push_back(RP_ROD(
        double, "rods/contact_polar_trap_deg", kTrapContactSlots, "deg",
        "polar angle on the bed sphere of each contact at trap (first Z_trap valid, NaN padded)",
        contact_polar_trap_deg));
    f.push_back(RP_ROD(double, "rods/entry_time_T", 1, "T",
                       "centre of mass first crosses z = 0 (-1: never)", entry_time_T));
    f.push_back(RP_ROD(double, "rods/inst_trap_time_T", 1, "T",
                       "paper's instantaneous criterion: first sample in the bed with |v_z| below "
                       "threshold (-1: never)",
                       inst_trap_time_T));
    f.push_back(RP_ROD(double, "rods/inst_trap_depth_d_L", 1, "d_L",
                       "depth at the instantaneous criterion", inst_trap_depth_d_L));
    f.push_back(RP_ROD(std::int32_t, "rods/false_stops", 1, "1",
                       "window criterion met, then moved on", false_stops));
    f.push_back(RP_ROD(double, "rods/final_z_d_L", 1, "d_L",
                       "z of the centre at the end (unwrapped)", final_z_d_L));
    f.push_back(RP_ROD(std::uint8_t, "rods/frozen", 1, "1", "1: confirmed and no longer integrated",
                       frozen));
    f.push_back(
        RP_ROD(double, "rods/arrest_time_T", 1, "T",
               "earliest time after which the centre stays within eps_arrest of its final position",
               arrest_time_T));
    f.push_back(
        RP_ROD(double, "rods/arrest_depth_d_L", 1, "d_L", "-z at arrest_time", arrest_depth_d_L));
    f.push_back(RP_ROD(std::uint8_t, "rods/arrested", 1, "1", "1: trapped or caged", arrested));
    f.push_back(RP_ROD(std::uint8_t, "rods/caged", 1, "1",
                       "1: not trapped, at rest for at least rest_time at the end of the run",
                       caged));
    f.push_back(RP_ROD(std::uint8_t, "rods/unpaused", 1, "1",
                       "1: rested for rest_time, then descended more than unpause_descent",
                       unpaused));
    f.push_back(RP_ROD(std::int32_t, "rods/Z_end", 1, "1",
                       "contacts at the end of integration (run end or freeze)", Z_end));
    f.push_back(RP_ROD(std::int32_t, "rods/distinct_end", 1, "1",
                       "distinct bed spheres touched at the end of integration", distinct_end));
    f.push_back(RP_ROD(double, "rods/theta_end_deg", 1, "deg",
                       "axis polar angle at the end of integration, folded to [0, 90]",
                       theta_end_deg));
    // The rod's share of the task's aggregates (combine_rods: the task's are these summed in
    // rod order), so that a task run in blocks combines to the bytes of the unsplit run.
    f.push_back(
        RP_ROD(std::int64_t, "rods/steps", 1, "1", "time steps the rod was integrated", steps));
    f.push_back(RP_ROD(std::int32_t, "rods/contact_count", 1, "1",
                       "rows of the rod's slot in /contacts/points in use", contact_count));
    f.push_back(RP_ROD(std::int64_t, "rods/perc_samples", 1, "1", "the rod's percolating samples",
                       perc.samples));
    f.push_back(RP_ROD(std::int64_t, "rods/perc_samples_in_contact", 1, "1",
                       "the rod's percolating samples with a contact", perc.samples_in_contact));
    f.push_back(RP_ROD(std::int64_t, "rods/perc_theta_hist", kThetaBins, "1",
                       "the rod's share of /perc/theta_hist", perc.theta_hist));
    f.push_back(RP_ROD(double, "rods/perc_vz_sum_by_theta_V", kThetaBins, "V",
                       "the rod's share of /perc/vz_sum_by_theta_V", perc.vz_sum_by_theta_V));
    f.push_back(RP_ROD(std::int64_t, "rods/perc_contact_angle_hist", kContactAngleBins, "1",
                       "the rod's share of /perc/contact_angle_hist", perc.contact_angle_hist));
    f.push_back(
        RP_ROD(double, "rods/perc_Z_sum", 1, "1", "the rod's share of /perc/Z_sum", perc.Z_sum));
    f.push_back(RP_ROD(double, "rods/perc_v_sum_V", 3, "V", "the rod's share of /perc/v_sum_V",
                       perc.v_sum));
    f.push_back(RP_ROD(double, "rods/perc_vv_sum_V2", 6, "V^2",
                       "the rod's share of /perc/vv_sum_V2", perc.vv_sum));
    f.push_back(RP_ROD(double, "rods/perc_v2v_sum_V3", 3, "V^3",
                       "the rod's share of /perc/v2v_sum_V3", perc.v2v_sum));
    f.push_back(RP_ROD(double, "rods/perc_v4_sum_V4", 1, "V^4",
                       "the rod's share of /perc/v4_sum_V4", perc.v4_sum));
    f.push_back(RP_ROD(double, "rods/perc_omega2_sum_T2", 1, "1/T^2",
                       "the rod's share of /perc/omega2_sum_T2", perc.omega2_sum));
    f.push_back(RP_ROD(double, "rods/perc_Erot2_sum", 1, "(m_L g d_L)^2",
                       "the rod's share of /perc/Erot2_sum", perc.Erot2_sum));
    // Trajectories and contact points.
    Field tz{"traj/z_d_L",
             Span::Traj,
             0,
             Ty::F32,
             0,
             "d_L",
             "centre height z per rod per sample (unwrapped; NaN past n_samples)",
             true,
             {},
             {},
             {},
             {},
             0};
    Field tt{"traj/theta_deg",
             Span::Traj,
             0,
             Ty::F32,
             0,
             "deg",
             "axis polar angle folded to [0, 90] per rod per sample",
             true,
             {},
             {},
             {},
             {},
             1};
    Field tv{"traj/vz_V", Span::Traj, 0,  Ty::F32, 0,  "V", "v_z per rod per sample",
             true,        {},         {}, {},      {}, 2};
    f.push_back(tz);
    f.push_back(tt);
    f.push_back(tv);
    Field cp{"contacts/points",
             Span::Contact,
             3,
             Ty::F32,
             0,
             "1",
             "contact points of percolating samples: unit vectors from the bed sphere centre (x, "
             "y, z); rod k of the task owns the slot of contact_sample_per_rod rows from "
             "contact_offset + k * contact_sample_per_rod, its first /rods/contact_count used, "
             "NaN after",
             true,
             {},
             {},
             {},
             {},
             -1};
    f.push_back(cp);
    // Full trajectories of the traced rods (RunParams::trace_rods): 20 bytes per rod-sample.
    const char* tnames[5] = {"trace/x_d_L", "trace/y_d_L", "trace/ux", "trace/uy", "trace/uz"};
    const char* tunits[5] = {"d_L", "d_L", "1", "1", "1"};
    const char* tdesc[5] = {
        "centre x per traced rod per sample (unwrapped: the bed repeats with period Lx; NaN past "
        "n_samples)",
        "centre y per traced rod per sample (unwrapped: the bed repeats with period Ly; NaN past "
        "n_samples)",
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

}  // namespace rodperc::store::schema
