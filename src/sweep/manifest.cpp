#include "sweep/manifest.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "core/version.hpp"
#include "sweep/json_reader.hpp"

namespace rodperc {

using nlohmann::json;
using nlohmann::ordered_json;
namespace ji = json_input;

ordered_json manifest_entry(const Task& t) {
  ordered_json e;
  e["id"] = t.id;
  e["index"] = t.index;
  e["R"] = t.input.size_ratio;
  e["Lstar"] = t.Lstar;
  e["A"] = t.input.A;
  e["n"] = t.input.n;
  e["seed"] = t.input.seed;
  e["bed"] = t.bed.id;
  e["est_rod_steps"] = t.est_rod_steps;
  return e;
}

namespace {

// Pretty print with lists of numbers on one line: a phase-diagram sweep stays readable.
void pretty(std::ostream& os, const json& v, int indent) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  const bool flat = !v.is_structured() || v.empty() ||
                    (v.is_array() && std::none_of(v.begin(), v.end(),
                                                  [](const json& e) { return e.is_structured(); }));
  if (flat) {
    os << v.dump();
    return;
  }
  os << (v.is_object() ? "{" : "[");
  bool first = true;
  for (auto it = v.begin(); it != v.end(); ++it, first = false) {
    os << (first ? "\n" : ",\n") << pad;
    if (v.is_object()) os << json(it.key()).dump() << ": ";
    pretty(os, *it, indent + 2);
  }
  os << "\n" << std::string(static_cast<std::size_t>(indent), ' ') << (v.is_object() ? "}" : "]");
}

}  // namespace

std::string manifest_text(const SweepSpec& spec, const TaskTable& tasks) {
  std::ostringstream os;
  os << "{\n  \"rodperc_manifest\": " << kManifestFormatVersion
     << ",\n  \"written_by\": " << json(std::string("rodperc ") + kCodeVersion).dump()
     << ",\n  \"sweep\": ";
  pretty(os, spec.to_json(), 2);
  os << ",\n  \"tasks\": [";
  for (std::size_t i = 0; i < tasks.tasks.size(); ++i)
    os << (i ? ",\n    " : "\n    ") << manifest_entry(tasks.tasks[i]).dump();
  os << (tasks.tasks.empty() ? "]\n}\n" : "\n  ]\n}\n");
  return os.str();
}

void write_manifest(const OutputRequest& out, const SweepSpec& spec, const TaskTable& tasks) {
  write_output_text(out, manifest_text(spec, tasks));
}

void write_manifest(const std::string& path, const SweepSpec& spec, const TaskTable& tasks) {
  write_manifest(OutputRequest{path, "write_manifest", "", true, {}, {}}, spec, tasks);
}

namespace {

Manifest parse_manifest_json(const json& j, const std::string& source) {
  const ji::Object top(j, "", {"rodperc_manifest", "written_by", "sweep", "tasks"});
  const auto version =
      ji::read_integer(top.required("rodperc_manifest"), top.at("rodperc_manifest"),
                       "rodperc_manifest", 0, LLONG_MAX);
  if (version != kManifestFormatVersion)
    ji::fail(top.at("rodperc_manifest"), "manifest format " + std::to_string(version) +
                                             " is not known to this rodperc (it reads format " +
                                             std::to_string(kManifestFormatVersion) + ")");
  if (top.has("written_by")) ji::read_string(top["written_by"], top.at("written_by"));

  Manifest m;
  m.sweep = SweepSpec::from_json_at(top.required("sweep"), source, "/sweep");
  const TaskTable full = expand(m.sweep);
  // One look-up per entry: a scan of the table per entry made reading 10^5 entries take minutes.
  const auto by_id = full.id_index();

  const json& list = top.required("tasks");
  if (!list.is_array())
    ji::fail(top.at("tasks"), "expected a list of tasks, got " + ji::brief(list));
  std::unordered_map<std::string, std::size_t> seen;
  seen.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = ji::join("/tasks", i);
    const ji::Object e(list[i], p,
                       {"id", "index", "R", "Lstar", "A", "n", "seed", "bed", "est_rod_steps"});
    const std::string id = ji::read_string(e.required("id"), e.at("id"));
    const auto index = ji::read_integer(e.required("index"), e.at("index"), "index", 0, INT_MAX);
    TaskInput in;
    in.material = m.sweep.material;
    in.run = m.sweep.run;
    in.size_ratio = ji::read_number(e.required("R"), e.at("R"), "R",
                                    ji::open(1, std::numeric_limits<double>::infinity()));
    in.A = ji::read_number(e.required("A"), e.at("A"), "A", ji::closed(1, kMaxConstituents));
    const double Lstar =
        ji::read_number(e.required("Lstar"), e.at("Lstar"), "Lstar", ji::positive());
    in.n = static_cast<int>(ji::read_integer(e.required("n"), e.at("n"), "n", 1, kMaxConstituents));
    in.seed = ji::read_u64(e.required("seed"), e.at("seed"), "seed");
    const std::string bed = ji::read_string(e.required("bed"), e.at("bed"));
    if (e.has("est_rod_steps"))  // informational: recomputed from the inputs, never trusted
      ji::read_integer(e["est_rod_steps"], e.at("est_rod_steps"), "est_rod_steps", 0, LLONG_MAX);

    BedProtocol protocol = m.sweep.bed;
    protocol.seed = in.seed;
    const std::string expected = task_id(in, protocol);
    if (expected != id)
      ji::fail(e.at("id"),
               "id " + id +
                   " does not match the entry's inputs (R, A, n, seed) "
                   "under the manifest's \"sweep\" section, which give " +
                   expected +
                   ": the entry or the sweep section was edited. Delete entries freely, "
                   "but regenerate the manifest (rodperc plan SWEEP --manifest FILE) to "
                   "change a value");
    const auto found = by_id.find(id);
    const Task* t = found == by_id.end() ? nullptr : &full.tasks[found->second];
    if (!t)
      ji::fail(p, "task " + id +
                      " is not part of the manifest's sweep (expand the \"sweep\" "
                      "section: no such task); a manifest lists tasks of its own sweep only");
    if (index != t->index)
      ji::fail(e.at("index"), "index " + std::to_string(index) + " was edited: task " + id +
                                  " has index " + std::to_string(t->index) + " in its sweep");
    if (Lstar != t->Lstar)
      ji::fail(e.at("Lstar"), "Lstar = " + ji::brief(e["Lstar"]) + " was edited: task " + id +
                                  " has L* = " + json(t->Lstar).dump());
    if (bed != t->bed.id)
      ji::fail(e.at("bed"), "bed " + bed + " was edited: task " + id + " runs in bed " + t->bed.id);
    const auto [it, fresh] = seen.emplace(id, i);
    if (!fresh)
      ji::fail(
          p, "task " + id + " is listed twice (also at /tasks/" + std::to_string(it->second) + ")");
    m.table.tasks.push_back(*t);
  }
  return m;
}

}  // namespace

Manifest parse_manifest(const std::string& text, const std::string& source) {
  const json j = ji::parse_strict(text, source);
  try {
    return parse_manifest_json(j, source);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string tag = " (in " + source + ")";
    if (source.empty() || source.front() == '<' ||
        (what.size() >= tag.size() && what.compare(what.size() - tag.size(), tag.size(), tag) == 0))
      throw;
    throw InputError(what + tag);
  }
}

Manifest read_manifest(const std::string& path) {
  return parse_manifest(ji::read_text_file(path), path);
}

}  // namespace rodperc
