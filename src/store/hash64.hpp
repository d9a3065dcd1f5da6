#pragma once
// XXH64 (xxHash, 64-bit variant), streaming, from Debian's libxxhash. The completion record of
// every task and bed in a store holds the XXH64 of the bytes written for it
// (docs/store_layout.md): fast enough (several GB/s) that verifying a whole campaign store costs
// little more than reading it. The bytes are the little-endian values as stored in the file.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace rodperc::store {

class Hash64 {
 public:
  explicit Hash64(std::uint64_t seed = 0);
  ~Hash64();
  Hash64(const Hash64&) = delete;
  Hash64& operator=(const Hash64&) = delete;
  void add(const void* data, std::size_t n);
  void add_u64(std::uint64_t v);  // 8 little-endian bytes
  std::uint64_t digest() const;
  static std::uint64_t of(const void* data, std::size_t n, std::uint64_t seed = 0);
  static std::string hex(std::uint64_t h);  // 16 lower-case hex digits

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace rodperc::store
