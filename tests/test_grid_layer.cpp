// The grid layer of CollisionWorld (Scene::occupancy): every query must answer as the same world
// built from one box per occupied cell (the FCL broadphase pieces, an independent code path), as
// the merged boxes for every yes/no question, and as a brute-force minimum over the cells for
// point clearance. Random small grids; resolutions of powers of two keep the cell corners exact
// in both representations. Also: loading a map that cannot be merged keeps it as a grid.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

using ::testing::HasSubstr;

OccupancyGrid random_grid(std::mt19937_64& rng, int w, int h, double resolution, double density) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.resolution = resolution;
  g.origin = Vec2(1.0, -2.0);
  std::bernoulli_distribution occupied(density);
  g.occupied.resize(static_cast<size_t>(w) * h);
  for (auto& c : g.occupied) c = occupied(rng) ? 1 : 0;
  return g;
}

std::vector<StaticObstacle> cell_boxes(const OccupancyGrid& g) {
  std::vector<StaticObstacle> boxes;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (g.is_occupied(x, y))
        boxes.push_back(
            {OrientedBox{g.origin + g.resolution * Vec2(x + 0.5, y + 0.5), g.resolution, g.resolution, 0.0},
             "cell"});
  return boxes;
}

std::vector<StaticObstacle> merged_boxes(const OccupancyGrid& g) {
  std::vector<StaticObstacle> boxes;
  for (const OrientedBox& b : merge_occupied_cells(g)) boxes.push_back({b, "map"});
  return boxes;
}

// Brute force: the least signed distance from p to a cell (the rectangle SDF) or a wall.
double brute_point_clearance(const OccupancyGrid& g, const Bounds2& bounds, const Vec2& p) {
  double best = std::min({p.x() - bounds.min.x(), p.y() - bounds.min.y(), bounds.max.x() - p.x(),
                          bounds.max.y() - p.y()});
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (!g.is_occupied(x, y)) continue;
      const Vec2 c = g.origin + g.resolution * Vec2(x + 0.5, y + 0.5);
      const Vec2 q = (p - c).cwiseAbs() - Vec2::Constant(0.5 * g.resolution);
      best = std::min(best, q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0));
    }
  return best;
}

struct Worlds {
  std::shared_ptr<const OccupancyGrid> grid;
  Bounds2 bounds;
  std::unique_ptr<CollisionWorld> layer, cells, merged;
};

Worlds make_worlds(std::mt19937_64& rng, const Footprint& robot, std::vector<StaticObstacle> extra = {}) {
  Worlds w;
  std::uniform_int_distribution<int> size(3, 14);
  std::uniform_real_distribution<double> density(0.1, 0.6);
  const double resolution = std::uniform_int_distribution<int>(0, 2)(rng) == 0 ? 1.0 : 0.5;
  w.grid = std::make_shared<const OccupancyGrid>(random_grid(rng, size(rng), size(rng), resolution, density(rng)));
  const Bounds2 extent = w.grid->extent();
  w.bounds = {extent.min - Vec2(1.0, 1.5), extent.max + Vec2(1.5, 1.0)};
  std::vector<StaticObstacle> cells = cell_boxes(*w.grid), merged = merged_boxes(*w.grid);
  cells.insert(cells.end(), extra.begin(), extra.end());
  merged.insert(merged.end(), extra.begin(), extra.end());
  w.layer = std::make_unique<CollisionWorld>(w.bounds, robot, extra, w.grid);
  w.cells = std::make_unique<CollisionWorld>(w.bounds, robot, cells);
  w.merged = std::make_unique<CollisionWorld>(w.bounds, robot, merged);
  return w;
}

void expect_same_answers(const Footprint& robot, std::uint64_t seed, std::vector<StaticObstacle> extra = {}) {
  std::mt19937_64 rng(seed);
  int collisions = 0, clear = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Worlds w = make_worlds(rng, robot, extra);
    std::uniform_real_distribution<double> x(w.bounds.min.x(), w.bounds.max.x()),
        y(w.bounds.min.y(), w.bounds.max.y()), heading(-M_PI, M_PI), step(-2.0, 2.0), turn(-1.0, 1.0);
    for (int q = 0; q < 150; ++q) {
      const Pose2 a{x(rng), y(rng), heading(rng)};
      const Pose2 b{a.x + step(rng), a.y + step(rng), a.heading + turn(rng)};
      for (const double margin : {0.0, 0.15}) {
        const bool valid = w.layer->is_valid(a, margin);
        EXPECT_EQ(valid, w.cells->is_valid(a, margin)) << "trial " << trial << " pose " << a.x << " " << a.y;
        EXPECT_EQ(valid, w.merged->is_valid(a, margin));
        const bool motion = w.layer->is_motion_valid(a, b, margin);
        EXPECT_EQ(motion, w.cells->is_motion_valid(a, b, margin)) << "trial " << trial;
        EXPECT_EQ(motion, w.merged->is_motion_valid(a, b, margin));
        (motion ? clear : collisions)++;
      }
      const double clearance = w.layer->clearance(a);
      EXPECT_NEAR(clearance, w.cells->clearance(a), 1e-9) << "trial " << trial;
      const double merged_clearance = w.merged->clearance(a);
      if (merged_clearance > 0.0) {
        EXPECT_NEAR(clearance, merged_clearance, 1e-9);
      } else {
        EXPECT_LE(clearance, 1e-12);
      }
      const Vec2 p = a.position();
      const double point = w.layer->point_clearance(p);
      EXPECT_NEAR(point, w.cells->point_clearance(p), 1e-9);
      if (extra.empty()) {
        EXPECT_NEAR(point, brute_point_clearance(*w.grid, w.bounds, p), 1e-9);
      }
    }
  }
  // Both outcomes occur often enough for the comparison to mean something.
  EXPECT_GT(collisions, 500);
  EXPECT_GT(clear, 500);
}

TEST(GridLayer, DiskRobotAnswersAsOneBoxPerCellAndAsTheMergedBoxes) {
  expect_same_answers(Footprint::disk(0.3), 1);
}

TEST(GridLayer, RectangleRobotAnswersAsOneBoxPerCellAndAsTheMergedBoxes) {
  expect_same_answers(Footprint::rectangle(0.9, 0.4, Vec2(0.25, 0.0)), 2);
}

TEST(GridLayer, CombinesWithObstaclePieces) {
  expect_same_answers(Footprint::disk(0.25), 3,
                      {{Circle{Vec2(2.0, 0.0), 0.7}, "disk"},
                       {Polygon{{Vec2(4.0, 1.0), Vec2(6.0, 1.5), Vec2(5.0, 3.0), Vec2(4.5, 1.8)}}, "poly"}});
}

TEST(GridLayer, InconsistentGridIsRejectedNamingTheField) {
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = 4;
  grid->height = 4;
  grid->occupied.assign(15, 0);
  EXPECT_THROW(CollisionWorld({{0, 0}, {4, 4}}, Footprint::disk(0.2), {}, grid), std::invalid_argument);
  grid->occupied.assign(16, 0);
  grid->origin = Vec2(1e9, 0.0);
  try {
    CollisionWorld({{0, 0}, {4, 4}}, Footprint::disk(0.2), {}, grid);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("occupancy.extent"));
  }
}

TEST(GridLayer, ReferencePathUsesTheGridSearchAndTheTangentGraphRefusesTheLayer) {
  // A wall of cells across the map but its top row: the path must go over it, not through it.
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = 20;
  grid->height = 10;
  grid->resolution = 0.5;
  grid->occupied.assign(200, 0);
  for (int y = 0; y < 8; ++y) grid->occupied[static_cast<size_t>(y) * 20 + 10] = 1;
  Scene scene;
  scene.bounds = grid->extent();
  scene.robot = Footprint::disk(0.2);
  scene.start = {1.0, 1.0, 0.0};
  scene.goal = {9.0, 1.0, 0.0};
  scene.occupancy = grid;
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, ReferenceOptions{});
  ASSERT_TRUE(path.found);
  EXPECT_EQ(path.method, ReferenceMethod::Grid);
  // Over the wall's top (y = 4 m, plus the radius): far longer than the straight 8 m.
  EXPECT_GT(path.length, 2.0 * std::hypot(4.0, 3.2) - 0.1);
  ReferenceOptions tangent;
  tangent.method = ReferenceMethod::TangentGraph;
  EXPECT_THROW(reference_shortest_path(scene, world, tangent), std::invalid_argument);
}

std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "amrrt_grid_layer" / info->name();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// A ROS map of n x n cells at 0.5 m: a checkerboard (black = occupied) with a free square at the
// lower left, and optionally unknown grey (205) cells at the top right.
std::string write_checkerboard_map(const std::string& dir, int n, const std::string& scene_extra,
                                   const std::string& start) {
  std::string pixels(static_cast<size_t>(n) * n, '\0');
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const int row_from_bottom = n - 1 - r;
      char v = (r + c) % 2 ? '\0' : static_cast<char>(254);
      if (row_from_bottom < 8 && c < 8) v = static_cast<char>(254);
      if (row_from_bottom >= n - 4 && c >= n - 4) v = static_cast<char>(205);
      pixels[static_cast<size_t>(r) * n + c] = v;
    }
  std::ofstream(dir + "/board.pgm", std::ios::binary)
      << "P5\n" << n << " " << n << "\n255\n" << pixels;
  std::ofstream(dir + "/board.yaml") << "image: board.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
                                        "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";
  const std::string scene = dir + "/scene.yaml";
  std::ofstream(scene) << "robot: {footprint: {type: disk, radius: 0.4}}\n"
                       << "start: " << start << "\ngoal: {x: 3.0, y: 3.0, heading: 0}\n"
                       << "map: {type: ros, file: board.yaml" << scene_extra << "}\n";
  return scene;
}

TEST(GridLayer, AMapThatCannotBeMergedLoadsAsAGridLayer) {
  const std::string dir = temp_dir();
  const Scene scene = load_scene(write_checkerboard_map(dir, 512, "", "{x: 1.0, y: 1.0, heading: 0}"));
  ASSERT_TRUE(scene.occupancy);
  EXPECT_TRUE(scene.obstacles.empty());
  EXPECT_EQ(scene.occupancy->width, 512);
  const CollisionWorld world(scene);
  EXPECT_TRUE(world.is_valid(scene.start));
  EXPECT_TRUE(world.is_motion_valid(scene.start, scene.goal));
  // Next to the free square every position touches a black square.
  EXPECT_FALSE(world.is_valid({6.0, 6.0, 0.0}));
  EXPECT_FALSE(world.is_motion_valid(scene.start, {100.0, 100.0, 0.0}));
}

TEST(GridLayer, StartOnAnOccupiedCellOfAGridLayerNamesTheCell) {
  const std::string dir = temp_dir();
  try {
    load_scene(write_checkerboard_map(dir, 512, "", "{x: 100.25, y: 100.25, heading: 0}"));
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "start");
    EXPECT_THAT(e.what(), HasSubstr("occupied map cell"));
  }
}

TEST(UnknownCells, StartOnUnknownCellsIsNamedAndAllowedWithUnknownFree) {
  const std::string dir = temp_dir();
  // 64 x 64 cells (merged into boxes); the unknown square spans x, y in [30, 32] m.
  const std::string start = "{x: 31.0, y: 31.0, heading: 0}";
  try {
    load_scene(write_checkerboard_map(dir, 64, "", start));
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "start");
    EXPECT_THAT(e.what(), HasSubstr("unknown cell"));
    EXPECT_THAT(e.what(), HasSubstr("map.unknown: free"));
  }
  const Scene free = load_scene(write_checkerboard_map(dir, 64, ", unknown: free", start));
  EXPECT_TRUE(CollisionWorld(free).is_valid(free.start));
  const Scene occupied = load_scene(write_checkerboard_map(dir, 64, ", unknown: occupied", "{x: 1, y: 1, heading: 0}"));
  EXPECT_FALSE(CollisionWorld(occupied).is_valid({31.0, 31.0, 0.0}));
  try {
    load_scene(write_checkerboard_map(dir, 64, ", unknown: maybe", start));
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "map.unknown");
  }
}

TEST(UnknownCells, GridLayerNamesUnknownCellsToo) {
  const std::string dir = temp_dir();
  try {
    load_scene(write_checkerboard_map(dir, 512, "", "{x: 255.0, y: 255.0, heading: 0}"));
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "start");
    EXPECT_THAT(e.what(), HasSubstr("unknown cell"));
  }
}

TEST(UnknownCells, LoaderOptionResolvesThemAndRecordsThem) {
  const std::string dir = temp_dir();
  write_checkerboard_map(dir, 16, "", "{x: 1, y: 1, heading: 0}");
  const OccupancyGrid occupied = load_ros_map(dir + "/board.yaml");
  const OccupancyGrid free = load_ros_map(dir + "/board.yaml", UnknownCells::Free);
  int unknown = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const bool in_square = x >= 12 && y >= 12;
      EXPECT_EQ(occupied.is_unknown(x, y), in_square);
      EXPECT_EQ(free.is_unknown(x, y), in_square);
      if (in_square) {
        ++unknown;
        EXPECT_TRUE(occupied.is_occupied(x, y));
        EXPECT_FALSE(free.is_occupied(x, y));
      } else {
        EXPECT_EQ(occupied.is_occupied(x, y), free.is_occupied(x, y));
      }
    }
  EXPECT_EQ(unknown, 16);
}

}  // namespace
}  // namespace amrrt
