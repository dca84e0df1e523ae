#pragma once
// The random stream of one path: xoshiro256++ seeded through splitmix64 from (seed, purpose,
// index), so that a path draws the same numbers whichever thread or machine runs it.

#include <cmath>
#include <cstdint>

namespace tasknet::analysis::statistical {

inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// What a stream is for: paths of transient questions and batch paths of the steady state draw
// from streams that never coincide.
enum class StreamPurpose : std::uint64_t { kPath = 1, kBatch = 2 };

class PathStream {
 public:
  PathStream() = default;
  PathStream(std::uint64_t seed, StreamPurpose purpose, std::uint64_t index) {
    std::uint64_t x = seed;
    const std::uint64_t a = splitmix64(x);
    x = a ^ (static_cast<std::uint64_t>(purpose) * 0xD1B54A32D192ED03ull);
    const std::uint64_t b = splitmix64(x);
    x = b ^ (index * 0x8CB92BA72F3D8DD7ull + 0x632BE59BD9B4E019ull);
    for (std::uint64_t& word : s_) word = splitmix64(x);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Exponential with the given rate (> 0).
  double exponential(double rate) { return -std::log1p(-uniform()) / rate; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4] = {1, 2, 3, 4};
};

}  // namespace tasknet::analysis::statistical
