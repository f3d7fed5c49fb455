#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>

#include "amrrt/path_planning/voronoi_points.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "planner_test_scenes.hpp"

namespace amrrt {
namespace {

// Circles are discretised with a 1 cm chord error (an inscribed polygon: a point's distance to
// the circle is at most 1 cm below its distance to the polygon) and inputs rounded to 0.1 mm.
constexpr double kDistanceTolerance = 1.1e-2;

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
  // number does not grow with the 20-25 chords per circle.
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

TEST(VoronoiGraph, ManyIsolatedDisksOfAllSizesGiveVerticesBetweenThreeElements) {
  // Disks alone in their groups get spokes to their centres inside (a non-degenerate interior for
  // Boost); the free-space diagram must still be that of the disks: every vertex free, equidistant to
  // its three nearest elements, and every segment end on the diagram.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    Scene scene = test::base_scene("disks", 12.0, 0.15);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(1.3, 10.7), radius(0.05, 1.2);
    while (scene.obstacles.size() < 14) {
      const Vec2 c(u(rng), u(rng));
      const double r = std::min(radius(rng), std::min({c.x(), c.y(), 12.0 - c.x(), 12.0 - c.y()}) - 0.3);
      bool apart = r > 0.05;  // boxes apart too: each disk is its own group
      for (const StaticObstacle& o : scene.obstacles) {
        const Circle& other = std::get<Circle>(o.shape);
        apart = apart && (c - other.center).cwiseAbs().maxCoeff() > r + other.radius + 0.3;
      }
      if (apart) scene.obstacles.push_back(test::disk(c.x(), c.y(), r));
    }
    expect_generalized_voronoi_properties(scene, 0.17);
    const CollisionWorld world(scene);
    for (const Vec2& v : voronoi_graph(world, 0.17).vertices) {
      const std::vector<double> d = element_distances(scene, v);
      EXPECT_NEAR(d[2], d[0], kDistanceTolerance) << "seed " << seed << " vertex " << v.transpose();
    }
  }
}

TEST(VoronoiGraph, RandomWorldsWithSpecksAndNeedlesAtTheirVerticesKeepEveryGraphPointClear) {
  // Vertices far enough beyond the clearance are taken as clear without measuring, which holds only
  // while every obstacle is among the sites. Specks and needles thinner than the 0.1 mm input unit,
  // put at the vertices of the world without them, vanish from Boost's input: the graph must still
  // keep none of those points, by the world's own point clearance.
  for (unsigned seed = 1; seed <= 6; ++seed) {
    Scene scene = test::base_scene("random", 10.0, 0.15);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 10.0), size(0.05, 1.5), angle(-M_PI, M_PI);
    for (int k = 0; k < 12; ++k) {
      const Vec2 c(u(rng), u(rng));
      switch (k % 3) {
        case 0:
          scene.obstacles.push_back(test::disk(c.x(), c.y(), size(rng)));
          break;
        case 1:
          scene.obstacles.push_back(test::box(c.x(), c.y(), size(rng), size(rng), k % 2 ? 0.0 : angle(rng)));
          break;
        default: {
          const double r = size(rng), a = angle(rng);
          scene.obstacles.push_back(test::polygon({c + r * heading_vector(a), c + r * heading_vector(a + 2.5),
                                                   c + 0.5 * r * heading_vector(a + 4.0)}));
        }
      }
    }
    for (const double min_clearance : {0.0, 0.1, 0.3}) {
      Scene specked = scene;
      const VoronoiGraph plain = voronoi_graph(CollisionWorld(scene), min_clearance);
      for (std::size_t i = 0; i < plain.vertices.size(); ++i) {
        const Vec2& v = plain.vertices[i];
        if (i % 2 == 0) {
          specked.obstacles.push_back(test::box(v.x(), v.y(), 2e-5, 2e-5, angle(rng)));
        } else {  // a needle from the vertex out to 0.5 m away
          const Vec2 d = heading_vector(angle(rng)), n(-d.y(), d.x());
          specked.obstacles.push_back(test::polygon({v - 1e-6 * n, v + 0.5 * d, v + 1e-6 * n}));
        }
      }
      const CollisionWorld world(specked);
      const VoronoiGraph graph = voronoi_graph(world, min_clearance);
      for (const Vec2& v : graph.vertices)
        EXPECT_GE(world.point_clearance(v), min_clearance) << "seed " << seed << " vertex " << v.transpose();
      for (const auto& [a, b] : graph.segments)
        for (const Vec2& p : {a, b})
          EXPECT_GE(world.point_clearance(p), min_clearance)
              << "seed " << seed << " segment end " << p.transpose();
    }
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

TEST(VoronoiGraph, StopsAtTheFirstTrueOfItsPredicate) {
  const CollisionWorld world(test::normal_scene());
  for (int k = 1; k <= 8; ++k) {
    int calls = 0;
    const auto graph = voronoi_graph(world, 0.25, [&] { return ++calls >= k; });
    EXPECT_FALSE(graph.has_value()) << k;
    EXPECT_EQ(calls, k);
  }
  int calls = 0;
  EXPECT_TRUE(voronoi_graph(world, 0.25, [&] { return ++calls < 0; }).has_value());
}

/// Blobs of occupied cells (rectangles of cells, in cell coordinates [x0, x1) x [y0, y1)).
struct CellBlob {
  int x0, y0, x1, y1;
};

std::shared_ptr<OccupancyGrid> blob_grid(int width, int height, double resolution,
                                         const std::vector<CellBlob>& blobs) {
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = width, grid->height = height, grid->resolution = resolution;
  grid->occupied.assign(static_cast<std::size_t>(width) * height, 0);
  for (const CellBlob& b : blobs)
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) grid->occupied[static_cast<std::size_t>(y) * width + x] = 1;
  return grid;
}

/// Distance from p to each blob (brute force over its occupied cells, each a closed square) and
/// to each wall, sorted.
std::vector<double> blob_distances(const OccupancyGrid& grid, const std::vector<CellBlob>& blobs,
                                   const Bounds2& bounds, const Vec2& p) {
  std::vector<double> d = {p.x() - bounds.min.x(), bounds.max.x() - p.x(), p.y() - bounds.min.y(),
                           bounds.max.y() - p.y()};
  for (const CellBlob& b : blobs) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) {
        const Vec2 lo = grid.origin + grid.resolution * Vec2(x, y), hi = lo + Vec2::Constant(grid.resolution);
        nearest = std::min(nearest, (p - p.cwiseMax(lo).cwiseMin(hi)).norm());
      }
    d.push_back(nearest);
  }
  std::sort(d.begin(), d.end());
  return d;
}

TEST(VoronoiGraph, GridLayerCellsAreObstacles) {
  // A grid-only scene: three blobs of cells, no obstacle. Vertices and segment ends must be as
  // far from the nearest blob or wall as from a second one, by the brute-force distances.
  const std::vector<CellBlob> blobs = {{30, 30, 50, 90}, {90, 20, 110, 60}, {140, 50, 170, 100}};
  const auto grid = blob_grid(200, 120, 0.1, blobs);
  const Bounds2 bounds{Vec2(0, 0), Vec2(20, 12)};
  const CollisionWorld world(bounds, Footprint::disk(0.2), {}, grid);
  const double min_clearance = 0.3, tolerance = 1e-3;
  const VoronoiGraph graph = voronoi_graph(world, min_clearance);
  const auto wall_distance = [&](const Vec2& p) {
    return std::min(
        {p.x() - bounds.min.x(), bounds.max.x() - p.x(), p.y() - bounds.min.y(), bounds.max.y() - p.y()});
  };
  // Points of the graph whose two nearest elements are blobs (both nearer than every wall), by gap.
  int in_gap_ab = 0, in_gap_bc = 0;
  const auto count_between = [&](const Vec2& p, const std::vector<double>& d) {
    if (wall_distance(p) <= d[1] + tolerance) return;
    in_gap_ab += p.x() > 5.0 && p.x() < 9.0;
    in_gap_bc += p.x() > 11.0 && p.x() < 14.0;
  };
  for (const Vec2& v : graph.vertices) {
    const std::vector<double> d = blob_distances(*grid, blobs, bounds, v);
    EXPECT_GE(d[0], min_clearance - tolerance) << v.transpose();
    EXPECT_NEAR(d[1], d[0], tolerance) << v.transpose();
    EXPECT_NEAR(world.point_clearance(v), d[0], tolerance) << v.transpose();
    count_between(v, d);
  }
  ASSERT_FALSE(graph.segments.empty());
  for (const auto& [a, b] : graph.segments)
    for (const Vec2& p : {a, b}) {
      const std::vector<double> d = blob_distances(*grid, blobs, bounds, p);
      EXPECT_NEAR(d[1], d[0], tolerance) << p.transpose();
      count_between(p, d);
    }
  EXPECT_GT(in_gap_ab, 0);  // blobs A and B (x 5-9 m) have graph points between them
  EXPECT_GT(in_gap_bc, 0);  // and B and C (x 11-14 m)
  // Without the grid layer the same bounds have only the empty room's two vertices.
  const CollisionWorld empty(bounds, Footprint::disk(0.2), {});
  EXPECT_EQ(voronoi_graph(empty, min_clearance).vertices.size(), 2u);
}

TEST(VoronoiGraph, TouchingMapBoxesAtTheWallsAreTracedExactly) {
  // Every occupied cell its own box obstacle (boxes touching along edges and at the walls, as a map's
  // merged boxes do): the graph is that of the blobs and walls, by the brute-force distances.
  const std::vector<CellBlob> blobs = {
      {0, 0, 25, 20}, {60, 50, 80, 120}, {120, 30, 150, 60}, {185, 0, 200, 25}};
  const auto grid = blob_grid(200, 120, 0.1, blobs);
  Scene scene = test::base_scene("cells", 1.0, 0.2);
  scene.bounds = {Vec2(0, 0), Vec2(20, 12)};
  for (const CellBlob& b : blobs)
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x)
        scene.obstacles.push_back(test::box(0.1 * x + 0.05, 0.1 * y + 0.05, 0.1, 0.1));
  const CollisionWorld world(scene.bounds, Footprint::disk(0.2), scene.obstacles);
  const double min_clearance = 0.3, tolerance = 1e-3;
  const VoronoiGraph graph = voronoi_graph(world, min_clearance);
  ASSERT_GE(graph.vertices.size(), 4u);
  for (const Vec2& v : graph.vertices) {
    const std::vector<double> d = blob_distances(*grid, blobs, scene.bounds, v);
    EXPECT_GE(d[0], min_clearance - tolerance) << v.transpose();
    EXPECT_NEAR(d[1], d[0], tolerance) << v.transpose();
    EXPECT_NEAR(d[2], d[0], tolerance) << "a vertex is between three elements " << v.transpose();
  }
  ASSERT_FALSE(graph.segments.empty());
  for (const auto& [a, b] : graph.segments)
    for (const Vec2& p : {a, b}) {
      const std::vector<double> d = blob_distances(*grid, blobs, scene.bounds, p);
      EXPECT_NEAR(d[1], d[0], tolerance) << p.transpose();
    }
}

TEST(VoronoiGraph, GridLayerTooFineToMergeIsCoarsenedAndCovered) {
  // A 220 x 220 checkerboard of single cells (24,200 occupied) merges into more boxes than
  // kMaxVoronoiGridBoxes: the coarsened blocks still cover every cell, so no vertex is nearer
  // to an occupied cell than the clearance.
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = grid->height = 240, grid->resolution = 0.05;
  grid->occupied.assign(240u * 240u, 0);
  for (int y = 10; y < 230; ++y)
    for (int x = 10; x < 230; ++x) grid->occupied[static_cast<std::size_t>(y) * 240 + x] = (x + y) % 2;
  const Bounds2 bounds{Vec2(0, 0), Vec2(20, 20)};
  const CollisionWorld world(bounds, Footprint::disk(0.2), {}, grid);
  const VoronoiGraph graph = voronoi_graph(world, 0.25);
  ASSERT_FALSE(graph.vertices.empty());
  for (const Vec2& v : graph.vertices)
    for (int y = 0; y < grid->height; ++y)
      for (int x = 0; x < grid->width; ++x) {
        if (!grid->is_occupied(x, y)) continue;
        const Vec2 lo = grid->resolution * Vec2(x, y), hi = lo + Vec2::Constant(grid->resolution);
        ASSERT_GE((v - v.cwiseMax(lo).cwiseMin(hi)).norm(), 0.25 - 1e-9) << v.transpose();
      }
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

/// 12 disks at random centres (seed 7) in a 20 m room, and those centres.
Scene random_disks(std::vector<Vec2>* centres) {
  Scene scene = test::base_scene("random", 20.0, 0.2);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(1.0, 19.0);
  for (int i = 0; i < 12; ++i) {
    centres->emplace_back(coord(rng), coord(rng));
    scene.obstacles.push_back(test::disk(centres->back().x(), centres->back().y(), 0.3));
  }
  return scene;
}

/// By brute force: the circumcentres of the centre triples whose circumcircle holds no other centre,
/// inside the bounds with the clearance.
std::vector<Vec2> empty_circumcircle_centres(const std::vector<Vec2>& centres, const Scene& scene,
                                             const CollisionWorld& world, double min_clearance) {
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
  return expected;
}

void expect_same_points(const std::vector<Vec2>& found, const std::vector<Vec2>& expected) {
  ASSERT_EQ(found.size(), expected.size());
  for (const Vec2& v : found)
    EXPECT_TRUE(std::any_of(expected.begin(), expected.end(), [&](const Vec2& e) {
      return (e - v).norm() < 1e-3;
    })) << v.transpose();
}

TEST(DelaunayCircumcentres, MatchesBruteForceEmptyCircumcircles) {
  std::vector<Vec2> centres;
  const Scene scene = random_disks(&centres);
  const CollisionWorld world(scene);
  const VoronoiGraph graph = delaunay_circumcentres(world, 0.2);
  EXPECT_EQ(graph.input, VoronoiInput::Centres);
  expect_same_points(graph.vertices, empty_circumcircle_centres(centres, scene, world, 0.2));
}

// attraction_graph() on a fake clock: time moves only when the test says, so where the budget cuts
// does not depend on the machine.
struct FakeClock {
  StopCondition::Clock::time_point t0{std::chrono::seconds(1000)};
  std::shared_ptr<double> seconds = std::make_shared<double>(0.0);  // now - t0
  StopCondition budget(double deadline_s) const {
    StopCondition c;
    c.deadline = t0 + std::chrono::duration_cast<StopCondition::Clock::duration>(
                          std::chrono::duration<double>(deadline_s));
    c.clock = [t0 = t0, seconds = seconds] {
      return t0 + std::chrono::duration_cast<StopCondition::Clock::duration>(
                      std::chrono::duration<double>(*seconds));
    };
    return c;
  }
};

TEST(AttractionGraph, WithinItsBudgetIsTheBoundaryGraph) {
  std::vector<Vec2> centres;
  const CollisionWorld world(random_disks(&centres));
  const FakeClock clock;
  const auto graph = attraction_graph(
      world, 0.2, [] { return false; }, clock.budget(1.0));
  ASSERT_TRUE(graph);
  EXPECT_EQ(graph->input, VoronoiInput::Boundaries);
  const VoronoiGraph full = voronoi_graph(world, 0.2);
  EXPECT_EQ(graph->vertices, full.vertices);
  EXPECT_EQ(graph->segments.size(), full.segments.size());
}

TEST(AttractionGraph, PastTheBoundaryShareFallsBackToTheCentres) {
  std::vector<Vec2> centres;
  const Scene scene = random_disks(&centres);
  const CollisionWorld world(scene);
  const FakeClock clock;
  // The clock reads 0 when the budget is split, then 0.8 s: past the boundary graph's 0.75 s share of
  // the 1 s budget (at its first poll), before the end of the budget.
  int calls = 0;
  StopCondition setup = clock.budget(1.0);
  const auto base = setup.clock;
  setup.clock = [&, base] {
    if (++calls > 1) *clock.seconds = 0.8;
    return base();
  };
  const auto graph = attraction_graph(
      world, 0.2, [] { return false; }, setup);
  ASSERT_TRUE(graph);
  EXPECT_EQ(graph->input, VoronoiInput::Centres);
  expect_same_points(graph->vertices, empty_circumcircle_centres(centres, scene, world, 0.2));
}

TEST(AttractionGraph, NothingFitsGivesNoGraphAndTheCallersStopGivesNothing) {
  std::vector<Vec2> centres;
  const CollisionWorld world(random_disks(&centres));
  const FakeClock clock;
  *clock.seconds = 2.0;  // past the 1 s budget from the start
  const auto none = attraction_graph(
      world, 0.2, [] { return false; }, clock.budget(1.0));
  ASSERT_TRUE(none);
  EXPECT_EQ(none->input, VoronoiInput::None);
  EXPECT_TRUE(none->vertices.empty());
  EXPECT_TRUE(none->segments.empty());
  *clock.seconds = 0.0;
  EXPECT_FALSE(attraction_graph(
      world, 0.2, [] { return true; }, clock.budget(1.0)));
  // Stopped by the caller half way through the boundary graph: nothing, not a fallback.
  int polls = 0;
  EXPECT_FALSE(attraction_graph(
      world, 0.2, [&] { return ++polls > 3; }, clock.budget(1.0)));
}

TEST(AttractionGraph, WithoutADeadlineLargeInputsUseTheCentres) {
  // kMaxVoronoiObstacleVertices / 8 + 1 disks (a circle counts 8 vertices) on a lattice.
  const int disks = static_cast<int>(kMaxVoronoiObstacleVertices / 8) + 1;
  const int side = static_cast<int>(std::ceil(std::sqrt(disks)));
  Scene scene = test::base_scene("lattice", 2.0 * side + 2.0, 0.2);
  std::vector<Vec2> centres;
  for (int k = 0; k < disks; ++k) {
    // Jittered so that no four centres are cocircular.
    centres.emplace_back(2.0 + 2.0 * (k % side) + 0.1 * std::sin(3.0 * k),
                         2.0 + 2.0 * (k / side) + 0.1 * std::cos(5.0 * k));
    scene.obstacles.push_back(test::disk(centres.back().x(), centres.back().y(), 0.3));
  }
  const CollisionWorld world(scene);
  const auto graph = attraction_graph(
      world, 0.2, [] { return false; }, StopCondition{});
  ASSERT_TRUE(graph);
  EXPECT_EQ(graph->input, VoronoiInput::Centres);
  EXPECT_GT(graph->vertices.size(), static_cast<std::size_t>(disks));
  // Each vertex is a Delaunay circumcentre: equidistant from its three nearest centres, by brute force.
  for (std::size_t i = 0; i < graph->vertices.size(); i += 97) {
    const Vec2 v = graph->vertices[i];
    std::vector<double> d;
    for (const Vec2& c : centres) d.push_back((c - v).norm());
    std::partial_sort(d.begin(), d.begin() + 3, d.end());
    EXPECT_NEAR(d[2], d[0], 1e-3) << v.transpose();
  }
  const CollisionWorld small(test::normal_scene());
  const auto boundary = attraction_graph(
      small, 0.25, [] { return false; }, StopCondition{});
  ASSERT_TRUE(boundary);
  EXPECT_EQ(boundary->input, VoronoiInput::Boundaries);
}

}  // namespace
}  // namespace amrrt
