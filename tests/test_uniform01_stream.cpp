// detail::Uniform01Stream against the generators it stands in for: ompl::RNG (uniform01, uniformReal)
// and std::mt19937 read through std::uniform_real_distribution<double>, draw for draw, bit for bit.
#include <gtest/gtest.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdint>
#include <cstring>
#include <random>

#include "path_planning/uniform01_stream.hpp"

namespace amrrt {
namespace {

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// More than three blocks of the engine's 624 outputs (312 doubles each).
constexpr int kDraws = 1000;

TEST(Uniform01Stream, DrawsOfOmplRng) {
  for (std::uint_fast32_t seed : {std::uint_fast32_t{0}, std::uint_fast32_t{1}, std::uint_fast32_t{20261221},
                                  std::uint_fast32_t{4294967295u}}) {
    ompl::RNG rng(seed);
    detail::Uniform01Stream stream(seed);
    for (int i = 0; i < kDraws; ++i) {
      const double expected = rng.uniform01(), got = stream.uniform01();
      ASSERT_EQ(bits(got), bits(expected)) << "seed " << seed << " draw " << i;
      ASSERT_GE(got, 0.0);
      ASSERT_LT(got, 1.0);
    }
  }
}

TEST(Uniform01Stream, SeedOfADefaultOmplRng) {  // as PotentialInformedSampler takes its seed
  ompl::RNG rng;
  detail::Uniform01Stream stream(rng.getLocalSeed());
  for (int i = 0; i < kDraws; ++i) ASSERT_EQ(bits(stream.uniform01()), bits(rng.uniform01())) << "draw " << i;
}

TEST(Uniform01Stream, UniformRealInterleaved) {
  ompl::RNG rng(7);
  detail::Uniform01Stream stream(7);
  for (int i = 0; i < kDraws; ++i) {
    if (i % 3 == 0) {
      ASSERT_EQ(bits(stream.uniform(-2.5, 40.0)), bits(rng.uniformReal(-2.5, 40.0))) << "draw " << i;
    } else {
      ASSERT_EQ(bits(stream.uniform01()), bits(rng.uniform01())) << "draw " << i;
    }
  }
}

TEST(Uniform01Stream, DrawsOfStdMt19937) {
  // A seed beyond 32 bits: std::mt19937 keeps its value modulo 2^32.
  for (std::uint_fast32_t seed :
       {std::uint_fast32_t{5489}, static_cast<std::uint_fast32_t>(0x123456789abcdefULL)}) {
    std::mt19937 engine(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    detail::Uniform01Stream stream(seed);
    for (int i = 0; i < kDraws; ++i) ASSERT_EQ(bits(stream.uniform01()), bits(unit(engine))) << "draw " << i;
  }
}

}  // namespace
}  // namespace amrrt
