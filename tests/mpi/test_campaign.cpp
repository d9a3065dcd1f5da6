// run_campaign at 1, 2 and 4 ranks: every task's stored result equals, bit for bit, the result
// of run_task on one rank; a resume of a finished store runs nothing; a killed-looking store
// (tasks pending) is completed by a resume.
#include <gtest/gtest.h>
#include <mpi.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "bed/bed_protocol.hpp"
#include "campaign/campaign.hpp"
#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "store/store.hpp"
#include "sweep/task_table.hpp"

using namespace rodperc;

namespace {

int rank_of() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

SweepSpec small_sweep() {
  return SweepSpec::parse(R"({
    "name": "mpi-test",
    "bed": {"n_bed": 250},
    "run": {"n_rods": 6, "t_end_T": 3.0, "trace_rods": 4},
    "grid": {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "seeds": [1, 2]}
  })");
}

std::string store_path(const std::string& name) {
  std::string p;
  if (rank_of() == 0)
    p = (std::filesystem::temp_directory_path() /
         ("rodperc_mpi_" + name + "_" + std::to_string(getpid()) + ".h5"))
            .string();
  long long n = static_cast<long long>(p.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  p.resize(static_cast<std::size_t>(n));
  MPI_Bcast(p.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return p;
}

bool same_result(const TaskResult& a, const TaskResult& b) {
  if (a.rods.size() != b.rods.size()) return false;
  for (std::size_t i = 0; i < a.rods.size(); ++i)
    if (std::memcmp(&a.rods[i], &b.rods[i], sizeof(RodResult)) != 0) return false;
  return a.traj_z_d_L == b.traj_z_d_L && a.traj_theta_deg == b.traj_theta_deg &&
         a.traj_vz_V == b.traj_vz_V && a.contact_points == b.contact_points &&
         std::memcmp(&a.perc, &b.perc, sizeof(PercolatingStats)) == 0 && a.steps == b.steps &&
         a.rod_steps == b.rod_steps && a.n_trace == b.n_trace && a.n_trace == 4 &&
         a.trace_x_d_L == b.trace_x_d_L && a.trace_y_d_L == b.trace_y_d_L &&
         a.trace_ux == b.trace_ux && a.trace_uy == b.trace_uy && a.trace_uz == b.trace_uz;
}

}  // namespace

TEST(Campaign, StoredResultsEqualSerialRunTaskAtAnyRankCount) {
  const SweepSpec spec = small_sweep();
  const TaskTable table = expand(spec);
  ASSERT_EQ(table.tasks.size(), 4u);
  const std::string path = store_path("det");
  campaign::Options opt;
  opt.store_path = path;
  opt.quiet = true;
  const campaign::Outcome o = campaign::run_campaign(spec, table, opt, MPI_COMM_WORLD);
  EXPECT_EQ(o.total, 4);
  EXPECT_EQ(o.done, 4);
  EXPECT_EQ(o.failed, 0);
  EXPECT_EQ(o.pending, 0);
  if (rank_of() == 0) {
    store::StoreReader r(path);
    std::map<std::string, Bed> beds;
    for (const Task& t : table.tasks) {
      const int row = r.info().task_row(t.id);
      ASSERT_GE(row, 0);
      EXPECT_EQ(r.verify_task(row).state, store::TaskState::Done);
      if (!beds.count(t.bed.id)) beds[t.bed.id] = build_bed(t.bed.protocol, t.input.material);
      const TaskResult ref = run_task(beds[t.bed.id], t.input);
      EXPECT_TRUE(same_result(r.read_task(row), ref)) << t.id;
    }
    for (std::size_t b = 0; b < r.info().beds.size(); ++b)
      EXPECT_EQ(r.verify_bed(static_cast<int>(b)).state, store::TaskState::Done);
  }
  // Resuming a finished store runs nothing and keeps every task.
  const campaign::Outcome again = campaign::run_campaign(spec, table, opt, MPI_COMM_WORLD);
  EXPECT_EQ(again.ran, 0);
  EXPECT_EQ(again.done, 4);
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank_of() == 0) std::filesystem::remove(path);
}

TEST(Campaign, ResumeRunsOnlyWhatIsUnfinished) {
  const SweepSpec spec = small_sweep();
  const TaskTable full = expand(spec);
  const std::string path = store_path("resume");
  campaign::Options opt;
  opt.store_path = path;
  opt.quiet = true;
  // A first run that stops after handing out nothing: the store exists with every task pending.
  campaign::g_stop_requested = true;
  const campaign::Outcome first = campaign::run_campaign(spec, full, opt, MPI_COMM_WORLD);
  campaign::g_stop_requested = false;
  EXPECT_EQ(first.ran, 0);
  EXPECT_EQ(first.pending, 4);
  const campaign::Outcome second = campaign::run_campaign(spec, full, opt, MPI_COMM_WORLD);
  EXPECT_EQ(second.ran, 4);
  EXPECT_EQ(second.done, 4);
  EXPECT_EQ(second.pending, 0);
  if (rank_of() == 0) {
    store::StoreReader r(path);
    for (const auto& s : r.verify_all()) EXPECT_EQ(s.state, store::TaskState::Done);
    for (auto att : r.attempts()) EXPECT_EQ(att, 1);  // nothing ran twice
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank_of() == 0) std::filesystem::remove(path);
}

TEST(Campaign, AnotherSweepOnTheSameStoreIsRefusedOnEveryRank) {
  const SweepSpec spec = small_sweep();
  const std::string path = store_path("refuse");
  campaign::Options opt;
  opt.store_path = path;
  opt.quiet = true;
  campaign::run_campaign(spec, expand(spec), opt, MPI_COMM_WORLD);
  SweepSpec other = spec;
  other.run.t_end_T = 4.0;
  try {
    campaign::run_campaign(other, expand(other), opt, MPI_COMM_WORLD);
    ADD_FAILURE() << "accepted a store of another sweep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/run/t_end_T"), std::string::npos) << e.what();
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank_of() == 0) std::filesystem::remove(path);
}
