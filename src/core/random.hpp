#pragma once
// Counter-based random streams: the draws of stream (seed, key) depend only on those two
// numbers, so a rod's initial condition is the same whichever rank runs it, in any order.
// SplitMix64 (Steele, Lea, Flood 2014) as mixer and generator: tiny, fast, statistically fine
// for initial conditions (we never draw inside the step loop).
#include <cmath>
#include <cstdint>
#include <numbers>

namespace rodperc {

inline std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Stream purposes, so that bed and rod draws never share a stream.
enum class StreamKind : std::uint64_t { Bed = 1, Rod = 2, ContactSample = 3 };

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, StreamKind kind, std::uint64_t key)
      : state_(splitmix64_mix(
            splitmix64_mix(seed ^ 0x9e3779b97f4a7c15ULL) +
            splitmix64_mix(static_cast<std::uint64_t>(kind) * 0x632be59bd9b4e019ULL + key))) {}

  std::uint64_t next_u64() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return splitmix64_mix(state_);
  }
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform unit vector (Marsaglia-free: z uniform in [-1,1], phi uniform).
  void unit_vector(double& x, double& y, double& z) {
    z = 2.0 * uniform() - 1.0;
    const double phi = 2.0 * std::numbers::pi * uniform();
    const double s = std::sqrt(std::fmax(0.0, 1.0 - z * z));
    x = s * std::cos(phi);
    y = s * std::sin(phi);
  }

 private:
  std::uint64_t state_;
};

}  // namespace rodperc
