// BSplineOptimizer for car-like robots: the footprint cover, the hard curvature limit and the
// statuses, each checked with an oracle independent of the optimizer's own verify(): oriented
// footprint poses every centimetre of arc (CollisionWorld::is_valid) and the curvature of the
// sampled curve by finite differences (three-point circles).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

constexpr double kCarKappaMax = 0.253;  // tan(0.6 rad) / 2.7 m

Footprint car() { return Footprint::rectangle(4.4, 1.8, {-0.2, 0.0}); }

StaticObstacle box(double x0, double y0, double x1, double y1) {
  return {OrientedBox{{0.5 * (x0 + x1), 0.5 * (y0 + y1)}, x1 - x0, y1 - y0, 0.0}, ""};
}

BSplineOptimizerOptions car_options() {
  BSplineOptimizerOptions o;
  o.control_point_spacing = 2.0;
  o.heading_lead = 1.0;
  o.max_curvature = kCarKappaMax;
  o.distance_field_resolution = 0.1;
  return o;
}

struct DenseCheck {
  int invalid_poses = 0;
  int samples = 0;
  double max_fd_curvature = 0.0;  // 1/m, three-point circles through samples 1 cm apart
};

DenseCheck dense_check(const CollisionWorld& world, const BSpline2d& spline) {
  DenseCheck check;
  const std::vector<double> us = spline.arc_length_parameters(0.01);
  std::vector<Vec2> points;
  for (double u : us) {
    const Vec2 p = spline.position(u);
    points.push_back(p);
    if (!world.is_valid({p.x(), p.y(), spline.heading(u)})) ++check.invalid_poses;
    ++check.samples;
  }
  for (size_t i = 1; i + 1 < points.size(); ++i) {
    const Vec2 a = points[i - 1], b = points[i], c = points[i + 1];
    const double denominator = (b - a).norm() * (c - b).norm() * (c - a).norm();
    if (denominator > 0.0)
      check.max_fd_curvature =
          std::max(check.max_fd_curvature, 2.0 * std::abs(cross(b - a, c - a)) / denominator);
  }
  return check;
}

// The outer lane of scenes/drive_course.yaml: east along y = 1.75, the 9 m corner, north.
std::vector<Vec2> drive_course_lane() {
  std::vector<Vec2> path;
  for (double x = 10.0; x < 119.0; x += 5.0) path.emplace_back(x, 1.75);
  path.emplace_back(119.0, 1.75);
  for (int degrees = 5; degrees <= 90; degrees += 5) {
    const double a = degrees * M_PI / 180.0;
    path.emplace_back(119.0 + 9.0 * std::sin(a), 10.75 - 9.0 * std::cos(a));
  }
  path.emplace_back(128.25, 17.0);
  path.emplace_back(128.25, 24.0);
  return path;
}

void expect_drivable(const CollisionWorld& world, const BSplineOptimizationResult& r) {
  ASSERT_TRUE(r.outcome == SmoothingOutcome::Optimized || r.outcome == SmoothingOutcome::OptimizedAfterRetry)
      << to_string(r.outcome) << " " << r.solver_status;
  ASSERT_TRUE(r.spline.has_value());
  EXPECT_TRUE(r.within_curvature_limit);
  EXPECT_LE(r.peak_curvature, kCarKappaMax);
  const DenseCheck check = dense_check(world, *r.spline);
  EXPECT_GT(check.samples, 100);
  EXPECT_EQ(check.invalid_poses, 0);
  // The three-point estimate on 1 cm chords is within ~1e-4 relative of the true curvature.
  EXPECT_LE(check.max_fd_curvature, kCarKappaMax * 1.001);
}

TEST(BSplineOptimizerVehicle, CoverGradientIncludesTheHeadingAndMatchesFiniteDifferences) {
  const auto world = std::make_shared<CollisionWorld>(
      Bounds2{{0, 0}, {20, 12}}, car(),
      std::vector<StaticObstacle>{box(6, 0, 9, 3.5), {Circle{{13.0, 8.0}, 1.5}, "disk"}});
  BSplineOptimizerOptions o = car_options();
  o.influence_distance = 2.0;  // the potential is active over most of the map
  o.distance_field_resolution = 0.05;
  const BSplineOptimizer optimizer(world, o);
  ASSERT_EQ(optimizer.cover().size(), 4u);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(2.0, 18.0), y(2.0, 10.0), v(-3.0, 3.0);
  int moved_by_heading = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 p(x(rng), y(rng)), vel(v(rng), v(rng));
    Vec2 gp, gv;
    optimizer.cover_clearance(p, vel, &gp, &gv);
    const double h = 1e-6;
    for (int axis = 0; axis < 2; ++axis) {
      Vec2 dp = Vec2::Zero();
      dp[axis] = h;
      const double fd_p =
          (optimizer.cover_clearance(p + dp, vel) - optimizer.cover_clearance(p - dp, vel)) / (2 * h);
      const double fd_v =
          (optimizer.cover_clearance(p, vel + dp) - optimizer.cover_clearance(p, vel - dp)) / (2 * h);
      // The min over disks has kinks where two disks tie: skip those rare samples.
      if (std::abs(fd_p - gp[axis]) > 1e-3 && std::abs(fd_v - gv[axis]) > 1e-3) continue;
      EXPECT_NEAR(gp[axis], fd_p, 1e-4);
      EXPECT_NEAR(gv[axis], fd_v, 1e-4 * (1.0 + std::abs(fd_v)));
    }
    if (gv.norm() > 1e-3) ++moved_by_heading;
  }
  EXPECT_GT(moved_by_heading, 50);  // the heading term is exercised
  // And the full energy's gradient, phantoms included, with the curvature penalty.
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<Vec2> points;
    for (int i = 0; i < 9; ++i) points.emplace_back(2.0 + 2.0 * i + 0.5 * v(rng), y(rng));
    std::vector<Vec2> gradient;
    optimizer.energy(points, 2.0, 20.0, &gradient);
    for (size_t i = 0; i < points.size(); ++i)
      for (int axis = 0; axis < 2; ++axis) {
        std::vector<Vec2> plus = points, minus = points;
        plus[i][axis] += 1e-6;
        minus[i][axis] -= 1e-6;
        const double fd =
            (optimizer.energy(plus, 2.0, 20.0).total - optimizer.energy(minus, 2.0, 20.0).total) / 2e-6;
        EXPECT_NEAR(gradient[i][axis], fd, 1e-3 * (1.0 + std::abs(fd))) << "point " << i << " axis " << axis;
      }
  }
}

TEST(BSplineOptimizerVehicle, CarOnTheDriveCourseOuterLaneIsDrivable) {
  const auto world =
      std::make_shared<CollisionWorld>(load_scene(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml"));
  const BSplineOptimizer optimizer(world, car_options());
  const BSplineOptimizationResult r = optimizer.optimize(drive_course_lane(), 0.0, std::nullopt);
  EXPECT_TRUE(r.input_collision_free);
  expect_drivable(*world, r);
  EXPECT_NEAR(r.spline->heading(0.0), 0.0, 1e-9);
}

TEST(BSplineOptimizerVehicle, CarThroughA90DegreeCornerOfATwoLaneRoad) {
  // A 7 m road: east along y in [0, 7], north along x in [23, 30]; the inside of the corner is solid.
  const auto world = std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {30, 30}}, car(),
                                                      std::vector<StaticObstacle>{box(0, 7, 23, 30)});
  const std::vector<Vec2> raw{{3.0, 1.75}, {24.0, 1.75}, {28.25, 6.0}, {28.25, 27.0}};
  const BSplineOptimizer optimizer(world, car_options());
  const BSplineOptimizationResult r = optimizer.optimize(raw, 0.0, M_PI / 2);
  expect_drivable(*world, r);
  EXPECT_NEAR(r.spline->heading(r.spline->max_parameter()), M_PI / 2, 1e-9);
}

// A car replanning in a bend leaves with its own curvature: the optimized curve's curvature at the start
// (the oracle: circles through its points a few millimetres apart) is the given one, clamped to the
// constraint's bound kappa_max (1 - curvature_margin) beyond it; the curve stays drivable.
TEST(BSplineOptimizerVehicle, AStartCurvatureIsLeftWith) {
  const auto world = std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {30, 30}}, car(),
                                                      std::vector<StaticObstacle>{box(0, 7, 23, 30)});
  const std::vector<Vec2> raw{{3.0, 1.75}, {24.0, 1.75}, {28.25, 6.0}, {28.25, 27.0}};
  const BSplineOptimizer optimizer(world, car_options());
  for (const double kappa : {0.05, -0.04, 0.3}) {
    const BSplineOptimizationResult r = optimizer.optimize(raw, 0.0, M_PI / 2, {}, kappa);
    expect_drivable(*world, r);
    // The circles through the points 0, 2, 4 mm and 4, 6, 8 mm along the curve read kappa at 2 and 6 mm
    // (here up to 1.3 1/m^2 of dkappa/ds), extrapolated linearly to 0.
    const std::vector<double> us = r.spline->arc_length_parameters(0.002);
    ASSERT_GE(us.size(), 5u);
    const auto circle = [&](int i) {
      const Vec2 a = r.spline->position(us[i]), b = r.spline->position(us[i + 1]),
                 c = r.spline->position(us[i + 2]);
      return 2.0 * cross(b - a, c - b) / ((b - a).norm() * (c - b).norm() * (c - a).norm());
    };
    const double fd = 1.5 * circle(0) - 0.5 * circle(2);
    double margin = car_options().curvature_margin;  // the returned attempt's (doubled per retry)
    for (int k = 1; k < r.attempts; ++k) margin = std::min(0.5, std::max(2.0 * margin, 0.01));
    const double expected = std::min(kappa, kCarKappaMax * (1.0 - margin));
    EXPECT_NEAR(fd, expected, 2e-3) << kappa;
    EXPECT_NEAR(r.spline->heading(0.0), 0.0, 1e-9);
  }
  EXPECT_THROW(optimizer.optimize(raw, std::nullopt, std::nullopt, {}, 0.1), std::invalid_argument);
}

TEST(BSplineOptimizerVehicle, CarSwervesAroundADoubleParkedCarInANarrowAisle) {
  // A 4 m aisle between two rows of perpendicular parking (cars 5 x 1.9 m, 0.6 m apart) and a
  // car standing 0.8 m into the aisle.
  std::vector<StaticObstacle> obstacles;
  for (int k = 0; k < 14; ++k) {
    const double x0 = 2.0 + 2.5 * k;
    obstacles.push_back(box(x0, 0.0, x0 + 1.9, 5.0));
    obstacles.push_back(box(x0, 9.0, x0 + 1.9, 14.0));
  }
  obstacles.push_back(box(18.0, 5.0, 22.0, 5.8));
  const auto world = std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {40, 14}}, car(), obstacles);
  const std::vector<Vec2> raw{{3.0, 7.0}, {15.0, 7.0}, {18.0, 7.6}, {22.0, 7.6}, {25.0, 7.0}, {37.0, 7.0}};
  const BSplineOptimizer optimizer(world, car_options());
  const BSplineOptimizationResult r = optimizer.optimize(raw, 0.0, std::nullopt);
  EXPECT_TRUE(r.input_collision_free);
  expect_drivable(*world, r);
}

TEST(BSplineOptimizerVehicle, UnreachableCurvatureLimitIsReportedWithTheBestCollisionFreeCurve) {
  const auto world = std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {30, 30}}, car(),
                                                      std::vector<StaticObstacle>{box(0, 7, 23, 30)});
  BSplineOptimizerOptions o = car_options();
  o.max_curvature = 0.02;  // a 50 m radius does not fit a 7 m road's corner
  o.max_attempts = 2;
  const BSplineOptimizer optimizer(world, o);
  const BSplineOptimizationResult r =
      optimizer.optimize({{3.0, 1.75}, {24.0, 1.75}, {28.25, 6.0}, {28.25, 27.0}}, 0.0, M_PI / 2);
  ASSERT_EQ(r.outcome, SmoothingOutcome::CurvatureLimitNotMet) << to_string(r.outcome);
  ASSERT_TRUE(r.spline.has_value());
  EXPECT_FALSE(r.within_curvature_limit);
  EXPECT_GT(r.peak_curvature, 0.02);
  EXPECT_EQ(dense_check(*world, *r.spline).invalid_poses, 0);
  EXPECT_NEAR(r.peak_curvature, BSplineOptimizer::peak_curvature(*r.spline), 1e-12);
}

TEST(BSplineOptimizerVehicle, TimeLimitReturnsTheInputAndSaysSo) {
  const auto world =
      std::make_shared<CollisionWorld>(load_scene(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml"));
  BSplineOptimizerOptions o = car_options();
  o.time_limit = 1e-9;
  const BSplineOptimizer optimizer(world, o);
  const std::vector<Vec2> lane = drive_course_lane();
  const BSplineOptimizationResult r = optimizer.optimize(lane, 0.0, std::nullopt);
  EXPECT_EQ(r.outcome, SmoothingOutcome::TimeLimitReached);
  EXPECT_TRUE(r.time_limit_reached);
  EXPECT_FALSE(r.spline.has_value());
  EXPECT_EQ(r.path, lane);
  EXPECT_EQ(to_string(r.outcome), "time_limit_reached");
}

TEST(BSplineOptimizerVehicle, CurvatureLimitHoldsAsAConstraintWithoutThePenalty) {
  // A disk robot on a zig-zag raw path: without a limit the curve bends at over 0.5 1/m.
  const auto world =
      std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {10, 10}}, Footprint::disk(0.2),
                                       std::vector<StaticObstacle>{{Circle{{5.0, 5.0}, 1.0}, ""}});
  const std::vector<Vec2> raw{{1.0, 1.0}, {3.0, 3.2}, {2.2, 4.0}, {3.0, 6.5}, {5.0, 7.0}, {9.0, 8.5}};
  BSplineOptimizerOptions free;
  free.lambda = 2.0;
  const BSplineOptimizationResult unlimited = BSplineOptimizer(world, free).optimize(raw);
  ASSERT_TRUE(unlimited.spline.has_value());
  ASSERT_GT(dense_check(*world, *unlimited.spline).max_fd_curvature, 0.5);
  for (BSplineConstrainedSolver solver :
       {BSplineConstrainedSolver::AugmentedLagrangianLbfgs, BSplineConstrainedSolver::Slsqp}) {
    BSplineOptimizerOptions limited = free;
    limited.max_curvature = 0.4;
    limited.curvature_weight = 0.0;  // the constraint alone
    limited.constrained_solver = solver;
    const BSplineOptimizationResult r = BSplineOptimizer(world, limited).optimize(raw);
    ASSERT_TRUE(r.outcome == SmoothingOutcome::Optimized ||
                r.outcome == SmoothingOutcome::OptimizedAfterRetry)
        << to_string(r.outcome) << " " << to_string(solver);
    const DenseCheck check = dense_check(*world, *r.spline);
    EXPECT_EQ(check.invalid_poses, 0) << to_string(solver);
    EXPECT_LE(check.max_fd_curvature, 0.4 * 1.001) << to_string(solver);
    EXPECT_TRUE(r.within_curvature_limit) << to_string(solver);
  }
}

}  // namespace
}  // namespace amrrt
