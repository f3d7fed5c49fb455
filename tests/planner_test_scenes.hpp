#pragma once
// Scenes built in code for the planner tests (the shapes of the paper's five scenes: Bug,
// Simple, Normal, Obstacle, Hard), plus helpers to pose an OMPL problem on them.

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>

#include <memory>
#include <string>
#include <vector>

#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::test {

inline StaticObstacle box(double cx, double cy, double length, double width, double heading = 0.0) {
  return {OrientedBox{Vec2(cx, cy), length, width, heading}, ""};
}
inline StaticObstacle disk(double cx, double cy, double r) { return {Circle{Vec2(cx, cy), r}, ""}; }
inline StaticObstacle polygon(std::vector<Vec2> v) { return {Polygon{std::move(v)}, ""}; }

inline Scene base_scene(const std::string& name, double size, double robot_radius) {
  Scene s;
  s.name = name;
  s.bounds = {Vec2(0, 0), Vec2(size, size)};
  s.robot = Footprint::disk(robot_radius);
  s.goal_tolerance = 0.05;
  return s;
}

/// A U-shaped trap (one non-convex polygon) around the start, opening away from the goal.
inline Scene bug_scene() {
  Scene s = base_scene("bug", 12.0, 0.2);
  s.start = {4.0, 6.0, 0.0};
  s.goal = {10.5, 6.0, 0.0};
  s.obstacles.push_back(polygon(
      {{2.5, 3.0}, {6.0, 3.0}, {6.0, 9.0}, {2.5, 9.0}, {2.5, 8.4}, {5.4, 8.4}, {5.4, 3.6}, {2.5, 3.6}}));
  s.obstacles.push_back(disk(8.5, 4.0, 0.8));
  return s;
}

/// A few large obstacles of each kind.
inline Scene simple_scene() {
  Scene s = base_scene("simple", 16.0, 0.2);
  s.start = {1.5, 1.5, 0.0};
  s.goal = {14.5, 14.5, 0.0};
  s.obstacles = {disk(5.0, 5.0, 1.8), box(10.0, 9.0, 5.0, 1.2, 0.6), disk(12.0, 4.0, 1.5),
                 polygon({{3.0, 10.0}, {6.5, 9.0}, {6.0, 13.0}}), disk(8.0, 14.0, 1.0)};
  return s;
}

/// A dense grid of small disks in a small room.
inline Scene normal_scene() {
  Scene s = base_scene("normal", 6.0, 0.1);
  s.start = {0.4, 0.4, 0.0};
  s.goal = {5.6, 5.6, 0.0};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      s.obstacles.push_back(disk(1.2 + 1.2 * i + 0.15 * (j % 2), 1.2 + 1.2 * j, 0.32));
  return s;
}

/// Many boxes at assorted headings, some overlapping.
inline Scene obstacle_scene() {
  Scene s = base_scene("obstacle", 12.0, 0.2);
  s.start = {1.0, 1.0, 0.0};
  s.goal = {11.0, 11.0, 0.0};
  const double spots[][4] = {{3, 3, 0.3, 1.6},     {6, 2.5, 1.1, 1.2},   {9, 3.5, 0.2, 1.4},
                             {2.5, 6.5, 1.4, 1.0}, {5.5, 6, 0.8, 2.0},   {6.5, 6.8, 0.0, 1.0},
                             {9, 7, 0.5, 1.8},     {3.5, 9.5, 0.9, 1.5}, {7, 10, 0.2, 1.3},
                             {10, 9.8, 1.3, 1.0}};
  for (const auto& p : spots) s.obstacles.push_back(box(p[0], p[1], 2.0 * p[3], 0.8 * p[3], p[2]));
  return s;
}

/// A maze of walls: the optimal path winds through three gaps.
inline Scene hard_scene() {
  Scene s = base_scene("hard", 16.0, 0.2);
  s.start = {1.0, 1.0, 0.0};
  s.goal = {15.0, 15.0, 0.0};
  s.obstacles = {box(5.0, 6.0, 10.0, 0.4), box(11.0, 10.0, 10.0, 0.4), box(5.0, 13.0, 10.0, 0.4),
                 box(13.0, 3.0, 0.4, 6.0), disk(8.0, 2.5, 1.0),        disk(3.0, 9.0, 1.2),
                 disk(12.0, 13.5, 0.9)};
  return s;
}

inline std::vector<Scene> paper_scenes() {
  return {bug_scene(), simple_scene(), normal_scene(), obstacle_scene(), hard_scene()};
}

/// A rectangle robot (SE(2)) in the Simple scene.
inline Scene car_scene() {
  Scene s = simple_scene();
  s.name = "simple_car";
  s.robot = Footprint::rectangle(0.6, 0.3);
  s.goal_tolerance = 0.3;
  return s;
}

/// An OMPL problem on a scene: its space information, start and goal (with tolerance).
struct Problem {
  Scene scene;
  std::shared_ptr<const CollisionWorld> world;
  ompl::base::SpaceInformationPtr si;
  ompl::base::ProblemDefinitionPtr pdef;
};

inline Problem make_problem(const Scene& scene) {
  Problem p{scene, std::make_shared<const CollisionWorld>(scene), nullptr, nullptr};
  p.si = make_space_information(scene, p.world);
  p.pdef = std::make_shared<ompl::base::ProblemDefinition>(p.si);
  ompl::base::ScopedState<> start(p.si), goal(p.si);
  from_pose(*p.si->getStateSpace(), scene.start, start.get());
  from_pose(*p.si->getStateSpace(), scene.goal, goal.get());
  p.pdef->setStartAndGoalStates(start, goal, scene.goal_tolerance);
  return p;
}

}  // namespace amrrt::test
