#include "cli/commands.hpp"

namespace rodperc::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"bed", "build a bed (--seed), import one (--import) or export one (--export)", cmd_bed,
       false},
      {"run", "run one task (R, L* or A, n, seed) into a single-task store", cmd_run, false},
      {"summary", "print a store's tasks (trapped, Z, v_p, ...) as a table or JSON", cmd_summary,
       false},
      {"plan", "validate a sweep file, count its tasks and beds, estimate its cost", cmd_plan,
       false},
      {"sweep", "run or resume a campaign on MPI into one store (mpirun -n P rodperc sweep ...)",
       cmd_sweep, true, sweep_signal_handlers},
      {"status", "done / pending / failed per (R, L*) of a store, also while a sweep runs",
       cmd_status, false},
      {"index",
       "compute lambda, L*_c, v_p, s_d, <Z>, K_rot/K_tra, ... into the store's /index (after a "
       "sweep)",
       cmd_index, false},
      {"export", "write one task's bed and rods as VTK (ParaView time series)", cmd_export, false},
      {"pores",
       "pore network of a bed: throat/pore sizes, R_perc, predicted trap depths (--write: into the "
       "file)",
       cmd_pores, false},
  };
  return table;
}

const Command* find_command(const std::string& name) {
  for (const Command& c : commands())
    if (name == c.name) return &c;
  return nullptr;
}

}  // namespace rodperc::cli
