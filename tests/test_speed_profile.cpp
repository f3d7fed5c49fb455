// Tests of the shared speed-planning pieces: edges between (t, s) states, limit checks,
// the braking fallback, sampling, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/speed_planning/speed_envelope.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"

namespace amrrt {
namespace {

constexpr double kExact = 1e-9;

ReferenceLine straight_road(double length) { return ReferenceLine({Vec2(0.0, 0.0), Vec2(length, 0.0)}); }

// A circular arc of `radius` and `length`, sampled every 0.05 m (curvature ~ 1 / radius away
// from the ends, where the curvature window is clipped).
ReferenceLine arc_road(double radius, double length) {
  return ReferenceLine::from_curve(
      [radius](double s) {
        return Vec2(radius * std::sin(s / radius), radius * (1.0 - std::cos(s / radius)));
      },
      0.0, length, static_cast<int>(length / 0.05) + 1);
}

StObstacleSpace empty_space(const ReferenceLine& path, double horizon) {
  StSpaceConfig config;
  config.horizon = horizon;
  config.s_end = path.length();
  return StObstacleSpace(path, Footprint::disk(0.4), {}, {}, config);
}

TEST(ConnectSpeedStates, ClosedFormConstantAcceleration) {
  const ReferenceLine road = straight_road(100.0);
  // From v = 1 m/s, reaching s = 4 m at t = 2 s needs a = 2 (4 - 1 * 2) / 2^2 = 1 m/s^2.
  const auto edge = connect_speed_states({0.0, 0.0, 1.0, 0.0}, 2.0, 4.0, SpeedEnvelope(road, SpeedLimits{}));
  ASSERT_TRUE(edge.has_value());
  ASSERT_EQ(edge->pieces.size(), 1u);
  EXPECT_NEAR(edge->pieces[0].a, 1.0, kExact);
  EXPECT_NEAR(edge->pieces[0].t1(), 2.0, kExact);
  EXPECT_NEAR(edge->pieces[0].s1(), 4.0, kExact);
  EXPECT_NEAR(edge->end_v(), 3.0, kExact);
}

TEST(ConnectSpeedStates, BrakesToRestInsteadOfReversing) {
  const ReferenceLine road = straight_road(100.0);
  // Constant acceleration to (4 s, 2.5 m) from 2 m/s would reverse; braking over 2 * 2.5 / 2 =
  // 2.5 s at -0.8 m/s^2 stops exactly at 2.5 m, then it waits 1.5 s.
  const auto edge = connect_speed_states({0.0, 0.0, 2.0, 0.0}, 4.0, 2.5, SpeedEnvelope(road, SpeedLimits{}));
  ASSERT_TRUE(edge.has_value());
  ASSERT_EQ(edge->pieces.size(), 2u);
  EXPECT_NEAR(edge->pieces[0].a, -0.8, kExact);
  EXPECT_NEAR(edge->pieces[0].duration, 2.5, kExact);
  EXPECT_NEAR(edge->pieces[0].s1(), 2.5, kExact);
  EXPECT_NEAR(edge->pieces[0].v1(), 0.0, kExact);
  EXPECT_NEAR(edge->pieces[1].t0, 2.5, kExact);
  EXPECT_NEAR(edge->pieces[1].t1(), 4.0, kExact);
  EXPECT_NEAR(edge->pieces[1].s1(), 2.5, kExact);
  EXPECT_DOUBLE_EQ(edge->end_v(), 0.0);
  EXPECT_DOUBLE_EQ(edge->end_a(), 0.0);
}

TEST(ConnectSpeedStates, NulloptWhenInfeasible) {
  const ReferenceLine road = straight_road(100.0);
  SpeedLimits strong;
  strong.a_max = 10.0;  // so only the speed limit can fail below
  strong.a_min = -10.0;
  // v_max: from 3 m/s, 3.9 m in 1 s needs a = 1.8 and ends at 4.8 m/s > 4 m/s.
  EXPECT_FALSE(connect_speed_states({0.0, 0.0, 3.0, 0.0}, 1.0, 3.9, SpeedEnvelope(road, strong)).has_value());
  // Even at v_max from t = 0 the robot covers only 4 m/s * 2 s = 8 m.
  EXPECT_FALSE(connect_speed_states({0.0, 0.0, 4.0, 0.0}, 2.0, 8.5, SpeedEnvelope(road, strong)).has_value());
  // a_max (default 1): from rest, 4.5 m in 2 s needs 2.25 m/s^2.
  EXPECT_FALSE(
      connect_speed_states({0.0, 0.0, 0.0, 0.0}, 2.0, 4.5, SpeedEnvelope(road, SpeedLimits{})).has_value());
  // a_min (default -1): stopping at 1 m from 2 m/s needs -2 m/s^2.
  EXPECT_FALSE(
      connect_speed_states({0.0, 0.0, 2.0, 0.0}, 4.0, 1.0, SpeedEnvelope(road, SpeedLimits{})).has_value());
  // Backwards in s or not forward in time.
  EXPECT_FALSE(
      connect_speed_states({0.0, 5.0, 1.0, 0.0}, 1.0, 4.0, SpeedEnvelope(road, SpeedLimits{})).has_value());
  EXPECT_FALSE(
      connect_speed_states({1.0, 0.0, 1.0, 0.0}, 1.0, 1.0, SpeedEnvelope(road, SpeedLimits{})).has_value());
  // The path's end: ending at s = 3 with 3 m/s needs 4.5 m more to stop at -1 m/s^2.
  EXPECT_FALSE(
      connect_speed_states({0.0, 0.0, 3.0, 0.0}, 1.0, 3.0, SpeedEnvelope(straight_road(7.4), SpeedLimits{}))
          .has_value());
  EXPECT_TRUE(
      connect_speed_states({0.0, 0.0, 3.0, 0.0}, 1.0, 3.0, SpeedEnvelope(straight_road(7.6), SpeedLimits{}))
          .has_value());
}

TEST(ConnectSpeedStates, RandomTargetsLandExactlyAndKeepLimits) {
  const ReferenceLine road = arc_road(8.0, 40.0);
  SpeedLimits limits;
  const SpeedEnvelope envelope(road, limits);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int feasible = 0;
  for (int i = 0; i < 400; ++i) {
    const SpeedState from{0.0, 5.0 * unit(rng), 4.0 * unit(rng), 0.0};
    const double t_to = 0.2 + 2.0 * unit(rng);
    const double s_to = from.s + 8.0 * unit(rng);
    const auto edge = connect_speed_states(from, t_to, s_to, envelope);
    if (!edge) continue;
    ++feasible;
    ASSERT_FALSE(edge->pieces.empty());
    EXPECT_NEAR(edge->pieces.front().t0, from.t, kExact);
    EXPECT_NEAR(edge->pieces.front().s0, from.s, kExact);
    EXPECT_NEAR(edge->pieces.front().v0, from.v, kExact);
    EXPECT_NEAR(edge->pieces.back().t1(), t_to, kExact);
    EXPECT_NEAR(edge->pieces.back().s1(), s_to, 1e-8);
    for (size_t k = 0; k < edge->pieces.size(); ++k) {
      const SpeedPiece& p = edge->pieces[k];
      EXPECT_TRUE(envelope.admits(p));
      if (k > 0) {  // contiguous in t, s and v
        EXPECT_NEAR(p.t0, edge->pieces[k - 1].t1(), kExact);
        EXPECT_NEAR(p.s0, edge->pieces[k - 1].s1(), 1e-8);
        EXPECT_NEAR(p.v0, edge->pieces[k - 1].v1(), 1e-8);
      }
      // Brute-force yaw-rate and speed check on 1 ms samples.
      for (double t = p.t0; t <= p.t1(); t += 1e-3) {
        const double v = p.v_at(t);
        EXPECT_GE(v, -1e-9);
        EXPECT_LE(v, limits.v_max + 1e-9);
        EXPECT_LE(v * std::abs(road.curvature_at(p.s_at(t))), limits.omega_max + 1e-6);
      }
    }
    const double v_end = edge->end_v();
    EXPECT_LE(s_to + v_end * v_end / (-2.0 * limits.a_min), road.length() + 1e-9);
  }
  EXPECT_GT(feasible, 20);  // the sweep must exercise accepted edges
}

TEST(EnvelopeAdmits, RejectsEachViolatedLimit) {
  const SpeedEnvelope envelope(straight_road(100.0), SpeedLimits{});
  EXPECT_TRUE(envelope.admits({0.0, 0.0, 2.0, 0.5, 2.0}));    // ends at 3 m/s
  EXPECT_FALSE(envelope.admits({0.0, 0.0, 3.9, 0.5, 1.0}));   // ends at 4.4 > v_max
  EXPECT_FALSE(envelope.admits({0.0, 0.0, 1.0, 1.5, 0.5}));   // a > a_max
  EXPECT_FALSE(envelope.admits({0.0, 0.0, 3.0, -1.5, 0.5}));  // a < a_min
  EXPECT_FALSE(envelope.admits({0.0, 0.0, 1.0, -1.0, 2.0}));  // reverses to -1 m/s
  EXPECT_FALSE(envelope.admits({0.0, 0.0, 1.0, 0.0, -0.1}));  // negative duration
  EXPECT_TRUE(envelope.admits({0.0, 0.0, 4.0, -1.0, 4.0}));   // v_max to rest at a_min
}

TEST(EnvelopeAdmits, YawRateOnCurvedRoad) {
  // Radius 5 m: kappa = 0.2 1/m; omega_max = 0.5 rad/s allows 2.5 m/s on the arc.
  const ReferenceLine road = arc_road(5.0, 15.0);
  ASSERT_NEAR(road.curvature_at(7.5), 0.2, 0.01);
  SpeedLimits limits;
  limits.omega_max = 0.5;
  const SpeedEnvelope envelope(road, limits);
  EXPECT_TRUE(envelope.admits({0.0, 3.0, 2.0, 0.0, 2.0}));   // 0.4 rad/s
  EXPECT_FALSE(envelope.admits({0.0, 3.0, 3.0, 0.0, 2.0}));  // 0.6 rad/s
  // Starts at 2 m/s (fine) but accelerates to 3 m/s on the arc.
  EXPECT_FALSE(envelope.admits({0.0, 3.0, 2.0, 0.5, 2.0}));
  // The same 3 m/s piece is fine on a straight road.
  EXPECT_TRUE(SpeedEnvelope(straight_road(100.0), limits).admits({0.0, 3.0, 3.0, 0.0, 2.0}));
}

TEST(BrakingProfile, BrakesAtAMinToRestAndStays) {
  const ReferenceLine road = straight_road(100.0);
  const StObstacleSpace space = empty_space(road, 5.0);
  const SpeedLimits limits;  // a_min = -1
  const SpeedProfile profile = braking_profile({0.0, 0.0, 3.0, 0.0}, 5.0, limits, space);
  EXPECT_EQ(profile.status, SpeedStatus::NoSafeProfile);
  EXPECT_TRUE(std::isnan(profile.first_conflict_time));
  EXPECT_NEAR(profile.t_begin(), 0.0, kExact);
  EXPECT_NEAR(profile.t_end(), 5.0, kExact);
  // 3 m/s at -1 m/s^2: rest at t = 3 s, s = 4.5 m.
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    const double expected_v = t < 3.0 ? 3.0 - t : 0.0;
    const double expected_s = t < 3.0 ? 3.0 * t - 0.5 * t * t : 4.5;
    EXPECT_NEAR(profile.v_at(t), expected_v, 1e-9) << "t = " << t;
    EXPECT_NEAR(profile.s_at(t), expected_s, 1e-9) << "t = " << t;
    EXPECT_NEAR(profile.a_at(t), t < 3.0 - 1e-9 ? -1.0 : 0.0, 1e-12) << "t = " << t;
  }
  ASSERT_EQ(profile.samples.size(), 51u);
  EXPECT_NEAR(profile.samples.back().s, 4.5, 1e-9);
  EXPECT_NEAR(profile.samples.back().v, 0.0, 1e-9);
}

TEST(BrakingProfile, AlreadyAtRestStaysPut) {
  const ReferenceLine road = straight_road(100.0);
  const StObstacleSpace space = empty_space(road, 5.0);
  const SpeedProfile profile = braking_profile({0.0, 2.0, 0.0, 0.0}, 5.0, SpeedLimits{}, space);
  for (int i = 0; i <= 500; ++i) {
    EXPECT_NEAR(profile.s_at(0.01 * i), 2.0, 1e-12);
    EXPECT_NEAR(profile.v_at(0.01 * i), 0.0, 1e-12);
  }
}

// Issue 15: a car parked on the robot (a dynamic obstacle at rest overlapping the start). Every
// profile conflicts at t = 0. At rest the braking profile stays put; moving at 2.5 m/s it brakes at
// a_min, the shortest stop within the limits (2.5^2 / 2 = 3.125 m at -1 m/s^2): no weaker braking,
// no speed above the start's, the limits kept throughout (checked every 0.01 s).
TEST(BrakingProfile, ObstacleParkedOnTheRobot) {
  const ReferenceLine road = straight_road(28.0);
  StSpaceConfig config;
  config.horizon = 5.0;
  config.s_end = road.length();
  DynamicObstacle parked;
  parked.footprint = Footprint::disk(0.5);
  parked.trajectory.start = Pose2{0.5, 0.0, 0.0};
  parked.trajectory.velocity = Vec2(0.0, 0.0);
  const StObstacleSpace space(road, Footprint::disk(0.5), {}, {parked}, config);
  ASSERT_FALSE(space.is_free(0.0, 0.0));
  const SpeedLimits limits;  // a_min = -1, v_max = 4
  const SpeedProfile at_rest = braking_profile({0.0, 0.0, 0.0, 0.0}, space.t_end(), limits, space);
  EXPECT_EQ(at_rest.status, SpeedStatus::NoSafeProfile);
  for (int i = 0; i <= 500; ++i) {
    EXPECT_EQ(at_rest.s_at(0.01 * i), 0.0);
    EXPECT_EQ(at_rest.v_at(0.01 * i), 0.0);
  }
  const SpeedProfile moving = braking_profile({0.0, 0.0, 2.5, 0.0}, space.t_end(), limits, space);
  EXPECT_EQ(moving.status, SpeedStatus::NoSafeProfile);
  EXPECT_NEAR(moving.first_conflict_time, 0.0, 1e-12);
  double previous_s = 0.0;
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    EXPECT_GE(moving.a_at(t), limits.a_min - 1e-12) << "t = " << t;
    EXPECT_GE(moving.v_at(t), -1e-12) << "t = " << t;
    EXPECT_LE(moving.v_at(t), 2.5 + 1e-12) << "t = " << t;
    EXPECT_GE(moving.s_at(t), previous_s - 1e-12) << "t = " << t;  // never reverses
    previous_s = moving.s_at(t);
  }
  EXPECT_NEAR(moving.s_at(space.t_end()), 3.125, 1e-9);
  EXPECT_NEAR(moving.v_at(space.t_end()), 0.0, 1e-12);
}

TEST(SamplePieces, EveryStepWithConsistentDerivatives) {
  const ReferenceLine road = arc_road(20.0, 30.0);
  const SpeedPiece first{0.0, 1.0, 1.0, 1.0, 2.0};
  const SpeedPiece second{2.0, first.s1(), first.v1(), -0.5, 3.05};  // ends off the 0.1 s grid
  const std::vector<SpeedSample> samples = sample_pieces({first, second}, road, 0.1);
  ASSERT_EQ(samples.size(), 52u);  // 0, 0.1, ..., 5.0 and the end 5.05
  const double dt = 0.1;
  for (size_t i = 0; i + 1 < samples.size(); ++i) {
    EXPECT_NEAR(samples[i].t, dt * static_cast<double>(i), 1e-9);
    const SpeedSample& a = samples[i];
    const SpeedSample& b = samples[i + 1];
    const double h = b.t - a.t;
    ASSERT_GT(h, 0.0);
    // Constant acceleration between samples (joints on samples): exact trapezoid / slope.
    EXPECT_NEAR((b.s - a.s) / h, 0.5 * (a.v + b.v), 1e-9) << "i = " << i;
    EXPECT_NEAR((b.v - a.v) / h, a.a, 1e-9) << "i = " << i;
  }
  EXPECT_NEAR(samples.back().t, 5.05, 1e-12);
  EXPECT_NEAR(samples.back().s, second.s1(), 1e-12);
  EXPECT_NEAR(samples.back().v, second.v1(), 1e-12);
  for (const SpeedSample& sample : samples) {
    const Pose2 expected = road.pose_at(sample.s);
    EXPECT_NEAR(sample.pose.x, expected.x, 1e-12);
    EXPECT_NEAR(sample.pose.y, expected.y, 1e-12);
    EXPECT_NEAR(sample.pose.heading, expected.heading, 1e-12);
  }
  EXPECT_TRUE(sample_pieces({}, road).empty());
}

TEST(Validate, AcceptsDefaultsAndRejectsEachBadField) {
  EXPECT_NO_THROW(validate(SpeedLimits{}, SpeedCostWeights{}));
  auto expect_rejects = [](const SpeedLimits& limits, const SpeedCostWeights& weights,
                           const std::string& field) {
    try {
      validate(limits, weights);
      ADD_FAILURE() << "expected std::invalid_argument naming " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SpeedLimits l;
  l.v_max = 0.0;
  expect_rejects(l, {}, "v_max");
  l = {};
  l.v_max = std::nan("");
  expect_rejects(l, {}, "v_max");
  l = {};
  l.a_min = 0.5;
  expect_rejects(l, {}, "a_min");
  l = {};
  l.a_max = -1.0;
  expect_rejects(l, {}, "a_max");
  l = {};
  l.omega_max = 0.0;
  expect_rejects(l, {}, "omega_max");
  SpeedCostWeights w;
  w.expected_speed = 5.0;  // above v_max = 4
  expect_rejects({}, w, "expected_speed");
  w = {};
  w.jerk = -0.1;
  expect_rejects({}, w, "weights");
  w = {};
  w.comfort_gap = 0.0;
  expect_rejects({}, w, "comfort_gap");
}

TEST(SpeedStatus, ToString) {
  EXPECT_EQ(to_string(SpeedStatus::Ok), "Ok");
  EXPECT_EQ(to_string(SpeedStatus::NoSafeProfile), "NoSafeProfile");
}

}  // namespace
}  // namespace amrrt
