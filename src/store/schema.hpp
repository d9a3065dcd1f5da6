#pragma once
// Internal: the schema of a store (docs/store_layout.md), as two tables that the file engine
// (store_file.hpp), the size estimate and the StoreDocs test walk:
//   table_columns(): the task table /tasks/<name>, one column per input, geometry and layout
//     quantity of a TaskLayout, written at creation;
//   result_fields(): what write_task writes for a row, one entry per dataset of a TaskResult.
// Adding an observable to the store is one line in result_fields() (schema.cpp) and one in
// docs/store_layout.md; creation, packing, the checksum, reading and the size follow.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "dem/task.hpp"
#include "store/layout.hpp"

namespace rodperc::store::schema {

// Element types of the datasets.
enum class Ty { F64, F32, I64, U64, I32, U8, I8, Str };

std::size_t elem_size(Ty t, std::size_t strw);

template <class T>
constexpr Ty ty_of() {
  if constexpr (std::is_same_v<T, double>)
    return Ty::F64;
  else if constexpr (std::is_same_v<T, float>)
    return Ty::F32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return Ty::I64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return Ty::U64;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return Ty::I32;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return Ty::U8;
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return Ty::I8;
  else
    static_assert(sizeof(T) == 0, "unsupported element type");
}

// Fixed-width, NUL-padded strings in a row buffer.
void put_string(unsigned char* dst, const std::string& s, std::size_t w);
std::string get_string(const unsigned char* src, std::size_t w);

// The task table: one column per input, geometry and layout quantity, written at creation.
struct Column {
  std::string name;  // under /tasks
  Ty ty;
  std::size_t strw = 0;
  std::string units, desc;
  std::function<void(const TaskLayout&, unsigned char*)> get;
  std::function<void(TaskLayout&, const unsigned char*)> set;
  // A column added after stores existed: a store without it is read as if every task had the
  // default (the struct's) value.
  bool absent_is_default = false;
};
const std::vector<Column>& table_columns();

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
      case 0:
        return r.trace_x_d_L;
      case 1:
        return r.trace_y_d_L;
      case 2:
        return r.trace_ux;
      case 3:
        return r.trace_uy;
      default:
        return r.trace_uz;
    }
  }
  return f.traj == 0 ? r.traj_z_d_L : f.traj == 1 ? r.traj_theta_deg : r.traj_vz_V;
}
inline bool per_sample(const Field& f) { return f.span == Span::Traj || f.span == Span::Trace; }
const std::vector<Field>& result_fields();

// Unused buffers of a Rod or Traj span (rows of rods that never ran, samples past n_samples)
// are NaN for floating types and 0 otherwise.
void pad(unsigned char* p, std::size_t n_elems, Ty ty);

}  // namespace rodperc::store::schema
