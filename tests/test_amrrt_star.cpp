#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/objectives/MaximizeMinClearanceObjective.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "child_output.hpp"
#include "planner_test_scenes.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::shared_ptr<AMRRTstar> make_planner(const test::Problem& p) {
  auto planner = std::make_shared<AMRRTstar>(p.si, p.world);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  return planner;
}

std::shared_ptr<og::PathGeometric> solution(const test::Problem& p) {
  return std::dynamic_pointer_cast<og::PathGeometric>(p.pdef->getSolutionPath());
}

/// Every edge of the path is collision-free, it starts at the start and ends in the goal region.
void expect_valid_path(const test::Problem& p, const og::PathGeometric& path) {
  const auto& space = *p.si->getStateSpace();
  ASSERT_GE(path.getStateCount(), 2u);
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
    ASSERT_TRUE(
        p.world->is_motion_valid(to_pose(space, path.getState(i)), to_pose(space, path.getState(i + 1))))
        << p.scene.name << " edge " << i;
  EXPECT_LT((to_pose(space, path.getState(0)).position() - p.scene.start.position()).norm(), 1e-12);
  EXPECT_LT(
      (to_pose(space, path.getState(path.getStateCount() - 1)).position() - p.scene.goal.position()).norm(),
      p.scene.goal_tolerance + 1e-9);
}

TEST(AMRRTstar, SolutionsAreCollisionFreeOnEveryScene) {
  for (const Scene& scene : test::paper_scenes()) {
    for (int run = 0; run < 3; ++run) {
      const test::Problem p = test::make_problem(scene);
      auto planner = make_planner(p);
      ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION)
          << scene.name;
      const auto path = solution(p);
      ASSERT_TRUE(path);
      expect_valid_path(p, *path);
      EXPECT_NEAR(path->length(), planner->best_cost(), 1e-9 * path->length());
      // The attraction's setup polls the termination condition a few times (once per 256 new edges of
      // the diagram's sweep and per 256 elements afterwards: 26 on `normal`, 6 to 11 on the others).
      EXPECT_LE(planner->iterations(), 3000u);
      EXPECT_GE(planner->iterations(), 2970u) << scene.name;
      // Never shorter than the straight line.
      EXPECT_GE(path->length(),
                (scene.start.position() - scene.goal.position()).norm() - scene.goal_tolerance);
    }
  }
}

TEST(AMRRTstar, BothVoronoiModesAndTheKNearestRuleSolve) {
  const test::Problem p = test::make_problem(test::hard_scene());
  auto planner = std::make_shared<AMRRTstar>(p.si, p.world);
  ASSERT_TRUE(planner->params().setParam("voronoi_mode", "0"));
  ASSERT_TRUE(planner->params().setParam("use_k_nearest", "1"));
  ASSERT_TRUE(planner->params().setParam("attraction_probability", "0.5"));
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  EXPECT_EQ(planner->getPotentialParams().mode, PotentialParams::VoronoiMode::Literal);
  EXPECT_TRUE(planner->getKNearest());
  ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(4000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_valid_path(p, *solution(p));
}

TEST(AMRRTstar, RectangleRobotInSE2) {
  const test::Problem p = test::make_problem(test::car_scene());
  auto planner = make_planner(p);
  ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(4000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_valid_path(p, *solution(p));
}

TEST(AMRRTstar, BestCostNeverIncreases) {
  const test::Problem p = test::make_problem(test::obstacle_scene());
  auto planner = std::make_shared<AMRRTstar>(p.si, p.world);
  std::vector<double> reported, progress;
  const auto& properties = planner->getPlannerProgressProperties();
  ASSERT_EQ(properties.count("best cost REAL"), 1u);
  ASSERT_EQ(properties.count("iterations INTEGER"), 1u);
  p.pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>& states, const ob::Cost cost) {
        reported.push_back(cost.value());
        progress.push_back(std::stod(properties.at("best cost REAL")()));
        double length = 0.0;
        for (std::size_t i = 0; i + 1 < states.size(); ++i)
          length += p.si->distance(states[i], states[i + 1]);
        EXPECT_NEAR(length, cost.value(), 1e-9 * length);
      });
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  for (int round = 0; round < 4; ++round) {  // solve() continues the same tree
    ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(1500)), ob::PlannerStatus::EXACT_SOLUTION);
    progress.push_back(planner->best_cost());
  }
  ASSERT_GE(reported.size(), 2u);
  for (std::size_t i = 1; i < reported.size(); ++i) EXPECT_LT(reported[i], reported[i - 1]);
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_LE(progress[i], progress[i - 1]);
  EXPECT_DOUBLE_EQ(reported.back(), planner->best_cost());
  // Only the first solve() builds the attraction, polling the condition a few times.
  EXPECT_LE(std::stoul(properties.at("iterations INTEGER")()), 6000u);
  EXPECT_GE(std::stoul(properties.at("iterations INTEGER")()), 5980u);
}

TEST(AMRRTstar, PlannerDataHoldsTheTree) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto planner = make_planner(p);
  ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(2000)), ob::PlannerStatus::EXACT_SOLUTION);
  ob::PlannerData data(p.si);
  planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), planner->tree_size());
  EXPECT_EQ(data.numEdges(), planner->tree_size() - 1);  // a tree
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_GE(data.numGoalVertices(), 1u);
  EXPECT_FALSE(planner->attraction().vertices.empty());
  // tree_edges: the same edges as the planner data, each child once.
  const auto edges = planner->tree_edges();
  ASSERT_EQ(edges.size(), data.numEdges());
  std::set<const ob::State*> children;
  for (const auto& [parent, child] : edges) {
    EXPECT_TRUE(data.edgeExists(data.vertexIndex(ob::PlannerDataVertex(parent)),
                                data.vertexIndex(ob::PlannerDataVertex(child))));
    EXPECT_TRUE(children.insert(child).second);
  }
  // tree_segments: the same edges, in the same order, as the states' positions.
  const auto segments = planner->tree_segments();
  ASSERT_EQ(segments.size(), edges.size());
  const ob::StateSpace& space = *planner->getSpaceInformation()->getStateSpace();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(segments[i].first, to_pose(space, edges[i].first).position());
    EXPECT_EQ(segments[i].second, to_pose(space, edges[i].second).position());
  }
}

TEST(AMRRTstar, ClearStartsAfresh) {
  const test::Problem p = test::make_problem(test::normal_scene());
  auto planner = make_planner(p);
  ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(1000)), ob::PlannerStatus::EXACT_SOLUTION);
  planner->clear();
  EXPECT_EQ(planner->iterations(), 0u);
  EXPECT_EQ(planner->best_cost(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(planner->tree_size(), 0u);
  p.pdef->clearSolutionPaths();
  planner->setup();
  ASSERT_EQ(planner->solve(ob::IterationTerminationCondition(1000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_valid_path(p, *solution(p));
}

TEST(AMRRTstar, InvalidStartIsReported) {
  Scene scene = test::simple_scene();
  scene.start = {5.0, 5.0, 0.0};  // inside the disk at (5, 5)
  const test::Problem p = test::make_problem(scene);
  auto planner = make_planner(p);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  EXPECT_EQ(planner->solve(ob::IterationTerminationCondition(100)), ob::PlannerStatus::INVALID_START);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  EXPECT_FALSE(p.pdef->hasSolution());
}

TEST(AMRRTstar, WalledOffGoalGivesNoExactSolution) {
  Scene scene = test::simple_scene();
  const Vec2 g = scene.goal.position();
  for (const auto& [dx, dy, l, w] : {std::array<double, 4>{0, 0.8, 2.0, 0.2},
                                     {0, -0.8, 2.0, 0.2},
                                     {0.8, 0, 0.2, 2.0},
                                     {-0.8, 0, 0.2, 2.0}})
    scene.obstacles.push_back(test::box(g.x() + dx, g.y() + dy, l, w));
  const test::Problem p = test::make_problem(scene);
  auto planner = make_planner(p);
  const double limit = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(limit));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(status, ob::PlannerStatus::APPROXIMATE_SOLUTION);
  EXPECT_TRUE(std::isinf(planner->best_cost()));
  EXPECT_LT(elapsed, limit + 2.0);  // returns (loose bound: no timing assertion, just no hang)
  const auto path = solution(p);
  ASSERT_TRUE(path);
  EXPECT_TRUE(p.pdef->hasApproximateSolution());
}

TEST(AMRRTstar, RejectsNonPathLengthObjectivesAndBadParameters) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto planner = std::make_shared<AMRRTstar>(p.si, p.world);
  EXPECT_THROW(planner->setRange(-1.0), std::invalid_argument);
  EXPECT_THROW(planner->setGoalBias(1.5), std::invalid_argument);
  EXPECT_THROW(planner->setInformedRewireFactor(0.0), std::invalid_argument);
  PotentialParams bad;
  bad.attraction_probability = 1.0;
  EXPECT_THROW(planner->setPotentialParams(bad), std::invalid_argument);
  EXPECT_THROW(AMRRTstar(p.si, std::shared_ptr<const CollisionWorld>()), std::invalid_argument);
  for (const char* name :
       {"range", "goal_bias", "rewire_factor", "use_k_nearest", "attraction_probability", "k_goal", "k_vor",
        "step_length", "max_steps", "voronoi_mode", "prune_threshold", "clearance_margin",
        "safety_certificates", "informed_radius", "informed_rewire_factor"})
    EXPECT_TRUE(planner->params().hasParam(name)) << name;
  p.pdef->setOptimizationObjective(std::make_shared<ob::MaximizeMinClearanceObjective>(p.si));
  planner->setProblemDefinition(p.pdef);
  EXPECT_THROW(planner->setup(), std::invalid_argument);
}

/// WorldValidityChecker's answers with its clearance declared APPROXIMATE, not EXACT: AM-RRT* then
/// checks every motion (the descent still keeps the clearance margin through the clearance).
class NoClearanceChecker : public ob::StateValidityChecker {
 public:
  explicit NoClearanceChecker(const ob::SpaceInformationPtr& si)
      : ob::StateValidityChecker(si), inner_(si->getStateValidityChecker()) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::APPROXIMATE;
  }
  bool isValid(const ob::State* state) const override { return inner_->isValid(state); }
  bool isValid(const ob::State* state, double& dist) const override { return inner_->isValid(state, dist); }
  double clearance(const ob::State* state) const override { return inner_->clearance(state); }

 private:
  ob::StateValidityCheckerPtr inner_;
};

/// The solution path's coordinates from a fresh process seeded with `seed`; on `scene`, with
/// or without the safety certificates (an EXACT clearance).
std::string path_in_child(std::uint32_t seed, const Scene& scene = test::bug_scene(),
                          bool certificates = true, bool informed_radius = false) {
  return test::output_of_child([&] {
    ompl::RNG::setSeed(seed);
    const test::Problem p = test::make_problem(scene);
    if (!certificates) p.si->setStateValidityChecker(std::make_shared<NoClearanceChecker>(p.si));
    auto planner = std::make_shared<AMRRTstar>(p.si, p.world);
    planner->setSafetyCertificates(certificates);
    planner->setInformedRadius(informed_radius);
    // The Edges weights use the checker's clearance, which the NoClearanceChecker run has not:
    // weigh by length only, so that both runs sample alike and only the certificates differ.
    PotentialParams potential = planner->getPotentialParams();
    potential.clearance_exponent = 0.0;
    planner->setPotentialParams(potential);
    planner->setProblemDefinition(p.pdef);
    planner->setup();
    std::string out = "status " + planner->solve(ob::IterationTerminationCondition(2000)).asString() + "\n";
    if (const auto path = solution(p))
      for (const ob::State* s : path->getStates()) {
        const Vec2 x = to_pose(*p.si->getStateSpace(), s).position();
        char line[64];
        std::snprintf(line, sizeof line, "%a %a\n", x.x(), x.y());
        out += line;
      }
    return out;
  });
}

TEST(AMRRTstar, SameSeedGivesTheSamePath) {
  // ompl::RNG::setSeed works once per process, so each run gets its own process.
  const std::string a = path_in_child(42), b = path_in_child(42), c = path_in_child(43);
  EXPECT_EQ(a.rfind("status Exact solution", 0), 0u) << a;
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(AMRRTstar, SafetyCertificatesChangeNoDecision) {
  // A certificate only skips checks whose answer it proves: the same seed must give the same
  // path, bit for bit, with every motion checked.
  for (const Scene& scene : test::paper_scenes()) {
    const std::string with = path_in_child(7, scene, true), without = path_in_child(7, scene, false);
    EXPECT_EQ(with.rfind("status Exact solution", 0), 0u) << scene.name << ": " << with;
    EXPECT_EQ(with, without) << scene.name;
  }
}

/// Length of the path printed by path_in_child (metres).
double printed_length(const std::string& out) {
  std::istringstream lines(out.substr(out.find('\n') + 1));
  std::string x, y;
  std::vector<Vec2> points;
  while (lines >> x >> y)
    points.emplace_back(std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr));
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

TEST(AMRRTstar, InformedRadiusActsOnlyWhereTheEllipseIsSmallerThanTheMap) {
  // The radius uses min(map area, ellipse area) for the best cost c: while the ellipse with foci
  // start and goal, major axis c, covers more area than the map (pi c/2 sqrt(c^2 - |goal - start|^2)/2,
  // computed here from the final path; costs only fall), the run must be the same bit for bit; where
  // it is smaller the radius shrinks and the same seed gives another tree.
  int same = 0, different = 0;
  for (const Scene& scene : test::paper_scenes()) {
    const std::string off = path_in_child(7, scene, false, false), on = path_in_child(7, scene, false, true);
    ASSERT_EQ(on.rfind("status Exact solution", 0), 0u) << scene.name << ": " << on;
    const double c = printed_length(on);
    const double foci = (scene.goal.position() - scene.start.position()).norm();
    const double ellipse = M_PI * 0.25 * c * std::sqrt(std::max(0.0, c * c - foci * foci));
    const double map = scene.bounds.width() * scene.bounds.height();
    // A margin for the goal tolerance (the path ends up to 0.05 m before the goal focus).
    if (ellipse > 1.05 * map) {
      EXPECT_EQ(on, off) << scene.name;
      ++same;
    } else if (ellipse < 0.95 * map) {
      EXPECT_NE(on, off) << scene.name;
      ++different;
    }
  }
  EXPECT_GE(same, 1);
  EXPECT_GE(different, 3);
}

}  // namespace
}  // namespace amrrt
