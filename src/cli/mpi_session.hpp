#pragma once
// MPI for the commands that need it (Command::needs_mpi). `rodperc run`, `bed` and `summary`
// never initialise MPI: they work without mpirun, and the store falls back to a POSIX file
// when MPI is not initialised. Commands that do need it get MPI_Init_thread(FUNNELED) once,
// which also works as a singleton (no mpirun); MPI_Finalize runs when the session ends.
namespace rodperc::cli {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  // For a failure on one rank: aborts every rank with `code` (after printing).
  static void abort_all(int code);

 private:
  bool owns_ = false;
};

}  // namespace rodperc::cli
