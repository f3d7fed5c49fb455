#include <gtest/gtest.h>

#include <cmath>

#include "amrrt/path_optimization/path_metrics.hpp"

namespace amrrt {
namespace {

TEST(ResamplePolyline, FixedSpacingAlongCornersAndRemainder) {
  const std::vector<Vec2> path{{0, 0}, {1, 0}, {1, 0.52}};
  const auto points = resample_polyline(path, 0.1);
  ASSERT_EQ(points.size(), 17u);  // 0, 0.1, ..., 1.5 and the end at 1.52
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    // Arc-length position i * 0.1, on the first edge or the second.
    const double s = 0.1 * i;
    const Vec2 expected = s <= 1.0 ? Vec2(s, 0) : Vec2(1, s - 1.0);
    EXPECT_LT((points[i] - expected).norm(), 1e-12) << i;
  }
  EXPECT_EQ(points.back(), path.back());
  EXPECT_EQ(resample_polyline({{2, 3}, {2, 3}}, 0.1).size(), 1u);
  EXPECT_THROW(resample_polyline({}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_polyline(path, 0.0), std::invalid_argument);
  EXPECT_THROW(resample_polyline({{0, 0}, {NAN, 1}}, 0.1), std::invalid_argument);
}

TEST(PathMetrics, StraightLine) {
  const PathMetrics m = compute_path_metrics({{0, 0}, {3, 4}}, nullptr, 0.05);
  EXPECT_NEAR(m.length, 5.0, 1e-12);
  EXPECT_NEAR(m.max_curvature, 0.0, 1e-9);
  EXPECT_NEAR(m.mean_curvature, 0.0, 1e-9);
  EXPECT_NEAR(m.max_heading_change, 0.0, 1e-9);
  EXPECT_NEAR(m.angle_over_length, 0.0, 1e-9);
  EXPECT_EQ(m.cusps, 0);
  EXPECT_FALSE(m.min_clearance.has_value());
  EXPECT_FALSE(m.mean_clearance.has_value());
}

TEST(PathMetrics, CircleArc) {
  // A quarter circle of radius 2 as a fine polyline (the chord error is below 2e-7 m).
  const double radius = 2.0, sweep = 0.5 * M_PI;
  std::vector<Vec2> arc;
  for (int i = 0; i <= 4000; ++i) {
    const double a = sweep * i / 4000.0;
    arc.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  const PathMetrics m = compute_path_metrics(arc, nullptr, 0.05);
  EXPECT_NEAR(m.length, radius * sweep, 1e-6);
  // Menger curvature of points on a circle is exactly 1 / radius.
  EXPECT_NEAR(m.max_curvature, 1.0 / radius, 1e-3);
  EXPECT_NEAR(m.mean_curvature, 1.0 / radius, 1e-3);
  // Total turn over the resampling: the sweep less the turns lost at the two end intervals.
  EXPECT_NEAR(m.angle_over_length, 1.0 / radius, 0.05 / radius / radius);
  EXPECT_NEAR(m.max_heading_change, 0.05 / radius, 1e-4);  // one spacing's worth of arc
  EXPECT_EQ(m.cusps, 0);
}

TEST(PathMetrics, CuspIsCountedAndExcludedFromCurvature) {
  // Forward 1 m, straight back 0.5 m: one reversal, no curvature anywhere else.
  const PathMetrics m = compute_path_metrics({{0, 0}, {1, 0}, {0.5, 0}}, nullptr, 0.05);
  EXPECT_NEAR(m.length, 1.5, 1e-12);
  EXPECT_EQ(m.cusps, 1);
  EXPECT_NEAR(m.max_heading_change, M_PI, 1e-9);
  EXPECT_NEAR(m.max_curvature, 0.0, 1e-9);
  EXPECT_NEAR(m.angle_over_length, M_PI / 1.5, 1e-9);
}

TEST(PathMetrics, RightAngleCornerTurnsByHalfPi) {
  // A corner between samples: the turn splits over the neighbouring vertices but sums to pi/2.
  const PathMetrics m = compute_path_metrics({{0, 0}, {1.02, 0}, {1.02, 1}}, nullptr, 0.05);
  EXPECT_NEAR(m.angle_over_length * m.length, 0.5 * M_PI, 1e-9);
  EXPECT_EQ(m.cusps, 0);
  EXPECT_GT(m.max_curvature, 10.0);  // a corner: curvature of the order of 1 / spacing
}

}  // namespace
}  // namespace amrrt
