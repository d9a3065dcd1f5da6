#pragma once
// XXH64 (Yann Collet's xxHash, 64-bit variant, seed 0), streaming. The completion record of
// every task and bed in a store holds the XXH64 of the bytes written for it (docs/store_layout.md):
// fast enough (several GB/s) that verifying a whole campaign store costs little more than
// reading it. The bytes are the little-endian values as stored in the file.
#include <cstddef>
#include <cstdint>
#include <string>

namespace rodperc::store {

class Hash64 {
 public:
  explicit Hash64(std::uint64_t seed = 0);
  void add(const void* data, std::size_t n);
  void add_u64(std::uint64_t v);  // 8 little-endian bytes
  std::uint64_t digest() const;
  static std::uint64_t of(const void* data, std::size_t n, std::uint64_t seed = 0);
  static std::string hex(std::uint64_t h);  // 16 lower-case hex digits

 private:
  std::uint64_t v_[4];
  std::uint64_t total_ = 0;
  unsigned char buf_[32];
  std::size_t buf_len_ = 0;
  std::uint64_t seed_;
};

}  // namespace rodperc::store
