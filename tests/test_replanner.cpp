// Replanner: stitching continuity (the test's own interpolation and finite differences), path
// reuse and its re-check, deadline and cancellation (statuses only, no wall-clock asserts),
// obstacle updates against a fresh world, input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

Scene corridor() { return load_scene(std::string(AMRRT_SCENES_DIR) + "/corridor_lead_car.yaml"); }

ReplannerConfig corridor_config(const Scene& scene) {
  ReplannerConfig config;
  config.planner = load_motion_planner_config(scene.source);
  config.planner.path.iterations = 500;       // keeps the test fast under the sanitizers
  config.cycle_budget = 30.0;                 // the deadline tests set their own
  config.slow_obstacles.around_budget = 1.0;  // the search for a way around ends by its iterations
  // PSEED=N offsets the path seed (sweeps over seeds by hand; unset in CI).
  if (const char* o = std::getenv("PSEED")) config.planner.path.seed += std::stoul(o);
  return config;
}

EgoState ego_at(const Scene& scene, double v, double t = 0.0) {
  return EgoState{scene.start.x, scene.start.y, scene.start.heading, 0.0, v, 0.0, t};
}

// The test's own linear interpolation of a trajectory at time t (heading the shorter way).
TrajectoryPoint at_time(const std::vector<TrajectoryPoint>& trajectory, double t) {
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const TrajectoryPoint& p = trajectory[i - 1];
    const TrajectoryPoint& q = trajectory[i];
    if (t < p.t || t > q.t) continue;
    const double w = (t - p.t) / (q.t - p.t);
    TrajectoryPoint r = p;
    r.t = t;
    r.x += w * (q.x - p.x);
    r.y += w * (q.y - p.y);
    r.heading += w * std::remainder(q.heading - p.heading, 2.0 * M_PI);
    r.curvature += w * (q.curvature - p.curvature);
    r.v += w * (q.v - p.v);
    r.a += w * (q.a - p.a);
    return r;
  }
  ADD_FAILURE() << "t = " << t << " outside the trajectory";
  return {};
}

// Finite differences along a trajectory agree with its own fields: speed with the displacement,
// heading with the chord direction, curvature with the heading change, speed change with the
// acceleration limits, dkappa/ds with the curvature change. This finds any jump at the stitch
// (position, heading, speed, curvature).
void expect_consistent(const std::vector<TrajectoryPoint>& trajectory, const SpeedLimits& limits) {
  ASSERT_GE(trajectory.size(), 3u);
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const TrajectoryPoint& p = trajectory[i - 1];
    const TrajectoryPoint& q = trajectory[i];
    const double dt = q.t - p.t;
    ASSERT_GT(dt, 0.0) << "point " << i;
    const double ds = std::hypot(q.x - p.x, q.y - p.y);
    // The chord is at most the arc; the mean of the end speeds is exact for constant acceleration.
    EXPECT_NEAR(ds / dt, 0.5 * (p.v + q.v), 0.05 + 0.5 * std::abs(q.a - p.a) * dt) << "point " << i;
    EXPECT_LE(std::abs(q.v - p.v), std::max(limits.a_max, -limits.a_min) * dt + 1e-6) << "point " << i;
    if (ds > 0.05) {
      const double chord = std::atan2(q.y - p.y, q.x - p.x);
      const double mean_heading = p.heading + 0.5 * std::remainder(q.heading - p.heading, 2.0 * M_PI);
      EXPECT_LT(std::abs(std::remainder(chord - mean_heading, 2.0 * M_PI)), 0.02) << "point " << i;
      const double turn = std::remainder(q.heading - p.heading, 2.0 * M_PI) / ds;
      // The mean curvature over the step lies between its ends' (a join of arcs is a step), give or
      // take a peak inside the step, which the ends' curvature slopes bound over half the step.
      const double peak = 0.5 * ds * std::max(std::abs(p.dkappa), std::abs(q.dkappa));
      EXPECT_GT(turn, std::min(p.curvature, q.curvature) - 0.03 - peak) << "point " << i;
      EXPECT_LT(turn, std::max(p.curvature, q.curvature) + 0.03 + peak) << "point " << i;
      // dkappa/ds on smooth stretches: where both ends' dkappa agree (at a step of the curvature, a
      // join of arcs, the field is the step over two path spacings at the samples next to it).
      // Not at the stitch (the last previous point, s < 0, then the new plan's first, s = 0): a path
      // planned afresh from the stitch state starts in its own curvature (a Dubins arc), so the
      // curvature may step there (measured up to 0.08 1/m; an open item of issue 13).
      const bool stitch = p.s < 0.0 && q.s >= 0.0;
      if (!stitch && std::abs(q.dkappa - p.dkappa) < 0.02) {
        EXPECT_NEAR((q.curvature - p.curvature) / ds, 0.5 * (p.dkappa + q.dkappa), 0.05) << "point " << i;
      }
    }
  }
}

class ReplannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    set_log_level(LogLevel::Warning);
    request.ego = ego_at(scene, 2.0);
  }
  // A cycle that must succeed.
  ReplanResult ok_cycle(Replanner& replanner) {
    ReplanResult result = replanner.cycle(request);
    EXPECT_EQ(result.status, ReplanStatus::Ok) << result.message;
    return result;
  }
  // The ego after driving `trajectory` exactly until t (the test's own interpolation).
  TrajectoryPoint drive_to(const std::vector<TrajectoryPoint>& trajectory, double t) {
    const TrajectoryPoint p = at_time(trajectory, t);
    request.ego = EgoState{p.x, p.y, p.heading, p.curvature, p.v, p.a, p.t};
    return p;
  }
  const Scene scene = corridor();
  ReplanRequest request;
};

TEST_F(ReplannerTest, LogLevelSwitchRoundTrips) {
  for (LogLevel level :
       {LogLevel::Debug, LogLevel::Info, LogLevel::Warning, LogLevel::Error, LogLevel::None}) {
    set_log_level(level);
    EXPECT_EQ(log_level(), level);
  }
}

// (a) The second cycle begins with the first cycle's trajectory at the ego time and continues it.
// The second cycle's predictions: the same as the first's (the previous speed profile may be kept),
// or a parked disk far from the path (a new one must be planned).
class ReplannerStitchTest : public ReplannerTest, public ::testing::WithParamInterface<bool> {};

TEST_P(ReplannerStitchTest, CycleContinuesThePreviousTrajectory) {
  Replanner replanner(corridor_config(scene), scene);
  const ReplanResult first = ok_cycle(replanner);
  EXPECT_EQ(first.stitch_mode, StitchMode::Ego);
  const SpeedLimits& limits = replanner.config().planner.speed.st_rrt.limits;
  expect_consistent(first.trajectory, limits);

  // The ego drove the first trajectory exactly for 0.1 s (the test's own interpolation).
  const TrajectoryPoint truth = drive_to(first.trajectory, 0.1);
  if (GetParam()) {
    DynamicObstacle parked;
    parked.name = "parked";
    parked.footprint = Footprint::disk(0.3);
    parked.trajectory.start = Pose2{28.0, 9.0, 0.0};
    request.predictions = {parked};
  }
  const ReplanResult second = replanner.cycle(request);
  ASSERT_EQ(second.status, ReplanStatus::Ok) << second.message;
  EXPECT_EQ(second.stitch_mode, StitchMode::Previous);
  EXPECT_TRUE(second.path_reused) << second.message;
  if (GetParam()) {
    EXPECT_EQ(second.message.find("kept"), std::string::npos) << second.message;
  }
  EXPECT_NEAR(second.stitch_time, 0.2, 1e-12);
  const TrajectoryPoint& start = second.trajectory.front();
  // Tolerances: round-off of the interpolation.
  EXPECT_NEAR(start.t, truth.t, 1e-12);
  EXPECT_NEAR(start.x, truth.x, 1e-9);
  EXPECT_NEAR(start.y, truth.y, 1e-9);
  EXPECT_NEAR(std::remainder(start.heading - truth.heading, 2.0 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(start.v, truth.v, 1e-9);
  EXPECT_NEAR(start.a, truth.a, 1e-9);
  EXPECT_NEAR(start.curvature, truth.curvature, 1e-9);
  for (const TrajectoryPoint& p : second.trajectory) EXPECT_NEAR(p.relative_time, p.t - truth.t, 1e-12);
  // At the stitch time the new plan starts in the previous trajectory's state (the chord between
  // 0.1 s samples and the path differ by millimetres).
  const TrajectoryPoint before = at_time(first.trajectory, second.stitch_time);
  const TrajectoryPoint after = at_time(second.trajectory, second.stitch_time);
  EXPECT_LT(std::hypot(after.x - before.x, after.y - before.y), 0.01);
  EXPECT_NEAR(after.v, before.v, 1e-6);
  EXPECT_NEAR(after.curvature, before.curvature, 0.01);
  expect_consistent(second.trajectory, limits);
}
INSTANTIATE_TEST_SUITE_P(Predictions, ReplannerStitchTest, ::testing::Bool());

TEST_F(ReplannerTest, DeviatedEgoReplansFromItsOwnState) {
  Replanner replanner(corridor_config(scene), scene);
  ok_cycle(replanner);
  request.ego = EgoState{scene.start.x + 0.2, scene.start.y + 1.0, 0.1, 0.0, 2.0, 0.0, 0.1};  // 1 m off
  const ReplanResult result = replanner.cycle(request);
  ASSERT_EQ(result.status, ReplanStatus::Ok) << result.message;
  EXPECT_EQ(result.stitch_mode, StitchMode::Ego);
  EXPECT_FALSE(result.path_reused);
  EXPECT_NEAR(result.trajectory.front().x, request.ego.x, 1e-9);
  EXPECT_NEAR(result.trajectory.front().y, request.ego.y, 1e-9);
  // The heading of a sampled path is its chord's: within kappa_max x path spacing of the tangent.
  EXPECT_NEAR(result.trajectory.front().heading, request.ego.heading, 0.26 * 0.02);
  EXPECT_NEAR(result.trajectory.front().v, request.ego.v, 1e-9);
}

// Two oriented rectangles overlap (separating axis test on their four edge normals).
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  const auto ca = a.corners(), cb = b.corners();
  for (double heading : {a.heading, a.heading + M_PI / 2, b.heading, b.heading + M_PI / 2}) {
    const Vec2 axis(std::cos(heading), std::sin(heading));
    double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
    for (const Vec2& p : ca) amin = std::min(amin, p.dot(axis)), amax = std::max(amax, p.dot(axis));
    for (const Vec2& p : cb) bmin = std::min(bmin, p.dot(axis)), bmax = std::max(bmax, p.dot(axis));
    if (amax < bmin || bmax < amin) return false;
  }
  return true;
}

TEST_F(ReplannerTest, NewObstacleOnThePathForcesANewPath) {
  Replanner replanner(corridor_config(scene), scene);
  const ReplanResult first = ok_cycle(replanner);
  // A box across the right lane ahead, on the first path.
  const OrientedBox box{Vec2(17.0, 2.0), 1.0, 4.0, 0.0};
  replanner.set_obstacles({StaticObstacle{box, "box"}});
  drive_to(first.trajectory, 0.1);
  const ReplanResult second = replanner.cycle(request);
  ASSERT_EQ(second.status, ReplanStatus::Ok) << second.message;
  EXPECT_FALSE(second.path_reused) << second.message;
  EXPECT_EQ(second.stitch_mode, StitchMode::Previous);
  // The new path's footprint, densely along it, never touches the box (the test's own geometry).
  const Footprint& robot = scene.robot;
  ASSERT_GE(second.path.size(), 2u);
  for (std::size_t i = 1; i < second.path.size(); ++i) {
    const Vec2 d = second.path[i] - second.path[i - 1];
    const Pose2 pose{second.path[i].x(), second.path[i].y(), std::atan2(d.y(), d.x())};
    const auto footprint = std::get<OrientedBox>(robot.at(pose));
    ASSERT_FALSE(boxes_overlap(footprint, box)) << "path point " << i;
  }
}

// The speed stage's danger distance (StSpaceConfig's default; the corridor keeps it), less a
// millimetre of round-off: the trajectory's footprint keeps it from the lead car at every sample.
constexpr double kDanger = 0.5 - 1e-3;

// The scene's lead car, stopped at x = 12 m in the right lane for good.
DynamicObstacle stopped_lead_car(const Scene& scene) {
  DynamicObstacle car = scene.dynamic_obstacles.at(0);
  car.trajectory.start = Pose2{12.0, 2.5, 0.0};
  car.trajectory.velocity = Vec2::Zero();
  return car;
}

// The smallest distance between the ego's footprint and the lead car's at the same time, along
// the trajectory (the test's own geometry: corner-to-edge distances of two boxes, 0 when they overlap).
double box_distance(const OrientedBox& a, const OrientedBox& b) {
  if (boxes_overlap(a, b)) return 0.0;
  const auto segment_distance = [](const Vec2& p, const Vec2& u, const Vec2& v) {
    const Vec2 d = v - u;
    const double w = std::clamp((p - u).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (p - (u + w * d)).norm();
  };
  double best = 1e9;
  const auto ca = a.corners(), cb = b.corners();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      best = std::min(best, segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return best;
}

double closest_approach(const Scene& scene, const std::vector<TrajectoryPoint>& trajectory,
                        const DynamicObstacle& other) {
  double closest = 1e9;
  for (const TrajectoryPoint& p : trajectory) {
    const auto ego = std::get<OrientedBox>(scene.robot.at(Pose2{p.x, p.y, p.heading}));
    const auto car = std::get<OrientedBox>(other.footprint.at(other.trajectory.pose_at(p.t)));
    closest = std::min(closest, box_distance(ego, car));
  }
  return closest;
}

// (c) A lead car stopped in the lane: a path around it through the free left lane; with the left
// lane closed, a stop behind it.
TEST_F(ReplannerTest, StoppedLeadCarIsPassedWhenTheOtherLaneIsFree) {
  Replanner replanner(corridor_config(scene), scene);
  const DynamicObstacle lead = stopped_lead_car(scene);
  request.ego = ego_at(scene, 3.0);
  request.predictions = {lead};
  ReplanResult result = ok_cycle(replanner);
  double max_y = 0.0, max_x = 0.0;
  for (int k = 0; k < 70 && !result.trajectory.empty(); ++k) {  // 7 s at 10 Hz, tracking exactly
    for (const TrajectoryPoint& p : result.trajectory) max_y = std::max(max_y, p.y);
    SCOPED_TRACE("cycle " + std::to_string(k));
    expect_consistent(result.trajectory, replanner.config().planner.speed.st_rrt.limits);
    EXPECT_GT(closest_approach(scene, result.trajectory, lead), kDanger)
        << "cycle " << k << ": " << result.message;
    drive_to(result.trajectory, request.ego.t + 0.1);
    max_x = request.ego.x;
    result = ok_cycle(replanner);
  }
  EXPECT_GT(max_y, 5.0);         // into the left lane
  EXPECT_GT(max_x, 12.0 + 4.5);  // the rear axle past the lead car's front
}

// The corridor with its left lane closed by `works`.
Scene closed_lane(const Scene& scene, const OrientedBox& works) {
  Scene closed = scene;
  closed.obstacles.push_back(StaticObstacle{works, "left_lane_works"});
  return closed;
}

// The search for a way around finds none and runs to path.time_limit; the fallback finds its path by
// its iterations well within it (also under the sanitizers).
ReplannerConfig closed_lane_config(const Scene& closed) {
  ReplannerConfig config = corridor_config(closed);
  config.planner.path.time_limit = 0.5;
  return config;
}

TEST_F(ReplannerTest, StoppedLeadCarGivesASafeStopWhenTheOtherLaneIsClosed) {
  const Scene closed = closed_lane(scene, OrientedBox{Vec2(14.0, 7.5), 8.0, 5.0, 0.0});
  Replanner replanner(closed_lane_config(closed), closed);
  const DynamicObstacle lead = stopped_lead_car(closed);
  request.ego = ego_at(closed, 3.0);
  request.predictions = {lead};
  ReplanResult result = replanner.cycle(request);
  double last_move = 0.0;          // the last time the car moved
  for (int k = 0; k < 200; ++k) {  // 20 s at 10 Hz
    ASSERT_FALSE(result.trajectory.empty()) << result.message;
    EXPECT_FALSE(result.full_plan && result.full_plan->status == MotionPlanStatus::Ok &&
                 std::any_of(result.trajectory.begin(), result.trajectory.end(),
                             [](const TrajectoryPoint& p) { return p.y > 5.0; }))
        << "cycle " << k << ": a path into the closed lane";
    EXPECT_GT(closest_approach(closed, result.trajectory, lead), kDanger)
        << "cycle " << k << ": " << result.message;
    drive_to(result.trajectory, request.ego.t + 0.1);
    if (request.ego.v > 1e-3) last_move = request.ego.t;
    result = replanner.cycle(request);
  }
  // At rest behind the lead car for good (StoppedLeadCarIsApproachedInOneStop: in one stop).
  EXPECT_LT(last_move, 18.0);
  EXPECT_LT(request.ego.x, 12.0);
}

// Drives the closed lane behind `lead` for 12 s at 10 Hz from 3 m/s, tracking every trajectory exactly;
// every trajectory keeps the danger distance (the test's own box distance).
struct BehindLead {
  int restarts = 0;          // times it moved off again after coming to rest
  double first_rest_x = -1;  // the rear axle's x where it first came to rest (-1: never)
  double final_x = 0.0;
  bool resting = false;  // at rest at the end
};
BehindLead drive_behind(const Scene& closed, const DynamicObstacle& lead, const ReplannerConfig& config) {
  Replanner replanner(config, closed);
  ReplanRequest request;
  request.ego = ego_at(closed, 3.0);
  request.predictions = {lead};
  BehindLead out;
  ReplanResult result = replanner.cycle(request);
  for (int k = 0; k < 120; ++k) {
    EXPECT_FALSE(result.trajectory.empty()) << result.message;
    if (result.trajectory.empty()) break;
    EXPECT_GT(closest_approach(closed, result.trajectory, lead), kDanger)
        << "cycle " << k << ": " << result.message;
    const TrajectoryPoint p = at_time(result.trajectory, request.ego.t + 0.1);
    request.ego = EgoState{p.x, p.y, p.heading, p.curvature, p.v, p.a, p.t};
    const bool at_rest = p.v <= 1e-3;
    if (out.resting && !at_rest) ++out.restarts;
    if (at_rest && out.first_rest_x < 0.0) out.first_rest_x = p.x;
    out.resting = at_rest;
    result = replanner.cycle(request);
  }
  out.final_x = request.ego.x;
  return out;
}

// The gap between the ego's front at rear-axle x and the rear of a lead car at x_lead (both 4.5 m
// long about their rear axles, 1.35 m from the axle to the centre).
double gap_behind(double x, double x_lead) { return (x_lead + 1.35 - 2.25) - (x + 1.35 + 2.25); }

// Behind the lead car stopped in the closed lane, the car stops once, at the safe gap: the speed stage
// plans to the stop where the way ends (an obstacle standing still), so it rests within a quarter of a
// metre beyond the danger distance and never moves again, whatever the seeds, with the hold of
// ReplannerConfig::min_restart_distance off or on.
TEST_F(ReplannerTest, StoppedLeadCarIsApproachedInOneStop) {
  const Scene closed = closed_lane(scene, OrientedBox{Vec2(14.0, 7.5), 8.0, 5.0, 0.0});
  const DynamicObstacle lead = stopped_lead_car(closed);
  for (std::uint32_t offset = 0; offset < 4; ++offset) {
    SCOPED_TRACE("seed offset " + std::to_string(offset));
    ReplannerConfig config = closed_lane_config(closed);
    config.planner.path.seed += offset;
    config.planner.speed.st_rrt.seed += offset;
    if (offset < 3) config.min_restart_distance = 0.0;
    const BehindLead drive = drive_behind(closed, lead, config);
    EXPECT_EQ(drive.restarts, 0);
    EXPECT_TRUE(drive.resting);
    EXPECT_NEAR(drive.final_x, drive.first_rest_x, 1e-9);
    EXPECT_GT(gap_behind(drive.first_rest_x, 12.0), kDanger);
    EXPECT_LT(gap_behind(drive.first_rest_x, 12.0), kDanger + 0.25);
  }
}

// ReplannerConfig::min_restart_distance: the car at rest just behind a car standing in the closed lane
// (at the danger distance and 2 cm), which then stands again 1 m further on (it inched forward). Every
// profile from rest gets less than 2 m far (to the new gap, about 1 m ahead). With the default, the
// car holds: over 1 s of cycles every trajectory point stays where the ego rests, at speed 0. With
// min_restart_distance = 0 it creeps up: its trajectories move it forward by more than half a metre and
// less than the 1 m (plus its 2 cm) the gap grew by, keeping the danger distance.
TEST_F(ReplannerTest, AtRestAProfileThatGetsLessThanTheMinimumRestartDistanceIsNotStarted) {
  const Scene closed = closed_lane(scene, OrientedBox{Vec2(14.0, 7.5), 8.0, 5.0, 0.0});
  // The lead car's rear axle where the ego at the scene's start keeps the danger distance and 2 cm
  // (gap_behind).
  const double x_lead = closed.start.x + 4.5 + kDanger + 0.02;
  DynamicObstacle lead = stopped_lead_car(closed);
  lead.trajectory.start.x = x_lead;
  for (const double min_restart : {ReplannerConfig{}.min_restart_distance, 0.0}) {
    SCOPED_TRACE("min_restart_distance " + std::to_string(min_restart));
    ReplannerConfig config = corridor_config(closed);
    config.slow_obstacles.avoid = false;  // the speed stage's alone: no search for a way around
    config.min_restart_distance = min_restart;
    Replanner replanner(config, closed);
    request.ego = ego_at(closed, 0.0);
    request.predictions = {lead};
    ReplanResult result = replanner.cycle(request);
    for (int k = 0; k < 5; ++k) {  // at rest behind it
      ASSERT_FALSE(result.trajectory.empty()) << result.message;
      drive_to(result.trajectory, request.ego.t + 0.1);
      result = replanner.cycle(request);
    }
    ASSERT_LE(request.ego.v, 1e-3) << result.message;
    ASSERT_LT(request.ego.x - closed.start.x, 0.02) << result.message;
    const EgoState rest = request.ego;
    DynamicObstacle inched = lead;
    inched.trajectory.start.x += 1.0;
    request.predictions = {inched};
    double ahead = 0.0;  // the farthest any trajectory goes beyond the rest position
    for (int k = 0; k < 10; ++k) {
      result = replanner.cycle(request);
      ASSERT_FALSE(result.trajectory.empty()) << result.message;
      EXPECT_GT(closest_approach(closed, result.trajectory, inched), kDanger) << result.message;
      double displaced = 0.0, fastest = 0.0, farthest = 0.0;  // over the trajectory's points
      for (const TrajectoryPoint& p : result.trajectory) {
        ahead = std::max(ahead, p.x - rest.x);
        displaced = std::max(displaced, std::hypot(p.x - rest.x, p.y - rest.y));
        fastest = std::max(fastest, std::abs(p.v));
        farthest = std::max(farthest, std::abs(p.s));
      }
      if (min_restart > 0.0) {
        EXPECT_LT(displaced, 1e-9) << "cycle " << k << ": " << result.message;
        EXPECT_EQ(fastest, 0.0) << "cycle " << k << ": " << result.message;
        EXPECT_EQ(farthest, 0.0) << "cycle " << k << ": " << result.message;
      }
      drive_to(result.trajectory, request.ego.t + 0.1);
    }
    if (min_restart == 0.0) {
      EXPECT_GT(ahead, 0.5) << result.message;
      EXPECT_LT(ahead, 1.02) << result.message;
    }
  }
}

// With the other lane free, the car that stops behind a car standing still keeps room to pull out past it
// (reverse is not available): with the path stage not planning around slow obstacles, it comes to rest
// at least the S-curve's length further back than the danger distance (the test's own geometry: two
// opposite arcs at the kinematic kappa_max = tan(0.6) / 2.7 moving the ego's right side 0.1 m past the
// lead car's left side grown by the danger distance; the library plans within a curvature no larger, so
// it keeps at least this); from there a Replanner that plans around slow obstacles pulls out past it in
// its first cycle without reversing and keeps the danger distance.
TEST_F(ReplannerTest, StoppedLeadCarWithTheOtherLaneFreeIsApproachedWithRoomToPullOut) {
  DynamicObstacle lead = stopped_lead_car(scene);
  lead.trajectory.start.x = 16.0;
  ReplannerConfig config = corridor_config(scene);
  config.slow_obstacles.avoid = false;
  Replanner follower(config, scene);
  request.ego = ego_at(scene, 1.0);
  request.predictions = {lead};
  ReplanResult result = follower.cycle(request);
  double rest_x = -1.0;
  for (int k = 0; k < 100 && rest_x < 0.0; ++k) {  // 10 s at 10 Hz, tracking exactly
    ASSERT_FALSE(result.trajectory.empty()) << result.message;
    EXPECT_GT(closest_approach(scene, result.trajectory, lead), kDanger)
        << "cycle " << k << ": " << result.message;
    const TrajectoryPoint p = at_time(result.trajectory, request.ego.t + 0.1);
    request.ego = EgoState{p.x, p.y, p.heading, p.curvature, p.v, p.a, p.t};
    if (p.v <= 1e-3) rest_x = p.x;
    result = follower.cycle(request);
  }
  ASSERT_GE(rest_x, 0.0) << "came to rest; last: " << result.message;
  const double kappa = std::tan(0.6) / 2.7, radius = 1.0 / kappa;
  // Lead car's left side at y = 2.5 + 0.9; the ego's right side 0.9 right of its axle, at y = 2.5.
  const double offset = (2.5 + 0.9 + 0.5 + 0.1) - (2.5 - 0.9);
  const double s_curve = 2.0 * std::sqrt(offset * radius - 0.25 * offset * offset);
  EXPECT_GE(gap_behind(rest_x, 16.0), kDanger + s_curve - 0.05) << result.message;
  // From where it stands, the way around.
  ReplannerConfig around = corridor_config(scene);
  Replanner passer(around, scene);
  request.ego.v = request.ego.a = 0.0;
  const ReplanResult pass = passer.cycle(request);
  ASSERT_EQ(pass.status, ReplanStatus::Ok) << pass.message;
  ASSERT_FALSE(pass.trajectory.empty());
  double ahead = pass.trajectory.front().x;
  for (const TrajectoryPoint& p : pass.trajectory) {
    EXPECT_GE(p.x, ahead - 1e-6) << "no reversing";
    ahead = std::max(ahead, p.x);
  }
  EXPECT_GT(closest_approach(scene, pass.trajectory, lead), kDanger) << pass.message;
  // Its path passes the lead car keeping the danger distance (the test's box distance, the heading along
  // the path's chords).
  const auto lead_box = std::get<OrientedBox>(lead.footprint.at(lead.trajectory.start));
  double max_x = 0.0;
  for (std::size_t i = 1; i < pass.path.size(); ++i) {
    const Vec2 d = pass.path[i] - pass.path[i - 1];
    const Pose2 at{pass.path[i].x(), pass.path[i].y(), std::atan2(d.y(), d.x())};
    EXPECT_GT(box_distance(std::get<OrientedBox>(scene.robot.at(at)), lead_box), kDanger) << "x = " << at.x;
    max_x = std::max(max_x, at.x);
  }
  EXPECT_GT(max_x, 16.0 + 3.6 + 0.9) << "its rear passes the lead car's front: " << pass.message;
}

// With following as the fallback, a new search for a way around starts only when the time left covers
// what the last one took: the first search runs to its 0.5 s time limit (no way exists), so a cycle
// with 100 ms left skips the next one and says so; a cycle with time enough runs it again.
TEST_F(ReplannerTest, ASearchForAWayAroundThatCannotFinishInTimeIsSkipped) {
  const Scene closed = closed_lane(scene, OrientedBox{Vec2(14.0, 7.5), 8.0, 5.0, 0.0});
  Replanner replanner(closed_lane_config(closed), closed);
  DynamicObstacle lead = stopped_lead_car(closed);
  request.ego = ego_at(closed, 3.0);
  request.predictions = {lead};
  const ReplanResult first = replanner.cycle(request);
  ASSERT_FALSE(first.trajectory.empty()) << first.message;
  ASSERT_NE(first.message.find("no way around"), std::string::npos) << first.message;
  // The lead car moved a little: its occupancy changed, so a search would be due.
  drive_to(first.trajectory, 0.1);
  lead.trajectory.start.x += 0.3;
  request.predictions = {lead};
  request.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  const ReplanResult hurried = replanner.cycle(request);
  EXPECT_EQ(hurried.status, ReplanStatus::Ok) << hurried.message;
  EXPECT_NE(hurried.message.find("no time to search for a way around"), std::string::npos) << hurried.message;
  EXPECT_TRUE(hurried.deadline_cut);
  EXPECT_TRUE(hurried.cut.path);
  EXPECT_GT(closest_approach(closed, hurried.trajectory, lead), kDanger);
  // Time enough: the search runs again (and finds no way).
  drive_to(hurried.trajectory, 0.2);
  lead.trajectory.start.x += 0.3;
  request.predictions = {lead};
  request.deadline.reset();
  const ReplanResult patient = replanner.cycle(request);
  EXPECT_NE(patient.message.find("no way around"), std::string::npos) << patient.message;
  EXPECT_FALSE(patient.cut.path);
}

// A lead car re-predicted every cycle from its observed pose (as a vehicle stack does): a search for a
// way around that found none is repeated once its occupancy moves on by a step (1 s), not every cycle.
TEST_F(ReplannerTest, FailedSearchAroundIsRepeatedOncePerOccupancyStep) {
  const Scene closed = closed_lane(scene, OrientedBox{Vec2(15.0, 7.5), 30.0, 5.0, 0.0});
  Replanner replanner(closed_lane_config(closed), closed);
  const DynamicObstacle truth = closed.dynamic_obstacles.at(0);  // 1 m/s from x = 10 m
  request.ego = ego_at(closed, 1.0);
  int searches = 0;
  const int cycles = 25;  // 2.5 s at 10 Hz: the occupancy steps at t = 1 s and 2 s
  for (int k = 0; k < cycles; ++k) {
    DynamicObstacle seen = truth;
    seen.trajectory.start_time = request.ego.t;
    seen.trajectory.start = truth.trajectory.pose_at(request.ego.t);
    request.predictions = {seen};
    const ReplanResult result = replanner.cycle(request);
    ASSERT_FALSE(result.trajectory.empty()) << result.message;
    if (result.message.find("no way around") != std::string::npos) ++searches;
    drive_to(result.trajectory, request.ego.t + 0.1);
  }
  EXPECT_GE(searches, 2) << "searched again once the occupancy moved on";
  EXPECT_LE(searches, 4) << "not every cycle";
}

// (b) Cancellation and deadlines: statuses and fallbacks.
TEST_F(ReplannerTest, CancelSetBeforeTheCallReturnsCancelled) {
  Replanner replanner(corridor_config(scene), scene);
  std::atomic<bool> cancel{true};
  request.cancel = &cancel;
  const ReplanResult result = replanner.cycle(request);
  EXPECT_EQ(result.status, ReplanStatus::Cancelled);
  EXPECT_TRUE(result.trajectory.empty());  // nothing planned before
  EXPECT_FALSE(result.full_plan.has_value());
}

TEST_F(ReplannerTest, CancelFromAnotherThreadStopsTheSearch) {
  ReplannerConfig config = corridor_config(scene);
  config.planner.path.iterations = 100000000;  // the path stage would run for hours
  config.planner.path.time_limit = 86400.0;
  config.cycle_budget = 86400.0;
  Replanner replanner(config, scene);
  std::atomic<bool> cancel{false};
  request.cancel = &cancel;
  std::thread canceller([&cancel] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    cancel = true;
  });
  const ReplanResult result = replanner.cycle(request);
  canceller.join();
  EXPECT_EQ(result.status, ReplanStatus::Cancelled) << result.message;
  ASSERT_TRUE(result.full_plan.has_value());
  EXPECT_EQ(result.full_plan->status, MotionPlanStatus::Cancelled);
}

TEST_F(ReplannerTest, PastDeadlineReturnsTheStitchedPreviousTrajectory) {
  Replanner replanner(corridor_config(scene), scene);
  const ReplanResult first = ok_cycle(replanner);
  const TrajectoryPoint truth = drive_to(first.trajectory, 0.1);
  request.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
  const ReplanResult late = replanner.cycle(request);
  EXPECT_EQ(late.status, ReplanStatus::DeadlineExceeded);
  ASSERT_FALSE(late.trajectory.empty());
  EXPECT_NEAR(late.trajectory.front().x, truth.x, 1e-9);
  EXPECT_NEAR(late.trajectory.front().y, truth.y, 1e-9);
  EXPECT_NEAR(late.trajectory.front().v, truth.v, 1e-9);
  // The rest is the previous trajectory itself, timed as before.
  std::size_t matched = 0;
  for (const TrajectoryPoint& p : late.trajectory) {
    if (p.t <= truth.t) continue;
    const TrajectoryPoint q = at_time(first.trajectory, p.t);
    EXPECT_NEAR(p.x, q.x, 1e-9);
    EXPECT_NEAR(p.y, q.y, 1e-9);
    EXPECT_NEAR(p.relative_time, p.t - truth.t, 1e-12);
    ++matched;
  }
  EXPECT_GT(matched, 10u);
  EXPECT_EQ(late.trajectory.back().t, first.trajectory.back().t);

  // Without a previous trajectory there is nothing to return.
  Replanner fresh(corridor_config(scene), scene);
  request.ego = ego_at(scene, 2.0);
  const ReplanResult nothing = fresh.cycle(request);
  EXPECT_EQ(nothing.status, ReplanStatus::DeadlineExceeded);
  EXPECT_TRUE(nothing.trajectory.empty());
}

// The deadline and the cancel flag on an injected clock (every reading advances it by 1 us), in a
// cycle that reuses the previous path: where the speed stage is cut depends on how often it reads
// the clock, not on the machine's speed.
TEST_F(ReplannerTest, ADeadlineOrACancelCutsTheSpeedStageAlongAReusedPath) {
  using Clock = std::chrono::steady_clock;
  std::int64_t readings = 0, cancel_at = -1;
  std::atomic<bool> cancel{false};
  const auto clock = [&] {
    if (++readings == cancel_at) {
      std::thread canceller([&cancel] { cancel = true; });  // set from another thread
      canceller.join();
    }
    return Clock::time_point{} + std::chrono::microseconds(readings);
  };
  // A second cycle (the path reused, the speed replanned) with the deadline at `deadline` readings,
  // or cancelled at `cancel_at` readings.
  ReplannerConfig config = corridor_config(scene);
  // Only the speed stage along the reused path reads the clock: no search for a way around the lead car
  // (its readings would dominate the cycle's, and the deadlines below would fall after the speed stage).
  config.slow_obstacles.avoid = false;
  const auto second_cycle = [&](std::int64_t deadline, std::int64_t cancel_reading, ReplanResult* first_out) {
    Replanner replanner(config, scene);
    request = ReplanRequest{};
    request.ego = ego_at(scene, 2.0);
    request.predictions = scene.dynamic_obstacles;
    const ReplanResult first = ok_cycle(replanner);
    if (first_out) *first_out = first;
    drive_to(first.trajectory, 0.1);
    readings = 0;
    cancel = false;
    cancel_at = cancel_reading;
    request.clock = clock;
    request.cancel = &cancel;
    request.deadline = Clock::time_point{} + std::chrono::microseconds(deadline);
    return replanner.cycle(request);
  };
  ReplanResult first;
  const ReplanResult uncut = second_cycle(1'000'000'000, -1, &first);
  ASSERT_EQ(uncut.status, ReplanStatus::Ok) << uncut.message;
  ASSERT_TRUE(uncut.path_reused) << uncut.message;
  EXPECT_FALSE(uncut.deadline_cut);
  const std::int64_t total = readings;
  const SpeedLimits& limits = config.planner.speed.st_rrt.limits;
  int cut = 0;
  for (const double share : {0.05, 0.3, 0.6}) {
    const auto at = static_cast<std::int64_t>(share * static_cast<double>(total));
    const ReplanResult late = second_cycle(at, -1, nullptr);
    SCOPED_TRACE("deadline at " + std::to_string(share) + ": " + to_string(late.status) + ": " +
                 late.message);
    ASSERT_FALSE(late.trajectory.empty());
    EXPECT_TRUE(late.deadline_cut);
    if (late.status == ReplanStatus::Ok) {
      // The s-t RRT's best safe profile so far, along the reused path, continuing the previous one.
      EXPECT_TRUE(late.cut.speed);
      EXPECT_TRUE(late.path_reused);
      expect_consistent(late.trajectory, limits);
      ++cut;
    } else {
      // No safe profile by the deadline: the braking profile, said so, or the previous trajectory.
      EXPECT_TRUE(late.status == ReplanStatus::NoSafeSpeed || late.status == ReplanStatus::DeadlineExceeded);
    }
    const ReplanResult stopped = second_cycle(1'000'000'000, std::max<std::int64_t>(at, 1), nullptr);
    EXPECT_EQ(stopped.status, ReplanStatus::Cancelled) << stopped.message;
    // The previous trajectory from the ego time on.
    ASSERT_FALSE(stopped.trajectory.empty());
    EXPECT_NEAR(stopped.trajectory.back().t, first.trajectory.back().t, 1e-12);
  }
  EXPECT_GT(cut, 0);
}

// (d) Obstacles replaced in a replanner give the same plan as a replanner built with them.
// A full replan starts AM-RRT*'s tree from the previous guide (MotionRequest::warm_start_path): the part
// before a new obstacle is kept, the result passes it (the obstacle's own geometry is the oracle).
TEST_F(ReplannerTest, AFullReplanIsWarmStartedFromThePreviousGuide) {
  Replanner replanner(corridor_config(scene), scene);
  const ReplanResult first = ok_cycle(replanner);
  ASSERT_TRUE(first.full_plan);
  EXPECT_EQ(first.full_plan->warm_start_states, 0u);
  const std::vector<Vec2> guide = first.full_plan->guide_path;
  ASSERT_GE(guide.size(), 3u);
  const Circle cone{guide[guide.size() / 2], 0.5};
  std::vector<StaticObstacle> obstacles = scene.obstacles;
  obstacles.push_back({cone, "cone"});
  replanner.set_obstacles(obstacles);
  const ReplanResult second = replanner.cycle(request);
  ASSERT_EQ(second.status, ReplanStatus::Ok) << second.message;
  ASSERT_TRUE(second.full_plan) << second.message;
  EXPECT_GE(second.full_plan->warm_start_states, 1u);
  EXPECT_LT(second.full_plan->warm_start_states, guide.size());
  const double clearance = 0.5 * std::min(scene.robot.length, scene.robot.width);
  for (const Vec2& p : second.full_plan->guide_path)
    EXPECT_GT((p - cone.center).norm(), cone.radius + clearance * 0.99);
  replanner.reset();
  const ReplanResult after_reset = replanner.cycle(request);
  ASSERT_TRUE(after_reset.full_plan);
  EXPECT_EQ(after_reset.full_plan->warm_start_states, 0u);
}

// Exactly the same points (position, heading, speed, time).
void expect_same_trajectory(const std::vector<TrajectoryPoint>& a, const std::vector<TrajectoryPoint>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x) << i;
    EXPECT_EQ(a[i].y, b[i].y) << i;
    EXPECT_EQ(a[i].heading, b[i].heading) << i;
    EXPECT_EQ(a[i].v, b[i].v) << i;
    EXPECT_EQ(a[i].t, b[i].t) << i;
  }
}

TEST_F(ReplannerTest, UpdatedObstaclesPlanAsAFreshWorld) {
  const std::vector<StaticObstacle> blocked{{OrientedBox{Vec2(15.0, 2.0), 1.0, 4.0, 0.0}, "box"},
                                            {Circle{Vec2(22.0, 8.0), 0.8}, "cone"}};
  Replanner updated(corridor_config(scene), scene);
  const ReplanResult before = ok_cycle(updated);  // caches the empty corridor's data
  const auto old_world = updated.world();
  updated.set_obstacles(scene.obstacles);  // unchanged: the world is kept
  EXPECT_EQ(updated.world(), old_world);
  updated.set_obstacles(blocked);
  EXPECT_NE(updated.world(), old_world);
  updated.reset();
  const ReplanResult after = updated.cycle(request);

  Scene blocked_scene = scene;
  blocked_scene.obstacles = blocked;
  Replanner fresh(corridor_config(scene), blocked_scene);
  const ReplanResult reference = fresh.cycle(request);
  ASSERT_EQ(reference.status, ReplanStatus::Ok) << reference.message;
  ASSERT_EQ(after.status, reference.status) << after.message;
  expect_same_trajectory(after.trajectory, reference.trajectory);
  // The update mattered: the box moved the path out of the right lane.
  double max_y_before = 0.0, max_y_after = 0.0;
  for (const TrajectoryPoint& p : before.trajectory) max_y_before = std::max(max_y_before, p.y);
  for (const TrajectoryPoint& p : after.trajectory) max_y_after = std::max(max_y_after, p.y);
  EXPECT_GT(max_y_after, max_y_before + 1.0);
}

// set_obstacles under the caller's budget: a deadline already past (on a fake clock) or a cancel flag cuts
// the distance field's build and says so, the world is replaced all the same, and the next cycle plans
// in it (its full plan builds the field) as a replanner given the obstacles at once does. The worlds are
// built from scratch (update_worlds false), so that their fields are too: the stop bounds a field's build
// (MotionPlanner::prepare), not its update for an updated world.
TEST_F(ReplannerTest, ObstacleUpdateCutByTheCallersBudgetStillPlansInTheNewWorld) {
  const std::vector<StaticObstacle> blocked{{OrientedBox{Vec2(15.0, 2.0), 1.0, 4.0, 0.0}, "box"}};
  ReplannerConfig config = corridor_config(scene);
  config.update_worlds = false;
  Replanner updated(config, scene);
  ok_cycle(updated);
  StopCondition expired;
  expired.deadline = std::chrono::steady_clock::time_point{};
  expired.clock = [] { return std::chrono::steady_clock::time_point{} + std::chrono::seconds(1); };
  const auto old_world = updated.world();
  EXPECT_FALSE(updated.set_obstacles(blocked, expired));
  EXPECT_NE(updated.world(), old_world);
  ASSERT_EQ(updated.world()->obstacles().size(), 1u);
  updated.reset();
  const ReplanResult after = updated.cycle(request);

  Scene blocked_scene = scene;
  blocked_scene.obstacles = blocked;
  Replanner fresh(config, blocked_scene);
  const ReplanResult reference = fresh.cycle(request);
  ASSERT_EQ(reference.status, ReplanStatus::Ok) << reference.message;
  ASSERT_EQ(after.status, reference.status) << after.message;
  expect_same_trajectory(after.trajectory, reference.trajectory);

  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  EXPECT_FALSE(updated.set_obstacles(scene.obstacles, cancelled));
  EXPECT_TRUE(updated.world()->obstacles().empty());
  EXPECT_TRUE(updated.set_obstacles(blocked));  // unbounded: prepared
  EXPECT_TRUE(updated.set_obstacles(blocked));  // unchanged: nothing to prepare
}

// The setup under the caller's budget (Replanner::create) on a fake clock, 1 us per reading: the stop is
// read before and after the collision world's build and then polled by the distance field's, so a deadline
// at 2.5 us lets the world be built and cuts the field. A cut field still plans (the first full plan builds
// it) as an uncut setup does; a stop before the world, or a cancel, gives no replanner and says where.
TEST_F(ReplannerTest, SetupWithinTheCallersBudgetSaysWhatWasCut) {
  ReplannerConfig config = corridor_config(scene);
  std::int64_t readings = 0;
  StopCondition fake;
  fake.clock = [&readings] {
    return std::chrono::steady_clock::time_point{} + std::chrono::microseconds(++readings);
  };
  const auto at = [&](double us) {
    readings = 0;
    StopCondition stop = fake;
    stop.deadline = std::chrono::steady_clock::time_point{} +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double, std::micro>(us));
    return stop;
  };
  ReplannerSetup ready = Replanner::create(config, scene, at(3.6e9));
  ASSERT_EQ(ready.status, ReplannerSetupStatus::Ready) << ready.message;
  ASSERT_TRUE(ready.replanner);
  EXPECT_TRUE(ready.message.empty());
  const std::int64_t ready_readings = readings;

  ReplannerSetup cut = Replanner::create(config, scene, at(2.5));
  ASSERT_EQ(cut.status, ReplannerSetupStatus::FieldCut) << cut.message;
  ASSERT_TRUE(cut.replanner);
  EXPECT_NE(cut.message.find("distance field"), std::string::npos) << cut.message;
  EXPECT_LT(readings, ready_readings);  // the field's build stopped early
  EXPECT_EQ(cut.replanner->world()->obstacles().size(), scene.obstacles.size());
  const ReplanResult after_cut = cut.replanner->cycle(request);
  const ReplanResult uncut = ready.replanner->cycle(request);
  ASSERT_EQ(uncut.status, ReplanStatus::Ok) << uncut.message;
  ASSERT_EQ(after_cut.status, uncut.status) << after_cut.message;
  expect_same_trajectory(after_cut.trajectory, uncut.trajectory);

  const ReplannerSetup late = Replanner::create(config, scene, at(0.5));
  EXPECT_EQ(late.status, ReplannerSetupStatus::Stopped);
  EXPECT_FALSE(late.replanner);
  EXPECT_NE(late.message.find("before the collision world"), std::string::npos) << late.message;
  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  const ReplannerSetup none = Replanner::create(config, scene, cancelled);
  EXPECT_EQ(none.status, ReplannerSetupStatus::Stopped);
  EXPECT_FALSE(none.replanner);
  EXPECT_NE(none.message.find("cancelled"), std::string::npos) << none.message;
  // Bad input is an error, as for the constructor.
  ReplannerConfig bad = config;
  bad.speed_segments = 0;
  EXPECT_THROW(Replanner::create(bad, scene, StopCondition{}), std::invalid_argument);
}

// A drive with static obstacles changing (a cone set down in the left lane, later moved) behind a stopped
// lead car (its predicted occupancy is a world of its own, changed as the occupancy samples move): a
// Replanner that updates its worlds (ReplannerConfig::update_worlds) drives exactly as one that builds
// every world from scratch (its MotionPlanner then builds every distance field and guide world anew too).
TEST_F(ReplannerTest, UpdatedWorldsDriveAsFreshWorlds) {
  ReplannerConfig updating = corridor_config(scene), building = corridor_config(scene);
  building.update_worlds = false;
  Replanner a(updating, scene), b(building, scene);
  request.ego = ego_at(scene, 3.0);
  request.predictions = {stopped_lead_car(scene)};
  int around = 0, compared = 0;
  for (int k = 0; k < 30; ++k) {
    SCOPED_TRACE("cycle " + std::to_string(k));
    if (k == 4 || k == 12) {
      std::vector<StaticObstacle> obstacles = scene.obstacles;
      obstacles.push_back({Circle{Vec2(k == 4 ? 19.0 : 22.0, 9.4), 0.3}, "cone"});
      const auto a_before = a.world(), b_before = b.world();
      a.set_obstacles(obstacles);
      b.set_obstacles(obstacles);
      EXPECT_TRUE(a.world()->shares_parts(*a_before));   // updated
      EXPECT_FALSE(b.world()->shares_parts(*b_before));  // built anew
    }
    const ReplanResult ra = a.cycle(request), rb = b.cycle(request);
    ASSERT_EQ(ra.status, rb.status) << ra.message << " | " << rb.message;
    ASSERT_EQ(ra.path_reused, rb.path_reused) << ra.message << " | " << rb.message;
    expect_same_trajectory(ra.trajectory, rb.trajectory);
    compared += static_cast<int>(ra.trajectory.size());
    around += ra.message.find("full replan around") != std::string::npos;
    ASSERT_FALSE(ra.trajectory.empty()) << ra.message;
    drive_to(ra.trajectory, request.ego.t + 0.1);
  }
  EXPECT_GT(around, 0);  // the world with the occupancy was planned in
  EXPECT_GT(compared, 300);
}

TEST_F(ReplannerTest, InputErrorsNameTheField) {
  Replanner replanner(corridor_config(scene), scene);
  request.ego.v = -1.0;
  EXPECT_THROW(
      {
        try {
          replanner.cycle(request);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("ego.v"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  request.ego = ego_at(scene, 2.0);
  request.ego.x = std::nan("");
  EXPECT_THROW(replanner.cycle(request), std::invalid_argument);
  for (const double kappa : {std::nan(""), std::numeric_limits<double>::infinity(), -2e5}) {
    request.ego = ego_at(scene, 2.0);
    request.ego.kappa = kappa;
    try {
      replanner.cycle(request);
      ADD_FAILURE() << "ego.kappa " << kappa << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("ego.kappa"), std::string::npos) << e.what();
    }
  }
  request.ego = ego_at(scene, 2.0);
  ReplannerConfig bad = corridor_config(scene);
  bad.latency = -0.1;
  EXPECT_THROW(Replanner(bad, scene), std::invalid_argument);
  for (const double distance : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    ReplannerConfig hold = corridor_config(scene);
    hold.min_restart_distance = distance;
    try {
      hold.validate();
      ADD_FAILURE() << "min_restart_distance " << distance << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("min_restart_distance"), std::string::npos) << e.what();
    }
  }
}

// Each field of the slow-obstacle settings out of range is named with its struct's path; the occupancy
// sampling it gives takes the speed stage's horizon and danger distance.
TEST(ReplannerSlowObstacles, ValidationNamesTheFieldAndOccupancyFollowsTheSpeedStage) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  using Slow = ReplannerConfig::SlowObstacles;
  const std::vector<std::pair<std::string, std::function<void(Slow&)>>> cases = {
      {"max_speed", [](Slow& s) { s.max_speed = -0.1; }},
      {"max_speed", [nan](Slow& s) { s.max_speed = nan; }},
      {"occupancy_step", [](Slow& s) { s.occupancy_step = 0.0; }},
      {"occupancy_step", [](Slow& s) { s.occupancy_step = 1e-4; }},  // 5e4 steps in a 5 s horizon
      {"occupancy_margin", [inf](Slow& s) { s.occupancy_margin = inf; }},
      {"around_budget", [](Slow& s) { s.around_budget = 0.0; }},
      {"around_budget", [nan](Slow& s) { s.around_budget = nan; }},
      {"retry_tolerance", [](Slow& s) { s.retry_tolerance = -1e-3; }},
  };
  for (const auto& [field, spoil] : cases) {
    ReplannerConfig config;
    spoil(config.slow_obstacles);
    try {
      config.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("ReplannerConfig.slow_obstacles." + field), std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(ReplannerConfig{}.validate());
  MotionPlannerConfig::SpeedPlanning speed;
  speed.horizon = 4.0;
  speed.danger_distance = 0.7;
  Slow slow;
  slow.occupancy_step = 0.5;
  slow.occupancy_margin = 0.2;
  slow.max_speed = 1.5;
  const OccupancyOptions options = slow.occupancy(speed);
  EXPECT_EQ(options.horizon, 4.0);
  EXPECT_EQ(options.step, 0.5);
  EXPECT_EQ(options.max_speed, 1.5);
  EXPECT_DOUBLE_EQ(options.inflation, 0.9);
}

}  // namespace
}  // namespace amrrt

namespace amrrt {
namespace {

// A scene whose static obstacles are a grid layer only (as a large map loads): a wall of occupied
// cells across the map with one door. The Replanner keeps the layer; every trajectory point keeps the
// disk clear of every occupied cell (the test's own distance to the cell squares).
TEST(ReplannerGridLayer, TheScenesGridLayerIsAnObstacle) {
  Scene scene;
  scene.bounds = {{0.0, 0.0}, {20.0, 10.0}};
  scene.robot = Footprint::disk(0.3);
  scene.start = {1.0, 8.0, 0.0};
  scene.goal = {19.0, 8.0, 0.0};
  scene.goal_tolerance = 0.2;
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = 200;
  grid->height = 100;
  grid->resolution = 0.1;
  grid->occupied.assign(200 * 100, 0);
  for (int y = 0; y < 100; ++y)
    for (int x = 95; x < 105; ++x)
      if (y < 10 || y >= 25) grid->occupied[static_cast<std::size_t>(y) * 200 + x] = 1;  // door y in [1, 2.5]
  scene.occupancy = grid;
  ReplannerConfig config;
  config.cycle_budget = 30.0;
  Replanner replanner(config, scene);
  ASSERT_TRUE(replanner.world()->occupancy());
  ReplanRequest request;
  request.ego = EgoState{scene.start.x, scene.start.y, scene.start.heading, 0.0, 0.0, 0.0, 0.0};
  const ReplanResult result = replanner.cycle(request);
  ASSERT_EQ(result.status, ReplanStatus::Ok) << result.message;
  ASSERT_FALSE(result.trajectory.empty());
  // The followed path (the trajectory covers one speed horizon of it), samples every few centimetres.
  ASSERT_GE(result.path.size(), 2u);
  double nearest = 1e9;
  for (const Vec2& p : result.path)
    for (int y = 0; y < grid->height; ++y)
      for (int x = 0; x < grid->width; ++x) {
        if (!grid->is_occupied(x, y)) continue;
        const double dx = std::max({x * 0.1 - p.x(), 0.0, p.x() - (x + 1) * 0.1});
        const double dy = std::max({y * 0.1 - p.y(), 0.0, p.y() - (y + 1) * 0.1});
        nearest = std::min(nearest, std::hypot(dx, dy));
      }
  EXPECT_GT(nearest, scene.robot.radius);
  // Through the door: the path dips below y = 2.5 m at the wall.
  bool through_door = false;
  for (const Vec2& p : result.path) through_door |= p.x() > 9.5 && p.x() < 10.5 && p.y() < 2.5;
  EXPECT_TRUE(through_door);
}

// The office_car robot approaching a pedestrian standing in the south corridor (at x = 9 m from 0.5 m/s
// and at x = 10.5 m from 1.5 m/s, 3 seeds each; slow_obstacles.avoid = false, so the speed stage's stop is
// the only answer), 60 cycles at 10 Hz tracking every trajectory exactly: it comes to rest once and holds,
// never crawling (0.001 < v < 0.05 m/s) for more than two cycles in a row: a car brakes to v = 0 at its
// stop. (Closer than one s-t sample to the stop, the speed stage along the whole path crawled on at
// 0.001-0.06 m/s to the last cycle in two of the six runs.) CREEP_LOG=1 prints every cycle.
TEST(ReplannerStandingPedestrian, TheCarComesToACleanStopBehindIt) {
  set_log_level(LogLevel::Warning);
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/office_car.yaml");
  const bool log = std::getenv("CREEP_LOG") != nullptr;
  struct Approach {
    double pedestrian_x, v0;
  };
  for (const Approach approach : {Approach{9.0, 0.5}, Approach{10.5, 1.5}}) {
    DynamicObstacle pedestrian = scene.dynamic_obstacles.at(0);
    pedestrian.trajectory.start = Pose2{approach.pedestrian_x, 18.0, 0.0};
    pedestrian.trajectory.velocity = Vec2::Zero();
    for (std::uint32_t offset = 0; offset < 3; ++offset) {
      SCOPED_TRACE("pedestrian at x = " + std::to_string(approach.pedestrian_x) + ", seed offset " +
                   std::to_string(offset));
      ReplannerConfig config;
      config.planner = load_motion_planner_config(scene.source);
      config.planner.path.seed += offset;
      config.planner.speed.st_rrt.seed += offset;
      config.cycle_budget = 30.0;
      config.slow_obstacles.avoid = false;
      Replanner replanner(config, scene);
      ReplanRequest request;
      request.ego = EgoState{scene.start.x, scene.start.y, scene.start.heading, 0.0, approach.v0, 0.0, 0.0};
      request.predictions = {pedestrian};
      int crawl = 0, longest_crawl = 0, restarts = 0;
      bool resting = false;
      for (int k = 0; k < 60; ++k) {
        const ReplanResult result = replanner.cycle(request);
        ASSERT_FALSE(result.trajectory.empty()) << result.message;
        const TrajectoryPoint p = at_time(result.trajectory, request.ego.t + 0.1);
        if (log)
          std::printf("cycle %2d x %.4f v %.4f a %.3f -> v %.4f; end s %.4f v %.4f | %s\n", k, request.ego.x,
                      request.ego.v, request.ego.a, p.v, result.trajectory.back().s,
                      result.trajectory.back().v, result.message.c_str());
        request.ego = EgoState{p.x, p.y, p.heading, p.curvature, p.v, p.a, p.t};
        const bool at_rest = p.v <= 1e-3;
        if (resting && !at_rest) ++restarts;
        resting = at_rest;
        crawl = (!at_rest && p.v < 0.05) ? crawl + 1 : 0;
        longest_crawl = std::max(longest_crawl, crawl);
      }
      EXPECT_TRUE(resting);
      EXPECT_EQ(restarts, 0);
      EXPECT_LE(longest_crawl, 2);
    }
  }
}

}  // namespace
}  // namespace amrrt
