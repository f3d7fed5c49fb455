// Tests of the braking envelope and the time-optimal profile against closed forms, a
// brute-force minimum-time search on an s-v grid, and dense sampling along the path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "amrrt/speed_planning/speed_envelope.hpp"

namespace amrrt {
namespace {

ReferenceLine straight_road(double length) { return ReferenceLine({Vec2(0.0, 0.0), Vec2(length, 0.0)}); }

// y = amplitude sin(x / period) for x in [0, x_end], sampled every 0.02 m in x, with its
// analytic curvature; `kappa` returns that curvature at x.
struct SineRoad {
  double amplitude = 1.0, period = 1.5, x_end = 10.0;
  double kappa(double x) const {
    const double d = amplitude / period * std::cos(x / period);
    const double dd = -amplitude / (period * period) * std::sin(x / period);
    return dd / std::pow(1.0 + d * d, 1.5);
  }
  ReferenceLine line() const {
    std::vector<Vec2> points;
    std::vector<double> curvatures;
    for (int i = 0; i <= static_cast<int>(std::lround(x_end / 0.02)); ++i) {
      const double x = 0.02 * i;
      points.emplace_back(x, amplitude * std::sin(x / period));
      curvatures.push_back(kappa(x));
    }
    return ReferenceLine(points, curvatures);
  }
};

// Minimum time from rest to rest over a grid of s (step ds) and v (step dv): every transition
// between neighbouring columns keeps (v1^2 - v0^2) / (2 ds) within [a_min, a_max] and both
// speeds below cap(s) at the ends and the middle of the interval.
template <typename Cap>
double brute_force_minimum_time(double length, const SpeedLimits& limits, Cap cap, double ds, double dv) {
  const int columns = static_cast<int>(std::lround(length / ds));
  const int rows = static_cast<int>(limits.v_max / dv) + 1;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> time(static_cast<size_t>(rows), inf), next(static_cast<size_t>(rows));
  time[0] = 0.0;
  for (int i = 0; i < columns; ++i) {
    const double s0 = i * length / columns, s1 = (i + 1) * length / columns, h = s1 - s0;
    const double limit = std::min({cap(s0), cap(0.5 * (s0 + s1)), cap(s1)});
    std::fill(next.begin(), next.end(), inf);
    for (int j = 0; j < rows; ++j) {
      if (!std::isfinite(time[static_cast<size_t>(j)])) continue;
      const double v0 = j * dv;
      if (v0 > limit + 1e-12) continue;
      const double v1_lo = std::sqrt(std::max(0.0, v0 * v0 + 2.0 * limits.a_min * h));
      const double v1_hi = std::sqrt(v0 * v0 + 2.0 * limits.a_max * h);
      const int k_hi = std::min(rows - 1, static_cast<int>(std::floor(v1_hi / dv)));
      for (int k = std::max(0, static_cast<int>(std::ceil(v1_lo / dv))); k <= k_hi; ++k) {
        const double v1 = k * dv;
        if (v1 > limit + 1e-12 || v0 + v1 == 0.0) continue;
        const double a = (v1 * v1 - v0 * v0) / (2.0 * h);
        if (a < limits.a_min - 1e-12 || a > limits.a_max + 1e-12) continue;
        next[static_cast<size_t>(k)] =
            std::min(next[static_cast<size_t>(k)], time[static_cast<size_t>(j)] + 2.0 * h / (v0 + v1));
      }
    }
    std::swap(time, next);
  }
  return time[0];
}

TEST(TimeOptimalProfile, StraightLineTrapezoidAndTriangle) {
  SpeedLimits limits;  // a_max = 1, a_min = -1
  // 20 m capped at 2.5 m/s: 3.125 m up, 3.125 m down, 13.75 m at 2.5 m/s.
  const SpeedProfile long_road = time_optimal_profile(straight_road(20.0), limits, 0.0, 0.0, 2.5);
  EXPECT_NEAR(long_road.t_end(), 2.5 + 2.5 + 13.75 / 2.5, 1e-9);
  EXPECT_NEAR(long_road.s_at(long_road.t_end()), 20.0, 1e-9);
  EXPECT_NEAR(long_road.v_at(long_road.t_end()), 0.0, 1e-9);
  // 4 m: the peak sqrt(2 * 1 * 2) = 2 m/s is below the cap; 2 s up, 2 s down.
  const SpeedProfile short_road = time_optimal_profile(straight_road(4.0), limits, 0.0, 0.0, 2.5);
  EXPECT_NEAR(short_road.t_end(), 4.0, 1e-9);
  EXPECT_NEAR(short_road.v_at(2.0), 2.0, 1e-9);
  // Arriving at 1 m/s from 1 m/s on 4 m: peak sqrt(1 + 4) m/s.
  const SpeedProfile moving = time_optimal_profile(straight_road(4.0), limits, 1.0, 1.0, 3.0);
  EXPECT_NEAR(moving.t_end(), 2.0 * (std::sqrt(5.0) - 1.0), 1e-9);
}

TEST(TimeOptimalProfile, ConstantCurvatureArcIsCappedByTheYawRate) {
  // Half a circle of radius 2 m given with its curvature 0.5 1/m: omega_max = 1 caps 2 m/s.
  std::vector<Vec2> points;
  std::vector<double> curvatures;
  for (int i = 0; i <= 1000; ++i) {
    const double u = M_PI * i / 1000.0;
    points.emplace_back(2.0 * std::sin(u), 2.0 * (1.0 - std::cos(u)));
    curvatures.push_back(0.5);
  }
  const ReferenceLine arc(points, curvatures);
  const double length = arc.length();
  const SpeedProfile profile = time_optimal_profile(arc, SpeedLimits{}, 0.0, 0.0, 2.5);
  EXPECT_NEAR(profile.t_end(), 2.0 + 2.0 + (length - 4.0) / 2.0, 1e-6);
  for (const SpeedSample& x : profile.samples) EXPECT_LE(x.v * 0.5, 1.0 + 1e-9);
}

TEST(TimeOptimalProfile, MatchesABruteForceMinimumTimeSearch) {
  const SineRoad road;
  const ReferenceLine line = road.line();
  SpeedLimits limits;
  limits.omega_max = 0.8;
  const double cap = 3.0;
  const SpeedProfile profile = time_optimal_profile(line, limits, 0.0, 0.0, cap);
  // The brute force follows the analytic curvature (x as a function of s from the line's samples).
  auto cap_at = [&](double s) {
    const double x = line.point_at(s).x();
    return std::min(cap, limits.omega_max / std::max(1e-12, std::abs(road.kappa(x))));
  };
  const double brute = brute_force_minimum_time(line.length(), limits, cap_at, 0.02, 0.001);
  EXPECT_NEAR(profile.t_end(), brute, 0.01 * brute);
  // And the profile itself keeps the analytic limits (sampled every 1 ms).
  for (double t = 0.0; t <= profile.t_end(); t += 1e-3) {
    const double s = profile.s_at(t), v = profile.v_at(t), a = profile.a_at(t);
    EXPECT_LE(v, cap_at(s) * 1.001 + 1e-9) << "s = " << s;
    EXPECT_GE(a, limits.a_min - 1e-9);
    EXPECT_LE(a, limits.a_max + 1e-9);
  }
}

TEST(SpeedEnvelope, BrakingFromTheEnvelopeKeepsEveryCapAhead) {
  const SineRoad road;
  const ReferenceLine line = road.line();
  const SpeedLimits limits;
  const SpeedEnvelope envelope(line, limits);
  EXPECT_NEAR(envelope.speed_at(line.length()), 0.0, 1e-9);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double s = line.length() * unit(rng);
    const double v = envelope.speed_at(s);
    EXPECT_LE(v, limits.v_max + 1e-9);
    // Braking at a_min from v_env(s): below omega_max / |kappa| everywhere ahead, to rest by the end.
    for (double x = s; x <= line.length(); x += 0.005) {
      const double v2 = v * v + 2.0 * limits.a_min * (x - s);
      if (v2 <= 0.0) break;
      EXPECT_LE(std::sqrt(v2) * std::abs(road.kappa(line.point_at(x).x())), limits.omega_max * 1.001)
          << "from s = " << s << " at " << x;
      EXPECT_LE(std::sqrt(v2) * std::abs(line.curvature_at(x)), limits.omega_max + 1e-9);
    }
    EXPECT_LE(s + v * v / (-2.0 * limits.a_min), line.length() + 1e-9);
  }
}

TEST(SpeedEnvelope, AdmitsExactlyThePiecesBelowIt) {
  const ReferenceLine line = SineRoad{}.line();
  const SpeedLimits limits;
  const SpeedEnvelope envelope(line, limits);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int admitted = 0, rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    const SpeedPiece p{0.0, 9.0 * unit(rng), 2.5 * unit(rng), -1.0 + 2.0 * unit(rng), 2.0 * unit(rng)};
    if (p.v1() < 0.0 || p.s1() > line.length()) continue;
    bool below = true;  // brute force: every 1 mm of s
    for (double s = p.s0; s <= p.s1(); s += 1e-3) {
      const double v = std::sqrt(std::max(0.0, p.v0 * p.v0 + 2.0 * p.a * (s - p.s0)));
      if (v > envelope.speed_at(s) + 1e-6) below = false;
    }
    if (envelope.admits(p)) {
      ++admitted;
      EXPECT_TRUE(below) << "s0 " << p.s0 << " v0 " << p.v0 << " a " << p.a;
    } else {
      ++rejected;
    }
  }
  EXPECT_GT(admitted, 50);
  EXPECT_GT(rejected, 50);
}

TEST(BrakingProfile, BrakingFromBelowTheEnvelopeKeepsTheLimits) {
  const SineRoad road;
  const ReferenceLine line = road.line();
  SpeedLimits limits;
  StSpaceConfig config;
  config.s_end = line.length();
  const StObstacleSpace space(line, Footprint::disk(0.4), {}, {}, config);
  const SpeedEnvelope envelope(line, limits);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const double s = 0.9 * line.length() * unit(rng);
    const SpeedState start{0.0, s, envelope.speed_at(s) * unit(rng), 0.0};
    const SpeedProfile braking = braking_profile(start, space.t_end(), limits, space);
    for (double t = 0.0; t <= braking.t_end(); t += 1e-3) {
      const double x = braking.s_at(t), v = braking.v_at(t);
      EXPECT_LE(v, envelope.speed_at(x) + 1e-9);
      EXPECT_LE(v * std::abs(road.kappa(line.point_at(x).x())), limits.omega_max * 1.001);
      EXPECT_GE(braking.a_at(t), limits.a_min - 1e-9);
    }
  }
}

TEST(SpeedEnvelope, FastestMotionIsCutAtTheHorizonAndContinuous) {
  const ReferenceLine line = SineRoad{}.line();
  const SpeedEnvelope envelope(line, SpeedLimits{});
  const auto pieces = envelope.fastest_motion({1.0, 0.5, 0.3, 0.0}, 4.0);
  ASSERT_FALSE(pieces.empty());
  EXPECT_NEAR(pieces.front().t0, 1.0, 1e-12);
  EXPECT_NEAR(pieces.back().t1(), 4.0, 1e-9);
  for (size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_TRUE(envelope.admits(pieces[i]));
    if (i == 0) continue;
    EXPECT_NEAR(pieces[i].t0, pieces[i - 1].t1(), 1e-9);
    EXPECT_NEAR(pieces[i].s0, pieces[i - 1].s1(), 1e-9);
    EXPECT_NEAR(pieces[i].v0, pieces[i - 1].v1(), 1e-9);
  }
  // Above the envelope there is no fastest motion.
  EXPECT_TRUE(envelope.fastest_motion({0.0, 9.9, 3.0, 0.0}).empty());
  EXPECT_THROW(time_optimal_profile(line, SpeedLimits{}, 10.0), std::invalid_argument);
  EXPECT_THROW(SpeedEnvelope(line, SpeedLimits{}, -1.0), std::invalid_argument);
  EXPECT_THROW(SpeedEnvelope(line, SpeedLimits{}, 0.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
