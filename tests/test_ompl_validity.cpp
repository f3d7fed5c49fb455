#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {
namespace {
namespace ob = ompl::base;

// OMPL's seed must be set before any OMPL random generator exists.
const bool kOmplSeeded = [] {
  ompl::RNG::setSeed(20240611);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  return true;
}();

Scene make_scene(const Footprint& robot) {
  Scene scene;
  scene.name = "wall with a gap";
  scene.bounds = Bounds2{Vec2(0, 0), Vec2(20, 10)};
  scene.robot = robot;
  scene.start = Pose2{2, 5, 0};
  scene.goal = Pose2{18, 5, 0};
  // A wall at x = 10 with a 2.4 m gap at y in [6.8, 9.2], and a circle in front of it.
  scene.obstacles = {{OrientedBox{Vec2(10, 3.4), 1.0, 6.8, 0.0}, "wall low"},
                     {Circle{Vec2(5, 5), 1.0}, "post"},
                     {Polygon{{{10.5, 9.2}, {9.5, 9.2}, {9.5, 10.5}, {10.5, 10.5}}}, "wall high"}};
  return scene;
}

TEST(OmplValidity, StateSpaceFitsTheFootprint) {
  const Scene disk = make_scene(Footprint::disk(0.4));
  const ob::StateSpacePtr plane = make_state_space(disk);
  EXPECT_EQ(plane->getType(), ob::STATE_SPACE_REAL_VECTOR);
  EXPECT_EQ(plane->getDimension(), 2u);
  const auto& b = plane->as<ob::RealVectorStateSpace>()->getBounds();
  EXPECT_EQ(b.low, (std::vector<double>{0, 0}));
  EXPECT_EQ(b.high, (std::vector<double>{20, 10}));

  const Scene rect = make_scene(Footprint::rectangle(1.0, 0.6));
  const ob::StateSpacePtr se2 = make_state_space(rect);
  EXPECT_EQ(se2->getType(), ob::STATE_SPACE_SE2);
  EXPECT_EQ(se2->as<ob::SE2StateSpace>()->getBounds().high, (std::vector<double>{20, 10}));
}

TEST(OmplValidity, PoseRoundTrip) {
  const ob::StateSpacePtr se2 = make_state_space(make_scene(Footprint::rectangle(1.0, 0.6)));
  ob::ScopedState<> s(se2);
  from_pose(*se2, Pose2{3.5, 4.25, 0.75}, s.get());
  const Pose2 p = to_pose(*se2, s.get());
  EXPECT_DOUBLE_EQ(p.x, 3.5);
  EXPECT_DOUBLE_EQ(p.y, 4.25);
  EXPECT_DOUBLE_EQ(p.heading, 0.75);
  from_pose(*se2, Pose2{0, 0, 3 * M_PI / 2}, s.get());  // stored wrapped, as SO(2) wants
  EXPECT_NEAR(to_pose(*se2, s.get()).heading, -M_PI / 2, 1e-12);

  const ob::StateSpacePtr plane = make_state_space(make_scene(Footprint::disk(0.4)));
  ob::ScopedState<> r(plane);
  from_pose(*plane, Pose2{1.5, 2.5, 1.0}, r.get());
  const Pose2 q = to_pose(*plane, r.get());
  EXPECT_EQ(q.x, 1.5);
  EXPECT_EQ(q.y, 2.5);
  EXPECT_EQ(q.heading, 0.0);

  const auto r3 = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::ScopedState<> t(r3);
  EXPECT_THROW(to_pose(*r3, t.get()), std::invalid_argument);
}

TEST(OmplValidity, ValidityCheckerAgreesWithWorld) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6, {0.2, 0.0})}) {
    const Scene scene = make_scene(robot);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const auto si = make_space_information(scene, world);
    const auto& checker = *si->getStateValidityChecker();
    ob::State* s = si->allocState();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> x(0, 20), y(0, 10), h(-M_PI, M_PI);
    int valid = 0;
    for (int i = 0; i < 2000; ++i) {
      const Pose2 p{x(rng), y(rng), robot.is_disk() ? 0.0 : h(rng)};
      from_pose(*si->getStateSpace(), p, s);
      EXPECT_EQ(checker.isValid(s), world->is_valid(p));
      EXPECT_EQ(checker.clearance(s), world->clearance(p));
      valid += world->is_valid(p);
    }
    EXPECT_GT(valid, 500);
    EXPECT_LT(valid, 1900);
    si->freeState(s);
  }
}

TEST(OmplValidity, ValidityWithClearanceIsOneConsistentQuery) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6, {0.2, 0.0})}) {
    const Scene scene = make_scene(robot);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const auto si = make_space_information(scene, world);
    const auto& checker = *si->getStateValidityChecker();
    ob::State* s = si->allocState();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> x(-1, 21), y(-1, 11), h(-M_PI, M_PI);
    std::vector<Pose2> poses;
    for (int i = 0; i < 2000; ++i) poses.push_back({x(rng), y(rng), robot.is_disk() ? 0.0 : h(rng)});
    // On the boundary of the post (circle of radius 1 at (5, 5)), within round-off either side.
    for (int i = 0; i < 200; ++i) {
      const double a = 2 * M_PI * i / 200, d = 1.0 + 0.4 + (i % 3 - 1) * 1e-12;
      poses.push_back({5 + d * std::cos(a), 5 + d * std::sin(a), 0.0});
    }
    for (const Pose2& p : poses) {
      from_pose(*si->getStateSpace(), p, s);
      double dist = 0.0;
      EXPECT_EQ(checker.isValid(s, dist), checker.isValid(s)) << p.x << " " << p.y;
      EXPECT_EQ(dist, checker.clearance(s));
    }
    si->freeState(s);
  }
}

// A checker with a constraint of its own: the motion validator must still ask it about the end.
class NoEastChecker : public ob::StateValidityChecker {
 public:
  NoEastChecker(const ob::SpaceInformationPtr& si, std::shared_ptr<const CollisionWorld> world)
      : ob::StateValidityChecker(si), world_(std::move(world)) {}
  bool isValid(const ob::State* state) const override {
    const Pose2 p = to_pose(*si_->getStateSpace(), state);
    return p.x < 15.0 && world_->is_valid(p);
  }

 private:
  std::shared_ptr<const CollisionWorld> world_;
};

TEST(OmplValidity, MotionValidatorAsksAnotherCheckerAboutTheEnd) {
  const Scene scene = make_scene(Footprint::disk(0.4));
  const auto world = std::make_shared<const CollisionWorld>(scene);
  const auto si = make_space_information(scene, world);
  si->setStateValidityChecker(std::make_shared<NoEastChecker>(si, world));
  ob::State* a = si->allocState();
  ob::State* b = si->allocState();
  from_pose(*si->getStateSpace(), Pose2{12, 5, 0}, a);
  from_pose(*si->getStateSpace(), Pose2{16, 5, 0}, b);
  EXPECT_TRUE(world->is_motion_valid(Pose2{12, 5, 0}, Pose2{16, 5, 0}));
  EXPECT_FALSE(si->checkMotion(a, b));
  from_pose(*si->getStateSpace(), Pose2{14, 5, 0}, b);
  EXPECT_TRUE(si->checkMotion(a, b));
  si->freeState(a);
  si->freeState(b);
}

TEST(OmplValidity, PlanarMotionCheckAgreesAndCounts) {
  const Scene scene = make_scene(Footprint::disk(0.4));
  const auto world = std::make_shared<const CollisionWorld>(scene);
  const auto si = make_space_information(scene, world);
  const auto& validator = dynamic_cast<const WorldMotionValidator&>(*si->getMotionValidator());
  ob::State* a = si->allocState();
  ob::State* b = si->allocState();
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> x(0, 20), y(0, 10);
  unsigned valid = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec2 pa(x(rng), y(rng)), pb(x(rng), y(rng));
    from_pose(*si->getStateSpace(), Pose2{pa.x(), pa.y(), 0}, a);
    from_pose(*si->getStateSpace(), Pose2{pb.x(), pb.y(), 0}, b);
    const bool expected = validator.checkMotion(a, b);
    EXPECT_EQ(validator.check_planar_motion(pa, pb), expected) << i;
    valid += expected;
  }
  EXPECT_EQ(validator.getValidMotionCount(), 2 * valid);
  EXPECT_EQ(validator.getInvalidMotionCount(), 2 * (1000 - valid));
  EXPECT_GT(valid, 50u);
  si->freeState(a);
  si->freeState(b);
}

TEST(OmplValidity, MotionValidatorAgreesAndCounts) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6, {0.2, 0.0})}) {
    const Scene scene = make_scene(robot);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const auto si = make_space_information(scene, world);
    const auto& validator = *si->getMotionValidator();
    ob::State* a = si->allocState();
    ob::State* b = si->allocState();
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> x(0, 20), y(0, 10), h(-M_PI, M_PI);
    unsigned valid = 0, invalid = 0;
    for (int i = 0; i < 1000; ++i) {
      const Pose2 pa{x(rng), y(rng), robot.is_disk() ? 0.0 : h(rng)};
      const Pose2 pb{x(rng), y(rng), robot.is_disk() ? 0.0 : h(rng)};
      from_pose(*si->getStateSpace(), pa, a);
      from_pose(*si->getStateSpace(), pb, b);
      const bool expected = world->is_valid(pb) && world->is_motion_valid(pa, pb);
      EXPECT_EQ(validator.checkMotion(a, b), expected);
      (expected ? valid : invalid)++;
    }
    EXPECT_EQ(validator.getValidMotionCount(), valid);
    EXPECT_EQ(validator.getInvalidMotionCount(), invalid);
    EXPECT_GT(valid, 50u);
    EXPECT_GT(invalid, 50u);
    si->freeState(a);
    si->freeState(b);
  }
}

TEST(OmplValidity, LastValidStateStopsBeforeTheObstacle) {
  // Disk of radius 0.4 moving along y = 5 from x = 1 to x = 9 meets the post (centre (5, 5),
  // radius 1) when its centre reaches x = 3.6: fraction (3.6 - 1) / 8.
  const Scene scene = make_scene(Footprint::disk(0.4));
  const auto world = std::make_shared<const CollisionWorld>(scene);
  const auto si = make_space_information(scene, world);
  const auto& validator = *si->getMotionValidator();
  ob::ScopedState<> a(si), b(si), last(si);
  from_pose(*si->getStateSpace(), Pose2{1, 5, 0}, a.get());
  from_pose(*si->getStateSpace(), Pose2{9, 5, 0}, b.get());
  std::pair<ob::State*, double> last_valid{last.get(), -1.0};
  EXPECT_FALSE(validator.checkMotion(a.get(), b.get(), last_valid));
  const double contact = (3.6 - 1.0) / 8.0;
  EXPECT_LE(last_valid.second, contact);
  EXPECT_GE(last_valid.second, contact - 1e-3);
  const Pose2 stop = to_pose(*si->getStateSpace(), last.get());
  EXPECT_NEAR(stop.x, 1.0 + 8.0 * last_valid.second, 1e-12);
  EXPECT_LT(stop.x, 3.6);
  EXPECT_TRUE(world->is_valid(stop));
  EXPECT_TRUE(world->is_motion_valid(Pose2{1, 5, 0}, stop));
  EXPECT_EQ(validator.getInvalidMotionCount(), 1u);

  // A valid motion leaves last_valid untouched and counts as valid.
  from_pose(*si->getStateSpace(), Pose2{1, 8, 0}, b.get());
  std::pair<ob::State*, double> untouched{nullptr, -1.0};
  EXPECT_TRUE(validator.checkMotion(a.get(), b.get(), untouched));
  EXPECT_EQ(untouched.second, -1.0);
  EXPECT_EQ(validator.getValidMotionCount(), 1u);
}

TEST(OmplValidity, RRTConnectPathIsValidPerWorld) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6, {0.2, 0.0})}) {
    const Scene scene = make_scene(robot);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const auto si = make_space_information(scene, world);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(si), goal(si);
    from_pose(*si->getStateSpace(), scene.start, start.get());
    from_pose(*si->getStateSpace(), scene.goal, goal.get());
    pdef->setStartAndGoalStates(start, goal);
    ompl::geometric::RRTConnect planner(si);
    planner.setProblemDefinition(pdef);
    planner.setup();
    const ob::PlannerStatus status = planner.solve(ob::timedPlannerTerminationCondition(5.0));
    ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    const auto& path = *pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    ASSERT_GE(path.getStateCount(), 2u);
    bool through_gap = false;
    for (size_t i = 0; i + 1 < path.getStateCount(); ++i) {
      const Pose2 p = to_pose(*si->getStateSpace(), path.getState(i));
      const Pose2 q = to_pose(*si->getStateSpace(), path.getState(i + 1));
      EXPECT_TRUE(world->is_valid(p) && world->is_valid(q)) << i;
      EXPECT_TRUE(world->is_motion_valid(p, q)) << "edge " << i;
      if ((p.x - 10) * (q.x - 10) <= 0 && p.x != q.x) {  // crossing the wall's line: inside the gap
        const double y = p.y + (10 - p.x) / (q.x - p.x) * (q.y - p.y);
        EXPECT_GT(y, 6.8);
        EXPECT_LT(y, 9.2);
        through_gap = true;
      }
    }
    EXPECT_TRUE(through_gap);
  }
}

TEST(OmplValidity, TreeSegmentsFollowThePlannerDataEdges) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6, {0.2, 0.0})}) {
    const Scene scene = make_scene(robot);
    const auto si = make_space_information(scene, std::make_shared<const CollisionWorld>(scene));
    const ob::StateSpace& space = *si->getStateSpace();
    ob::PlannerData data(si);
    std::vector<ob::ScopedState<>> states;  // the vertices point into these: no reallocation
    states.reserve(3);
    const std::vector<Pose2> poses{{1.0, 2.0, 0.5}, {3.0, 4.0, -1.0}, {5.0, 1.5, 2.0}};
    for (const Pose2& pose : poses) {
      states.emplace_back(si);
      from_pose(space, pose, states.back().get());
      data.addVertex(ob::PlannerDataVertex(states.back().get()));
    }
    data.addEdge(0, 1);
    data.addEdge(0, 2);
    data.addEdge(2, 1);
    const auto segments = tree_segments(data);
    const std::vector<std::pair<int, int>> expected{{0, 1}, {0, 2}, {2, 1}};
    ASSERT_EQ(segments.size(), expected.size());
    for (size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(segments[k].first, poses[expected[k].first].position()) << k;
      EXPECT_EQ(segments[k].second, poses[expected[k].second].position()) << k;
    }
  }
}

// The query read back through OMPL's own state accessors, and OMPL's strict goal test at the threshold.
TEST(OmplValidity, ProblemDefinitionHoldsTheQuery) {
  for (const Footprint& robot : {Footprint::disk(0.4), Footprint::rectangle(1.0, 0.6)}) {
    const Scene scene = make_scene(robot);
    const auto si = make_space_information(scene, std::make_shared<const CollisionWorld>(scene));
    const auto pose_of = [&robot](const ob::State* state) {
      if (robot.is_disk()) {
        const auto* v = state->as<ob::RealVectorStateSpace::StateType>();
        return Pose2{v->values[0], v->values[1], 0.0};
      }
      const auto* v = state->as<ob::SE2StateSpace::StateType>();
      return Pose2{v->getX(), v->getY(), v->getYaw()};
    };
    const auto set_xy = [&robot](ob::State* state, double x, double y, double yaw) {
      if (robot.is_disk()) {
        state->as<ob::RealVectorStateSpace::StateType>()->values[0] = x;
        state->as<ob::RealVectorStateSpace::StateType>()->values[1] = y;
      } else {
        state->as<ob::SE2StateSpace::StateType>()->setXY(x, y);
        state->as<ob::SE2StateSpace::StateType>()->setYaw(yaw);
      }
    };
    const double yaw = robot.is_disk() ? 0.0 : -1.0;
    const auto pdef = make_problem_definition(si, Pose2{2.0, 5.0, 0.5}, Pose2{18.0, 4.0, yaw}, 0.25);
    ASSERT_EQ(pdef->getStartStateCount(), 1u);
    const Pose2 start = pose_of(pdef->getStartState(0));
    EXPECT_EQ(start.x, 2.0);
    EXPECT_EQ(start.y, 5.0);
    EXPECT_EQ(start.heading, robot.is_disk() ? 0.0 : 0.5);
    const auto goal = std::dynamic_pointer_cast<ob::GoalState>(pdef->getGoal());
    ASSERT_NE(goal, nullptr);
    EXPECT_EQ(goal->getThreshold(), 0.25);
    const Pose2 target = pose_of(goal->getState());
    EXPECT_EQ(target.x, 18.0);
    EXPECT_EQ(target.y, 4.0);
    EXPECT_EQ(target.heading, yaw);
    ob::ScopedState<> probe(si);
    set_xy(probe.get(), 18.0, 4.2, yaw);
    EXPECT_TRUE(goal->isSatisfied(probe.get()));
    set_xy(probe.get(), 18.0, 4.3, yaw);
    EXPECT_FALSE(goal->isSatisfied(probe.get()));
  }
  const auto cube = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(3));
  EXPECT_THROW(make_problem_definition(cube, Pose2{}, Pose2{}, 0.1), std::invalid_argument);
}

TEST(OmplValidity, RejectsMismatchedInputs) {
  const Scene disk = make_scene(Footprint::disk(0.4));
  const auto world = std::make_shared<const CollisionWorld>(disk);
  EXPECT_THROW(make_space_information(disk, nullptr), std::invalid_argument);
  EXPECT_THROW(make_space_information(make_scene(Footprint::rectangle(1, 1)), world), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
