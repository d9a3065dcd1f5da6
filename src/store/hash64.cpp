#include "store/hash64.hpp"

#include <xxhash.h>

#include <cstdio>
#include <new>

namespace rodperc::store {

struct Hash64::State {
  XXH64_state_t* st = nullptr;
};

Hash64::Hash64(std::uint64_t seed) : s_(std::make_unique<State>()) {
  s_->st = XXH64_createState();
  if (!s_->st) throw std::bad_alloc();
  XXH64_reset(s_->st, seed);
}

Hash64::~Hash64() { XXH64_freeState(s_->st); }

void Hash64::add(const void* data, std::size_t n) { XXH64_update(s_->st, data, n); }

void Hash64::add_u64(std::uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  add(b, 8);
}

std::uint64_t Hash64::digest() const { return XXH64_digest(s_->st); }

std::uint64_t Hash64::of(const void* data, std::size_t n, std::uint64_t seed) {
  return XXH64(data, n, seed);
}

std::string Hash64::hex(std::uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

}  // namespace rodperc::store
