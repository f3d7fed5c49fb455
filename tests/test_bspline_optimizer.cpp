#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/path_optimization/path_metrics.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

StaticObstacle box(double x0, double y0, double x1, double y1) {
  return {OrientedBox{{0.5 * (x0 + x1), 0.5 * (y0 + y1)}, x1 - x0, y1 - y0, 0.0}, ""};
}

// 10 m x 10 m with a disk robot and three kinds of obstacle.
std::shared_ptr<const CollisionWorld> mixed_world() {
  std::vector<StaticObstacle> obstacles{
      {Circle{{5.0, 5.0}, 1.0}, "disk"},
      {OrientedBox{{2.5, 7.5}, 2.0, 1.0, 0.4}, "box"},
      {Polygon{{{7.0, 1.0}, {9.0, 1.5}, {8.0, 3.0}}}, "triangle"},
  };
  return std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {10, 10}}, Footprint::disk(0.2), obstacles);
}

// Dense check independent of BSplineOptimizer::verify: footprint poses every ~1 mm of curve.
double dense_min_clearance(const CollisionWorld& world, const BSpline2d& spline, bool* all_valid) {
  double min_clearance = std::numeric_limits<double>::infinity();
  *all_valid = true;
  const int per_segment = 400;
  const int samples = spline.num_segments() * per_segment;
  for (int i = 0; i <= samples; ++i) {
    const double u = spline.max_parameter() * i / samples;
    const Vec2 p = spline.position(u);
    const Pose2 pose{p.x(), p.y(), spline.heading(u)};
    if (!world.is_valid(pose)) *all_valid = false;
    min_clearance = std::min(min_clearance, world.clearance(pose));
  }
  return min_clearance;
}

TEST(ObstacleDistanceField, MatchesPointClearanceAndHasConsistentGradient) {
  const auto world = mixed_world();
  const ObstacleDistanceField field(*world, 0.05);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(0.3, 9.7);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec2 p(coord(rng), coord(rng));
    Vec2 g;
    const double d = field.distance(p, &g);
    // Interpolation error is small away from corners and the medial axis; 1 cm covers both.
    EXPECT_NEAR(d, world->point_clearance(p), 0.01) << p.transpose();
    const double h = 1e-6;
    const double gx = (field.distance(p + Vec2(h, 0)) - field.distance(p - Vec2(h, 0))) / (2 * h);
    const double gy = (field.distance(p + Vec2(0, h)) - field.distance(p - Vec2(0, h))) / (2 * h);
    EXPECT_NEAR(g.x(), gx, 1e-5);
    EXPECT_NEAR(g.y(), gy, 1e-5);
    ++compared;
  }
  EXPECT_EQ(compared, 300);
  // Exact at grid nodes (the grid starts two cells outside the bounds).
  EXPECT_NEAR(field.distance({1.0, 1.0}), world->point_clearance({1.0, 1.0}), 1e-12);
  // Beyond the grid the value keeps falling.
  EXPECT_LT(field.distance({-5.0, 3.0}), field.distance({-1.0, 3.0}));
  EXPECT_THROW(ObstacleDistanceField(*world, 0.0), std::invalid_argument);
}

TEST(BSplineOptimizer, PotentialIsC1AtTheCutoffsAndDecreasing) {
  BSplineOptimizerOptions options;
  options.influence_distance = 1.0;
  const BSplineOptimizer optimizer(mixed_world(), options);
  double previous = std::numeric_limits<double>::infinity();
  for (double d = -0.5; d <= 1.5; d += 0.001) {
    double derivative = 0.0;
    const double phi = optimizer.potential(d, &derivative);
    EXPECT_LE(phi, previous + 1e-12);
    EXPECT_LE(derivative, 0.0);
    previous = phi;
    const double h = 1e-7;
    EXPECT_NEAR(derivative, (optimizer.potential(d + h) - optimizer.potential(d - h)) / (2 * h),
                1e-4 * (1.0 + std::abs(derivative)))
        << d;
  }
  EXPECT_EQ(optimizer.potential(1.0), 0.0);
  EXPECT_NEAR(optimizer.potential(0.5), 1.0, 1e-12);  // (1/0.5 - 1/1)^2
  // Continuous across d_c = d0 / 10 from both sides.
  EXPECT_NEAR(optimizer.potential(0.1 - 1e-9), optimizer.potential(0.1 + 1e-9), 1e-4);
}

// Relative-plus-absolute tolerance for the analytic gradient against central differences
// (h = 1e-6 m): the truncation error is ~h^2 * |E'''| and the roundoff ~1e-16 |E| / h.
constexpr double kGradientTolerance = 1e-4;

void expect_gradient_matches(const BSplineOptimizer& optimizer, const std::vector<Vec2>& points,
                             double lambda) {
  // A reference length near the random curves' length keeps both terms of E comparable.
  const double reference_length = 20.0;
  std::vector<Vec2> gradient;
  optimizer.energy(points, lambda, reference_length, &gradient);
  ASSERT_EQ(gradient.size(), points.size());
  const double h = 1e-6;
  for (size_t i = 0; i < points.size(); ++i)
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<Vec2> plus = points, minus = points;
      plus[i][axis] += h;
      minus[i][axis] -= h;
      const double fd = (optimizer.energy(plus, lambda, reference_length).total -
                         optimizer.energy(minus, lambda, reference_length).total) /
                        (2 * h);
      EXPECT_NEAR(gradient[i][axis], fd, kGradientTolerance * (1.0 + std::abs(fd)))
          << "control point " << i << " axis " << axis;
    }
}

TEST(BSplineOptimizer, GradientMatchesFiniteDifferencesAtRandomControlPoints) {
  const auto world = mixed_world();
  BSplineOptimizerOptions plain;
  plain.influence_distance = 1.5;
  BSplineOptimizerOptions with_curvature = plain;
  with_curvature.max_curvature = 0.5;
  with_curvature.curvature_weight = 2.0;
  const BSplineOptimizer a(world, plain), b(world, with_curvature);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> coord(0.5, 9.5);
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<Vec2> points;
    for (int i = 0; i < 9; ++i) points.emplace_back(coord(rng), coord(rng));
    // Random control points put parts of the curve inside obstacles: all branches of phi are used.
    expect_gradient_matches(a, points, 3.0);
    expect_gradient_matches(b, points, 3.0);
    EXPECT_GT(b.energy(points, 3.0, 20.0).curvature, 0.0);
  }
}

TEST(BSplineOptimizer, EnergyOfAStraightUniformCurveAwayFromObstaclesIsOne) {
  // Control points evenly spaced on a line: |dC/ds| = curve length everywhere, so L = length^2
  // and E = L / l^2 = 1 for l = the curve's length; P = 0 beyond d0 from every obstacle.
  const BSplineOptimizer optimizer(mixed_world());
  std::vector<Vec2> points;
  for (int i = 0; i < 8; ++i) points.emplace_back(5.0 + 0.5 * i, 9.0);  // > d0 from all obstacles
  const double length = 0.5 * (points.size() - 3);                      // the curve spans P_1..P_n-2
  const BSplineEnergy e = optimizer.energy(points, 0.25, length);
  EXPECT_NEAR(e.length, length * length, 1e-12);
  EXPECT_EQ(e.potential, 0.0);
  EXPECT_NEAR(e.total, 1.0, 1e-12);
  EXPECT_NEAR(optimizer.energy(points, 0.25, 2.0 * length).total, 0.25, 1e-12);
  EXPECT_THROW(optimizer.energy(points, 0.25, 0.0), std::invalid_argument);
}

// The mixed world with every length multiplied by `scale`.
std::shared_ptr<const CollisionWorld> scaled_mixed_world(double scale) {
  std::vector<StaticObstacle> obstacles{
      {Circle{scale * Vec2(5.0, 5.0), scale * 1.0}, "disk"},
      {OrientedBox{scale * Vec2(2.5, 7.5), scale * 2.0, scale * 1.0, 0.4}, "box"},
      {Polygon{{scale * Vec2(7.0, 1.0), scale * Vec2(9.0, 1.5), scale * Vec2(8.0, 3.0)}}, "triangle"},
  };
  return std::make_shared<CollisionWorld>(Bounds2{{0, 0}, scale * Vec2(10, 10)}, Footprint::disk(scale * 0.2),
                                          obstacles);
}

BSplineOptimizerOptions scaled_options(double scale) {
  BSplineOptimizerOptions o;
  o.influence_distance *= scale;
  o.control_point_spacing *= scale;
  o.heading_lead *= scale;
  o.distance_field_resolution *= scale;
  o.verification_tolerance *= scale;
  o.max_curvature = 0.3 / scale;  // also exercises the (relative) curvature term
  return o;
}

TEST(BSplineOptimizer, EnergyIsScaleFree) {
  // Scaling the world, the control points, the reference length and every length option by
  // one factor leaves E and each of its dimensionless parts unchanged.
  const std::vector<Vec2> points{{0.5, 0.8}, {1.0, 1.0}, {2.5, 3.0}, {3.8, 4.1}, {3.9, 5.8},
                                 {4.7, 7.9}, {7.0, 8.8}, {9.0, 9.0}, {9.5, 9.1}};
  const BSplineOptimizer unit(scaled_mixed_world(1.0), scaled_options(1.0));
  const BSplineEnergy e1 = unit.energy(points, 0.25, 12.0);
  ASSERT_GT(e1.potential, 0.0);  // the curve passes within d0 of the disk
  ASSERT_GT(e1.curvature, 0.0);
  for (double scale : {0.5, 3.0}) {
    const BSplineOptimizer scaled(scaled_mixed_world(scale), scaled_options(scale));
    std::vector<Vec2> scaled_points;
    for (const Vec2& p : points) scaled_points.push_back(scale * p);
    const BSplineEnergy e = scaled.energy(scaled_points, 0.25, scale * 12.0);
    EXPECT_NEAR(e.total, e1.total, 1e-9 * e1.total) << "scale " << scale;
    EXPECT_NEAR(e.potential, e1.potential, 1e-9 * e1.potential) << "scale " << scale;
    EXPECT_NEAR(e.curvature, e1.curvature, 1e-9 * e1.curvature) << "scale " << scale;
    EXPECT_NEAR(e.length, scale * scale * e1.length, 1e-9 * scale * scale * e1.length) << "scale " << scale;
  }
}

// scaled_options solved to convergence, so that the minimum, not where the solver happened to
// stop, is compared.
BSplineOptimizerOptions converged_scaled_options(double scale) {
  BSplineOptimizerOptions o = scaled_options(scale);
  o.relative_tolerance = 1e-12;
  o.max_evaluations = 5000;
  return o;
}

TEST(BSplineOptimizer, ScaledSceneAndPathGiveTheScaledCurve) {
  const std::vector<Vec2> raw{{1.0, 1.0}, {3.6, 4.2}, {3.7, 5.9}, {4.6, 8.0}, {9.0, 9.0}};
  const BSplineOptimizer unit(scaled_mixed_world(1.0), converged_scaled_options(1.0));
  const BSplineOptimizationResult r1 = unit.optimize(raw);
  ASSERT_TRUE(r1.spline.has_value());
  const std::vector<Vec2>& cp1 = r1.spline->control_points();
  for (double scale : {0.5, 3.0}) {
    const BSplineOptimizer scaled(scaled_mixed_world(scale), converged_scaled_options(scale));
    std::vector<Vec2> scaled_raw;
    for (const Vec2& p : raw) scaled_raw.push_back(scale * p);
    const BSplineOptimizationResult r = scaled.optimize(scaled_raw);
    ASSERT_TRUE(r.spline.has_value()) << "scale " << scale;
    EXPECT_EQ(r.outcome, r1.outcome);
    const std::vector<Vec2>& cp = r.spline->control_points();
    ASSERT_EQ(cp.size(), cp1.size()) << "scale " << scale;
    // Same minimum up to the solver's convergence and rounding: 1 mm on a 10 m map.
    double worst = 0.0;
    for (size_t i = 0; i < cp.size(); ++i) worst = std::max(worst, (cp[i] / scale - cp1[i]).norm());
    EXPECT_LT(worst, 0.001) << "scale " << scale;
    EXPECT_NEAR(r.final_energy.total, r1.final_energy.total, 1e-4 * r1.final_energy.total)
        << "scale " << scale;
  }
  // The unnormalised energy of the paper would make lambda act 1 / scale^2 as strongly: the
  // curve's shape would change with the scale. A control: lambda x 9 at scale 1 moves the curve.
  BSplineOptimizerOptions stronger = converged_scaled_options(1.0);
  stronger.lambda *= 9.0;
  const BSplineOptimizationResult r9 = BSplineOptimizer(scaled_mixed_world(1.0), stronger).optimize(raw);
  ASSERT_TRUE(r9.spline.has_value());
  double moved = 0.0;
  for (size_t i = 0; i < cp1.size(); ++i)
    moved = std::max(moved, (r9.spline->control_points()[i] - cp1[i]).norm());
  EXPECT_GT(moved, 0.05);
}

TEST(BSplineOptimizer, OptimizedCurveIsCollisionFreePerAnIndependentDenseCheck) {
  const auto world = mixed_world();
  const BSplineOptimizer optimizer(world);
  // A raw path passing 15 cm from the disk with a sharp turn, as an RRT* path does.
  const std::vector<Vec2> raw{{1.0, 1.0}, {3.6, 4.2}, {3.7, 5.9}, {4.6, 8.0}, {9.0, 9.0}};
  const BSplineOptimizationResult r = optimizer.optimize(raw);
  ASSERT_NE(r.outcome, SmoothingOutcome::ReturnedInput) << r.solver_status;
  ASSERT_TRUE(r.spline.has_value());
  bool all_valid = false;
  const double clearance = dense_min_clearance(*world, *r.spline, &all_valid);
  EXPECT_TRUE(all_valid);
  EXPECT_GT(clearance, 0.0);
  EXPECT_LT(r.final_energy.total, r.initial_energy.total);
  // Interpolates start and goal.
  EXPECT_LT((r.spline->position(0.0) - raw.front()).norm(), 1e-9);
  EXPECT_LT((r.spline->position(r.spline->max_parameter()) - raw.back()).norm(), 1e-9);
  // The returned polyline's chords are collision-free too.
  for (size_t i = 1; i < r.path.size(); ++i)
    EXPECT_TRUE(world->is_motion_valid({r.path[i - 1].x(), r.path[i - 1].y(), 0.0},
                                       {r.path[i].x(), r.path[i].y(), 0.0}));
}

TEST(BSplineOptimizer, LargerLambdaDoesNotReduceMinimumClearance) {
  const auto world =
      std::make_shared<CollisionWorld>(Bounds2{{0, 0}, {10, 10}}, Footprint::disk(0.1),
                                       std::vector<StaticObstacle>{{Circle{{5.0, 5.0}, 1.0}, "disk"}});
  const std::vector<Vec2> raw{{2.0, 5.0}, {5.0, 6.3}, {8.0, 5.0}};  // passes 9 cm from the disk
  double previous_clearance = -1.0, previous_length = 0.0;
  for (double lambda : {0.1, 1.0, 10.0}) {
    BSplineOptimizerOptions options;
    options.lambda = lambda;
    options.influence_distance = 1.0;
    options.max_attempts = 1;
    const BSplineOptimizer optimizer(world, options);
    const BSplineOptimizationResult r = optimizer.optimize(raw);
    ASSERT_EQ(r.outcome, SmoothingOutcome::Optimized) << "lambda " << lambda;
    const PathMetrics m = compute_path_metrics(r.spline->resample(0.02), world.get(), 0.02);
    EXPECT_GE(*m.min_clearance, previous_clearance - 1e-3) << "lambda " << lambda;
    EXPECT_GE(m.length, previous_length - 1e-3) << "lambda " << lambda;
    previous_clearance = *m.min_clearance;
    previous_length = m.length;
  }
  EXPECT_GT(previous_clearance, 0.3);  // lambda = 10 keeps well away from the disk
}

TEST(BSplineOptimizer, ReturnsTheInputWhenNoSmoothCurveFits) {
  // An L-shaped corridor only 1 mm wider than the robot: any smooth curve through the corner
  // either leaves the corridor or comes closer than the verification tolerance.
  const double w = 0.2 + 0.0005;  // half-width
  const auto world = std::make_shared<CollisionWorld>(
      Bounds2{{0, 0}, {4, 4}}, Footprint::disk(0.2),
      std::vector<StaticObstacle>{box(0, 0, 4, 1 - w), box(0, 1 + w, 3 - w, 4), box(3 + w, 1 - w, 4, 4)});
  const std::vector<Vec2> raw{{0.5, 1.0}, {3.0, 1.0}, {3.0, 3.5}};
  BSplineOptimizerOptions options;
  options.max_attempts = 2;
  const BSplineOptimizer optimizer(world, options);
  const BSplineOptimizationResult r = optimizer.optimize(raw);
  EXPECT_EQ(r.outcome, SmoothingOutcome::ReturnedInput);
  EXPECT_EQ(r.attempts, 2);
  EXPECT_FALSE(r.spline.has_value());
  EXPECT_EQ(r.path, raw);
}

TEST(BSplineOptimizer, CollidingInputIsAStatusAndMalformedInputThrows) {
  const auto world = mixed_world();
  const BSplineOptimizer optimizer(world);
  // Straight through the disk: the input collides, but the potential pushes the curve around it.
  const BSplineOptimizationResult around = optimizer.optimize({{1.0, 5.0}, {9.0, 5.0}});
  EXPECT_FALSE(around.input_collision_free);
  ASSERT_TRUE(around.spline.has_value());
  bool all_valid = false;
  dense_min_clearance(*world, *around.spline, &all_valid);
  EXPECT_TRUE(all_valid);
  // Through a wall across the map: nothing collision-free exists.
  const BSplineOptimizer walled(std::make_shared<CollisionWorld>(
      Bounds2{{0, 0}, {10, 10}}, Footprint::disk(0.2), std::vector<StaticObstacle>{box(4.5, 0, 5.5, 10)}));
  const BSplineOptimizationResult r = walled.optimize({{1.0, 5.0}, {9.0, 5.0}});
  EXPECT_EQ(r.outcome, SmoothingOutcome::InputInCollision);
  EXPECT_FALSE(r.input_collision_free);
  EXPECT_FALSE(r.spline.has_value());
  EXPECT_TRUE(r.path.empty());
  EXPECT_EQ(to_string(r.outcome), "input_in_collision");
  EXPECT_THROW(optimizer.optimize({{1.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(optimizer.optimize({{1.0, 1.0}, {1.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(optimizer.optimize({{1.0, 1.0}, {2.0, NAN}}), std::invalid_argument);
  EXPECT_THROW(optimizer.optimize({{1.0, 1.0}, {2.0, 1.0}}, INFINITY), std::invalid_argument);
  BSplineOptimizerOptions bad;
  bad.quadrature_points = 1;
  EXPECT_THROW(BSplineOptimizer(world, bad), std::invalid_argument);
  bad = {};
  bad.lambda = -1.0;
  EXPECT_THROW(BSplineOptimizer(world, bad), std::invalid_argument);
  EXPECT_THROW(BSplineOptimizer(nullptr), std::invalid_argument);
}

TEST(BSplineOptimizer, GivenHeadingsAreKept) {
  const auto world = mixed_world();
  const BSplineOptimizer optimizer(world);
  const BSplineOptimizationResult r = optimizer.optimize({{1.0, 1.0}, {4.0, 2.0}, {8.0, 6.0}}, 0.0, M_PI / 2);
  ASSERT_TRUE(r.spline.has_value());
  EXPECT_NEAR(r.spline->heading(0.0), 0.0, 1e-9);
  EXPECT_NEAR(r.spline->heading(r.spline->max_parameter()), M_PI / 2, 1e-9);
}

// scenes/bug.yaml: the start lies in a trap open to the west, so the route leaves westward.
std::vector<Vec2> bug_route() {
  return {{4.2, 6.0}, {2.2, 6.0}, {2.0, 8.4}, {6.4, 8.4}, {9.6, 7.6}, {10.6, 5.2}};
}

TEST(BSplineOptimizer, WithoutHeadingsTheCurveNeverReversesNearItsEnds) {
  const auto world =
      std::make_shared<CollisionWorld>(load_scene(std::string(AMRRT_SCENES_DIR) + "/bug.yaml"));
  const BSplineOptimizer optimizer(world);
  const std::vector<Vec2> route = bug_route();
  const BSplineOptimizationResult r = optimizer.optimize(route);
  ASSERT_TRUE(r.input_collision_free);
  ASSERT_TRUE(r.spline.has_value()) << to_string(r.outcome);
  // Points 1 cm apart along the curve: consecutive steps never turn by more than 0.1 rad (a
  // cusp turns by pi), and the first and last half metre head along the route's end edges.
  const std::vector<Vec2> points = r.spline->resample(0.01);
  double largest_turn = 0.0;
  for (size_t i = 2; i < points.size(); ++i) {
    const Vec2 a = points[i - 1] - points[i - 2], b = points[i] - points[i - 1];
    largest_turn = std::max(largest_turn, std::abs(std::atan2(cross(a, b), a.dot(b))));
  }
  EXPECT_LT(largest_turn, 0.1);
  const Vec2 first_edge = (route[1] - route[0]).normalized();
  const Vec2 last_edge = (route.back() - route[route.size() - 2]).normalized();
  for (size_t i = 1; i <= 50; ++i) {
    EXPECT_GT((points[i] - points[i - 1]).normalized().dot(first_edge), 0.9) << i;
    EXPECT_GT((points[points.size() - i] - points[points.size() - i - 1]).normalized().dot(last_edge), 0.9)
        << i;
  }
}

TEST(BSplineOptimizer, OnlyAStartHeadingLeavesTheEndFree) {
  const auto world = mixed_world();
  const BSplineOptimizer optimizer(world);
  const std::vector<Vec2> raw{{1.0, 1.0}, {4.0, 2.0}, {8.0, 6.0}};
  const BSplineOptimizationResult start_only = optimizer.optimize(raw, 0.3, std::nullopt);
  ASSERT_TRUE(start_only.spline.has_value());
  EXPECT_NEAR(start_only.spline->heading(0.0), 0.3, 1e-9);
  // The free end arrives roughly along the last edge (45 degrees), not at a heading it was never given.
  const double free_end = start_only.spline->heading(start_only.spline->max_parameter());
  EXPECT_NEAR(free_end, M_PI / 4, 0.3);
  const BSplineOptimizationResult forced = optimizer.optimize(raw, 0.3, M_PI / 2);
  ASSERT_TRUE(forced.spline.has_value());
  EXPECT_NEAR(forced.spline->heading(forced.spline->max_parameter()), M_PI / 2, 1e-9);
  EXPECT_GT(std::abs(M_PI / 2 - free_end), 0.4);
  // And only a goal heading leaves the start free.
  const BSplineOptimizationResult goal_only = optimizer.optimize(raw, std::nullopt, M_PI / 2);
  ASSERT_TRUE(goal_only.spline.has_value());
  EXPECT_NEAR(goal_only.spline->heading(0.0), std::atan2(1.0, 3.0), 0.3);
  EXPECT_GT(std::abs(goal_only.spline->heading(0.0) - 0.3), 0.1);
  EXPECT_NEAR(goal_only.spline->heading(goal_only.spline->max_parameter()), M_PI / 2, 1e-9);
}

TEST(ObstacleDistanceField, NarrowBandIsExactWithinTheBandAndBoundedBeyond) {
  // A large sparse map: most nodes are far from the two obstacles and the walls.
  const auto world = std::make_shared<CollisionWorld>(
      Bounds2{{0, 0}, {60, 40}}, Footprint::disk(0.2),
      std::vector<StaticObstacle>{{Circle{{20.0, 20.0}, 3.0}, "disk"}, box(35, 10, 45, 30)});
  const double band = 1.0;
  const ObstacleDistanceField full(*world, 0.1), banded(*world, 0.1, band);
  EXPECT_EQ(full.num_exact_nodes(), full.num_nodes());
  EXPECT_LT(banded.num_exact_nodes(), banded.num_nodes() / 3);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> x(-0.2, 60.2), y(-0.2, 40.2);
  int near = 0;
  for (int i = 0; i < 20000; ++i) {
    // Grid nodes (the grid starts two cells outside the bounds at -0.2).
    const Vec2 node(-0.2 + 0.1 * std::round((x(rng) + 0.2) / 0.1),
                    -0.2 + 0.1 * std::round((y(rng) + 0.2) / 0.1));
    const double exact = world->point_clearance(node), value = banded.distance(node);
    if (std::abs(exact) <= band) {
      ++near;
      EXPECT_NEAR(value, exact, 1e-9) << node.transpose();
    } else {
      EXPECT_GT(value * exact, 0.0) << node.transpose();  // same sign
      EXPECT_GT(std::abs(value), band - 1e-9) << node.transpose();
    }
  }
  EXPECT_GT(near, 500);
}

}  // namespace
}  // namespace amrrt
