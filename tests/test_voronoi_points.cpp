#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "amrrt/path_planning/voronoi_points.hpp"
#include "planner_test_scenes.hpp"

namespace amrrt {
namespace {

// Circles are discretised with a 1 mm chord error and inputs rounded to 0.1 mm.
constexpr double kDistanceTolerance = 2e-3;

/// Distances from p to every boundary element of the scene: each wall, each circle, each
/// edge of every box and polygon (edges apart, so that a vertex inside a concave polygon
/// counts as between two boundaries).
std::vector<double> element_distances(const Scene& scene, const Vec2& p) {
  const Bounds2& b = scene.bounds;
  std::vector<double> d = {p.x() - b.min.x(), b.max.x() - p.x(), p.y() - b.min.y(), b.max.y() - p.y()};
  for (const StaticObstacle& o : scene.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o.shape)) {
      d.push_back((p - c->center).norm() - c->radius);
      continue;
    }
    const std::vector<Vec2> v = shape_vertices(o.shape);
    for (std::size_t i = 0; i < v.size(); ++i)
      d.push_back(point_segment_distance(p, v[i], v[(i + 1) % v.size()]));
  }
  std::sort(d.begin(), d.end());
  return d;
}

void expect_generalized_voronoi_properties(const Scene& scene, double min_clearance) {
  const CollisionWorld world(scene);
  const VoronoiGraph graph = voronoi_graph(world, min_clearance);
  ASSERT_FALSE(graph.vertices.empty()) << scene.name;
  for (const Vec2& v : graph.vertices) {
    EXPECT_TRUE(scene.bounds.contains(v)) << scene.name;
    const double clearance = world.point_clearance(v);
    EXPECT_GE(clearance, min_clearance) << scene.name << " vertex " << v.transpose();
    const std::vector<double> d = element_distances(scene, v);
    // The nearest boundary is at the point clearance, and a second one is equally far.
    EXPECT_NEAR(d[0], clearance, kDistanceTolerance) << scene.name << " vertex " << v.transpose();
    EXPECT_NEAR(d[1], d[0], kDistanceTolerance) << scene.name << " vertex " << v.transpose();
  }
  ASSERT_FALSE(graph.segments.empty()) << scene.name;
  for (const auto& [a, b] : graph.segments) {
    EXPECT_GT((a - b).norm(), 0.0);
    EXPECT_GE(world.point_clearance(0.5 * (a + b)), min_clearance);
    for (const Vec2& p : {a, b}) {  // segment ends lie on the diagram
      EXPECT_GE(world.point_clearance(p), min_clearance);
      const std::vector<double> d = element_distances(scene, p);
      EXPECT_NEAR(d[1], d[0], kDistanceTolerance) << scene.name << " segment end " << p.transpose();
    }
  }
}

TEST(VoronoiGraph, EmptyRoomHasTheRectanglesMedialAxisVertices) {
  Scene scene = test::base_scene("room", 10.0, 0.2);
  scene.bounds.max.y() = 6.0;
  const CollisionWorld world(scene);
  const VoronoiGraph graph = voronoi_graph(world, 0.5);
  ASSERT_EQ(graph.vertices.size(), 2u);
  std::vector<Vec2> v = graph.vertices;
  std::sort(v.begin(), v.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x(); });
  EXPECT_NEAR((v[0] - Vec2(3.0, 3.0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((v[1] - Vec2(7.0, 3.0)).norm(), 0.0, 1e-6);
  ASSERT_EQ(graph.segments.size(), 1u);  // the medial axis segment between them
  EXPECT_NEAR((graph.segments[0].first - graph.segments[0].second).norm(), 4.0, 1e-6);
}

TEST(VoronoiGraph, VerticesOfThePaperScenesAreFreeAndEquidistant) {
  for (const Scene& scene : test::paper_scenes()) expect_generalized_voronoi_properties(scene, 0.25);
}

TEST(VoronoiGraph, OverlappingObstaclesAreMerged) {
  Scene scene = test::base_scene("overlap", 10.0, 0.2);
  scene.obstacles = {test::disk(4.0, 5.0, 1.5), test::box(5.5, 5.0, 3.0, 1.0, 0.3),
                     test::disk(5.0, 6.0, 1.0)};
  expect_generalized_voronoi_properties(scene, 0.1);
}

TEST(VoronoiGraph, CircleChordsAddNoVertices) {
  // Three disks and no other obstacle: vertices are only where three elements meet, so their
  // number does not grow with the ~40-70 chords per circle.
  Scene scene = test::base_scene("disks", 10.0, 0.2);
  scene.obstacles = {test::disk(3.0, 3.0, 1.0), test::disk(7.0, 3.5, 1.2), test::disk(5.0, 7.0, 0.8)};
  const CollisionWorld world(scene);
  const VoronoiGraph graph = voronoi_graph(world, 0.2);
  EXPECT_LE(graph.vertices.size(), 12u);
  EXPECT_GE(graph.vertices.size(), 1u);
  for (const Vec2& v : graph.vertices) {
    const std::vector<double> d = element_distances(scene, v);
    EXPECT_NEAR(d[2], d[0], kDistanceTolerance) << v.transpose();
  }
}

TEST(VoronoiGraph, HigherClearanceKeepsASubset) {
  const CollisionWorld world(test::normal_scene());
  const std::vector<Vec2> loose = voronoi_vertices(world, 0.1);
  const std::vector<Vec2> strict = voronoi_vertices(world, 0.5);
  EXPECT_LT(strict.size(), loose.size());
  for (const Vec2& s : strict)
    EXPECT_TRUE(
        std::any_of(loose.begin(), loose.end(), [&](const Vec2& l) { return (l - s).norm() < 1e-12; }));
}

TEST(VoronoiGraph, RejectsNegativeClearance) {
  const CollisionWorld world(test::simple_scene());
  EXPECT_THROW(voronoi_graph(world, -0.1), std::invalid_argument);
  EXPECT_THROW(delaunay_circumcentres(world, std::nan("")), std::invalid_argument);
}

Vec2 circumcentre(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double d = 2.0 * cross(b - a, c - a);
  const Vec2 ab = b - a, ac = c - a;
  return a + Vec2(ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm(),
                  ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) /
                 d;
}

TEST(DelaunayCircumcentres, ThreeObstaclesGiveTheirCircumcentre) {
  Scene scene = test::base_scene("three", 10.0, 0.2);
  scene.obstacles = {test::disk(2.0, 2.0, 0.5), test::disk(8.0, 2.5, 0.5), test::box(5.0, 8.0, 1.0, 1.0)};
  const CollisionWorld world(scene);
  const VoronoiGraph graph = delaunay_circumcentres(world, 0.3);
  ASSERT_EQ(graph.vertices.size(), 1u);
  EXPECT_NEAR((graph.vertices[0] - circumcentre({2, 2}, {8, 2.5}, {5, 8})).norm(), 0.0, 1e-3);
}

TEST(DelaunayCircumcentres, MatchesBruteForceEmptyCircumcircles) {
  Scene scene = test::base_scene("random", 20.0, 0.2);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(1.0, 19.0);
  std::vector<Vec2> centres;
  for (int i = 0; i < 12; ++i) {
    centres.emplace_back(coord(rng), coord(rng));
    scene.obstacles.push_back(test::disk(centres.back().x(), centres.back().y(), 0.3));
  }
  const CollisionWorld world(scene);
  const double min_clearance = 0.2;
  std::vector<Vec2> expected;
  for (std::size_t i = 0; i < centres.size(); ++i)
    for (std::size_t j = i + 1; j < centres.size(); ++j)
      for (std::size_t k = j + 1; k < centres.size(); ++k) {
        const Vec2 c = circumcentre(centres[i], centres[j], centres[k]);
        const double r = (c - centres[i]).norm();
        const bool empty = std::none_of(centres.begin(), centres.end(),
                                        [&](const Vec2& p) { return (p - c).norm() < r - 1e-6; });
        if (empty && scene.bounds.contains(c) && world.point_clearance(c) >= min_clearance)
          expected.push_back(c);
      }
  const VoronoiGraph graph = delaunay_circumcentres(world, min_clearance);
  ASSERT_EQ(graph.vertices.size(), expected.size());
  for (const Vec2& v : graph.vertices)
    EXPECT_TRUE(std::any_of(expected.begin(), expected.end(), [&](const Vec2& e) {
      return (e - v).norm() < 1e-3;
    })) << v.transpose();
}

}  // namespace
}  // namespace amrrt
