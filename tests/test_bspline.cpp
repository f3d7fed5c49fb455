#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "amrrt/path_optimization/bspline.hpp"

namespace amrrt {
namespace {

using Vec = Eigen::Vector2d;

std::vector<Vec> random_points(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-5.0, 5.0);
  std::vector<Vec> p;
  for (int i = 0; i < n; ++i) p.emplace_back(coord(rng), coord(rng));
  return p;
}

TEST(CubicBSplineBasis, PartitionOfUnityAndDerivativeSums) {
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    const auto f = CubicBSplineBasis<double>::values(t);
    const auto d1 = CubicBSplineBasis<double>::first_derivatives(t);
    const auto d2 = CubicBSplineBasis<double>::second_derivatives(t);
    EXPECT_NEAR(f[0] + f[1] + f[2] + f[3], 1.0, 1e-15);
    EXPECT_NEAR(d1[0] + d1[1] + d1[2] + d1[3], 0.0, 1e-15);
    EXPECT_NEAR(d2[0] + d2[1] + d2[2] + d2[3], 0.0, 1e-15);
    for (double v : f) EXPECT_GE(v, 0.0);
  }
  // Eq. 10 at the knots: (1/6, 4/6, 1/6, 0) at t = 0.
  const auto f0 = CubicBSplineBasis<double>::values(0.0);
  EXPECT_NEAR(f0[0], 1.0 / 6, 1e-15);
  EXPECT_NEAR(f0[1], 4.0 / 6, 1e-15);
  EXPECT_NEAR(f0[2], 1.0 / 6, 1e-15);
  EXPECT_NEAR(f0[3], 0.0, 1e-15);
}

TEST(CubicBSplineBasis, DerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  for (double t : {0.05, 0.3, 0.5, 0.77, 0.95}) {
    const auto fp = CubicBSplineBasis<double>::values(t + h), fm = CubicBSplineBasis<double>::values(t - h);
    const auto d1 = CubicBSplineBasis<double>::first_derivatives(t);
    const auto d1p = CubicBSplineBasis<double>::first_derivatives(t + h);
    const auto d1m = CubicBSplineBasis<double>::first_derivatives(t - h);
    const auto d2 = CubicBSplineBasis<double>::second_derivatives(t);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(d1[k], (fp[k] - fm[k]) / (2 * h), 1e-8);
      EXPECT_NEAR(d2[k], (d1p[k] - d1m[k]) / (2 * h), 1e-8);
    }
  }
}

TEST(UniformCubicBSpline, CurveDerivativesMatchFiniteDifferencesAndAreContinuousAtKnots) {
  const BSpline2d spline(random_points(9, 7));
  ASSERT_EQ(spline.num_segments(), 6);
  const double h = 1e-6;
  for (double u : {0.1, 0.9, 1.5, 2.25, 3.7, 5.99}) {
    const Vec fd1 = (spline.position(u + h) - spline.position(u - h)) / (2 * h);
    const Vec fd2 = (spline.first_derivative(u + h) - spline.first_derivative(u - h)) / (2 * h);
    EXPECT_LT((spline.first_derivative(u) - fd1).norm(), 1e-7) << "u=" << u;
    EXPECT_LT((spline.second_derivative(u) - fd2).norm(), 1e-7) << "u=" << u;
  }
  // C^2 at the interior knots: the two adjacent segments agree.
  const double e = 1e-9;
  for (int knot = 1; knot < spline.num_segments(); ++knot) {
    EXPECT_LT((spline.position(knot - e) - spline.position(knot + e)).norm(), 1e-7);
    EXPECT_LT((spline.first_derivative(knot - e) - spline.first_derivative(knot + e)).norm(), 1e-7);
    EXPECT_LT((spline.second_derivative(knot - e) - spline.second_derivative(knot + e)).norm(), 1e-6);
  }
}

TEST(UniformCubicBSpline, RejectsTooFewOrNonFiniteControlPoints) {
  EXPECT_THROW(BSpline2d(random_points(3, 1)), std::invalid_argument);
  auto p = random_points(5, 1);
  p[2].x() = std::nan("");
  EXPECT_THROW(BSpline2d{p}, std::invalid_argument);
}

TEST(UniformCubicBSpline, CollinearEquallySpacedControlPointsGiveAStraightUniformLine) {
  std::vector<Vec> p;
  for (int i = 0; i < 6; ++i) p.emplace_back(1.0 + 0.5 * i, 2.0);
  const BSpline2d spline(p);
  // A linear function is reproduced: C(u) = P_1 + 0.5 u (1, 0).
  for (double u : {0.0, 0.4, 1.0, 2.6, 3.0}) {
    EXPECT_LT((spline.position(u) - Vec(1.5 + 0.5 * u, 2.0)).norm(), 1e-14);
    EXPECT_NEAR(spline.curvature(u), 0.0, 1e-12);
    EXPECT_NEAR(spline.heading(u), 0.0, 1e-12);
  }
  EXPECT_NEAR(spline.arc_length(), 1.5, 1e-12);
}

TEST(UniformCubicBSpline, CircleApproximationHasCurvatureOneOverRadius) {
  // Control points on a circle of radius rho: the spline is a circle of radius
  // (2 + cos(a)) / 3 * rho to first order, with a the angular step; for small steps its
  // curvature approaches 1 / radius. Closed: wrap three extra points.
  const double radius = 2.0;
  const int n = 64;
  const double step = 2 * M_PI / n;
  std::vector<Vec> p;
  for (int i = 0; i < n + 3; ++i) p.emplace_back(radius * std::cos(i * step), radius * std::sin(i * step));
  const BSpline2d spline(p);
  const double expected_radius = radius * (2.0 + std::cos(step)) / 3.0;  // value at the knots
  for (int i = 0; i <= 200; ++i) {
    const double u = spline.max_parameter() * i / 200.0;
    EXPECT_NEAR(spline.position(u).norm(), expected_radius, 2e-4 * radius);
    // The curvature ripples between knots by O(step^2) relative: 1e-3 bounds it for 64 points.
    EXPECT_NEAR(spline.curvature(u), 1.0 / expected_radius, 1e-3 / radius);  // counter-clockwise: positive
  }
  EXPECT_NEAR(spline.arc_length(), 2 * M_PI * expected_radius, 2e-3);
}

TEST(UniformCubicBSpline, ArcLengthResamplingIsEvenlySpaced) {
  const BSpline2d spline(random_points(10, 3));
  const double spacing = 0.1;
  const std::vector<double> u = spline.arc_length_parameters(spacing);
  ASSERT_GE(u.size(), 3u);
  EXPECT_EQ(u.front(), 0.0);
  EXPECT_EQ(u.back(), spline.max_parameter());
  for (size_t i = 1; i + 1 < u.size(); ++i) {
    EXPECT_GT(u[i], u[i - 1]);
    // Random control points make near-stationary stretches where the quadrature is least
    // accurate; 1e-6 m still bounds the error there.
    EXPECT_NEAR(spline.arc_length(u[i - 1], u[i]), spacing, 1e-6) << i;
  }
  const double last = spline.arc_length(u[u.size() - 2], u.back());
  EXPECT_GT(last, 0.0);
  EXPECT_LE(last, spacing + 1e-6);
  EXPECT_NEAR((u.size() - 2) * spacing + last, spline.arc_length(), 1e-6);

  // Arc length against a brute-force polyline of the curve.
  double polyline = 0.0;
  const int samples = 200000;
  for (int i = 1; i <= samples; ++i)
    polyline += (spline.position(spline.max_parameter() * i / samples) -
                 spline.position(spline.max_parameter() * (i - 1) / samples))
                    .norm();
  EXPECT_NEAR(spline.arc_length(), polyline, 1e-6 * polyline);

  const auto points = spline.resample(spacing);
  ASSERT_EQ(points.size(), u.size());
  EXPECT_THROW(spline.resample(0.0), std::invalid_argument);
  EXPECT_THROW(spline.resample(-1.0), std::invalid_argument);
}

TEST(UniformCubicBSpline, SecondDerivativeBoundHoldsOnEachSegment) {
  const BSpline2d spline(random_points(8, 11));
  for (int j = 0; j < spline.num_segments(); ++j) {
    const double bound = spline.max_second_derivative_on_segment(j);
    for (int i = 0; i <= 50; ++i) EXPECT_LE(spline.second_derivative(j + i / 50.0).norm(), bound + 1e-12);
  }
}

TEST(ClampedControlPoints, EqualSpacingSpreadsPointsEvenlyAlongThePath) {
  const std::vector<Vec> path{{0, 0}, {0.05, 0}, {0.1, 0}, {2, 0}, {2, 3}};  // clustered nodes, length 5
  ControlPointOptions options;
  options.max_spacing = 0.45;
  const ClampedControlPoints cp = clamped_control_points(path, options);
  ASSERT_EQ(cp.points.size(), 12u + 3u);  // 12 pieces of 5/12 m: 13 points and two phantoms
  for (size_t i = 2; i + 1 < cp.points.size(); ++i) {
    const double s = 5.0 / 12.0 * (i - 1);  // arc length of points[i]
    const Vec expected = s <= 2.0 ? Vec(s, 0) : Vec(2, s - 2.0);
    EXPECT_LT((cp.points[i] - expected).norm(), 1e-12) << i;
  }
}

TEST(ClampedControlPoints, CurveInterpolatesStartAndGoal) {
  const std::vector<Vec> path{{0, 0}, {2, 0}, {2, 3}, {5, 4}};
  ControlPointOptions options;
  options.max_spacing = 0.5;
  options.equal_spacing = false;  // keep the nodes (Eq. 7)
  const ClampedControlPoints cp = clamped_control_points(path, options);
  // The nodes are control points.
  for (const Vec& node : path)
    EXPECT_TRUE(std::any_of(cp.points.begin(), cp.points.end(),
                            [&](const Vec& p) { return (p - node).norm() < 1e-12; }));
  const BSpline2d spline(cp.points);
  EXPECT_LT((spline.position(0.0) - path.front()).norm(), 1e-12);
  EXPECT_LT((spline.position(spline.max_parameter()) - path.back()).norm(), 1e-12);
  // Zero curvature at both ends (phantom points mirror their neighbours).
  EXPECT_LT(spline.second_derivative(0.0).norm(), 1e-12);
  EXPECT_LT(spline.second_derivative(spline.max_parameter()).norm(), 1e-12);
  // Leaves along the first edge, arrives along the last.
  EXPECT_NEAR(spline.heading(0.0), 0.0, 1e-12);
  EXPECT_NEAR(spline.heading(spline.max_parameter()), std::atan2(1.0, 3.0), 1e-12);
  // Densified: no two consecutive interior points farther apart than max_spacing.
  for (size_t i = 2; i + 1 < cp.points.size() - 1; ++i)
    EXPECT_LE((cp.points[i] - cp.points[i - 1]).norm(), options.max_spacing + 1e-12);
  // Only the interior points are free.
  EXPECT_FALSE(cp.free[0]);
  EXPECT_FALSE(cp.free[1]);
  EXPECT_TRUE(cp.free[2]);
  EXPECT_FALSE(cp.free[cp.free.size() - 2]);
  EXPECT_FALSE(cp.free.back());
}

TEST(ClampedControlPoints, GivenHeadingsAreLeftAndArrivedWith) {
  const std::vector<Vec> path{{0, 0}, {4, 0}, {4, 4}};
  ControlPointOptions options;
  options.start_heading = 0.7;
  options.goal_heading = -2.0;
  const ClampedControlPoints cp = clamped_control_points(path, options);
  const BSpline2d spline(cp.points);
  EXPECT_LT((spline.position(0.0) - path.front()).norm(), 1e-12);
  EXPECT_LT((spline.position(spline.max_parameter()) - path.back()).norm(), 1e-12);
  EXPECT_NEAR(spline.heading(0.0), 0.7, 1e-12);
  EXPECT_NEAR(spline.heading(spline.max_parameter()), -2.0, 1e-12);
  EXPECT_FALSE(cp.free[2]);                   // the heading point is fixed
  EXPECT_FALSE(cp.free[cp.free.size() - 3]);  // at both ends
}

TEST(ClampedControlPoints, AGivenStartCurvatureIsLeftWithAndFixesTheFirstThreePoints) {
  const std::vector<Vec> path{{0, 0}, {4, 0}, {4, 4}};
  for (const double kappa : {0.4, -0.15}) {
    ControlPointOptions options;
    options.start_heading = 0.3;
    options.start_curvature = kappa;
    const ClampedControlPoints cp = clamped_control_points(path, options);
    EXPECT_TRUE(cp.start_fixed);
    EXPECT_FALSE(cp.free[0] || cp.free[1] || cp.free[2]);
    const BSpline2d spline(cp.points);
    EXPECT_LT((spline.position(0.0) - path.front()).norm(), 1e-12);
    EXPECT_NEAR(spline.heading(0.0), 0.3, 1e-12);
    // Oracle: the circle through three of the curve's points within the first ~0.05 mm (finite differences:
    // the circle's error is first order in the spacing, ~1e-4 1/m here).
    const Vec a = spline.position(0.0), b = spline.position(2e-5), c = spline.position(4e-5);
    const double fd = 2.0 * ((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x()) /
                      ((b - a).norm() * (c - b).norm() * (c - a).norm());
    EXPECT_NEAR(fd, kappa, 5e-3 * std::abs(kappa)) << kappa;
    // The phantom is no mirror now, and update_phantoms keeps it.
    ClampedControlPoints moved = cp;
    moved.points[3] += Vec(0.1, 0.2);
    moved.update_phantoms();
    EXPECT_EQ(moved.points[0], cp.points[0]);
  }
  // Zero (or none) keeps the mirrored phantom.
  ControlPointOptions zero;
  zero.start_heading = 0.3;
  zero.start_curvature = 0.0;
  EXPECT_FALSE(clamped_control_points(path, zero).start_fixed);
  zero.start_curvature = std::nan("");
  EXPECT_THROW(clamped_control_points(path, zero), std::invalid_argument);
}

TEST(ClampedControlPoints, TwoPointPathAndBadInput) {
  ControlPointOptions wide;
  wide.max_spacing = 5.0;
  const ClampedControlPoints cp = clamped_control_points({{0, 0}, {0, 0}, {1, 1}}, wide);
  ASSERT_EQ(cp.points.size(), 4u);  // duplicate merged, no densification needed
  const BSpline2d spline(cp.points);
  EXPECT_LT((spline.position(0.5) - Vec(0.5, 0.5)).norm(), 1e-12);
  EXPECT_THROW(clamped_control_points({{1, 1}}), std::invalid_argument);
  EXPECT_THROW(clamped_control_points({{1, 1}, {1, 1}}), std::invalid_argument);
  ControlPointOptions zero;
  zero.max_spacing = 0.0;
  EXPECT_THROW(clamped_control_points({{0, 0}, {1, 1}}, zero), std::invalid_argument);
  EXPECT_THROW(clamped_control_points({{0, 0}, {std::nan(""), 1}}), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
