#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "amrrt/speed_planning/reference_line.hpp"

namespace amrrt {
namespace {

TEST(ReferenceLine, StraightLineIsArcLengthParametrized) {
  const ReferenceLine line({Vec2(1, 1), Vec2(4, 5)});
  EXPECT_NEAR(line.length(), 5.0, 1e-12);
  const Pose2 p = line.pose_at(2.5);
  EXPECT_NEAR(p.x, 2.5, 1e-12);
  EXPECT_NEAR(p.y, 3.0, 1e-12);
  EXPECT_NEAR(p.heading, std::atan2(4.0, 3.0), 1e-12);
  EXPECT_EQ(line.curvature_at(2.0), 0.0);
  EXPECT_EQ(line.max_abs_curvature(), 0.0);
  // Clamped beyond the ends.
  EXPECT_NEAR((line.point_at(-3.0) - Vec2(1, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((line.point_at(9.0) - Vec2(4, 5)).norm(), 0.0, 1e-12);
  // Projection: a point off the line projects to the foot of its perpendicular.
  EXPECT_NEAR(line.project(Vec2(2.5, 3.0) + 2.0 * Vec2(-0.8, 0.6)), 2.5, 1e-12);
  EXPECT_NEAR(line.project(Vec2(-10, -10)), 0.0, 1e-12);
}

TEST(ReferenceLine, CornerTurnIsSpreadOverTheWindow) {
  const double w = 0.8;
  const ReferenceLine line({Vec2(0, 0), Vec2(10, 0), Vec2(10, 10)}, w);
  EXPECT_NEAR(line.length(), 20.0, 1e-12);
  const double kappa = (M_PI / 2.0) / w;
  EXPECT_NEAR(line.curvature_at(10.0), kappa, 1e-12);
  EXPECT_NEAR(line.curvature_at(10.0 - 0.49 * w), kappa, 1e-12);
  EXPECT_EQ(line.curvature_at(10.0 - 0.51 * w), 0.0);
  EXPECT_EQ(line.curvature_at(10.0 + 0.51 * w), 0.0);
  EXPECT_NEAR(line.heading_at(5.0), 0.0, 1e-12);
  EXPECT_NEAR(line.heading_at(10.0), M_PI / 4.0, 1e-12);
  EXPECT_NEAR(line.heading_at(15.0), M_PI / 2.0, 1e-12);
  EXPECT_NEAR(line.max_abs_curvature(), kappa, 1e-12);
  EXPECT_NEAR(line.max_abs_curvature(0.0, 9.0), 0.0, 1e-12);
  EXPECT_NEAR(line.max_abs_curvature(9.0, 9.7), kappa, 1e-12);
  // Steps tile the queried range without gaps, and integrate to the total turn.
  const auto steps = line.curvature_steps(0.0, 20.0);
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps.front().s_begin, 0.0);
  EXPECT_EQ(steps.back().s_end, 20.0);
  double turn = 0.0;
  for (size_t i = 0; i < steps.size(); ++i) {
    if (i > 0) {
      EXPECT_EQ(steps[i].s_begin, steps[i - 1].s_end);
    }
    turn += steps[i].curvature * (steps[i].s_end - steps[i].s_begin);
  }
  EXPECT_NEAR(turn, M_PI / 2.0, 1e-12);
  EXPECT_NEAR(line.project(Vec2(12, 5)), 15.0, 1e-12);
  EXPECT_NEAR(line.project(Vec2(5, -1)), 5.0, 1e-12);
}

TEST(ReferenceLine, DenselySampledCircleHasItsCurvature) {
  const double r = 5.0;
  const auto circle = [r](double u) { return Vec2(r * std::cos(u), r * std::sin(u)); };
  const ReferenceLine line = ReferenceLine::from_curve(circle, 0.0, M_PI, 2001, 0.3);
  EXPECT_NEAR(line.length(), M_PI * r, 1e-4);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1.0, M_PI * r - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double s = u(rng);
    // Box filtering impulses spaced h apart over a window w errs by up to h / w relatively.
    EXPECT_NEAR(line.curvature_at(s), 1.0 / r, 0.03 / r) << "s=" << s;
    const double angle = s / r;
    EXPECT_NEAR(std::abs(wrap_angle(line.heading_at(s) - (angle + M_PI / 2.0))), 0.0, 2e-3) << "s=" << s;
    EXPECT_NEAR((line.point_at(s) - circle(angle)).norm(), 0.0, 2e-3);
    // A point outside the circle projects to the same angle.
    EXPECT_NEAR(line.project(circle(angle) * 1.5), s, 5e-3);
  }
}

TEST(ReferenceLine, RightTurnsHaveNegativeCurvature) {
  const ReferenceLine line({Vec2(0, 0), Vec2(5, 0), Vec2(5, -5)}, 1.0);
  EXPECT_NEAR(line.curvature_at(5.0), -M_PI / 2.0, 1e-12);
  EXPECT_NEAR(line.heading_at(10.0), -M_PI / 2.0, 1e-12);
}

TEST(ReferenceLine, DuplicatesAreDroppedAndBadInputThrows) {
  const ReferenceLine line({Vec2(0, 0), Vec2(0, 0), Vec2(3, 0), Vec2(3, 0)});
  EXPECT_EQ(line.vertices().size(), 2u);
  EXPECT_THROW(ReferenceLine({Vec2(1, 1), Vec2(1, 1)}), std::invalid_argument);
  EXPECT_THROW(ReferenceLine({Vec2(1, 1)}), std::invalid_argument);
  EXPECT_THROW(ReferenceLine({Vec2(0, 0), Vec2(1, 0)}, 0.0), std::invalid_argument);
  EXPECT_THROW(ReferenceLine({Vec2(0, 0), Vec2(NAN, 0)}), std::invalid_argument);
  EXPECT_THROW(ReferenceLine::from_curve([](double u) { return Vec2(u, 0); }, 0, 1, 1),
               std::invalid_argument);
  EXPECT_THROW(ReferenceLine::from_curve([](double u) { return Vec2(u, 0); }, 1, 1, 5),
               std::invalid_argument);
}

// A clothoid-like curve with known curvature: kappa(u) = 0.3 + sin(u), sampled in arc length u
// (heading = integral of kappa) every 0.02 m by fine numerical integration.
struct KnownCurve {
  std::vector<Vec2> points;
  std::vector<double> curvatures, headings;
};
KnownCurve known_curve() {
  KnownCurve c;
  Vec2 p(0.0, 0.0);
  double heading = 0.2;
  const int substeps = 200;
  for (int i = 0; i <= 400; ++i) {
    const double u = 0.02 * i;
    c.points.push_back(p);
    c.curvatures.push_back(0.3 + std::sin(u));
    c.headings.push_back(heading);
    for (int k = 0; k < substeps; ++k) {  // midpoint rule over the next 0.02 m
      const double h = 0.02 / substeps, um = u + (k + 0.5) * h;
      const double mid_heading = heading + 0.5 * h * (0.3 + std::sin(um - 0.5 * h));
      p += h * Vec2(std::cos(mid_heading), std::sin(mid_heading));
      heading += h * (0.3 + std::sin(um));
    }
  }
  return c;
}

TEST(ReferenceLine, GivenCurvatureIsTheCurvesOwnAndConservative) {
  const KnownCurve c = known_curve();
  const ReferenceLine line(c.points, c.curvatures);
  EXPECT_EQ(line.curvature_window(), 0.0);
  EXPECT_NEAR(line.length(), 8.0, 1e-4);
  for (size_t i = 0; i + 1 < c.points.size(); ++i) {
    const double s = 0.02 * static_cast<double>(i) + 0.01;  // chord i's middle (arc ~ chord here)
    const double expected =
        std::abs(c.curvatures[i]) >= std::abs(c.curvatures[i + 1]) ? c.curvatures[i] : c.curvatures[i + 1];
    EXPECT_NEAR(line.curvature_at(s), expected, 1e-12) << "s = " << s;
    // Never below the curve's own |kappa| on the chord (sampled analytically).
    for (double f = 0.0; f <= 1.0; f += 0.25)
      EXPECT_GE(std::abs(line.curvature_at(s)) + 1e-4, std::abs(0.3 + std::sin(0.02 * (i + f))));
  }
  EXPECT_NEAR(line.max_abs_curvature(), 1.3, 1e-3);
  EXPECT_NEAR(line.max_abs_curvature(0.0, 0.49), 0.3 + std::sin(0.5), 1e-3);  // the chord [0.48, 0.5]
  // Headings: the curve's tangent, to O(spacing^2).
  for (size_t i = 0; i < c.points.size(); i += 7)
    EXPECT_NEAR(wrap_angle(line.heading_at(0.02 * static_cast<double>(i)) - c.headings[i]), 0.0, 1e-3) << i;
  EXPECT_NEAR(wrap_angle(line.heading_at(line.length()) - c.headings.back()), 0.0, 1e-3);
}

TEST(ReferenceLine, GivenCurvatureBadInputThrows) {
  const std::vector<Vec2> points = {Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)};
  EXPECT_THROW(ReferenceLine(points, std::vector<double>{0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(ReferenceLine(points, std::vector<double>{0.0, NAN, 0.0}), std::invalid_argument);
  EXPECT_THROW(ReferenceLine({Vec2(0, 0), Vec2(0, 0)}, std::vector<double>{1.0, 1.0}), std::invalid_argument);
  // A repeated sample is dropped with its curvature.
  const ReferenceLine line({Vec2(0, 0), Vec2(0, 0), Vec2(1, 0)}, std::vector<double>{5.0, 0.5, 0.1});
  EXPECT_EQ(line.vertices().size(), 2u);
  EXPECT_NEAR(line.curvature_at(0.5), 5.0, 1e-12);
}

TEST(ReferenceLine, CornerNearTheEndKeepsTheTotalTurn) {
  // The window of a vertex 0.1 m from the start is clipped; the heading still reaches the
  // second segment's direction.
  const ReferenceLine line({Vec2(0, 0), Vec2(0.1, 0), Vec2(0.1, 5)}, 1.0);
  EXPECT_NEAR(line.heading_at(3.0), M_PI / 2.0, 1e-12);
  EXPECT_NEAR(line.heading_at(0.0), 0.0, 1e-12);
}

}  // namespace
}  // namespace amrrt
