#pragma once
// The draws of ompl::RNG::uniform01 and uniformReal, bit for bit, at a fraction of their cost (private to
// the library: PotentialInformedSampler draws about 3.5 numbers a sample).
#include <boost/random/mersenne_twister.hpp>
#include <cstdint>
#include <random>

namespace amrrt::detail {

/// The doubles in [0, 1) that an ompl::RNG of local seed `seed` returns from uniform01(), in the same
/// order. ompl::RNG is std::mt19937 read through std::uniform_real_distribution<double>(0, 1), which is
/// generate_canonical<double, 53>; it pays a library call per double, and libstdc++'s engine keeps its
/// 32-bit words in 64-bit ones (uint_fast32_t). Boost.Random's mt19937 is the same engine (the same
/// outputs) over 32-bit words, and generate_canonical is inlined here. The test checks the draws
/// against ompl::RNG and std::mt19937.
class Uniform01Stream {
 public:
  /// The stream of ompl::RNG(seed) (std::mt19937(seed): only the seed's low 32 bits count).
  explicit Uniform01Stream(std::uint_fast32_t seed) : engine_(static_cast<std::uint32_t>(seed)) {}

  /// ompl::RNG::uniform01().
  double uniform01() { return std::generate_canonical<double, 53>(engine_); }
  /// ompl::RNG::uniformReal(low, high): the same arithmetic on the same draw.
  double uniform(double low, double high) { return (high - low) * uniform01() + low; }

 private:
  boost::random::mt19937 engine_;
};

}  // namespace amrrt::detail
