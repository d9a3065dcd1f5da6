#include "campaign/agreement.hpp"

namespace rodperc::campaign {

namespace {
void bcast_string_from(std::string& s, int root, MPI_Comm comm) {
  long long n = static_cast<long long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, comm);
  s.resize(static_cast<std::size_t>(n));
  if (n) MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, root, comm);
}
}  // namespace

void bcast_string(std::string& s, MPI_Comm comm) { bcast_string_from(s, 0, comm); }

void on_root_agreed(MPI_Comm comm, const std::function<void()>& f, const std::string& prefix) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  int kind = 0;  // 0 ok, 2 input error, 1 runtime failure
  std::string msg;
  if (rank == 0) {
    try {
      f();
    } catch (const InputError& e) {
      kind = 2;
      msg = e.what();
    } catch (const std::exception& e) {
      kind = 1;
      msg = e.what();
    }
  }
  MPI_Bcast(&kind, 1, MPI_INT, 0, comm);
  if (kind == 0) return;
  bcast_string(msg, comm);
  if (kind == 2) throw InputError(prefix + msg);
  throw AgreedFailure(prefix + msg);
}

void agree_on_failure(MPI_Comm comm, const std::string& mine) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int who = mine.empty() ? size : rank;
  MPI_Allreduce(MPI_IN_PLACE, &who, 1, MPI_INT, MPI_MIN, comm);
  if (who == size) return;
  std::string msg = mine;
  bcast_string_from(msg, who, comm);
  throw AgreedFailure(msg);
}

}  // namespace rodperc::campaign
