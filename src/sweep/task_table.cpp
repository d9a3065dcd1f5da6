#include "sweep/task_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "geometry/rod_geometry.hpp"
#include "sweep/json_reader.hpp"

namespace rodperc {

using nlohmann::json;

namespace {

constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;

// FNV-1a of the bytes after those already hashed into h.
std::uint64_t fnv1a64_more(std::uint64_t h, std::string_view bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) { return fnv1a64_more(kFnvOffsetBasis, bytes); }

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

namespace {

RodGeometry geometry_of(const TaskInput& in) {
  return RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material, in.run.dt_fraction,
                             in.run.mass_model(), in.run.contact);
}

// The task of inputs whose zeros are canonical, with its geometry; the id is left to the
// caller (task_id, or SeedIds for many seeds).
Task task_of(const TaskInput& in, const RodGeometry& g, const BedProtocol& bed_protocol,
             int index) {
  Task t;
  t.index = index;
  t.input = in;
  t.input.n = g.n;
  t.input.A = g.A;  // 1 for spheres, min(A, n) within from_A's tolerance
  t.Lstar = Lstar_key(g.A, in.size_ratio);
  t.bed.protocol = bed_protocol;
  canonicalise_zeros(t.bed.protocol);
  t.bed.protocol.seed = in.seed;
  t.bed.id = bed_protocol_id(t.bed.protocol, in.material);
  const double steps = std::ceil(in.run.t_end_T / g.dt_T);
  t.est_rod_steps = static_cast<std::int64_t>(in.run.n_rods) * static_cast<std::int64_t>(steps);
  return t;
}

// The ids of tasks that differ only in their seed. Their canonical texts differ only in the
// seed's digits, in its two places (the task's and its bed's): the text is serialised once,
// cut there, and each id hashes the pieces with the seed's digits between them, the same
// bytes as task_id's. Serialising per task made expansion of 10^6 seeds take most of a minute.
class SeedIds {
 public:
  SeedIds(const TaskInput& in, const BedProtocol& bed) : in_(in), bed_(bed) {
    TaskInput probe = in;
    probe.seed = kProbe;
    const std::string text = task_canonical_json(probe, bed).dump();
    const std::string mark = std::to_string(kProbe);
    std::size_t from = 0;
    for (auto at = text.find(mark); at != std::string::npos; at = text.find(mark, from)) {
      pieces_.push_back(text.substr(from, at - from));
      from = at + mark.size();
    }
    pieces_.push_back(text.substr(from));
    // Anything else (the digits elsewhere in the text) falls back to serialising per task.
    spliced_ = pieces_.size() == 3;
    if (spliced_) head_ = fnv1a64_more(kFnvOffsetBasis, pieces_[0]);
  }

  std::string id(std::uint64_t seed) const {
    if (!spliced_) {
      TaskInput in = in_;
      in.seed = seed;
      return task_id(in, bed_);
    }
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, seed);
    const std::string_view digits(buf, static_cast<std::size_t>(r.ptr - buf));
    std::uint64_t h = head_;
    for (std::size_t i = 1; i < pieces_.size(); ++i)
      h = fnv1a64_more(fnv1a64_more(h, digits), pieces_[i]);
    return hex16(h);
  }

 private:
  static constexpr std::uint64_t kProbe = UINT64_MAX;  // 20 digits no other input can print
  TaskInput in_;
  BedProtocol bed_;
  std::vector<std::string> pieces_;
  bool spliced_ = false;
  std::uint64_t head_ = 0;
};

}  // namespace

Task make_task(const TaskInput& given, const BedProtocol& bed_protocol, int index) {
  TaskInput in = given;
  canonicalise_zeros(in);  // -0 and 0 are one task
  Task t = task_of(in, geometry_of(in), bed_protocol, index);
  t.id = task_id(t.input, t.bed.protocol);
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

std::size_t count_tasks(const SweepSpec& spec) {
  // Saturating: a grid of 10^5 values on each of four axes must not wrap around.
  auto times = [](std::size_t a, std::size_t b) {
    return b != 0 && a > SIZE_MAX / b ? SIZE_MAX : a * b;
  };
  std::size_t n = spec.tasks.size();
  for (const auto& g : spec.grids) {
    std::size_t k = times(times(g.R.size(), g.values.size()), g.n.size());
    k = times(times(k, std::max<std::size_t>(g.mu.size(), 1)), g.seeds.size());
    n = n > SIZE_MAX - k ? SIZE_MAX : n + k;
  }
  return n;
}

void TaskTable::check_unique() const {
  std::unordered_map<std::string_view, std::size_t> seen;
  seen.reserve(tasks.size());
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
  // A set of the ids seen, not a scan of the beds found so far: a sweep of 10^6 seeds has 10^6
  // beds, and the scan made `plan` quadratic.
  std::vector<BedKey> out;
  std::unordered_set<std::string_view> seen;
  seen.reserve(tasks.size());
  for (const auto& t : tasks)
    if (seen.insert(t.bed.id).second) out.push_back(t.bed);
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

std::unordered_map<std::string_view, std::size_t> TaskTable::id_index() const {
  std::unordered_map<std::string_view, std::size_t> m;
  m.reserve(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) m.emplace(tasks[i].id, i);
  return m;
}

TaskTable expand(const SweepSpec& spec) {
  TaskTable table;
  TaskInput base;
  base.material = spec.material;
  base.run = spec.run;
  auto room_for = [&](const std::string& origin) {
    if (table.tasks.size() >= kMaxTasks)
      throw InputError(origin + ": the sweep expands to more than " + std::to_string(kMaxTasks) +
                       " tasks; split it into several sweeps");
  };
  auto add = [&](const TaskInput& in, const std::string& origin) {
    room_for(origin);
    Task t = make_task(in, spec.bed, static_cast<int>(table.tasks.size()));
    t.origin = origin;
    table.tasks.push_back(std::move(t));
  };
  table.tasks.reserve(std::min(count_tasks(spec), kMaxTasks));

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
          RodGeometry geometry;
          try {
            canonicalise_zeros(in);
            geometry = geometry_of(in);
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
            in.run.mu = json_input::canonical_zero(mu);
            in.seed = g.seeds.front();
            const Task first = task_of(in, geometry, spec.bed, 0);
            const SeedIds ids(first.input, first.bed.protocol);
            for (auto seed : g.seeds) {
              room_for(g.path);
              in.seed = seed;
              Task t = task_of(in, geometry, spec.bed, static_cast<int>(table.tasks.size()));
              t.id = ids.id(seed);
              t.origin = g.path;
              table.tasks.push_back(std::move(t));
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
                          in.run.mass_model(), in.run.contact);
    } catch (const InputError& err) {
      throw InputError(e.path + ": " + err.what());
    }
    add(in, e.path);
  }
  table.check_unique();
  return table;
}

}  // namespace rodperc
