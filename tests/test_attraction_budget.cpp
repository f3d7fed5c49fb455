// AM-RRT* with a setup budget too short for its attraction graph: the setup falls back (obstacle centres,
// then no graph) and the planner still samples with its share of the budget and returns a path.
#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "planner_test_scenes.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// A 1 s setup budget on a fake clock (no wall clock): it reads 0 s on its first call (when
/// attraction_graph() splits the budget) and `seconds_later` on every call after.
StopCondition jumping_budget(double seconds_later) {
  const StopCondition::Clock::time_point t0{std::chrono::seconds(1000)};
  StopCondition c;
  c.deadline = t0 + std::chrono::seconds(1);
  const auto later = t0 + std::chrono::duration_cast<StopCondition::Clock::duration>(
                              std::chrono::duration<double>(seconds_later));
  c.clock = [t0, later, calls = std::make_shared<int>(0)] { return ++*calls == 1 ? t0 : later; };
  return c;
}

/// Solves `p` with AM-RRT* and the attraction of voronoi_attraction(world, setup) for 3000 iterations.
std::shared_ptr<AMRRTstar> solve_with(const test::Problem& p, const StopCondition& setup) {
  auto planner = std::make_shared<AMRRTstar>(p.si, voronoi_attraction(p.world, setup));
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  EXPECT_EQ(planner->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  return planner;
}

/// Distance from q to the obstacle (negative inside), by brute force: a disk's centre distance, or a ray
/// crossing count and the nearest edge of the outline.
double obstacle_distance(const StaticObstacle& o, const Vec2& q) {
  if (const auto* c = std::get_if<Circle>(&o.shape)) return (q - c->center).norm() - c->radius;
  const std::vector<Vec2> v = shape_vertices(o.shape);
  bool inside = false;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > q.y()) != (v[j].y() > q.y()) &&
        q.x() < v[j].x() + (q.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y()))
      inside = !inside;
    nearest = std::min(nearest, point_segment_distance(q, v[i], v[j]));
  }
  return inside ? -nearest : nearest;
}

/// The path starts at the start, ends in the goal region, and every point 1 cm apart along it keeps the
/// robot's radius from every obstacle (brute force over the scene's disks and boxes).
void expect_free_path(const test::Problem& p) {
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(p.pdef->getSolutionPath());
  ASSERT_TRUE(path);
  const auto& space = *p.si->getStateSpace();
  const double radius = p.scene.robot.bounding_radius();
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i) {
    const Vec2 a = to_pose(space, path->getState(i)).position(),
               b = to_pose(space, path->getState(i + 1)).position();
    const int steps = 1 + static_cast<int>((b - a).norm() / 0.01);
    for (int k = 0; k <= steps; ++k) {
      const Vec2 q = a + (b - a) * (static_cast<double>(k) / steps);
      for (const StaticObstacle& o : p.scene.obstacles)
        EXPECT_GE(obstacle_distance(o, q), radius - 1e-9) << q.transpose();
    }
  }
  EXPECT_LT((to_pose(space, path->getState(0)).position() - p.scene.start.position()).norm(), 1e-12);
  EXPECT_LE(
      (to_pose(space, path->getState(path->getStateCount() - 1)).position() - p.scene.goal.position()).norm(),
      p.scene.goal_tolerance + 1e-9);
}

TEST(AttractionBudget, NoTimeForAnyGraphPlansWithTheGoalPotentialOnly) {
  const test::Problem p = test::make_problem(test::simple_scene());
  const auto planner = solve_with(p, jumping_budget(2.0));
  EXPECT_EQ(planner->attraction_input(), VoronoiInput::None);
  EXPECT_TRUE(planner->attraction().vertices.empty());
  ob::PlannerData data(p.si);
  planner->getPlannerData(data);
  EXPECT_EQ(data.properties["attraction input INTEGER"], "2");  // OMPL copies progress properties there
  EXPECT_EQ(planner->getPlannerProgressProperties().at("attraction input INTEGER")(), "2");
  EXPECT_GE(planner->iterations(), 2980u);  // the planner kept its iterations
  expect_free_path(p);
}

TEST(AttractionBudget, NoTimeForTheBoundaryGraphUsesTheObstacleCentres) {
  const test::Problem p = test::make_problem(test::simple_scene());
  const auto planner = solve_with(p, jumping_budget(0.8));  // past the 0.75 s share, before the deadline
  EXPECT_EQ(planner->attraction_input(), VoronoiInput::Centres);
  const VoronoiGraph centres = delaunay_circumcentres(
      *p.world, p.world->robot().bounding_radius() + planner->getPotentialParams().clearance_margin);
  EXPECT_EQ(planner->attraction().vertices, centres.vertices);
  EXPECT_EQ(planner->getPlannerProgressProperties().at("attraction input INTEGER")(), "1");
  expect_free_path(p);
}

TEST(AttractionBudget, WithinTheBudgetTheBoundaryGraphIsBuilt) {
  const test::Problem p = test::make_problem(test::simple_scene());
  const auto planner = solve_with(p, jumping_budget(0.0));
  EXPECT_EQ(planner->attraction_input(), VoronoiInput::Boundaries);
  EXPECT_EQ(planner->attraction().vertices,
            voronoi_graph(*p.world,
                          p.world->robot().bounding_radius() + planner->getPotentialParams().clearance_margin)
                .vertices);
  expect_free_path(p);
}

}  // namespace
}  // namespace amrrt
