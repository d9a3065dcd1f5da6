#include "sweep/task_table.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "geometry/rod_geometry.hpp"
#include "sweep/json_reader.hpp"

namespace rodperc {

using nlohmann::json;

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string hex16(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = digits[v & 15];
  return s;
}

// Sorted keys and nlohmann's shortest round-trip numbers make the text, and so the id, a
// function of the values alone. The version tag changes only if the meaning of an input does.
json task_canonical_json(const TaskInput& in, const BedProtocol& bed) {
  json b = bed_to_json(bed);
  b["seed"] = in.seed;
  const double R = json_input::canonical_zero(in.size_ratio);
  const double A = json_input::canonical_zero(in.A);
  return json{{"rodperc_task", 1},
              {"R", R},
              {"A", A},
              {"Lstar", json_input::canonical_zero(Lstar_key(A, R))},
              {"n", in.n},
              {"seed", in.seed},
              {"material", material_to_json(in.material)},
              {"run", run_to_json(in.run)},
              {"bed", b}};
}

std::string task_id(const TaskInput& in, const BedProtocol& bed) {
  return hex16(fnv1a64(task_canonical_json(in, bed).dump()));
}

Task on_given_bed(const Task& t, const std::string& bed_id) {
  Task r = t;
  r.id = hex16(fnv1a64(task_canonical_json(t.input, t.bed.protocol).dump() + "|bed:" + bed_id));
  r.bed.id = bed_id;
  return r;
}

Task make_task(const TaskInput& in, const BedProtocol& bed_protocol, int index) {
  const RodGeometry g = RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material,
                                            in.run.dt_fraction, in.run.mass_model());
  Task t;
  t.index = index;
  t.input = in;
  t.input.n = g.n;
  t.input.A = g.A;  // 1 for spheres, min(A, n) within from_A's tolerance
  t.Lstar = Lstar_key(g.A, in.size_ratio);
  t.bed.protocol = bed_protocol;
  t.bed.protocol.seed = in.seed;
  t.bed.id = bed_protocol_id(t.bed.protocol, in.material);
  t.id = task_id(t.input, t.bed.protocol);
  const double steps = std::ceil(in.run.t_end_T / g.dt_T);
  t.est_rod_steps = static_cast<std::int64_t>(in.run.n_rods) * static_cast<std::int64_t>(steps);
  return t;
}

namespace {

std::string describe(const Task& t) {
  std::ostringstream os;
  os << "(R = " << t.input.size_ratio << ", A = " << t.input.A << ", L* = " << t.Lstar
     << ", n = " << t.input.n << ", seed " << t.input.seed << ")";
  return os.str();
}

std::string num(double x) { return json_input::number_text(x); }

constexpr std::size_t kMaxTasks = 1'000'000;

}  // namespace

void TaskTable::check_unique() const {
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto [it, fresh] = seen.emplace(tasks[i].id, i);
    if (fresh) continue;
    const Task& a = tasks[it->second];
    const Task& b = tasks[i];
    throw InputError(b.origin + ": task " + describe(b) + " has the same inputs as task " +
                     std::to_string(a.index) + " from " + a.origin + " (id " + b.id +
                     "); remove one of them");
  }
}

std::vector<BedKey> TaskTable::beds() const {
  std::vector<BedKey> out;
  for (const auto& t : tasks)
    if (std::none_of(out.begin(), out.end(), [&](const BedKey& b) { return b.id == t.bed.id; }))
      out.push_back(t.bed);
  return out;
}

std::vector<int> TaskTable::dispatch_order() const {
  std::vector<int> order(tasks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [this](int a, int b) {
    const Task& x = tasks[static_cast<std::size_t>(a)];
    const Task& y = tasks[static_cast<std::size_t>(b)];
    if (x.est_rod_steps != y.est_rod_steps) return x.est_rod_steps > y.est_rod_steps;
    return x.index < y.index;
  });
  return order;
}

std::int64_t TaskTable::total_est_rod_steps() const {
  std::int64_t s = 0;
  for (const auto& t : tasks) s += t.est_rod_steps;
  return s;
}

const Task* TaskTable::find(std::string_view id) const {
  for (const auto& t : tasks)
    if (t.id == id) return &t;
  return nullptr;
}

TaskTable expand(const SweepSpec& spec) {
  TaskTable table;
  TaskInput base;
  base.material = spec.material;
  base.run = spec.run;
  auto add = [&](TaskInput in, const std::string& origin) {
    if (table.tasks.size() >= kMaxTasks)
      throw InputError(origin + ": the sweep expands to more than " + std::to_string(kMaxTasks) +
                       " tasks; split it into several sweeps");
    Task t = make_task(in, spec.bed, static_cast<int>(table.tasks.size()));
    t.origin = origin;
    table.tasks.push_back(std::move(t));
  };

  for (const auto& g : spec.grids) {
    const char* key = g.by_Lstar ? "Lstar" : "A";
    for (std::size_t i = 0; i < g.R.size(); ++i) {
      for (std::size_t j = 0; j < g.values.size(); ++j) {
        for (int n : g.n) {
          TaskInput in = base;
          in.size_ratio = g.R[i];
          in.A = g.by_Lstar ? A_of_Lstar(g.values[j], g.R[i]) : g.values[j];
          in.n = n;
          // The geometry does not depend on the seed: check it once per combination.
          const std::string where = g.path + "/" + key + "/" + std::to_string(j);
          try {
            RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material, in.run.dt_fraction,
                                in.run.mass_model());
          } catch (const InputError& e) {
            std::string combo =
                std::string(g.by_Lstar ? "L* = " : "A = ") + num(g.values[j]) +
                " with R = " + num(g.R[i]) + " (" + g.path + "/R/" + std::to_string(i) +
                "), n = " + (n == kAutoN ? std::string("auto") : std::to_string(n)) + ": " +
                e.what();
            if (!spec.skip_invalid)
              throw InputError(where + ": " + combo +
                               "; set \"skip_invalid\": true to skip such combinations");
            table.skipped.push_back(where + ": " + combo);
            continue;
          }
          // mu changes neither the geometry nor the bed: the check above holds for every mu.
          const std::vector<double> mus = g.mu.empty() ? std::vector<double>{base.run.mu} : g.mu;
          for (double mu : mus) {
            in.run.mu = mu;
            for (auto seed : g.seeds) {
              in.seed = seed;
              add(in, g.path);
            }
          }
        }
      }
    }
  }
  for (const auto& e : spec.tasks) {
    TaskInput in = base;
    in.size_ratio = e.R;
    in.A = e.by_Lstar ? A_of_Lstar(e.value, e.R) : e.value;
    in.n = e.n;
    in.seed = e.seed;
    in.run = apply_run_override(spec.run, e);
    try {  // explicit tasks are never skipped: the user asked for this one
      RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material, in.run.dt_fraction,
                          in.run.mass_model());
    } catch (const InputError& err) {
      throw InputError(e.path + ": " + err.what());
    }
    add(in, e.path);
  }
  table.check_unique();
  return table;
}

}  // namespace rodperc
