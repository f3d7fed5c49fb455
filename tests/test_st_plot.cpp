#include <gtest/gtest.h>

#include "../apps/st_plot.hpp"

namespace amrrt::apps {
namespace {

TEST(StCurve, SamplesEachPieceAtMostEvery50msWithBothEnds) {
  // 1 s at 2 m/s, then 0.12 s braking at -5 m/s^2.
  const std::vector<SpeedPiece> pieces = {{0.0, 0.0, 2.0, 0.0, 1.0}, {1.0, 2.0, 2.0, -5.0, 0.12}};
  const std::vector<Vec2> points = st_curve(pieces);
  ASSERT_EQ(points.size(), 21u + 4u);  // ceil(1 / 0.05) + 1 and ceil(0.12 / 0.05) + 1
  EXPECT_DOUBLE_EQ(points.front().x(), 0.0);
  EXPECT_DOUBLE_EQ(points[20].x(), 1.0);
  EXPECT_NEAR(points[20].y(), 2.0, 1e-12);
  EXPECT_NEAR(points.back().x(), 1.12, 1e-12);
  EXPECT_NEAR(points.back().y(), 2.0 + 2.0 * 0.12 - 2.5 * 0.12 * 0.12, 1e-12);
  for (std::size_t i = 1; i < points.size(); ++i) {
    EXPECT_LE(points[i].x() - points[i - 1].x(), 0.05 + 1e-12) << i;
    EXPECT_GE(points[i].x() - points[i - 1].x(), 0.0) << i;
  }
  // Points lie on s(t) of their piece.
  EXPECT_NEAR(points[22].y(), pieces[1].s_at(points[22].x()), 1e-12);
}

TEST(StCurve, ZeroDurationPieceGivesItsPointTwice) {
  const std::vector<Vec2> points = st_curve({{3.0, 1.5, 0.0, 0.0, 0.0}});
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].x(), 3.0);
  EXPECT_DOUBLE_EQ(points[1].y(), 1.5);
}

}  // namespace
}  // namespace amrrt::apps
