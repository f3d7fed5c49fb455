#pragma once
// The draws of ompl::RNG::uniform01 and uniformReal, bit for bit, at a fraction of their cost (private to
// the library: PotentialInformedSampler draws about 3.5 numbers a sample).
#include <cstddef>
#include <cstdint>

namespace amrrt::detail {

/// The doubles in [0, 1) that an ompl::RNG of local seed `seed` returns from uniform01(), in the same
/// order: std::mt19937 seeded with `seed`, read through std::uniform_real_distribution<double>(0, 1),
/// which in libstdc++ is generate_canonical<double, 53>: two outputs z0, z1 of the engine and
/// (z0 + z1 * 2^32) / 2^64, rounded once to a double (the exact sum fits 64 bits), less than 1.
/// ompl::RNG pays a library call per double and the engine keeps 32-bit words in 64-bit ones
/// (uint_fast32_t); this one keeps 32-bit words, and twists and tempers a block of 624 at a time in
/// loops the compiler vectorizes. The test checks it against ompl::RNG and std::mt19937.
class Uniform01Stream {
 public:
  /// The stream of ompl::RNG(seed) (std::mt19937(seed): only the seed's low 32 bits count).
  explicit Uniform01Stream(std::uint_fast32_t seed) {
    state_[0] = static_cast<std::uint32_t>(seed);
    for (std::uint32_t i = 1; i < kWords; ++i)
      state_[i] = 1812433253u * (state_[i - 1] ^ (state_[i - 1] >> 30)) + i;
  }

  /// ompl::RNG::uniform01().
  double uniform01() {
    if (next_ == kWords) refill();  // doubles take the outputs in pairs and a block holds 312 of them
    const std::uint64_t low = tempered_[next_], high = tempered_[next_ + 1];
    next_ += 2;
    const double r = static_cast<double>(high << 32 | low) * 0x1p-64;
    // generate_canonical's guard: a sum that rounded up to 2^64 gives the largest double below 1.
    return r < 1.0 ? r : 1.0 - 0x1p-53;
  }
  /// ompl::RNG::uniformReal(low, high): the same arithmetic on the same draw.
  double uniform(double low, double high) { return (high - low) * uniform01() + low; }

 private:
  static constexpr std::size_t kWords = 624, kShift = 397;

  static std::uint32_t twist(std::uint32_t word, std::uint32_t next, std::uint32_t far) {
    const std::uint32_t y = (word & 0x80000000u) | (next & 0x7fffffffu);
    return far ^ (y >> 1) ^ ((0u - (y & 1u)) & 0x9908b0dfu);
  }

  // The next 624 words of the engine (its state's twist), then their tempered outputs.
  void refill() {
    std::size_t k = 0;
    for (; k < kWords - kShift; ++k) state_[k] = twist(state_[k], state_[k + 1], state_[k + kShift]);
    for (; k < kWords - 1; ++k) state_[k] = twist(state_[k], state_[k + 1], state_[k + kShift - kWords]);
    state_[kWords - 1] = twist(state_[kWords - 1], state_[0], state_[kShift - 1]);
    for (k = 0; k < kWords; ++k) {
      std::uint32_t z = state_[k];
      z ^= z >> 11;
      z ^= (z << 7) & 0x9d2c5680u;
      z ^= (z << 15) & 0xefc60000u;
      tempered_[k] = z ^ (z >> 18);
    }
    next_ = 0;
  }

  std::uint32_t state_[kWords];
  std::uint32_t tempered_[kWords];
  std::size_t next_ = kWords;  // the next output of tempered_ (kWords: none left)
};

}  // namespace amrrt::detail
