// Counter-based random numbers: every value is a pure function of a key and a counter, so a
// trial's draws (and a sensor's noise) do not depend on which thread, rank or call order asked.
//
//   word(key, n)  = mix64(key + (n + 1) * kGolden)       the n-th output of SplitMix64 (Steele,
//                                                         Lea, Flood 2014) seeded by key
//   derive_key(a, b, c) = mix64(mix64(mix64(a ^ kSalt) ^ (b + kGolden)) ^ (c + 2 kGolden))
//   uniform01(w)  = (w >> 11) 2^-53                      exact, in [0, 1)
//   normal        Marsaglia's polar method on successive words (only +, *, /, sqrt and log:
//                 no std::*_distribution, whose algorithms are implementation-defined)
//
// Portable bit for bit wherever std::log is correctly rounded (glibc's is, in practice); the
// integer part and uniform01 are exact everywhere.
#pragma once

#include <cmath>
#include <cstdint>

namespace pkmlab::rng {

inline constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
inline constexpr std::uint64_t kSalt = 0x5851f42d4c957f2dULL;

// The SplitMix64 output function (a bijection of 64-bit words).
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A stream key from up to three integers (seed, trial, purpose; key, interval, joint; ...).
constexpr std::uint64_t derive_key(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
  return mix64(mix64(mix64(a ^ kSalt) ^ (b + kGolden)) ^ (c + 2 * kGolden));
}

// [0, 1) with 53 random bits; exact.
constexpr double uniform01(std::uint64_t w) { return static_cast<double>(w >> 11) * 0x1.0p-53; }

// A stream of words: word n = mix64(key + (n + 1) kGolden), i.e. SplitMix64 seeded with key.
class CounterRng {
 public:
  explicit constexpr CounterRng(std::uint64_t key) : key_(key) {}
  constexpr std::uint64_t next() {
    ++counter_;
    return mix64(key_ + counter_ * kGolden);
  }
  constexpr double uniform() { return uniform01(next()); }  // [0, 1)
  // Uniform in [lo, hi) (lo + (hi - lo) u).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal, Marsaglia's polar method (the second value of each pair is discarded, so
  // that every call starts from a fresh pair: simpler to reason about than a cached value).
  double normal() {
    for (;;) {
      const double u = 2.0 * uniform() - 1.0;
      const double v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }
  constexpr std::uint64_t key() const { return key_; }
  constexpr std::uint64_t counter() const { return counter_; }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace pkmlab::rng
