// The parameter tables (core/material_parameters.hpp, dem/run_parameters.hpp,
// bed/bed_parameters.hpp) walked line by line against every consumer: the sweep reader takes
// each key and refuses a value outside its range with the key's JSON path; what `plan`
// accepts passes the checks run_task applies; the store has a task column for each run
// parameter, with its unit; `rodperc run` has each option and refuses out of range naming it;
// docs/sweep_format.md shows each table as generated. A consumer that misses a field, or a
// bound moved in one place only, fails here.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bed/bed_parameters.hpp"
#include "bed/bed_protocol.hpp"
#include "cli_runner.hpp"
#include "core/error.hpp"
#include "core/material_parameters.hpp"
#include "dem/percolation_run.hpp"
#include "dem/run_parameters.hpp"
#include "index/index_parameters.hpp"
#include "scratch_dir.hpp"
#include "store/schema.hpp"
#include "store/store.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const double kInf = std::numeric_limits<double>::infinity();

// The scratch folder of this test program (removed at its end).
fs::path dir() { return rodperc::testing::scratch_in("params", ""); }

// The values just inside and just outside each finite end of a parameter's range. Ends given
// as another key (lo_is / hi_is) are rules across keys, tested with those keys.
struct Probe {
  double value;
  bool inside;
};
template <class S>
std::vector<Probe> probes(const Parameter<S>& p) {
  std::vector<Probe> out;
  const ParamRange& r = p.range;
  const bool integer = kind_of(p) == ParamKind::Integer;
  if (std::isfinite(r.lo) && !p.lo_is) {
    if (integer) {
      out.push_back({r.lo, true});
      out.push_back({r.lo - 1, false});
    } else {
      out.push_back({r.lo_open ? std::nextafter(r.lo, kInf) : r.lo, true});
      out.push_back({r.lo_open ? r.lo : std::nextafter(r.lo, -kInf), false});
    }
  }
  if (std::isfinite(r.hi) && !p.hi_is) {
    if (integer) {
      out.push_back({r.hi, true});
      out.push_back({r.hi + 1, false});
    } else {
      out.push_back({r.hi_open ? std::nextafter(r.hi, -kInf) : r.hi, true});
      out.push_back({r.hi_open ? r.hi : std::nextafter(r.hi, kInf), false});
    }
  }
  return out;
}

json json_value(ParamKind k, double v) {
  if (k == ParamKind::Integer) return static_cast<long long>(v);
  return v;
}

// Other keys set with a key at one end, where a rule across keys would otherwise refuse the
// document for a reason that is not this bound.
json companions(const std::string& section, const std::string& name, double v) {
  if (section == "bed" && name == "n_bed" && v < 100)  // a box side > 2.2 d_L only if loose
    return json::parse(R"({"bed": {"aspect_x": 1, "aspect_y": 1, "aspect_z": 1,
                                   "phi_max": 0.4, "phi_final": 0.35}})");
  if (section == "bed" && name == "phi_initial")  // phi_max > phi_initial
    return json::parse(R"({"bed": {"phi_max": 0.7, "phi_final": 0.6}})");
  if (section == "run" && name == "t_end_T" && v < 1)  // sample_dt_T <= t_end_T
    return {{"run", {{"sample_dt_T", std::numeric_limits<double>::denorm_min()}}}};
  if (section == "run" && name == "sample_dt_T" && v > 1) return {{"run", {{"t_end_T", 1e7}}}};
  return json::object();
}

json sweep_with(const std::string& section, const std::string& name, const json& v,
                const json& extra) {
  json j = json::parse(R"({"grid": {"R": [7], "Lstar": [0.43]}})");
  j.merge_patch(extra);
  j[section][name] = v;
  return j;
}

// What run_task, the bed builder and the contact timing check of every task of the sweep
// (each throws an InputError before any work).
void expect_tasks_run(const SweepSpec& s) {
  for (const Task& t : expand(s).tasks) {
    EXPECT_NO_THROW(task_geometry(t.input)) << t.origin;
    EXPECT_NO_THROW(validate_bed_protocol(t.bed.protocol)) << t.origin;
    EXPECT_NO_THROW(validate_material(t.input.material)) << t.origin;
  }
}

template <class S>
void walk_sweep_keys(const std::string& section, const std::vector<Parameter<S>>& table,
                     int& ends) {
  for (const Parameter<S>& p : table) {
    const std::string path = "/" + section + "/" + p.name;
    SCOPED_TRACE(path);
    const ParamKind k = kind_of(p);
    // The default, written out, is accepted and gives the sweep of no key at all.
    {
      const S d{};
      json v;
      if (k == ParamKind::Boolean)
        v = param_value(p, d) != 0;
      else if (k == ParamKind::Choice)
        v = choice_word(p, static_cast<int>(param_value(p, d)));
      else
        v = json_value(k, param_value(p, d));
      const SweepSpec with = SweepSpec::from_json(sweep_with(section, p.name, v, json::object()));
      const SweepSpec without =
          SweepSpec::from_json(json::parse(R"({"grid": {"R": 7, "Lstar": 0.43}})"));
      EXPECT_EQ(expand(with).tasks[0].id, expand(without).tasks[0].id);
    }
    if (k == ParamKind::Boolean || k == ParamKind::Choice) {
      for (const json& bad : {json("no such word"), json(2), json::array()}) {
        try {
          SweepSpec::from_json(sweep_with(section, p.name, bad, json::object()));
          ADD_FAILURE() << bad.dump() << " accepted";
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
        }
      }
      for (const ParamChoice& c : p.choices) {
        if (k == ParamKind::Boolean) break;  // words are the CLI's; the sweep takes true/false
        const SweepSpec s =
            SweepSpec::from_json(sweep_with(section, p.name, c.word, json::object()));
        expect_tasks_run(s);
      }
      continue;
    }
    for (const Probe& pr : probes(p)) {
      ++ends;
      SCOPED_TRACE(param_number_text(pr.value) + (pr.inside ? " (inside)" : " (outside)"));
      const json doc = sweep_with(section, p.name, json_value(k, pr.value),
                                  companions(section, p.name, pr.value));
      if (pr.inside) {
        try {
          const SweepSpec s = SweepSpec::from_json(doc);
          EXPECT_EQ(s.to_json()[section][p.name].template get<double>(), pr.value);
          expect_tasks_run(s);  // what plan accepts runs
        } catch (const InputError& e) {
          // Only a rule naming another path may refuse it (the damping of a bed contact).
          EXPECT_NE(std::string(e.what()).rfind(path + ": ", 0), 0u) << "refused: " << e.what();
        }
      } else {
        try {
          SweepSpec::from_json(doc);
          ADD_FAILURE() << "accepted";
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
        }
      }
    }
  }
}

TEST(ParameterTable, TheSweepReaderTakesEveryKeyAndRefusesEachEndWithItsPath) {
  int ends = 0;
  walk_sweep_keys("material", material_parameters(), ends);
  walk_sweep_keys("run", run_parameters(), ends);
  walk_sweep_keys("bed", bed_parameters(), ends);
  EXPECT_GE(ends, 60);
}

TEST(ParameterTable, SweepKeyBoundsAreTheTables) {
  std::size_t bounded = 0;
  auto count = [&bounded](const auto& table) {
    for (const auto& p : table)
      if (kind_of(p) == ParamKind::Real || kind_of(p) == ParamKind::Integer) ++bounded;
  };
  count(material_parameters());
  count(run_parameters());
  count(bed_parameters());
  EXPECT_EQ(sweep_key_bounds().size(), bounded);
}

TEST(ParameterTable, TheChecksBeforeATaskRunsRefuseWhatTheSweepRefuses) {
  // run_task (task_geometry), the bed builder and the material check: "run.<name> = ..."
  for (const auto& p : run_parameters())
    for (const Probe& pr : probes(p)) {
      SCOPED_TRACE(std::string(p.name) + " = " + param_number_text(pr.value));
      TaskInput in;
      set_param(p, in.run, pr.value);
      if (std::string(p.name) == "t_end_T") in.run.sample_dt_T = in.run.t_end_T;
      if (pr.inside) {
        EXPECT_NO_THROW(validate_run_params(in.run));
      } else {
        try {
          task_geometry(in);
          ADD_FAILURE() << "accepted";
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("run." + std::string(p.name) + " = "),
                    std::string::npos)
              << e.what();
        }
      }
    }
  for (const auto& p : bed_parameters())
    for (const Probe& pr : probes(p))
      if (!pr.inside) {
        BedProtocol b;
        set_param(p, b, pr.value);
        EXPECT_THROW(validate_bed_protocol(b), InputError) << p.name;
      }
  for (const auto& p : material_parameters())
    for (const Probe& pr : probes(p))
      if (!pr.inside) {
        Material m;
        set_param(p, m, pr.value);
        EXPECT_THROW(validate_material(m), InputError) << p.name;
      }
}

TEST(ParameterTable, TheStoreHasATaskColumnForEveryRunParameter) {
  const auto& cols = store::schema::table_columns();
  for (const auto& p : run_parameters()) {
    SCOPED_TRACE(p.name);
    const store::schema::Column* c = nullptr;
    for (const auto& col : cols)
      if (col.name == p.name) c = &col;
    ASSERT_NE(c, nullptr) << "no /tasks column";
    EXPECT_EQ(c->units, p.unit);
    EXPECT_EQ(c->desc, p.help);
    const ParamKind k = kind_of(p);
    EXPECT_EQ(c->ty, k == ParamKind::Real      ? store::schema::Ty::F64
                     : k == ParamKind::Integer ? store::schema::Ty::I32
                                               : store::schema::Ty::U8);
    EXPECT_EQ(c->absent_is_default, p.id == IdRule::UnlessDefault);
    // A value other than the default goes through the column and back.
    store::TaskLayout a, b;
    const double v =
        k == ParamKind::Boolean || k == ParamKind::Choice
            ? 1.0
            : (std::isfinite(p.range.hi) ? p.range.hi : param_value(p, RunParams{}) + 1);
    set_param(p, a.input.run, v);
    unsigned char buf[16] = {};
    c->get(a, buf);
    c->set(b, buf);
    EXPECT_EQ(param_value(p, b.input.run), v);
  }
}

TEST(ParameterTable, RodpercRunHasAnOptionForEveryParameterAndRefusesEachEndNamingIt) {
  const rodperc::testing::CliOut help = rodperc::testing::run_rodperc("run --help", dir());
  ASSERT_EQ(help.code, 0) << help.err;
  int refused = 0;
  auto has_option = [&](const std::string& opt) {
    return help.out.find("  " + opt + " ") != std::string::npos ||
           help.out.find("  " + opt + "\n") != std::string::npos;
  };
  auto walk_refusals = [&](const auto& table) {
    for (const auto& p : table) {
      const std::string opt = cli_option(p);
      if (opt.empty()) continue;
      SCOPED_TRACE(opt);
      EXPECT_TRUE(has_option(opt)) << "rodperc run has no " << opt;
      for (const Probe& pr : probes(p)) {
        if (pr.inside) continue;
        const rodperc::testing::CliOut r = rodperc::testing::run_rodperc(
            "run --R 7 --Lstar 0.43 " + opt + " " + param_number_text(pr.value) + " --out '" +
                (dir() / "never.h5").string() + "'",
            dir());
        ++refused;
        EXPECT_EQ(r.code, 2) << r.err;
        EXPECT_NE(r.err.find(opt + " = "), std::string::npos) << r.err;
      }
      if (kind_of(p) == ParamKind::Choice) {
        const rodperc::testing::CliOut r =
            rodperc::testing::run_rodperc("run --R 7 --Lstar 0.43 " + opt + " nosuchword --out '" +
                                              (dir() / "never.h5").string() + "'",
                                          dir());
        EXPECT_EQ(r.code, 2) << r.err;
        EXPECT_NE(r.err.find(opt + " = nosuchword"), std::string::npos) << r.err;
      }
    }
  };
  walk_refusals(run_parameters());
  walk_refusals(material_parameters());
  walk_refusals(bed_parameters());
  EXPECT_GE(refused, 20);
  // The names scripts and tests have always used, whatever the table derives.
  for (const char* opt : {"--rods",
                          "--t-end",
                          "--sample-dt",
                          "--clip-attractive",
                          "--n-bed",
                          "--dt-fraction",
                          "--trap-window",
                          "--trap-threshold",
                          "--confirm-window",
                          "--contact-samples",
                          "--trace-rods",
                          "--drop-gap",
                          "--eps-arrest",
                          "--rest-time",
                          "--arrest-resolution",
                          "--unpause-descent",
                          "--mass",
                          "--inertia",
                          "--mu",
                          "--kt-ratio",
                          "--gammat-ratio",
                          "--k-n",
                          "--gamma-n",
                          "--contact"})
    EXPECT_TRUE(has_option(opt)) << opt;
}

TEST(ParameterTable, ATaskAtTheUpperEndsOfTheListsAndTheSkinRuns) {
  // The ends the DEM and the sweep reader once disagreed on, in a real run and its store.
  const fs::path out = dir() / "ends.h5";
  const rodperc::testing::CliOut r = rodperc::testing::run_rodperc(
      "run --R 7 --Lstar 0.43 --rods 2 --t-end 1 --n-bed 300 --skin 1 --contact-samples 1000 "
      "--trace-rods 100000000 --quiet --out '" +
          out.string() + "'",
      dir());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(ParameterTable, TheContactLawIsStoredAndAStoreWithoutItsColumnReadsAsHooke) {
  const fs::path out = dir() / "hertz.h5";
  const rodperc::testing::CliOut r = rodperc::testing::run_rodperc(
      "run --R 7 --Lstar 0.43 --rods 2 --t-end 0.5 --n-bed 300 --contact hertz --quiet --out '" +
          out.string() + "'",
      dir());
  ASSERT_EQ(r.code, 0) << r.err;
  {
    store::StoreReader rd(out.string());
    EXPECT_EQ(rd.info().tasks[0].input.run.contact, ContactModel::Hertz);
  }
  // A store written before /tasks/contact existed: the same file without that dataset opens,
  // its task verifies and reads as Hooke.
  const fs::path old = dir() / "before_contact.h5";
  const rodperc::testing::CliOut h = rodperc::testing::run_rodperc(
      "run --R 7 --Lstar 0.43 --rods 2 --t-end 0.5 --n-bed 300 --quiet --out '" + old.string() +
          "'",
      dir());
  ASSERT_EQ(h.code, 0) << h.err;
  {
    const hid_t f = H5Fopen(old.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_GE(H5Ldelete(f, "/tasks/contact", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  store::StoreReader rd(old.string());
  EXPECT_EQ(rd.info().tasks[0].input.run.contact, ContactModel::Hooke);
  EXPECT_EQ(rd.verify_task(0).state, store::TaskState::Done);
}

// The generated table between "<!-- parameters SECTION: ... -->" and "<!-- end parameters -->".
struct DocBlock {
  std::size_t begin = std::string::npos, end = std::string::npos;  // of the table's text
};
DocBlock find_block(const std::string& doc, const std::string& section) {
  DocBlock b;
  const std::size_t open = doc.find("<!-- parameters " + section + ":");
  if (open == std::string::npos) return b;
  b.begin = doc.find('\n', open) + 1;
  b.end = doc.find("<!-- end parameters -->", b.begin);
  return b;
}

// Each block of the doc is the generated table. With RODPERC_UPDATE_DOCS set the blocks are
// rewritten first (the file written, then read back), so the comparison holds either way.
void expect_generated_blocks(const std::string& doc_name,
                             const std::vector<std::pair<std::string, std::string>>& blocks) {
  const fs::path path = fs::path(RODPERC_SOURCE_DIR) / "docs" / doc_name;
  std::string doc = rodperc::testing::slurp(path);
  ASSERT_FALSE(doc.empty()) << path;
  if (std::getenv("RODPERC_UPDATE_DOCS") != nullptr) {
    for (const auto& [section, want] : blocks) {
      const DocBlock b = find_block(doc, section);
      if (b.begin != std::string::npos && b.end != std::string::npos)
        doc.replace(b.begin, b.end - b.begin, want);
    }
    std::ofstream(path) << doc;
    doc = rodperc::testing::slurp(path);
  }
  for (const auto& [section, want] : blocks) {
    SCOPED_TRACE(doc_name + ": " + section);
    const DocBlock b = find_block(doc, section);
    ASSERT_NE(b.begin, std::string::npos) << "no <!-- parameters " << section << ": --> block";
    ASSERT_NE(b.end, std::string::npos) << "no <!-- end parameters --> after it";
    EXPECT_EQ(doc.substr(b.begin, b.end - b.begin), want)
        << "docs/" << doc_name << " differs from the parameter table; rewrite it with "
        << "RODPERC_UPDATE_DOCS=1 build/tests/test_cli_parameter_table";
  }
}

TEST(ParameterTable, DocsShowEachTableAsGenerated) {
  expect_generated_blocks("sweep_format.md", {{"material", parameter_table_markdown("material")},
                                              {"bed", parameter_table_markdown("bed")},
                                              {"run", parameter_table_markdown("run")}});
  expect_generated_blocks("index.md", {{"index", index::index_parameter_markdown()}});
}

TEST(ParameterTable, RodpercIndexHasAnOptionForEachIndexParameterWithOneAndRefusesEachEnd) {
  const rodperc::testing::CliOut help = rodperc::testing::run_rodperc("index --help", dir());
  ASSERT_EQ(help.code, 0) << help.err;
  int options = 0;
  for (const auto& p : index::index_parameters()) {
    const std::string opt = cli_option(p);
    if (opt.empty()) continue;
    ++options;
    SCOPED_TRACE(opt);
    EXPECT_NE(help.out.find("  " + opt + " "), std::string::npos) << "rodperc index has no " << opt;
    for (const Probe& pr : probes(p)) {
      if (pr.inside) continue;
      // Refused before the store is opened: no store is needed.
      const rodperc::testing::CliOut r = rodperc::testing::run_rodperc(
          "index '" + (dir() / "none.h5").string() + "' " + opt + " " + param_number_text(pr.value),
          dir());
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_NE(r.err.find(opt + " = "), std::string::npos) << r.err;
    }
  }
  EXPECT_EQ(options, 6);
  // Every parameter's default passes the index's own check.
  EXPECT_NO_THROW(index::validate_index_params(index::IndexParams{}));
}

TEST(ParameterTable, ContactEntersTheTaskIdOnlyWhenNotHooke) {
  EXPECT_FALSE(run_to_json(RunParams{}).contains("contact"));
  RunParams hertz;
  hertz.contact = ContactModel::Hertz;
  EXPECT_EQ(run_to_json(hertz).at("contact"), "hertz");
  const char* base = R"({"grid": {"R": 7, "Lstar": 0.43}})";
  json with_hooke = json::parse(base), with_hertz = json::parse(base);
  with_hooke["run"]["contact"] = "hooke";
  with_hertz["run"]["contact"] = "hertz";
  const Task t0 = expand(SweepSpec::from_json(json::parse(base))).tasks[0];
  const Task t1 = expand(SweepSpec::from_json(with_hooke)).tasks[0];
  const Task t2 = expand(SweepSpec::from_json(with_hertz)).tasks[0];
  EXPECT_EQ(t0.id, t1.id);
  EXPECT_NE(t0.id, t2.id);
  EXPECT_EQ(t2.input.run.contact, ContactModel::Hertz);
  EXPECT_EQ(SweepSpec::from_json(with_hooke).to_json(),
            SweepSpec::from_json(json::parse(base)).to_json());
  // An explicit task may override it.
  const SweepSpec s = SweepSpec::parse(
      R"({"tasks": [{"R": 7, "Lstar": 0.43}, {"R": 7, "Lstar": 0.43, "run": {"contact": "hertz"}}]})");
  const TaskTable tt = expand(s);
  EXPECT_EQ(tt.tasks[0].input.run.contact, ContactModel::Hooke);
  EXPECT_EQ(tt.tasks[1].input.run.contact, ContactModel::Hertz);
  EXPECT_NE(tt.tasks[0].id, tt.tasks[1].id);
}

TEST(ParameterTable, DerivedOptionNamesDropTheUnit) {
  EXPECT_EQ(derived_cli_name("kt_ratio"), "--kt-ratio");
  EXPECT_EQ(derived_cli_name("t_end_T"), "--t-end");
  EXPECT_EQ(derived_cli_name("drop_gap_d_L"), "--drop-gap");
  EXPECT_EQ(derived_cli_name("k_n_dyn_cm"), "--k-n");
  EXPECT_EQ(derived_cli_name("gamma_n_g_s"), "--gamma-n");
  EXPECT_EQ(derived_cli_name("trap_threshold_V"), "--trap-threshold");
}

}  // namespace
}  // namespace rodperc
