#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>

#include "amrrt/speed_planning/speed_scenarios.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"
#include "speed_test_support.hpp"

namespace amrrt {
namespace {

StSpaceConfig config_for(double s_end, double danger = 0.5) {
  StSpaceConfig c;
  c.s_end = s_end;
  c.danger_distance = danger;
  return c;
}

TEST(StObstacleSpace, StaticDiskOnAStraightRoadClosedForm) {
  // Disk robot r = 0.5 and disk obstacle r = 1 at x = 10 on the road: distance < 0.5 exactly
  // for |s - 10| < 2. The occupied set contains that and exceeds it by at most s_step.
  const ReferenceLine road({Vec2(0, 0), Vec2(30, 0)});
  const StObstacleSpace space(road, Footprint::disk(0.5), {{Circle{Vec2(10, 0), 1.0}, "c"}}, {},
                              config_for(25.0));
  for (double t : {0.0, 1.3, 5.0}) {
    for (double s = 0.0; s <= 25.0; s += 0.01) {
      const bool truly_occupied = std::abs(s - 10.0) < 2.0;
      if (truly_occupied) {
        EXPECT_FALSE(space.is_free(s, t)) << s;
      }
      if (std::abs(s - 10.0) > 2.0 + 0.05 + 1e-3 + 1e-9) {
        EXPECT_TRUE(space.is_free(s, t)) << s;
      }
    }
    EXPECT_NEAR(space.s_gap(5.0, t), 3.0, 0.05 + 1e-3 + 1e-9);
    EXPECT_EQ(space.s_gap(10.0, t), 0.0);
    EXPECT_NEAR(space.s_gap(20.0, t), 8.0, 0.05 + 1e-3 + 1e-9);
  }
  EXPECT_NEAR(space.distance(5.0, 0.0), 3.5, 1e-6);
  EXPECT_EQ(space.distance(10.0, 0.0), 0.0);
  // Outside the domain nothing is free.
  EXPECT_FALSE(space.is_free(-0.1, 1.0));
  EXPECT_FALSE(space.is_free(25.1, 1.0));
  EXPECT_FALSE(space.is_free(5.0, 5.1));
  EXPECT_TRUE(space.is_free(5.0, 5.02));  // within half a slice of the last one
}

TEST(StObstacleSpace, ConstantSpeedLeadVehicleClosedForm) {
  // A 4 x 2 box starting with its centre at x = 8, driving at 2 m/s along the road, a disk
  // robot r = 0.5: occupied for |s - (8 + 2 t)| < 2 + 0.5 + d. Conservatism: the nearest
  // sample is up to half a slice and half an s-step away, and its threshold is inflated by
  // the obstacle's displacement over half a slice (0.05 m) and half an s-step: 2 x 0.075 m.
  const ReferenceLine road({Vec2(0, 0), Vec2(40, 0)});
  DynamicObstacle lead;
  lead.footprint = Footprint::rectangle(4.0, 2.0);
  lead.trajectory.start = {8.0, 0.0, 0.0};
  lead.trajectory.velocity = Vec2(2.0, 0.0);
  const double d = 0.5;
  const StObstacleSpace space(road, Footprint::disk(0.5), {}, {lead}, config_for(30.0, d));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> us(0.0, 30.0), ut(0.0, 5.0);
  for (int i = 0; i < 20000; ++i) {
    const double s = us(rng), t = ut(rng);
    const double gap = std::abs(s - (8.0 + 2.0 * t)) - 2.5;
    if (gap < d) {
      EXPECT_FALSE(space.is_free(s, t)) << s << " " << t;
    }
    if (gap >= d + 2.0 * (0.05 + 0.025) + 1e-3 + 1e-9) {
      EXPECT_TRUE(space.is_free(s, t)) << s << " " << t;
    }
  }
}

// The brief's cross-check: random (s, t) on random scenarios, against direct distance queries
// (distance(), no precomputed data) and against exact 2-D geometry computed by the test.
TEST(StObstacleSpace, AgreesWithDirectQueriesOnRandomScenarios) {
  std::mt19937_64 rng(11);
  int occupied_seen = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const SpeedScenario sc = random_speed_scenario(seed);
    const SpeedLimits limits;
    const StObstacleSpace space = make_st_obstacle_space(sc, limits);
    const double d = space.config().danger_distance;
    std::uniform_real_distribution<double> us(0.0, space.s_end()), ut(0.0, space.t_end());
    // Any point of the footprint moves at most this far within half a slice / half an s-step.
    double obstacle_speed = 0.0;
    for (const auto& o : sc.dynamic_obstacles) {
      const double r = o.footprint.bounding_radius();
      for (double t = 0.0; t < 6.0; t += 0.01) {
        const Pose2 a = o.trajectory.pose_at(t), b = o.trajectory.pose_at(t + 0.01);
        obstacle_speed = std::max(
            obstacle_speed,
            ((b.position() - a.position()).norm() + r * std::abs(wrap_angle(b.heading - a.heading))) / 0.01);
      }
    }
    const double slack =
        1e-3 + obstacle_speed * 0.5 * space.config().time_step +
        0.5 * space.config().s_step * (1.0 + sc.robot.bounding_radius() * sc.path.max_abs_curvature()) + 1e-6;
    for (int i = 0; i < 400; ++i) {
      const double s = us(rng), t = ut(rng);
      const double direct = space.distance(s, t);
      const double exact = speed_test::exact_distance(sc, s, t);
      ASSERT_NEAR(std::min(direct, 1e3), std::min(exact, 1e3), 1e-4)
          << "seed " << seed << " s=" << s << " t=" << t;
      if (space.is_free(s, t)) {
        EXPECT_GE(exact, d) << "reported free within d_danger: seed " << seed << " s=" << s << " t=" << t;
      } else {
        ++occupied_seen;
        // Not more conservative than the documented inflation (two slack terms: the nearest
        // sample can be half a step away in both s and t).
        EXPECT_LT(exact, d + 2.0 * slack) << "seed " << seed << " s=" << s << " t=" << t;
      }
    }
  }
  EXPECT_GT(occupied_seen, 100);  // the campaign did exercise occupied points
}

// With `reach` only what the robot can reach is swept: every motion within the limits from the start
// (random constant-acceleration chains), and the stop at the last slice, reads the same as in the
// fully swept space; outside its window a slice knows nothing.
TEST(StObstacleSpace, ReachSweepsLessAndAnswersTheSameForReachableMotions) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t full_queries = 0, reach_queries = 0;
  int occupied_seen = 0, outside_seen = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const SpeedScenario sc = random_speed_scenario(seed);
    const SpeedLimits limits;
    const StObstacleSpace full = make_st_obstacle_space(sc, limits);
    StSpaceConfig config = full.config();
    const double margin = 0.3;
    config.reach = StSpaceConfig::Reach{sc.start.v, limits.v_max, limits.a_min, limits.a_max, margin};
    const StObstacleSpace reach(sc.path, sc.robot, sc.obstacles, sc.dynamic_obstacles, config);
    full_queries += full.precompute_queries();
    reach_queries += reach.precompute_queries();
    ASSERT_EQ(reach.slice_count(), full.slice_count());
    for (int m = 0; m < 30; ++m) {
      double t = sc.start.t, s = sc.start.s, v = sc.start.v;
      while (t < full.t_end()) {
        const double a = limits.a_min + (limits.a_max - limits.a_min) * unit(rng);
        double tau = std::min(0.2 + unit(rng), full.t_end() - t);
        if (a < 0.0) tau = std::min(tau, v / -a);
        if (a > 0.0) tau = std::min(tau, (limits.v_max - v) / a);
        const double hold = tau < 1e-6 ? std::min(0.5, full.t_end() - t) : 0.0;  // at a limit: hold the speed
        const double aa = tau < 1e-6 ? 0.0 : a;
        tau = std::max(tau, hold);
        if (s + v * tau + 0.5 * aa * tau * tau > full.s_end()) break;
        const bool f = full.is_constant_acceleration_free(t, s, v, aa, tau);
        ASSERT_EQ(reach.is_constant_acceleration_free(t, s, v, aa, tau), f) << "seed " << seed << " t " << t;
        occupied_seen += !f;
        const double tm = t + 0.5 * tau, sm = s + v * 0.5 * tau + 0.125 * aa * tau * tau;
        // The proximity cost reads gaps up to the margin: those are the same.
        if (full.s_gap(sm, tm) < margin) {
          EXPECT_DOUBLE_EQ(reach.s_gap(sm, tm), full.s_gap(sm, tm));
        }
        s += v * tau + 0.5 * aa * tau * tau;
        v = std::max(0.0, v + aa * tau);
        t += tau;
      }
      if (t >= full.t_end() - 1e-9) {
        const double stop = std::min(full.s_end(), s + v * v / (-2.0 * limits.a_min));
        EXPECT_EQ(reach.is_segment_free(s, full.t_end(), stop, full.t_end()),
                  full.is_segment_free(s, full.t_end(), stop, full.t_end()));
      }
    }
    // Beyond full acceleration (plus the margin) at the first slices nothing is known.
    const double beyond = sc.start.s + sc.start.v * 0.05 + limits.a_max * 0.01 + margin + 0.2;
    if (beyond < full.s_end()) {
      EXPECT_FALSE(reach.is_free(beyond, sc.start.t));
      ++outside_seen;
    }
  }
  EXPECT_GT(occupied_seen, 20);  // the motions did meet obstacles
  EXPECT_GT(outside_seen, 20);
  EXPECT_LT(reach_queries, full_queries);
}

TEST(StObstacleSpace, MotionChecksMatchDenseSampling) {
  std::mt19937_64 rng(5);
  int blocked = 0;
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    const SpeedScenario sc = random_speed_scenario(seed);
    const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 100; ++i) {
      const double t0 = 4.0 * u(rng), duration = 1.0 * u(rng), v0 = 4.0 * u(rng);
      const double a = std::max(-v0 / std::max(duration, 1e-9), -1.0 + 2.0 * u(rng));
      const double s0 = 12.0 * u(rng);
      const bool free = space.is_constant_acceleration_free(t0, s0, v0, a, duration);
      bool sampled_free = true;
      for (int k = 0; k <= 200; ++k) {
        const double t = t0 + duration * k / 200.0;
        sampled_free = sampled_free && space.is_free(s0 + v0 * (t - t0) + 0.5 * a * (t - t0) * (t - t0), t);
      }
      if (free) {
        EXPECT_TRUE(sampled_free) << "seed " << seed << " i " << i;
      }
      if (!sampled_free) ++blocked;
      // Straight s-t segments.
      const double s1 = s0 + 4.0 * u(rng), t1 = t0 + duration;
      const bool seg_free = space.is_segment_free(s0, t0, s1, t1);
      bool seg_sampled = true;
      for (int k = 0; k <= 200; ++k)
        seg_sampled = seg_sampled && space.is_free(s0 + (s1 - s0) * k / 200.0, t0 + duration * k / 200.0);
      if (seg_free) {
        EXPECT_TRUE(seg_sampled);
      }
    }
  }
  EXPECT_GT(blocked, 50);
}

TEST(StObstacleSpace, PolygonAndRectangleRobotOnACurve) {
  // Non-convex static polygon (an L) next to a curved road, rectangular robot with offset.
  const ReferenceLine road = ReferenceLine::from_curve(
      [](double u) { return Vec2(10.0 * std::sin(u), 10.0 * (1.0 - std::cos(u))); }, 0.0, 1.5, 301);
  const Polygon ell{{Vec2(6, 0), Vec2(9, 0), Vec2(9, 1), Vec2(7, 1), Vec2(7, 3), Vec2(6, 3)}};
  SpeedScenario sc{"poly", road, Footprint::rectangle(1.2, 0.7, Vec2(0.3, 0.0)), {{ell, "L"}}, {}, {}};
  const StObstacleSpace space(road, sc.robot, sc.obstacles, {}, config_for(15.0, 0.3));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> us(0.0, 15.0);
  int occupied = 0;
  for (int i = 0; i < 3000; ++i) {
    const double s = us(rng);
    const double exact = speed_test::exact_distance(sc, s, 1.0);
    EXPECT_NEAR(std::min(space.distance(s, 1.0), 1e3), std::min(exact, 1e3), 1e-4);
    if (space.is_free(s, 1.0)) {
      EXPECT_GE(exact, 0.3);
    } else {
      ++occupied;
    }
  }
  EXPECT_GT(occupied, 0);
}

// A path shared by several spaces (the speed stage's horizons) gives each the intervals a space on its
// own copy of the path has; a null path is refused.
TEST(StObstacleSpace, ASharedPathGivesTheSameSpace) {
  const auto road =
      std::make_shared<const ReferenceLine>(std::vector<Vec2>{Vec2(0, 0), Vec2(20, 0), Vec2(30, 8)});
  DynamicObstacle lead;
  lead.footprint = Footprint::rectangle(4.4, 1.8, Vec2(-0.2, 0.0));
  lead.trajectory.start = {9.0, 0.3, 0.0};
  lead.trajectory.velocity = Vec2(1.5, 0.0);
  const Footprint car = Footprint::rectangle(4.4, 1.8, Vec2(-0.2, 0.0));
  for (const double t_begin : {0.0, 2.5}) {
    StSpaceConfig c = config_for(28.0, 1.0);
    c.t_begin = t_begin;
    c.s_begin = 1.0 + t_begin;
    const StObstacleSpace shared(road, car, {}, {lead}, c), own(*road, car, {}, {lead}, c);
    EXPECT_EQ(&shared.path(), road.get());
    ASSERT_EQ(shared.slice_count(), own.slice_count());
    bool any = false;
    for (int k = 0; k < own.slice_count(); ++k) {
      const auto& a = shared.obstacle_intervals(k);
      const auto& b = own.obstacle_intervals(k);
      ASSERT_EQ(a.size(), b.size()) << k;
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].s_lo, b[i].s_lo);
        EXPECT_EQ(a[i].s_hi, b[i].s_hi);
      }
      any = any || !a.empty();
    }
    EXPECT_TRUE(any);
  }
  EXPECT_THROW(StObstacleSpace(std::shared_ptr<const ReferenceLine>(), car, {}, {lead}, config_for(20.0)),
               std::invalid_argument);
}

TEST(StObstacleSpace, TimesFarOutsideTheHorizonAreNotFree) {
  // An empty road: everything within the horizon is free, nothing past it is known. Times of 1e300 s or
  // NaN overflowed the slice index (INT_MIN on x86: the segment's slice loop never ran, answering free).
  const ReferenceLine road({Vec2(0, 0), Vec2(30, 0)});
  const StObstacleSpace space(road, Footprint::disk(0.5), {}, {}, config_for(25.0));
  EXPECT_TRUE(space.is_free(5.0, 1.0));
  EXPECT_TRUE(space.is_segment_free(1.0, 0.0, 2.0, 4.0));
  EXPECT_TRUE(space.is_constant_acceleration_free(0.0, 1.0, 1.0, 0.0, 2.0));
  for (const double t : {1e300, -1e300, 1e12, std::nan("")}) {
    SCOPED_TRACE(t);
    EXPECT_FALSE(space.is_free(5.0, t));
    EXPECT_EQ(space.s_gap(5.0, t), std::numeric_limits<double>::infinity());
  }
  EXPECT_FALSE(space.is_segment_free(1.0, 0.0, 2.0, 1e300));
  EXPECT_FALSE(space.is_segment_free(1.0, -1e300, 2.0, 1.0));
  EXPECT_FALSE(space.is_constant_acceleration_free(0.0, 1.0, 0.0, 0.0, 1e300));
  EXPECT_FALSE(space.is_constant_acceleration_free(-1e300, 1.0, 0.0, 0.0, 1.0));
}

TEST(StObstacleSpace, BadConfigThrows) {
  const ReferenceLine road({Vec2(0, 0), Vec2(30, 0)});
  StSpaceConfig c = config_for(20.0);
  c.time_step = 0.0;
  EXPECT_THROW(StObstacleSpace(road, Footprint::disk(0.5), {}, {}, c), std::invalid_argument);
  c = config_for(20.0);
  c.s_end = -1.0;
  EXPECT_THROW(StObstacleSpace(road, Footprint::disk(0.5), {}, {}, c), std::invalid_argument);
  c = config_for(20.0);
  c.danger_distance = -0.1;
  EXPECT_THROW(StObstacleSpace(road, Footprint::disk(0.5), {}, {}, c), std::invalid_argument);
  EXPECT_THROW(StObstacleSpace(road, Footprint::disk(0.0), {}, {}, config_for(20.0)), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
