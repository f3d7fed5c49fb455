// Tests of vehicle_ompl.hpp: the tree state, the motion validator (rewiring included) and planning with
// make_vehicle_amrrt_star on the Normal scene, driven end to end by drive_path.
#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include "amrrt/path_optimization/path_metrics.hpp"
#include "amrrt/path_planning/arc_path_check.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/path_planning/vehicle_ompl.hpp"
#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/vehicle/steady_state.hpp"
#include "vehicle_test_support.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;
using namespace vehicle_test;

TEST(VehicleMotionValidator, RejectsAnArcThroughAnObstacleTheChordMisses) {
  // A quarter circle of radius 1 (L = 1, delta_max = 45 deg) from (0, 0, 0) to (1, 1, pi/2):
  // its middle lies R (1 - cos 45 deg) = 0.29 m outside the chord.
  VehiclePlanningOptions o = kinematic_options(45);
  o.kinematic.wheelbase = 1.0;
  const Vec2 arc_middle(std::sin(M_PI / 4), 1 - std::cos(M_PI / 4));
  const Scene scene = open_scene({{Circle{arc_middle, 0.05}, "on_arc"}});
  const auto world = std::make_shared<CollisionWorld>(scene);
  const Pose2 start{0, 0, 0}, end{1, 1, M_PI / 2};
  ASSERT_TRUE(world->is_motion_valid(start, end));  // the straight chord misses the obstacle
  const auto si = make_vehicle_space_information(scene, world, o);
  ob::ScopedState<> a(si->getStateSpace()), b(si->getStateSpace());
  from_pose(*si->getStateSpace(), start, a.get());
  from_pose(*si->getStateSpace(), end, b.get());
  const ArcPath path = dubins_arc_path(start, end, 1.0);
  ASSERT_EQ(path.size(), 1u);  // one left arc
  EXPECT_NEAR(path[0].length, M_PI / 2, 1e-9);
  EXPECT_FALSE(si->checkMotion(a.get(), b.get()));
  std::pair<ob::State*, double> last_valid{nullptr, -1.0};
  EXPECT_FALSE(si->getMotionValidator()->checkMotion(a.get(), b.get(), last_valid));
  EXPECT_GT(last_valid.second, 0.0);
  EXPECT_LT(last_valid.second, 0.5);

  const Scene free_scene = open_scene({{Circle{Vec2(0.5, 0.5), 0.05}, "on_chord"}});
  const auto free_world = std::make_shared<CollisionWorld>(free_scene);
  ASSERT_FALSE(free_world->is_motion_valid(start, end));  // the chord hits, the arc does not
  const auto free_si = make_vehicle_space_information(free_scene, free_world, o);
  EXPECT_TRUE(free_si->checkMotion(a.get(), b.get()));
}

TEST(VehicleMotionValidator, CommitEdgeCarriesTheDrivesFinalLateralState) {
  const VehiclePlanningOptions o = dynamic_options(45);
  const Scene scene = open_scene({});
  const auto world = std::make_shared<CollisionWorld>(scene);
  const auto si = make_vehicle_space_information(scene, world, o);
  const auto validator = std::dynamic_pointer_cast<const VehicleMotionValidator>(si->getMotionValidator());
  ASSERT_TRUE(validator);
  ob::ScopedState<> a(si->getStateSpace()), b(si->getStateSpace());
  from_pose(*si->getStateSpace(), Pose2{0, 0, 0}, a.get());
  const double radius = planning_turning_radius(o);  // a quarter turn left at the planning radius
  from_pose(*si->getStateSpace(), Pose2{radius, radius, M_PI / 2}, b.get());
  ASSERT_TRUE(si->checkMotion(a.get(), b.get()));
  validator->commit_edge(a.get(), b.get());
  const TrackedDrive drive = validator->drive(a.get(), b.get());
  const auto* child = b.get()->as<VehicleStateSpace::StateType>();
  EXPECT_EQ(child->lateral_speed, drive.track.back().vy);
  EXPECT_EQ(child->yaw_rate, drive.track.back().yaw_rate);
  EXPECT_NE(child->yaw_rate, 0.0);  // the edge ends turning
  // copyState copies the carried numbers.
  ob::ScopedState<> c(si->getStateSpace());
  si->copyState(c.get(), b.get());
  EXPECT_EQ(c.get()->as<VehicleStateSpace::StateType>()->yaw_rate, child->yaw_rate);
}

// A small hand-built tree for the rewiring tests, in an open world, dynamic model at 45 deg:
// a -> b straight 1 m, b -> c a left quarter turn at the planning radius R, c -> d straight 1 m;
// p -> b a right arc and q -> b a left arc, both of the planning radius and ending at b. Arriving
// at b in a right turn, the car needs more than the 3 cm bound to swing into the left turn to c
// (3.08 cm against 1.23 cm when arriving straight); arriving in a left turn it needs 1.07 cm.
struct HandBuiltTree {
  VehiclePlanningOptions options = dynamic_options(45);
  Scene scene = open_scene({});
  std::shared_ptr<CollisionWorld> world = std::make_shared<CollisionWorld>(scene);
  ob::SpaceInformationPtr si = make_vehicle_space_information(scene, world, options);
  std::shared_ptr<const VehicleMotionValidator> validator =
      std::dynamic_pointer_cast<const VehicleMotionValidator>(si->getMotionValidator());
  double radius = planning_turning_radius(options);
  Pose2 pose_a{0, 0, 0}, pose_b{1, 0, 0}, pose_c{1 + radius, radius, M_PI / 2},
      pose_d{1 + radius, radius + 1, M_PI / 2};
  Pose2 pose_p{1 - radius, -radius, M_PI / 2};
  Pose2 pose_q{1 - radius * std::sin(M_PI / 4), radius*(1 - std::cos(M_PI / 4)), -M_PI / 4};
  ob::ScopedState<> a{si->getStateSpace()}, b{si->getStateSpace()}, c{si->getStateSpace()},
      d{si->getStateSpace()};

  HandBuiltTree() {
    from_pose(*si->getStateSpace(), pose_a, a.get());
    from_pose(*si->getStateSpace(), pose_b, b.get());
    from_pose(*si->getStateSpace(), pose_c, c.get());
    from_pose(*si->getStateSpace(), pose_d, d.get());
  }
  const VehicleStateSpace& space() const { return *si->getStateSpace()->as<VehicleStateSpace>(); }
  // Checks and commits a -> b -> c -> d.
  void build() {
    ASSERT_TRUE(validator);
    for (auto [from, to] : {std::make_pair(a.get(), b.get()), {b.get(), c.get()}, {c.get(), d.get()}}) {
      ASSERT_TRUE(si->checkMotion(from, to));
      validator->commit_edge(from, to);
    }
  }
  // The largest difference of two dynamic states (m, rad, m/s, rad/s).
  static double deviation(const DynamicState& u, const DynamicState& v) {
    return std::max({std::abs(u.x - v.x), std::abs(u.y - v.y), std::abs(wrap_angle(u.yaw - v.yaw)),
                     std::abs(u.vy - v.vy), std::abs(u.yaw_rate - v.yaw_rate)});
  }
};

TEST(VehicleMotionValidator, RewiringReSimulatesTheSubtreeFromTheNewCarriedState) {
  HandBuiltTree t;
  t.build();
  const DynamicState c_before = to_dynamic_state(t.options, t.c.get());
  ob::ScopedState<> q(t.si->getStateSpace());
  from_pose(*t.si->getStateSpace(), t.pose_q, q.get());
  ASSERT_TRUE(t.si->checkMotion(q.get(), t.b.get()));
  t.validator->commit_edge(q.get(), t.b.get());
  EXPECT_EQ(t.space().tree_parent(t.b.get()), q.get());
  EXPECT_TRUE(t.space().tree_children(t.a.get()).empty());
  // Each node's carried state is the end of the drive from its parent's (round trip through
  // the carried offsets: 1e-12).
  const TrackedDrive qb = track_arc_path(t.options, dubins_arc_path(t.pose_q, t.pose_b, t.radius),
                                         dynamic_state_at_rear_axle(t.options.dynamic, 1.0, t.pose_q, 0, 0));
  EXPECT_LT(t.deviation(to_dynamic_state(t.options, t.b.get()), qb.track.back()), 1e-12);
  const TrackedDrive bc =
      track_arc_path(t.options, dubins_arc_path(t.pose_b, t.pose_c, t.radius), qb.track.back());
  ASSERT_TRUE(bc.feasible());
  EXPECT_LT(t.deviation(to_dynamic_state(t.options, t.c.get()), bc.track.back()), 1e-12);
  const TrackedDrive cd =
      track_arc_path(t.options, dubins_arc_path(t.pose_c, t.pose_d, t.radius), bc.track.back());
  EXPECT_LT(t.deviation(to_dynamic_state(t.options, t.d.get()), cd.track.back()), 1e-12);
  // The rewiring did change the grandchild's state (arriving at b turning, not straight).
  EXPECT_GT(t.deviation(to_dynamic_state(t.options, t.c.get()), c_before), 1e-3);
  // A cycle is refused.
  EXPECT_THROW(t.validator->commit_edge(t.d.get(), t.b.get()), std::invalid_argument);
}

TEST(VehicleMotionValidator, RefusesARewiringThatPushesADescendantOutOfTheBound) {
  HandBuiltTree t;
  t.build();
  ob::ScopedState<> p(t.si->getStateSpace());
  from_pose(*t.si->getStateSpace(), t.pose_p, p.get());
  // The drive of b -> c from the state p -> b ends in leaves the bound; p -> b itself does not.
  const TrackedDrive pb = track_arc_path(t.options, dubins_arc_path(t.pose_p, t.pose_b, t.radius),
                                         dynamic_state_at_rear_axle(t.options.dynamic, 1.0, t.pose_p, 0, 0));
  ASSERT_TRUE(pb.feasible());
  EXPECT_FALSE(
      track_arc_path(t.options, dubins_arc_path(t.pose_b, t.pose_c, t.radius), pb.track.back()).feasible());
  ob::ScopedState<> lone_b(t.si->getStateSpace());  // b's pose without its subtree
  from_pose(*t.si->getStateSpace(), t.pose_b, lone_b.get());
  EXPECT_TRUE(t.si->checkMotion(p.get(), lone_b.get()));
  EXPECT_FALSE(t.si->checkMotion(p.get(), t.b.get()));
  std::pair<ob::State*, double> last_valid{nullptr, -1.0};
  EXPECT_FALSE(t.validator->checkMotion(p.get(), t.b.get(), last_valid));
  EXPECT_EQ(last_valid.second, 1.0);  // the motion itself is drivable to its end
  EXPECT_TRUE(t.si->checkMotion(t.a.get(), t.b.get()));
}

TEST(VehicleStateSpace, FreeStateUnlinksTheTree) {
  HandBuiltTree t;
  t.build();
  ASSERT_EQ(t.space().tree_children(t.c.get()).size(), 1u);
  {
    ob::ScopedState<> other(t.si->getStateSpace());
    from_pose(*t.si->getStateSpace(), Pose2{t.pose_c.x, t.pose_c.y - 1, M_PI / 2}, other.get());
    ASSERT_TRUE(t.si->checkMotion(other.get(), t.d.get()));
    t.validator->commit_edge(other.get(), t.d.get());
    EXPECT_TRUE(t.space().tree_children(t.c.get()).empty());
  }  // `other` freed: d is a root again
  EXPECT_EQ(t.space().tree_parent(t.d.get()), nullptr);
  // Copies carry the numbers, not the links.
  ob::ScopedState<> copy(t.si->getStateSpace());
  t.si->copyState(copy.get(), t.b.get());
  EXPECT_EQ(t.space().tree_parent(copy.get()), nullptr);
  EXPECT_TRUE(t.space().tree_children(copy.get()).empty());
  EXPECT_EQ(copy->as<VehicleStateSpace::StateType>()->axle_offset_y,
            t.b->as<VehicleStateSpace::StateType>()->axle_offset_y);
}

// ---- planning on the Normal scene ------------------------------------------------------------

struct Plan {
  bool solved = false;
  std::vector<Pose2> states;
};

struct SolvedNormal {
  std::shared_ptr<CollisionWorld> world;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<AMRRTstar> planner;
  bool solved = false;
};

SolvedNormal solve_normal(const VehiclePlanningOptions& o, unsigned iterations) {
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/normal.yaml");
  SolvedNormal out;
  out.world = std::make_shared<CollisionWorld>(scene);
  const auto si = out.si = make_vehicle_space_information(scene, out.world, o);
  out.pdef = make_problem_definition(si, scene.start, scene.goal, scene.goal_tolerance);
  out.planner = make_vehicle_amrrt_star(si, out.world);
  out.planner->setProblemDefinition(out.pdef);
  out.planner->setup();
  out.solved =
      out.planner->solve(ob::IterationTerminationCondition(iterations)) == ob::PlannerStatus::EXACT_SOLUTION;
  return out;
}

std::vector<Pose2> solution_poses(const SolvedNormal& solved) {
  std::vector<Pose2> poses;
  for (const ob::State* s : solved.pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>()->getStates())
    poses.push_back(to_pose(*solved.si->getStateSpace(), s));
  return poses;
}

Plan plan_normal(const VehiclePlanningOptions& o, unsigned iterations) {
  const SolvedNormal solved = solve_normal(o, iterations);
  Plan out;
  out.solved = solved.solved;
  if (out.solved) out.states = solution_poses(solved);
  return out;
}

// Runs `function` in a forked child after ompl::RNG::setSeed(seed) and returns its result
// (trivially copyable, sent through a pipe). @throws std::runtime_error if the child fails.
template <class Result, class Function>
Result run_in_child(std::uint32_t seed, Function function) {
  static_assert(std::is_trivially_copyable_v<Result>);
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(seed);
    const Result result = function();
    const bool ok = ::write(fds[1], &result, sizeof result) == sizeof result;
    ::close(fds[1]);
    _exit(ok ? 0 : 1);
  }
  ::close(fds[1]);
  Result result{};
  const bool ok = ::read(fds[0], &result, sizeof result) == sizeof result;
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("child failed");
  return result;
}

// Plans in a forked child (ompl::RNG::setSeed applies once per process, before any OMPL object).
Plan plan_in_child(const VehiclePlanningOptions& o, unsigned iterations, std::uint32_t seed) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(seed);
    const Plan p = plan_normal(o, iterations);
    const std::uint64_t n = p.solved ? p.states.size() : 0;
    bool ok = ::write(fds[1], &n, sizeof n) == sizeof n;
    for (const Pose2& s : p.states) ok = ok && ::write(fds[1], &s, sizeof s) == sizeof s;
    ::close(fds[1]);
    _exit(ok ? 0 : 1);
  }
  ::close(fds[1]);
  Plan p;
  std::uint64_t n = 0;
  bool ok = ::read(fds[0], &n, sizeof n) == sizeof n;
  p.states.resize(ok ? n : 0);
  for (Pose2& s : p.states) ok = ok && ::read(fds[0], &s, sizeof s) == sizeof s;
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  p.solved = ok && n > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return p;
}

class PlannedPath : public ::testing::TestWithParam<std::pair<VehicleModelKind, double>> {};

TEST_P(PlannedPath, RespectsTheSteeringLimitAndIsCollisionFreeAsDriven) {
  const auto [model, steering_deg] = GetParam();
  const VehiclePlanningOptions o =
      model == VehicleModelKind::Kinematic ? kinematic_options(steering_deg) : dynamic_options(steering_deg);
  // Dynamic edges cost a simulation each: fewer iterations keep the test fast.
  const Plan plan = plan_in_child(o, model == VehicleModelKind::Kinematic ? 1500 : 600, 3);
  ASSERT_TRUE(plan.solved);
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/normal.yaml");
  const CollisionWorld world(scene);
  const DrivenPath driven = drive_path(world, o, plan.states);
  EXPECT_TRUE(driven.feasible);
  EXPECT_TRUE(driven.collision_free);
  EXPECT_TRUE(dense_free(world, driven.poses));
  // Every Dubins edge of the planned path within tan(delta_max) / L (the dynamic planning radius
  // is larger still).
  const double limit = std::tan(o.max_steering()) /
                       (model == VehicleModelKind::Kinematic ? o.kinematic.wheelbase : o.dynamic.wheelbase());
  for (const ArcSegment& piece : driven.reference) EXPECT_LE(std::abs(piece.curvature), limit + 1e-9);
  if (model == VehicleModelKind::Kinematic) {
    EXPECT_LE(driven.max_abs_steering, o.max_steering() + 1e-9);
    // Measured on what the model drives, resampled (Menger curvature; 2% for the resampling).
    const PathMetrics metrics = compute_path_metrics(driven.positions, nullptr, kDefaultMetricSpacing);
    EXPECT_LE(metrics.max_curvature, 1.02 * limit);
  } else {
    const double reachable = dynamic_steady_state_curvature(o.dynamic, o.speed, o.dynamic.max_steering);
    for (const ArcSegment& piece : driven.reference) EXPECT_LE(std::abs(piece.curvature), reachable);
    EXPECT_LT(driven.max_tracking_error, o.max_tracking_error);
  }
  // The driven path ends at the goal.
  EXPECT_LT((driven.positions.back() - scene.goal.position()).norm(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Models, PlannedPath,
                         ::testing::Values(std::make_pair(VehicleModelKind::Kinematic, 45.0),
                                           std::make_pair(VehicleModelKind::Kinematic, 30.0),
                                           std::make_pair(VehicleModelKind::Dynamic, 45.0),
                                           std::make_pair(VehicleModelKind::Dynamic, 30.0)));

void expect_same_plan_twice(const VehiclePlanningOptions& o, unsigned iterations, std::uint32_t seed) {
  const Plan a = plan_in_child(o, iterations, seed), b = plan_in_child(o, iterations, seed);
  ASSERT_TRUE(a.solved);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.states[i].x, b.states[i].x);
    EXPECT_EQ(a.states[i].y, b.states[i].y);
    EXPECT_EQ(a.states[i].heading, b.states[i].heading);
  }
}

TEST(PlannedPath, IsDeterministicPerSeed) { expect_same_plan_twice(kinematic_options(30), 800, 11); }

TEST(PlannedPath, DynamicIsDeterministicPerSeed) { expect_same_plan_twice(dynamic_options(45), 300, 5); }

// Seeds whose dynamic 45 deg path left the 3 cm bound when re-driven end to end while rewiring
// left descendants with the carried state of an edge they no longer followed (3.07-3.11 cm).
TEST(PlannedPath, DynamicPathsStayWithinTheTrackingBoundWhenDrivenEndToEnd) {
  const VehiclePlanningOptions o = dynamic_options(45);
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/normal.yaml");
  const CollisionWorld world(scene);
  for (const std::uint32_t seed : {5u, 17u, 30u}) {
    const Plan plan = plan_in_child(o, 600, seed);
    ASSERT_TRUE(plan.solved) << seed;
    const DrivenPath driven = drive_path(world, o, plan.states);
    EXPECT_TRUE(driven.feasible) << seed;
    EXPECT_LE(driven.max_tracking_error, o.max_tracking_error) << seed;
    EXPECT_TRUE(driven.collision_free) << seed;
    EXPECT_LT((driven.positions.back() - scene.goal.position()).norm(), 0.05) << seed;
  }
}

// What a planned dynamic tree looks like against an exact re-simulation (in a child process).
struct TreeAudit {
  bool solved = false;
  std::uint64_t planner_nodes = 0;       // AMRRTstar::tree_size()
  std::uint64_t linked_nodes = 0;        // reached from the start through the space's tree_children()
  std::uint64_t wrong_links = 0;         // planner edges whose child's tree_parent() is not the parent
  std::uint64_t unacceptable_edges = 0;  // tree edges whose exact drive breaks the bound or collides
  double max_state_deviation = 0.0;      // carried vs exact, largest component (m, rad, m/s, rad/s)
  bool driven_feasible = false;          // drive_path of the solution
  bool driven_collision_free = false;
  std::uint64_t chained_samples = 0;  // the solution's edge drives, chained
  std::uint64_t driven_samples = 0;   // drive_path's track
  double max_chain_deviation = 0.0;   // metres, between the two tracks sample by sample
};

TreeAudit audit_dynamic_tree(const VehiclePlanningOptions& o, unsigned iterations) {
  const SolvedNormal solved = solve_normal(o, iterations);
  TreeAudit audit;
  audit.solved = solved.solved;
  if (!solved.solved) return audit;
  audit.planner_nodes = solved.planner->tree_size();
  const ob::StateSpace& space = *solved.si->getStateSpace();
  const VehicleStateSpace& links = *space.as<VehicleStateSpace>();
  ob::PlannerData data(solved.si);
  solved.planner->getPlannerData(data);
  for (unsigned i = 0; i < data.numVertices(); ++i) {
    std::vector<unsigned> children;
    data.getEdges(i, children);
    for (const unsigned j : children)
      audit.wrong_links += links.tree_parent(data.getVertex(j).getState()) != data.getVertex(i).getState();
  }
  // Breadth first from the start: each node's exact state is the drive from its parent's exact one.
  const double radius = planning_turning_radius(o);
  const ob::State* root = data.getStartVertex(0).getState();
  audit.wrong_links += links.tree_parent(root) != nullptr;
  std::vector<std::pair<const ob::State*, DynamicState>> order{
      {root, dynamic_state_at_rear_axle(o.dynamic, o.speed, to_pose(space, root), 0.0, 0.0)}};
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto [node, exact] = order[k];
    audit.max_state_deviation =
        std::max(audit.max_state_deviation, HandBuiltTree::deviation(exact, to_dynamic_state(o, node)));
    for (const ob::State* child : links.tree_children(node)) {
      const TrackedDrive drive =
          track_arc_path(o, dubins_arc_path(to_pose(space, node), to_pose(space, child), radius), exact);
      audit.unacceptable_edges +=
          !drive.feasible() || !check_pose_polyline(*solved.world, drive.poses, o.max_chord_margin);
      order.emplace_back(child, drive.track.back());
    }
  }
  audit.linked_nodes = order.size();
  // The solution: its edge drives chained against drive_path's drive of the whole reference.
  const std::vector<Pose2> poses = solution_poses(solved);
  std::vector<Pose2> chained;
  DynamicState state = dynamic_state_at_rear_axle(o.dynamic, o.speed, poses.front(), 0.0, 0.0);
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    const TrackedDrive drive = track_arc_path(o, dubins_arc_path(poses[i], poses[i + 1], radius), state);
    chained.insert(chained.end(), drive.poses.begin() + (chained.empty() ? 0 : 1), drive.poses.end());
    state = drive.track.back();
  }
  const DrivenPath driven = drive_path(*solved.world, o, poses);
  audit.driven_feasible = driven.feasible;
  audit.driven_collision_free = driven.collision_free;
  audit.chained_samples = chained.size();
  audit.driven_samples = driven.poses.size();
  for (std::size_t i = 0; i < std::min(chained.size(), driven.poses.size()); ++i)
    audit.max_chain_deviation =
        std::max(audit.max_chain_deviation, (chained[i].position() - driven.poses[i].position()).norm());
  return audit;
}

// The tree invariant: every node's carried state is the drive along its tree path from the start
// (within 1e-6; the re-simulation stops below 1e-9 per component), every tree edge driven so is
// within the bound and collision-free, and the solution's edge drives chained are drive_path's drive.
TEST(VehicleTree, CarriedStatesAreTheDriveAlongTheTreePath) {
  for (const double steering_deg : {45.0, 30.0})
    for (const std::uint32_t seed : {5u, 17u}) {
      const VehiclePlanningOptions o = dynamic_options(steering_deg);
      const TreeAudit audit = run_in_child<TreeAudit>(seed, [&o] { return audit_dynamic_tree(o, 600); });
      SCOPED_TRACE(::testing::Message() << steering_deg << " deg, seed " << seed);
      ASSERT_TRUE(audit.solved);
      EXPECT_GT(audit.planner_nodes, 50u);
      EXPECT_EQ(audit.linked_nodes, audit.planner_nodes);
      EXPECT_EQ(audit.wrong_links, 0u);
      EXPECT_EQ(audit.unacceptable_edges, 0u);
      EXPECT_LE(audit.max_state_deviation, 1e-6);
      EXPECT_TRUE(audit.driven_feasible);
      EXPECT_TRUE(audit.driven_collision_free);
      EXPECT_EQ(audit.chained_samples, audit.driven_samples);
      EXPECT_LE(audit.max_chain_deviation, 1e-6);
      std::printf("%g deg seed %u: %lu nodes, state deviation %.3g, chain deviation %.3g\n", steering_deg,
                  seed, static_cast<unsigned long>(audit.planner_nodes), audit.max_state_deviation,
                  audit.max_chain_deviation);
    }
}

TEST(VehicleOmpl, ConstructorsAndFactoriesRejectInvalidArguments) {
  EXPECT_THROW(VehicleStateSpace{0.0}, std::invalid_argument);
  EXPECT_THROW(VehicleStateSpace{std::numeric_limits<double>::infinity()}, std::invalid_argument);
  const Scene scene = open_scene({});
  const auto world = std::make_shared<CollisionWorld>(scene);
  const VehiclePlanningOptions o = dynamic_options(45);
  EXPECT_THROW(make_vehicle_space_information(scene, nullptr, o), std::invalid_argument);
  const auto si = make_vehicle_space_information(scene, world, o);
  EXPECT_THROW(VehicleMotionValidator(si, nullptr, o), std::invalid_argument);
  const auto plain = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::DubinsStateSpace>(1.0));
  EXPECT_THROW(VehicleMotionValidator(plain, world, o), std::invalid_argument);
  EXPECT_THROW(make_vehicle_amrrt_star(plain, world), std::invalid_argument);
}

// The links live in the space's table, not in the states: two trees linked and freed at the same
// time in two threads on one space keep their own links. Only commit_edge and the link queries
// run in the threads (OMPL's motion validators count checks without a lock); every edge is a
// translation of the straight 0.5 m edge checked first.
TEST(VehicleStateSpace, TreesOfTwoThreadsOnOneSpaceKeepTheirLinks) {
  HandBuiltTree t;
  const auto space = t.si->getStateSpace();
  {
    ob::ScopedState<> from(space), to(space);
    from_pose(*space, Pose2{-1.0, -1.0, 0.0}, from.get());
    from_pose(*space, Pose2{-0.5, -1.0, 0.0}, to.get());
    ASSERT_TRUE(t.si->checkMotion(from.get(), to.get()));
  }
  const auto build_and_check = [&t, &space](double y, bool* ok) {
    std::vector<ob::ScopedState<>> nodes;
    for (int k = 0; k < 4; ++k) {
      nodes.emplace_back(space);
      from_pose(*space, Pose2{0.5 * k - 1.0, y, 0.0}, nodes.back().get());
    }
    for (int k = 0; k + 1 < 4; ++k) t.validator->commit_edge(nodes[k].get(), nodes[k + 1].get());
    *ok = t.space().tree_parent(nodes[0].get()) == nullptr;
    for (int k = 0; k + 1 < 4; ++k) {
      *ok = *ok && t.space().tree_parent(nodes[k + 1].get()) == nodes[k].get();
      *ok = *ok && t.space().tree_children(nodes[k].get()) == std::vector<ob::State*>{nodes[k + 1].get()};
    }
  };
  bool ok1 = false, ok2 = false;
  std::thread first(build_and_check, -1.0, &ok1), second(build_and_check, 1.0, &ok2);
  first.join();
  second.join();
  EXPECT_TRUE(ok1);
  EXPECT_TRUE(ok2);
}

}  // namespace
}  // namespace amrrt
