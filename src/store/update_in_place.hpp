#pragma once
// The one way a command changes an existing store or bed file in place (a new /index, a
// /beds/<id>/pores group): the writer lock of the file (store_lock.hpp: refused while a sweep,
// a resume or another writer holds it, through any name of the file), the file's kind checked
// by `check` while it is untouched, the space the change needs reserved past the end of the
// file (a full disk or `ulimit -f` refuses before anything is written), then `write` (which
// opens the file read-write, writes its new group under a temporary name, moves it into place
// and closes the file), and the unused reservation given back. Every refusal leaves the file
// byte-identical.
#include <cstdint>
#include <functional>
#include <string>

namespace rodperc::store {

void update_in_place(const std::string& path, const std::string& command, std::uint64_t need_bytes,
                     const std::function<void()>& check, const std::function<void()>& write);

}  // namespace rodperc::store
