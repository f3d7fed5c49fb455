#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {
namespace {

constexpr double kTol = 1e-12;

TEST(Geometry, WrapAngleMapsIntoHalfOpenRange) {
  EXPECT_NEAR(wrap_angle(0.0), 0.0, kTol);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, kTol);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, kTol);
  EXPECT_NEAR(wrap_angle(2.0 * M_PI + 0.25), 0.25, kTol);
  EXPECT_NEAR(wrap_angle(-2.0 * M_PI - 0.25), -0.25, kTol);
  EXPECT_NEAR(wrap_angle(3.0 * M_PI / 2.0), -M_PI / 2.0, kTol);
  EXPECT_NEAR(wrap_angle(101.0 * M_PI + 0.1), -M_PI + 0.1, 1e-9);
  // pi itself maps to -pi: the range is [-pi, pi).
  EXPECT_NEAR(wrap_angle(M_PI), -M_PI, kTol);
  EXPECT_NEAR(wrap_angle(-M_PI), -M_PI, kTol);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> any(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = any(rng), w = wrap_angle(a);
    EXPECT_GE(w, -M_PI);
    EXPECT_LT(w, M_PI);
    // Same direction: differs by a whole number of turns.
    const double turns = (a - w) / (2.0 * M_PI);
    EXPECT_NEAR(turns, std::round(turns), 1e-9);
  }
}

TEST(Geometry, CrossOrientAndHeadingVector) {
  EXPECT_DOUBLE_EQ(cross(Vec2(1, 0), Vec2(0, 1)), 1.0);
  EXPECT_DOUBLE_EQ(cross(Vec2(0, 1), Vec2(1, 0)), -1.0);
  EXPECT_DOUBLE_EQ(cross(Vec2(2, 3), Vec2(4, 6)), 0.0);
  EXPECT_GT(orient(Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)), 0.0);
  EXPECT_LT(orient(Vec2(0, 0), Vec2(1, 0), Vec2(1, -1)), 0.0);
  EXPECT_EQ(orient(Vec2(0, 0), Vec2(1, 1), Vec2(3, 3)), 0.0);
  EXPECT_NEAR((heading_vector(M_PI / 2) - Vec2(0, 1)).norm(), 0.0, kTol);
  EXPECT_NEAR(heading_vector(1.234).norm(), 1.0, kTol);
}

TEST(Geometry, PoseToWorldRotatesThenTranslates) {
  const Pose2 identity{0, 0, 0};
  EXPECT_NEAR((identity.to_world(Vec2(1.5, -2)) - Vec2(1.5, -2)).norm(), 0.0, kTol);
  const Pose2 pose{1.0, 2.0, M_PI / 2};  // body x points along world +y
  EXPECT_NEAR((pose.position() - Vec2(1, 2)).norm(), 0.0, kTol);
  EXPECT_NEAR((pose.to_world(Vec2(1, 0)) - Vec2(1, 3)).norm(), 0.0, kTol);
  EXPECT_NEAR((pose.to_world(Vec2(0, 1)) - Vec2(0, 2)).norm(), 0.0, kTol);  // body left = world -x
  EXPECT_NEAR((pose.to_world(Vec2::Zero()) - Vec2(1, 2)).norm(), 0.0, kTol);
  // Distances are preserved for any heading.
  const Pose2 tilted{-3.0, 0.5, 2.2};
  const Vec2 a(0.3, -1.1), b(-2.0, 0.7);
  EXPECT_NEAR((tilted.to_world(a) - tilted.to_world(b)).norm(), (a - b).norm(), 1e-12);
}

TEST(Geometry, BoundsSizeAndContainsIncludingEdges) {
  const Bounds2 b{Vec2(-1, 2), Vec2(3, 5)};
  EXPECT_DOUBLE_EQ(b.width(), 4.0);
  EXPECT_DOUBLE_EQ(b.height(), 3.0);
  EXPECT_TRUE(b.contains(Vec2(0, 3)));
  EXPECT_TRUE(b.contains(Vec2(-1, 2)));  // closed
  EXPECT_TRUE(b.contains(Vec2(3, 5)));
  EXPECT_FALSE(b.contains(Vec2(3.0001, 4)));
  EXPECT_FALSE(b.contains(Vec2(0, 1.9999)));
}

TEST(Geometry, OrientedBoxCornersAreCounterClockwiseAndSized) {
  const OrientedBox axis{Vec2(1, 1), 4.0, 2.0, 0.0};
  const auto c = axis.corners();
  EXPECT_NEAR((c[0] - Vec2(-1, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((c[1] - Vec2(3, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((c[2] - Vec2(3, 2)).norm(), 0.0, kTol);
  EXPECT_NEAR((c[3] - Vec2(-1, 2)).norm(), 0.0, kTol);

  const OrientedBox turned{Vec2(-2, 0.5), 3.0, 1.0, 0.7};
  const auto t = turned.corners();
  const std::vector<Vec2> v(t.begin(), t.end());
  EXPECT_NEAR(signed_area2(v), 2.0 * 3.0 * 1.0, 1e-12);  // CCW, area length * width
  EXPECT_NEAR((t[1] - t[0]).norm(), 3.0, 1e-12);         // first edge runs along the heading
  EXPECT_NEAR(((t[1] - t[0]).normalized() - heading_vector(0.7)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t[2] - t[1]).norm(), 1.0, 1e-12);
  EXPECT_NEAR((0.25 * (t[0] + t[1] + t[2] + t[3]) - turned.center).norm(), 0.0, 1e-12);
  EXPECT_TRUE(is_convex_polygon(v));
}

TEST(Geometry, SignedAreaSignFollowsOrientation) {
  std::vector<Vec2> square{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(signed_area2(square), 8.0);
  std::reverse(square.begin(), square.end());
  EXPECT_DOUBLE_EQ(signed_area2(square), -8.0);
  const std::vector<Vec2> triangle{{1, 1}, {4, 1}, {1, 5}};
  EXPECT_DOUBLE_EQ(signed_area2(triangle), 12.0);  // twice 3*4/2
  EXPECT_DOUBLE_EQ(signed_area2({{0, 0}, {1, 1}, {2, 2}}), 0.0);
  // Translation-invariant.
  std::vector<Vec2> shifted = triangle;
  for (Vec2& p : shifted) p += Vec2(100, -50);
  EXPECT_NEAR(signed_area2(shifted), 12.0, 1e-9);
}

TEST(Geometry, SegmentsIntersectProperCrossingAndDisjoint) {
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {0, 1}, {1, 1}));        // parallel apart
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 1}, {2, 0}, {3, -5}));       // lines cross outside
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {0.5, 0.1}, {0.5, 2}));  // stops just short
}

TEST(Geometry, SegmentsIntersectTouchingCounts) {
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 0}, {1, 0}, {1, 1}));   // shared endpoint
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {1, 3}));   // T: endpoint on interior
  EXPECT_TRUE(segments_intersect({1, -1}, {1, 1}, {0, 0}, {1, 0}));  // endpoint on the other's interior
  EXPECT_TRUE(segments_intersect({0, 0}, {0, 0}, {-1, 0}, {1, 0}));  // a point on a segment
}

TEST(Geometry, SegmentsIntersectCollinearCases) {
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));   // overlapping
  EXPECT_TRUE(segments_intersect({0, 0}, {3, 0}, {1, 0}, {2, 0}));   // contained
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 1}, {1, 1}, {2, 2}));   // collinear, touching at an end
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));  // collinear, gap
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 1}, {1.5, 1.5}, {3, 3}));
  EXPECT_FALSE(segments_intersect({0, 0}, {0, 1}, {0, 2}, {0, 5}));  // vertical collinear, gap
}

TEST(Geometry, SegmentsIntersectIsSymmetricOnRandomSegments) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int crossings = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec2 a(u(rng), u(rng)), b(u(rng), u(rng)), c(u(rng), u(rng)), d(u(rng), u(rng));
    const bool hit = segments_intersect(a, b, c, d);
    EXPECT_EQ(hit, segments_intersect(c, d, a, b));
    EXPECT_EQ(hit, segments_intersect(b, a, d, c));
    // Brute force in general position: a proper crossing iff the endpoints straddle both lines.
    const bool straddle =
        (orient(c, d, a) > 0) != (orient(c, d, b) > 0) && (orient(a, b, c) > 0) != (orient(a, b, d) > 0);
    EXPECT_EQ(hit, straddle);
    crossings += hit;
  }
  EXPECT_GT(crossings, 100);  // both outcomes exercised
  EXPECT_LT(crossings, 1900);
}

TEST(Geometry, SimplePolygonAcceptsValidShapes) {
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {1, 0}, {0, 1}}));
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {0, 1}, {1, 0}}));  // clockwise too
  // Non-convex U shape.
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}));
  // Collinear vertex that does not fold back is fine.
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}}));
}

TEST(Geometry, SimplePolygonRejectsDegenerateShapes) {
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 2}, {2, 0}, {0, 2}}));          // bowtie
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}}));  // repeated vertex
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 0}, {1, 0}, {1, 1}}));          // collinear fold-back
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 1}, {2, 2}}));                  // zero area
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 0}}));                          // too few vertices
  // Two lobes touching at one vertex (non-adjacent edges share a point).
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 0}, {1, 1}, {2, 2}, {0, 2}, {1, 1}}));
  // Fold-back across the wrap-around: last edge (1,0)->(0,0) returns along the first.
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 0}, {2, 1}, {1, 0}}));
  // Two disjoint-looking loops joined by crossing edges.
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {4, 0}, {4, 1}, {1, -1}, {0, 1}}));
}

TEST(Geometry, ConvexPolygonDetectsReflexVertices) {
  EXPECT_TRUE(is_convex_polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  EXPECT_TRUE(is_convex_polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}));             // clockwise
  EXPECT_TRUE(is_convex_polygon({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}}));     // collinear allowed
  EXPECT_FALSE(is_convex_polygon({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}));  // dent
  EXPECT_FALSE(is_convex_polygon({{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}));
  EXPECT_FALSE(is_convex_polygon({{0, 0}, {1, 0}}));
}

TEST(Geometry, PointSegmentDistanceClampsToEnds) {
  const Vec2 a(0, 0), b(4, 0);
  EXPECT_DOUBLE_EQ(point_segment_distance({2, 3}, a, b), 3.0);   // interior foot
  EXPECT_DOUBLE_EQ(point_segment_distance({-3, 4}, a, b), 5.0);  // beyond a
  EXPECT_DOUBLE_EQ(point_segment_distance({7, -4}, a, b), 5.0);  // beyond b
  EXPECT_DOUBLE_EQ(point_segment_distance({1, 0}, a, b), 0.0);   // on it
  EXPECT_DOUBLE_EQ(point_segment_distance({3, 4}, a, a), 5.0);   // degenerate segment
  // Brute force against dense sampling of the segment.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    const Vec2 p(u(rng), u(rng)), s(u(rng), u(rng)), t(u(rng), u(rng));
    double sampled = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 2000; ++k) sampled = std::min(sampled, (s + (t - s) * (k / 2000.0) - p).norm());
    const double exact = point_segment_distance(p, s, t);
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_NEAR(exact, sampled, (t - s).norm() / 2000.0);
  }
}

TEST(Geometry, PolygonContainsNonConvexEitherOrientation) {
  std::vector<Vec2> u_shape{{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
  for (int pass = 0; pass < 2; ++pass) {
    EXPECT_TRUE(polygon_contains(u_shape, {0.5, 2.0}));   // left arm
    EXPECT_TRUE(polygon_contains(u_shape, {2.5, 2.0}));   // right arm
    EXPECT_TRUE(polygon_contains(u_shape, {1.5, 0.5}));   // base
    EXPECT_FALSE(polygon_contains(u_shape, {1.5, 2.0}));  // inside the notch
    EXPECT_FALSE(polygon_contains(u_shape, {5.0, 1.0}));
    EXPECT_FALSE(polygon_contains(u_shape, {-0.1, 0.5}));
    std::reverse(u_shape.begin(), u_shape.end());
  }
}

TEST(Geometry, ShapeVerticesPerKind) {
  EXPECT_TRUE(shape_vertices(Shape{Circle{Vec2(1, 1), 2.0}}).empty());
  const OrientedBox box{Vec2(0, 0), 2.0, 1.0, 0.3};
  const auto from_box = shape_vertices(Shape{box});
  ASSERT_EQ(from_box.size(), 4u);
  const auto corners = box.corners();
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(from_box[i], corners[i]);
  const Polygon poly{{{0, 0}, {1, 0}, {0.5, 2}}};
  EXPECT_EQ(shape_vertices(Shape{poly}), poly.vertices);
}

TEST(Geometry, ConvexHullOfASquareWithInnerAndEdgePoints) {
  const std::vector<Vec2> hull =
      convex_hull({{1, 1}, {0, 0}, {2, 0}, {1, 0}, {2, 2}, {0, 2}, {0.5, 1.5}, {2, 1}, {0, 0}});
  const std::vector<Vec2> expected = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};  // no collinear, no repeat
  EXPECT_EQ(hull, expected);
  EXPECT_EQ(convex_hull({{3, 1}, {1, 2}}), (std::vector<Vec2>{{1, 2}, {3, 1}}));
  EXPECT_EQ(convex_hull({{2, 2}, {0, 0}, {1, 1}, {3, 3}}), (std::vector<Vec2>{{0, 0}, {3, 3}}));
}

TEST(Geometry, ConvexHullContainsEveryPointAndIsStrictlyConvex) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec2> points(3 + trial % 40);
    for (Vec2& p : points) p = {u(rng), u(rng)};
    const std::vector<Vec2> hull = convex_hull(points);
    ASSERT_GE(hull.size(), 3u);
    EXPECT_GT(signed_area2(hull), 0.0) << trial;  // counter-clockwise
    for (size_t i = 0; i < hull.size(); ++i) {
      const Vec2 &a = hull[i], &b = hull[(i + 1) % hull.size()], &c = hull[(i + 2) % hull.size()];
      EXPECT_GT(orient(a, b, c), 0.0) << trial;  // strictly convex: no collinear vertex
      for (const Vec2& p : points) EXPECT_GE(orient(a, b, p), -1e-12) << trial;      // p inside or on
      EXPECT_NE(std::find(points.begin(), points.end(), a), points.end()) << trial;  // an input point
    }
  }
}

}  // namespace
}  // namespace amrrt
