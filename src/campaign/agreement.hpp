#pragma once
// Agreement between the ranks of a communicator: rank 0 (or the lowest failing rank) decides,
// every rank throws the same error, so no rank waits in a collective the others left and no
// MPI_Abort is needed. Used by the campaign and by `rodperc sweep` before it.
#include <mpi.h>

#include <functional>
#include <string>

#include "core/error.hpp"

namespace rodperc::campaign {

// A failure every rank of the campaign throws with the same message (a refused store, a second
// writer, a store write error): rank 0 prints it once and every rank returns normally.
struct AgreedFailure : RuntimeFailure {
  using RuntimeFailure::RuntimeFailure;
};

// Collective: rank 0's `s` on every rank.
void bcast_string(std::string& s, MPI_Comm comm);

// Collective: runs f on rank 0 only; an exception there is rethrown on every rank, as
// InputError (bad input) or AgreedFailure (anything else), its message after `prefix`.
void on_root_agreed(MPI_Comm comm, const std::function<void()>& f, const std::string& prefix = "");

// Collective: every rank passes its own failure ("" if none); when any rank has one, every
// rank throws AgreedFailure with the lowest failing rank's message.
void agree_on_failure(MPI_Comm comm, const std::string& mine);

}  // namespace rodperc::campaign
