#pragma once
// The subcommands of `rodperc`. To add one: write src/cli/cmd_<name>.cpp with an
// `int cmd_<name>(const std::vector<std::string>& args)` (args exclude the program and
// subcommand names), declare it here and add a line to the table in commands.cpp. A command
// returns the exit code; bad input throws InputError (exit 2), runtime failures throw any
// other std::exception (exit 1); main() prints the message as one line.
#include <string>
#include <vector>

namespace rodperc::cli {

struct Command {
  const char* name;
  const char* summary;  // one line for `rodperc --help`
  int (*run)(const std::vector<std::string>& args);
  bool needs_mpi;                  // main() initialises MPI (MPI_Init_thread) before running it
  void (*before_mpi)() = nullptr;  // run first (signal handlers that must precede MPI start-up)
};

const std::vector<Command>& commands();
const Command* find_command(const std::string& name);

int cmd_bed(const std::vector<std::string>& args);
int cmd_run(const std::vector<std::string>& args);
int cmd_summary(const std::vector<std::string>& args);
int cmd_plan(const std::vector<std::string>& args);
int cmd_sweep(const std::vector<std::string>& args);
void sweep_signal_handlers();  // SIGUSR1/SIGTERM: stop after the running tasks
int cmd_status(const std::vector<std::string>& args);
int cmd_index(const std::vector<std::string>& args);
int cmd_export(const std::vector<std::string>& args);
int cmd_pores(const std::vector<std::string>& args);

}  // namespace rodperc::cli
