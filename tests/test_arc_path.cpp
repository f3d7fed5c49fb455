// Tests of arc_path.hpp (arc_path_through: test_path_tracker).
#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "amrrt/path_planning/arc_path.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;

TEST(DubinsArcPath, EndsAtTheTargetWithOmplsLength) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-2, 2), heading(-M_PI, M_PI);
  ob::DubinsStateSpace space(0.5);
  for (int i = 0; i < 50; ++i) {
    const Pose2 a{xy(rng), xy(rng), heading(rng)}, b{xy(rng), xy(rng), heading(rng)};
    const ArcPath path = dubins_arc_path(a, b, 0.5);
    const Pose2 end = path.back().end();
    EXPECT_NEAR(end.x, b.x, 1e-9);
    EXPECT_NEAR(end.y, b.y, 1e-9);
    EXPECT_NEAR(wrap_angle(end.heading - b.heading), 0.0, 1e-9);
    ob::ScopedState<ob::SE2StateSpace> sa(std::make_shared<ob::DubinsStateSpace>(0.5)), sb(sa.getSpace());
    sa->setXY(a.x, a.y), sa->setYaw(a.heading), sb->setXY(b.x, b.y), sb->setYaw(b.heading);
    EXPECT_NEAR(arc_path_length(path), space.distance(sa.get(), sb.get()), 1e-9);
    for (const ArcSegment& piece : path) EXPECT_LE(std::abs(piece.curvature), 2.0 + 1e-12);
  }
}

TEST(DubinsArcPath, ThrowsForARadiusThatIsNotPositiveAndFinite) {
  for (const double radius :
       {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(dubins_arc_path({0, 0, 0}, {1, 1, 0}, radius), std::invalid_argument) << radius;
}

TEST(SampleArcPath, StepsEachPieceEquallyAtMostTheSpacing) {
  const ArcPath path = {{Pose2{0, 0, 0}, 0.0, 1.0}, {Pose2{1, 0, 0}, 2.0, M_PI / 2}};
  const std::vector<Pose2> samples = sample_arc_path(path, 0.3);
  // ceil(1 / 0.3) = 4 steps of 0.25 m on the line, ceil((pi / 2) / 0.3) = 6 on the arc, plus the start.
  ASSERT_EQ(samples.size(), 1u + 4u + 6u);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(samples[k].x, 0.25 * k, 1e-12);
    EXPECT_NEAR(samples[k].y, 0.0, 1e-12);
  }
  // Independent: the arc of curvature 2 from (1, 0, 0) is the circle of radius 0.5 around (1, 0.5).
  for (int j = 1; j <= 6; ++j) {
    const double turn = 2.0 * (M_PI / 2) * j / 6.0;
    const Pose2& p = samples[4 + j];
    EXPECT_NEAR(p.x, 1.0 + 0.5 * std::sin(turn), 1e-12);
    EXPECT_NEAR(p.y, 0.5 - 0.5 * std::cos(turn), 1e-12);
    EXPECT_NEAR(wrap_angle(p.heading - turn), 0.0, 1e-12);  // headings are wrapped to [-pi, pi)
  }
  for (std::size_t k = 1; k < samples.size(); ++k)
    EXPECT_LE((samples[k].position() - samples[k - 1].position()).norm(), 0.3);
  EXPECT_NEAR(arc_path_length(path), 1.0 + M_PI / 2, 1e-15);
  EXPECT_EQ(arc_path_curvature_at(path, 1.0), 2.0);  // the later piece at a junction
  EXPECT_TRUE(sample_arc_path({}, 0.3).empty());
  EXPECT_THROW(sample_arc_path(path, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_arc_path(path, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
