// The completion-record hash is XXH64 from Debian's libxxhash. These digests were computed by
// the hand-written XXH64 that stores of format 1 and 2 were checksummed with (its code was
// replaced by the library): equal digests keep every stored checksum valid.
#include <gtest/gtest.h>

#include <vector>

#include "store/hash64.hpp"

using rodperc::store::Hash64;

namespace {
std::vector<unsigned char> bytes() {
  std::vector<unsigned char> b(1000);
  for (int i = 0; i < 1000; ++i) b[i] = static_cast<unsigned char>((i * 131 + 7) & 0xff);
  return b;
}
}  // namespace

TEST(StoreHash, DigestsOfTheStoresChecksumsAreUnchanged) {
  const std::vector<unsigned char> b = bytes();
  const std::pair<int, const char*> want[] = {
      {0, "ef46db3751d8e999"},   {1, "a96c7f0ce858bbb7"},   {3, "bed43740ee6332bb"},
      {31, "6711d55e306b5d8f"},  {32, "07f7b8e3bc5d6e25"},  {33, "09f85eeb4e1cbe9f"},
      {100, "9ddada11d3dc2d8f"}, {1000, "0bf0bdbcc82eb373"}};
  for (const auto& [n, hex] : want)
    EXPECT_EQ(Hash64::hex(Hash64::of(b.data(), n)), hex) << n << " bytes";
  EXPECT_EQ(Hash64::hex(Hash64::of(b.data(), 100, 42)), "42c8b9ebf60e6ba4");
}

TEST(StoreHash, StreamingEqualsOneShot) {
  const std::vector<unsigned char> b = bytes();
  Hash64 h;
  h.add(b.data(), 10);
  h.add_u64(0x0123456789abcdefULL);
  h.add(b.data() + 10, 500);
  EXPECT_EQ(Hash64::hex(h.digest()), "cc59631f8b6fac7c");
  Hash64 s;
  for (int i = 0; i < 1000; ++i) s.add(&b[i], 1);
  EXPECT_EQ(s.digest(), Hash64::of(b.data(), 1000));
}
