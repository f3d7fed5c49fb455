#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "amrrt/speed_planning/dp_speed.hpp"
#include "amrrt/speed_planning/st_rrt.hpp"
#include "speed_test_support.hpp"

namespace amrrt {
namespace {

using speed_test::check_profile;

StRrtResult plan(const SpeedScenario& sc, const StObstacleSpace& space, std::uint64_t seed = 1) {
  StRrtConfig config;
  config.seed = seed;
  return plan_speed_st_rrt(space, sc.start, config);
}

void expect_safe(const SpeedProfile& profile, const SpeedScenario& sc, const StObstacleSpace& space) {
  ASSERT_EQ(profile.status, SpeedStatus::Ok) << sc.name;
  const auto check = check_profile(profile, sc, SpeedLimits{}, space.t_end());
  EXPECT_EQ(check.limit_violations, 0) << sc.name << ": " << check.first_problem;
  EXPECT_GE(check.min_distance, space.config().danger_distance) << sc.name;
  // Samples every 0.1 s from 0 to the horizon, with poses on the path.
  ASSERT_EQ(profile.samples.size(), 51u);
  for (size_t i = 0; i < profile.samples.size(); ++i) {
    const SpeedSample& x = profile.samples[i];
    EXPECT_NEAR(x.t, 0.1 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(x.s, profile.s_at(x.t), 1e-9);
    EXPECT_NEAR((x.pose.position() - sc.path.point_at(x.s)).norm(), 0.0, 1e-9);
  }
}

TEST(StRrt, FreeRoadApproachesTheExpectedSpeed) {
  const SpeedScenario sc = speed_test::free_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan(sc, space);
  expect_safe(result.profile, sc, space);
  // From rest at a_max = 1 the expected 2.5 m/s is reachable after 2.5 s.
  EXPECT_NEAR(result.profile.v_at(5.0), 2.5, 0.2);
  EXPECT_GT(result.profile.s_at(5.0), 8.0);
}

TEST(StRrt, FollowsASlowLeadVehicle) {
  const SpeedScenario sc = speed_test::follow_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan(sc, space);
  expect_safe(result.profile, sc, space);
  // The lead car's rear is at 5 + t; at 2 m/s the robot would reach it within the horizon,
  // so it slows toward the lead's 1 m/s and stays behind (front at s + 0.4, plus d_danger).
  EXPECT_LT(result.profile.v_at(5.0), 1.6);
  for (double t = 0.0; t <= 5.0; t += 0.01) {
    EXPECT_LT(result.profile.s_at(t), 5.0 + t - 0.4 - 0.5);
  }
}

TEST(StRrt, CrossingVehicleIsYieldedToOrPassedSafely) {
  const SpeedScenario sc = speed_test::crossing_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan(sc, space);
  expect_safe(result.profile, sc, space);
  EXPECT_GT(result.tree.nodes.size(), 100u);
}

TEST(StRrt, StopsBeforeAStaticObstacle) {
  const SpeedScenario sc = speed_test::static_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan(sc, space);
  expect_safe(result.profile, sc, space);
  // The block's face is at x = 7.5: the robot (r = 0.4) stays below 6.6, slows down, and
  // ends the horizon able to stop before it.
  for (double t = 0.0; t <= 5.0; t += 0.01) {
    EXPECT_LT(result.profile.s_at(t), 7.5 - 0.4 - 0.5);
  }
  const double v_end = result.profile.v_at(5.0);
  EXPECT_LT(v_end, 1.5);
  EXPECT_LE(result.profile.s_at(5.0) + v_end * v_end / 2.0, 7.5 - 0.4 - 0.5);
}

TEST(StRrt, ObstacleClosingFromBehindGivesNoSafeProfileAndBraking) {
  const SpeedScenario sc = speed_test::from_behind_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto result = plan(sc, space);
  EXPECT_EQ(result.profile.status, SpeedStatus::NoSafeProfile);
  EXPECT_EQ(result.goal_nodes, 0);
  ASSERT_FALSE(result.profile.pieces.empty());
  for (const SpeedPiece& p : result.profile.pieces) {
    EXPECT_LE(p.a, 0.0);
  }
  EXPECT_FALSE(std::isnan(result.profile.first_conflict_time));
  EXPECT_GE(result.profile.first_conflict_time, 0.0);
  EXPECT_LE(result.profile.first_conflict_time, 5.0);
  EXPECT_NEAR(result.profile.t_end(), space.t_end(), 1e-9);

  // With the robot driving at 3 m/s, braking is chosen to delay the conflict.
  SpeedScenario moving = sc;
  moving.start.v = 3.0;
  const StObstacleSpace space2 = make_st_obstacle_space(moving, SpeedLimits{});
  const auto braking = plan(moving, space2);
  EXPECT_EQ(braking.profile.status, SpeedStatus::NoSafeProfile);
  for (const SpeedPiece& p : braking.profile.pieces) {
    EXPECT_LE(p.a, 0.0);
  }
  EXPECT_GE(braking.profile.pieces.front().a, -1.0 - 1e-12);
}

TEST(StRrt, SameSeedSameResult) {
  const SpeedScenario sc = speed_test::crossing_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto a = plan(sc, space, 42), b = plan(sc, space, 42);
  ASSERT_EQ(a.tree.nodes.size(), b.tree.nodes.size());
  ASSERT_EQ(a.profile.pieces.size(), b.profile.pieces.size());
  for (size_t i = 0; i < a.profile.pieces.size(); ++i) {
    EXPECT_EQ(a.profile.pieces[i].t0, b.profile.pieces[i].t0);
    EXPECT_EQ(a.profile.pieces[i].s0, b.profile.pieces[i].s0);
    EXPECT_EQ(a.profile.pieces[i].a, b.profile.pieces[i].a);
  }
  EXPECT_EQ(a.profile.cost, b.profile.cost);
}

TEST(StRrt, YawRateLimitHoldsOnATightCurve) {
  // Radius 2 m: with omega_max = 1 rad/s the robot may not exceed 2 m/s on the arc.
  SpeedScenario sc = speed_test::free_scenario();
  sc.path =
      ReferenceLine::from_curve([](double u) { return Vec2(2.0 * std::sin(u), 2.0 * (1.0 - std::cos(u))); },
                                0.0, 2.0 * M_PI, 1201, 0.3);
  sc.start.v = 1.5;
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  StRrtConfig config;
  config.cost.expected_speed = 4.0;  // pushes against the limit
  const auto result = plan_speed_st_rrt(space, sc.start, config);
  ASSERT_EQ(result.profile.status, SpeedStatus::Ok);
  const auto check = check_profile(result.profile, sc, config.limits, space.t_end());
  EXPECT_EQ(check.limit_violations, 0) << check.first_problem;
  EXPECT_GT(result.profile.v_at(5.0), 1.5);
}

TEST(StRrt, RandomizedCampaignIsSafeAndMatchesTheBaseline) {
  int rrt_ok = 0, dp_ok = 0, both = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const SpeedScenario sc = random_speed_scenario(seed);
    const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
    StRrtConfig config;
    config.seed = seed;
    const auto rrt = plan_speed_st_rrt(space, sc.start, config);
    const auto dp = plan_speed_dp(space, sc.start, DpSpeedConfig{});
    rrt_ok += rrt.profile.status == SpeedStatus::Ok;
    dp_ok += dp.profile.status == SpeedStatus::Ok;
    both += rrt.profile.status == SpeedStatus::Ok && dp.profile.status == SpeedStatus::Ok;
    if (rrt.profile.status != SpeedStatus::Ok) continue;
    const auto check = check_profile(rrt.profile, sc, config.limits, space.t_end());
    EXPECT_EQ(check.limit_violations, 0) << "seed " << seed << ": " << check.first_problem;
    EXPECT_GE(check.min_distance, space.config().danger_distance) << "seed " << seed;
  }
  EXPECT_GT(dp_ok, 50);  // the campaign is not trivially infeasible
  EXPECT_GE(both, static_cast<int>(std::ceil(0.95 * dp_ok))) << "rrt " << rrt_ok << " dp " << dp_ok;
}

TEST(StRrt, ConvergenceRuleEndsSamplingOnAPrefixOfTheFullRun) {
  const SpeedScenario sc = speed_test::crossing_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  StRrtConfig config;
  config.iterations = 400;
  config.stall_iterations = 30;
  const auto ruled = plan_speed_st_rrt(space, sc.start, config);
  ASSERT_EQ(ruled.profile.status, SpeedStatus::Ok);
  EXPECT_GE(ruled.samples, 30);
  EXPECT_LT(ruled.samples, 400);  // a 30-sample stall happens well within 400 on this scene
  // The rule only cuts: the same search without it, stopped after as many samples, is the same.
  config.stall_iterations = 0;
  config.iterations = ruled.samples;
  const auto cut = plan_speed_st_rrt(space, sc.start, config);
  EXPECT_EQ(cut.samples, ruled.samples);
  EXPECT_EQ(cut.tree.nodes.size(), ruled.tree.nodes.size());
  EXPECT_EQ(cut.profile.cost, ruled.profile.cost);
  // Off, every sample is drawn.
  config.iterations = 400;
  EXPECT_EQ(plan_speed_st_rrt(space, sc.start, config).samples, 400);
}

TEST(StRrt, BadConvergenceRuleIsRefusedNamingTheField) {
  const SpeedScenario sc = speed_test::free_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  const auto message = [&](const StRrtConfig& config) {
    try {
      plan_speed_st_rrt(space, sc.start, config);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  StRrtConfig config;
  config.stall_iterations = -1;
  EXPECT_NE(message(config).find("stall_iterations"), std::string::npos) << message(config);
  for (double bad : {-0.1, 1.0, std::nan("")}) {
    config = StRrtConfig{};
    config.stall_tolerance = bad;
    EXPECT_NE(message(config).find("stall_tolerance"), std::string::npos) << bad << ": " << message(config);
  }
}

TEST(StRrt, BadInputThrows) {
  const SpeedScenario sc = speed_test::free_scenario();
  const StObstacleSpace space = make_st_obstacle_space(sc, SpeedLimits{});
  StRrtConfig config;
  SpeedState start = sc.start;
  start.v = 5.0;
  EXPECT_THROW(plan_speed_st_rrt(space, start, config), std::invalid_argument);
  start = sc.start;
  start.t = 1.0;
  EXPECT_THROW(plan_speed_st_rrt(space, start, config), std::invalid_argument);
  config.limits.a_min = 0.5;
  EXPECT_THROW(plan_speed_st_rrt(space, sc.start, config), std::invalid_argument);
  config = StRrtConfig{};
  config.cost.expected_speed = 5.0;
  EXPECT_THROW(plan_speed_st_rrt(space, sc.start, config), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
