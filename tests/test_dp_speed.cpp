#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "amrrt/speed_planning/dp_speed.hpp"
#include "amrrt/speed_planning/speed_envelope.hpp"
#include "speed_test_support.hpp"

namespace amrrt {
namespace {

using speed_test::check_profile;

void expect_safe(const SpeedProfile& profile, const SpeedScenario& sc, const StObstacleSpace& space) {
  ASSERT_EQ(profile.status, SpeedStatus::Ok) << sc.name;
  const auto check = check_profile(profile, sc, SpeedLimits{}, space.t_end());
  EXPECT_EQ(check.limit_violations, 0) << sc.name << ": " << check.first_problem;
  EXPECT_GE(check.min_distance, space.config().danger_distance) << sc.name;
}

TEST(DpSpeed, FreeRoadApproachesTheExpectedSpeed) {
  const SpeedScenario sc = speed_test::free_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan_speed_dp(space, sc.start, DpSpeedConfig{});
  expect_safe(result.profile, sc, space);
  EXPECT_NEAR(result.profile.v_at(5.0), 2.5, 0.3);
  EXPECT_GT(result.edges_evaluated, 100);
}

TEST(DpSpeed, FigureFiveScenarios) {
  for (const SpeedScenario& sc :
       {speed_test::follow_scenario(), speed_test::crossing_scenario(), speed_test::static_scenario()}) {
    const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
    expect_safe(plan_speed_dp(space, sc.start, DpSpeedConfig{}).profile, sc, space);
  }
  const SpeedScenario sc = speed_test::static_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan_speed_dp(space, sc.start, DpSpeedConfig{});
  // The block's face is at x = 7.5: the robot (r = 0.4) stays below 6.6, slows down, and
  // ends the horizon able to stop before it.
  for (double t = 0.0; t <= 5.0; t += 0.01) {
    EXPECT_LT(result.profile.s_at(t), 7.5 - 0.4 - 0.5);
  }
  const double v_end = result.profile.v_at(5.0);
  EXPECT_LT(v_end, 1.5);
  EXPECT_LE(result.profile.s_at(5.0) + v_end * v_end / 2.0, 7.5 - 0.4 - 0.5);
}

TEST(DpSpeed, ObstacleClosingFromBehindGivesNoSafeProfile) {
  const SpeedScenario sc = speed_test::from_behind_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan_speed_dp(space, sc.start, DpSpeedConfig{});
  EXPECT_EQ(result.profile.status, SpeedStatus::NoSafeProfile);
  EXPECT_FALSE(std::isnan(result.profile.first_conflict_time));
}

// With two columns every grid point of the first column has a single predecessor, so the DP
// is exact: it must equal brute-force enumeration of all two-edge grid paths.
TEST(DpSpeed, TwoColumnsMatchBruteForce) {
  const SpeedScenario sc = speed_test::follow_scenario();
  StSpaceConfig c;
  c.horizon = 2.0;
  c.s_end = 12.0;
  const StObstacleSpace space(sc.path, sc.robot, sc.obstacles, sc.dynamic_obstacles, c);
  DpSpeedConfig config;
  config.time_step = 1.0;
  config.s_step = 0.1;
  const auto dp = plan_speed_dp(space, sc.start, config);
  ASSERT_EQ(dp.profile.status, SpeedStatus::Ok);
  double best = std::numeric_limits<double>::infinity();
  const SpeedEnvelope envelope(sc.path, config.limits);
  for (int j1 = 0; j1 <= 120; ++j1) {
    auto e1 = connect_speed_states(sc.start, 1.0, 0.1 * j1, envelope);
    if (!e1 || !edge_is_free(*e1, space)) continue;
    double c1 = 0.0, prev = sc.start.a;
    for (const auto& p : e1->pieces) {
      c1 += piece_cost(p, prev, config.cost, space);
      prev = p.a;
    }
    const SpeedState mid{1.0, 0.1 * j1, std::max(0.0, e1->end_v()), e1->end_a()};
    for (int j2 = j1; j2 <= 120; ++j2) {
      auto e2 = connect_speed_states(mid, 2.0, 0.1 * j2, envelope);
      if (!e2 || !edge_is_free(*e2, space)) continue;
      double c2 = c1, prev2 = mid.a;
      for (const auto& p : e2->pieces) {
        c2 += piece_cost(p, prev2, config.cost, space);
        prev2 = p.a;
      }
      if (can_stop_safely({2.0, 0.1 * j2, std::max(0.0, e2->end_v()), e2->end_a()}, config.limits, space)) {
        best = std::min(best, c2);
      }
    }
  }
  EXPECT_NEAR(dp.profile.cost, best, 1e-9);
}

TEST(DpSpeed, RandomizedCampaignIsSafe) {
  int ok = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const SpeedScenario sc = random_speed_scenario(seed);
    const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
    const auto dp = plan_speed_dp(space, sc.start, DpSpeedConfig{});
    if (dp.profile.status != SpeedStatus::Ok) continue;
    ++ok;
    const auto check = check_profile(dp.profile, sc, SpeedLimits{}, space.t_end());
    EXPECT_EQ(check.limit_violations, 0) << "seed " << seed << ": " << check.first_problem;
    EXPECT_GE(check.min_distance, space.config().danger_distance) << "seed " << seed;
  }
  EXPECT_GT(ok, 50);
}

TEST(DpSpeed, BadConfigThrows) {
  const SpeedScenario sc = speed_test::free_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  DpSpeedConfig config;
  config.time_step = 0.0;
  EXPECT_THROW(plan_speed_dp(space, sc.start, config), std::invalid_argument);
  config = DpSpeedConfig{};
  config.s_step = -1.0;
  EXPECT_THROW(plan_speed_dp(space, sc.start, config), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
