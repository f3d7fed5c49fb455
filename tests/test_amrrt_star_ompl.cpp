// AM-RRT* as a plain OMPL planner: the test's own state space, lambda validity checker and
// geometry oracle, no CollisionWorld anywhere.
#include <gtest/gtest.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/datastructures/NearestNeighborsGNAT.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "child_output.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Disc {
  double x, y, r;
};
// Three discs between the start (1, 1) and the goal (9, 9) of a 10 x 10 m square.
const std::vector<Disc> kDiscs = {{5.0, 5.0, 1.5}, {3.0, 7.0, 1.0}, {7.0, 3.0, 1.0}};
std::vector<Disc> discs = kDiscs;  // what the checker and the oracle see (a test may add one)
// The checker keeps this much from the discs, so that OMPL's discrete motion checks (every 1.4 cm)
// cannot cut into the discs themselves, which the oracle checks.
constexpr double kCheckerMargin = 0.01;

/// Smallest distance from (x, y) to the discs' boundaries (negative inside one).
double disc_clearance(double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (const Disc& d : discs) best = std::min(best, std::hypot(x - d.x, y - d.y) - d.r);
  return best;
}

ob::StateSpacePtr plane() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 10.0);
  return space;
}

ob::StateSpacePtr se2_plane() {
  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0.0);
  bounds.setHigh(10.0);
  space->setBounds(bounds);
  return space;
}

/// (x, y) of an R^2 or SE(2) state.
std::pair<double, double> xy(const ob::State* s) {
  if (const auto* se2 = dynamic_cast<const ob::SE2StateSpace::StateType*>(s))
    return {se2->getX(), se2->getY()};
  const auto* rv = s->as<ob::RealVectorStateSpace::StateType>();
  return {rv->values[0], rv->values[1]};
}

/// A SimpleSetup on `space` with the lambda checker, start (1, 1) and goal (9, 9) within 0.1 m.
std::shared_ptr<og::SimpleSetup> make_setup(const ob::StateSpacePtr& space) {
  auto ss = std::make_shared<og::SimpleSetup>(space);
  ss->setStateValidityChecker([](const ob::State* s) {
    const auto [x, y] = xy(s);
    return disc_clearance(x, y) >= kCheckerMargin;
  });
  ss->getSpaceInformation()->setStateValidityCheckingResolution(0.001);
  ob::ScopedState<> start(space), goal(space);
  start[0] = 1.0, start[1] = 1.0, goal[0] = 9.0, goal[1] = 9.0;
  ss->setStartAndGoalStates(start, goal, 0.1);
  return ss;
}

/// Checks every edge of `path` at 1 mm against the discs (the test's own geometry) and its ends.
void expect_path_clear_of_discs(const og::PathGeometric& path) {
  ASSERT_GE(path.getStateCount(), 2u);
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const auto [ax, ay] = xy(path.getState(i));
    const auto [bx, by] = xy(path.getState(i + 1));
    const int samples = 1 + static_cast<int>(std::hypot(bx - ax, by - ay) / 0.001);
    for (int k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) / samples;
      const double x = ax + t * (bx - ax), y = ay + t * (by - ay);
      ASSERT_GT(disc_clearance(x, y), 0.0) << "edge " << i << " at (" << x << ", " << y << ")";
      ASSERT_TRUE(x >= 0.0 && x <= 10.0 && y >= 0.0 && y <= 10.0);
    }
  }
  const auto [sx, sy] = xy(path.getState(0));
  const auto [gx, gy] = xy(path.getState(path.getStateCount() - 1));
  EXPECT_NEAR(sx, 1.0, 1e-12);
  EXPECT_NEAR(sy, 1.0, 1e-12);
  EXPECT_LT(std::hypot(gx - 9.0, gy - 9.0), 0.1);
  // No shorter than the straight line minus the goal tolerance.
  EXPECT_GE(path.length(), std::hypot(8.0, 8.0) - 0.1);
}

TEST(AMRRTstarOmpl, PlainProgramSolvesWithALambdaChecker) {
  const auto ss = make_setup(plane());
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
  ss->setPlanner(planner);
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
  EXPECT_TRUE(planner->attraction().vertices.empty());  // no source: goal potential only
}

TEST(AMRRTstarOmpl, PlainProgramWithAttractionPointsAndDescent) {
  const auto ss = make_setup(plane());
  VoronoiGraph points;
  points.vertices = {{5.0, 7.5}, {7.5, 5.0}, {2.0, 5.0}};  // between the discs and the walls
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation(), fixed_attraction(points));
  ASSERT_TRUE(planner->params().setParam("attraction_probability", "0.5"));
  ss->setPlanner(planner);
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
  EXPECT_EQ(planner->attraction().vertices.size(), 3u);
}

TEST(AMRRTstarOmpl, PlainSE2SpaceSolves) {
  const auto ss = make_setup(se2_plane());
  ss->setPlanner(std::make_shared<AMRRTstar>(ss->getSpaceInformation()));
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
}

TEST(AMRRTstarOmpl, ToolsBenchmarkWithAPlainAllocator) {
  const auto ss = make_setup(plane());
  ompl::tools::Benchmark benchmark(*ss, "plain discs");
  benchmark.addPlannerAllocator(
      [](const ob::SpaceInformationPtr& si) { return std::make_shared<AMRRTstar>(si); });
  int checked = 0;
  benchmark.setPostRunEvent([&](const ob::PlannerPtr& planner, ompl::tools::Benchmark::RunProperties&) {
    const auto path =
        std::dynamic_pointer_cast<og::PathGeometric>(planner->getProblemDefinition()->getSolutionPath());
    ASSERT_TRUE(path);
    expect_path_clear_of_discs(*path);
    ++checked;
  });
  ompl::tools::Benchmark::Request request(0.2, 1024.0, 2);
  request.displayProgress = false;
  request.saveConsoleOutput = false;
  request.simplify = false;
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  benchmark.benchmark(request);
  ompl::msg::setLogLevel(level);
  const auto& experiment = benchmark.getRecordedExperimentData();
  ASSERT_EQ(experiment.planners.size(), 1u);
  EXPECT_EQ(experiment.planners[0].name, "geometric_AMRRTstar");
  ASSERT_EQ(experiment.planners[0].runs.size(), 2u);
  for (const auto& run : experiment.planners[0].runs) EXPECT_EQ(run.at("solved BOOLEAN"), "1");
  EXPECT_EQ(checked, 2);
  // The planner's progress properties are recorded (polled from another thread).
  ASSERT_EQ(experiment.planners[0].runsProgressData.size(), 2u);
}

TEST(AMRRTstarOmpl, CostThresholdStopsSolve) {
  const auto ss = make_setup(plane());
  const double threshold = 1.25 * std::hypot(8.0, 8.0);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(ss->getSpaceInformation());
  objective->setCostThreshold(ob::Cost(threshold));
  ss->setOptimizationObjective(objective);
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
  ss->setPlanner(planner);
  constexpr unsigned kBudget = 200000;
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(kBudget)), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LT(planner->iterations(), kBudget / 10);
  EXPECT_LE(planner->best_cost(), threshold);
  EXPECT_LE(ss->getSolutionPath().length(), threshold + 1e-9);
  expect_path_clear_of_discs(ss->getSolutionPath());
}

TEST(AMRRTstarOmpl, AttractionSetupRunsOnTheCallersCondition) {
  // A source that works until told to stop: solve() returns without a path and tries again next time.
  const auto ss = make_setup(plane());
  int calls = 0, polls = 0;
  auto planner = std::make_shared<AMRRTstar>(
      ss->getSpaceInformation(),
      [&](double, const std::function<bool()>& stop) -> std::optional<VoronoiGraph> {
        ++calls;
        if (calls == 1) {
          while (!stop()) ++polls;
          return std::nullopt;
        }
        return VoronoiGraph{};
      });
  ss->setPlanner(planner);
  EXPECT_EQ(ss->solve(ob::IterationTerminationCondition(50)), ob::PlannerStatus::TIMEOUT);
  EXPECT_EQ(polls, 50);
  EXPECT_EQ(planner->iterations(), 0u);
  EXPECT_EQ(planner->getPlannerProgressProperties().count("setup time REAL"), 1u);
  EXPECT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(calls, 2);
  expect_path_clear_of_discs(ss->getSolutionPath());
}

/// Status, tree size, best cost and path of a seeded run on `space()` (hexadecimal floats: bit for
/// bit). `configure_setup`, if given, sees the SimpleSetup before the planner is set.
std::string seeded_run(std::uint32_t seed, const std::function<void(AMRRTstar&)>& configure,
                       const std::function<void(og::SimpleSetup&)>& configure_setup = {},
                       const std::function<ob::StateSpacePtr()>& space = plane) {
  return test::output_of_child([&] {
    ompl::RNG::setSeed(seed);
    const auto ss = make_setup(space());
    if (configure_setup) configure_setup(*ss);
    auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
    configure(*planner);
    ss->setPlanner(planner);
    std::string out = ss->solve(ob::IterationTerminationCondition(2000)).asString();
    char line[96];
    std::snprintf(line, sizeof line, " nodes %zu cost %a\n", planner->tree_size(), planner->best_cost());
    out += line;
    for (const ob::State* state : ss->getSolutionPath().getStates()) {
      const auto [x, y] = xy(state);
      std::snprintf(line, sizeof line, "%a %a\n", x, y);
      out += line;
    }
    return out;
  });
}

TEST(AMRRTstarOmpl, GridNeighboursEqualALinearScan) {
  // OMPL's brute-force NearestNeighborsLinear is the oracle of the grid's queries: the same
  // seed must grow the same tree, for both neighbourhood rules. With the grid on R^2 the planner
  // also asks for a sample's neighbourhood before (and mostly instead of) its nearest node
  // (AMRRTstar::extend), with NearestNeighborsLinear the nearest node first: the same trees also
  // say the order changes no target (this test fails when an invalid sample is taken as unsteered
  // whenever the tree is not empty, or a k-nearest neighbourhood as holding a node within range).
  for (const bool k_nearest : {false, true}) {
    const auto rule = [k_nearest](AMRRTstar& planner) { planner.setKNearest(k_nearest); };
    const std::string grid = seeded_run(11, rule);
    const std::string linear = seeded_run(11, [&](AMRRTstar& planner) {
      planner.setNearestNeighbors<ompl::NearestNeighborsLinear>();
      rule(planner);
    });
    EXPECT_EQ(grid.rfind("Exact solution", 0), 0u) << grid;
    EXPECT_EQ(grid, linear) << "k-nearest " << k_nearest;
  }
}

TEST(AMRRTstarOmpl, GridNeighboursOnSE2EqualALinearScan) {
  // On OMPL's SE(2) the grid computes the space's weighted distance itself; NearestNeighborsLinear,
  // through the space's own distance(), is the oracle (and keeps the nearest-first order of
  // AMRRTstar::extend: this test fails with MotionGrid::any_within made always true on SE(2)). With the
  // default weights (1, 0.5) and with a position weight below 1, where a motion within the radius can lie
  // farther than it in the plane.
  const auto weighted = [] {
    auto space = se2_plane();
    space->as<ob::SE2StateSpace>()->setSubspaceWeight(0, 0.5);
    space->as<ob::SE2StateSpace>()->setSubspaceWeight(1, 0.05);
    return space;
  };
  const std::function<ob::StateSpacePtr()> spaces[] = {se2_plane, weighted};
  for (std::size_t s = 0; s < 2; ++s)
    for (const bool k_nearest : {false, true}) {
      const auto rule = [k_nearest](AMRRTstar& planner) { planner.setKNearest(k_nearest); };
      const std::string grid = seeded_run(5, rule, {}, spaces[s]);
      const std::string linear = seeded_run(
          5,
          [&](AMRRTstar& planner) {
            planner.setNearestNeighbors<ompl::NearestNeighborsLinear>();
            rule(planner);
          },
          {}, spaces[s]);
      EXPECT_EQ(grid.rfind("Exact solution", 0), 0u) << grid;
      EXPECT_EQ(grid, linear) << "space " << s << ", k-nearest " << k_nearest;
    }
}

TEST(AMRRTstarOmpl, SE2WithoutAPositionWeightIsRejected) {
  auto space = se2_plane();
  space->as<ob::SE2StateSpace>()->setSubspaceWeight(0, 0.0);
  const auto ss = make_setup(space);
  AMRRTstar planner(ss->getSpaceInformation());
  planner.setProblemDefinition(ss->getProblemDefinition());
  try {
    planner.setup();
    ADD_FAILURE() << "setup() accepted a zero position weight";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position weight"), std::string::npos) << e.what();
  }
}

TEST(AMRRTstarOmpl, SE2PositionWeightBelowOneStillConverges) {
  // With weights (0.5, 0.05) a path of cost c moves up to c / 0.5 in the plane: an informed set
  // taken as the planar ellipse of c itself is empty (c is below the foci's distance) and the tree
  // stops improving at its first solution (that sampler: 1.27, 1.12, 1.23 x the optimum for seeds
  // 7-9). Free square, start (1, 1, 0), goal (9, 9, 0): the optimum is the straight line,
  // 0.5 * 8 sqrt(2) less the goal threshold (0.05, in the space's distance); 3000 iterations come
  // within 1.5-2.2 % of it.
  for (const std::uint32_t seed : {7u, 8u, 9u}) {
    // Each seed in a child, seeded before any of OMPL's generators exists.
    const std::string cost_text = test::output_of_child([seed] {
      ompl::RNG::setSeed(seed);
      auto space = se2_plane();
      space->as<ob::SE2StateSpace>()->setSubspaceWeight(0, 0.5);
      space->as<ob::SE2StateSpace>()->setSubspaceWeight(1, 0.05);
      auto ss = std::make_shared<og::SimpleSetup>(space);
      ss->setStateValidityChecker([](const ob::State*) { return true; });
      ob::ScopedState<> start(space), goal(space);
      start[0] = 1.0, start[1] = 1.0, start[2] = 0.0, goal[0] = 9.0, goal[1] = 9.0, goal[2] = 0.0;
      ss->setStartAndGoalStates(start, goal, 0.05);
      ss->setOptimizationObjective(
          std::make_shared<ob::PathLengthOptimizationObjective>(ss->getSpaceInformation()));
      ss->setPlanner(std::make_shared<AMRRTstar>(ss->getSpaceInformation()));
      if (ss->solve(ob::IterationTerminationCondition(3000)) != ob::PlannerStatus::EXACT_SOLUTION)
        return std::string("no exact solution");
      char text[32];
      std::snprintf(text, sizeof text, "%a", ss->getSolutionPath().length());  // the space's distance
      return std::string(text);
    });
    char* end = nullptr;
    const double cost = std::strtod(cost_text.c_str(), &end);
    ASSERT_TRUE(end != cost_text.c_str() && *end == '\0') << "seed " << seed << ": " << cost_text;
    const double optimum = 0.5 * std::hypot(8.0, 8.0) - 0.05;
    EXPECT_GE(cost, optimum - 1e-9) << "seed " << seed;
    EXPECT_LT(cost, 1.05 * optimum) << "seed " << seed;
  }
}

TEST(AMRRTstarOmpl, CostToGoFromTheGoalDistanceEqualsOmplsCostToGo) {
  // With the path-length objective's own heuristic and a GoalState the planner derives a node's
  // cost-to-go from the goal distance isSatisfied reports. A lambda around the same OMPL function
  // hides that, so the planner asks the objective (OMPL's computation is the oracle): the costs-to-go
  // decide rewiring and pruning, and the same seed must grow the same tree.
  const auto objective = [](bool wrapped) {
    return [wrapped](og::SimpleSetup& ss) {
      auto path_length = std::make_shared<ob::PathLengthOptimizationObjective>(ss.getSpaceInformation());
      if (wrapped)
        path_length->setCostToGoHeuristic(
            [](const ob::State* state, const ob::Goal* goal) { return ob::goalRegionCostToGo(state, goal); });
      ss.setOptimizationObjective(path_length);
    };
  };
  const auto defaults = [](AMRRTstar&) {};
  for (const std::uint32_t seed : {11u, 12u}) {
    const std::string derived = seeded_run(seed, defaults, objective(false));
    EXPECT_EQ(derived.rfind("Exact solution", 0), 0u) << derived;
    EXPECT_EQ(derived, seeded_run(seed, defaults, objective(true))) << "seed " << seed;
  }
}

TEST(AMRRTstarOmpl, OmplNearestNeighborsPlugIn) {
  const auto ss = make_setup(plane());
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
  planner->setNearestNeighbors<ompl::NearestNeighborsGNAT>();
  ss->setPlanner(planner);
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
  ob::PlannerData data(ss->getSpaceInformation());
  planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), planner->tree_size());
}

/// A path solved from scratch on the three discs.
og::PathGeometric previous_solution() {
  const auto ss = make_setup(plane());
  ss->setPlanner(std::make_shared<AMRRTstar>(ss->getSpaceInformation()));
  EXPECT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  return ss->getSolutionPath();
}

TEST(AMRRTstarOmpl, WarmStartWithAValidPathSolvesAtOnce) {
  const og::PathGeometric previous = previous_solution();
  const auto ss = make_setup(plane());
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
  ss->setPlanner(planner);
  ss->setup();
  planner->setWarmStartPath(previous);
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(1)), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LE(planner->iterations(), 1u);
  EXPECT_EQ(planner->warmStartStates(), previous.getStateCount() - 1);  // all but the start itself
  expect_path_clear_of_discs(ss->getSolutionPath());
  EXPECT_LE(ss->getSolutionPath().length(), previous.length() + 1e-9);
  // The tree goes on improving from there; the seed is used once.
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(500)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
  EXPECT_LE(ss->getSolutionPath().length(), previous.length() + 1e-9);
}

TEST(AMRRTstarOmpl, WarmStartDropsTheInvalidatedPart) {
  const og::PathGeometric previous = previous_solution();
  ASSERT_GE(previous.getStateCount(), 3u);
  // A new disc on a middle state of the old path.
  const auto [mx, my] = xy(previous.getState(previous.getStateCount() / 2));
  discs.push_back({mx, my, 0.3});
  const auto ss = make_setup(plane());
  auto planner = std::make_shared<AMRRTstar>(ss->getSpaceInformation());
  ss->setPlanner(planner);
  ss->setup();
  planner->setWarmStartPath(previous);
  const ob::PlannerStatus status = ss->solve(ob::IterationTerminationCondition(1));
  EXPECT_LT(planner->warmStartStates(), previous.getStateCount() - 1);
  if (status == ob::PlannerStatus::EXACT_SOLUTION) expect_path_clear_of_discs(ss->getSolutionPath());
  ob::PlannerData data(ss->getSpaceInformation());
  planner->getPlannerData(data);
  // The tree holds no state and no edge in the new disc (the test's own geometry).
  for (unsigned i = 0; i < data.numVertices(); ++i) {
    std::vector<unsigned> out;
    data.getEdges(i, out);
    for (unsigned j : out) {  // every tree edge at 1 mm against the discs
      const auto [ax, ay] = xy(data.getVertex(i).getState());
      const auto [bx, by] = xy(data.getVertex(j).getState());
      const int samples = 1 + static_cast<int>(std::hypot(bx - ax, by - ay) / 0.001);
      for (int k = 0; k <= samples; ++k) {
        const double t = static_cast<double>(k) / samples;
        ASSERT_GT(disc_clearance(ax + t * (bx - ax), ay + t * (by - ay)), 0.0)
            << "tree edge " << i << "-" << j;
      }
    }
  }
  // Planning on from the partial seed finds a path around the new disc.
  ASSERT_EQ(ss->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_path_clear_of_discs(ss->getSolutionPath());
  discs = kDiscs;
}

TEST(AMRRTstarOmpl, WarmStartRejectsAPathOfAnotherSpace) {
  const auto other = make_setup(se2_plane());
  const auto ss = make_setup(plane());
  AMRRTstar planner(ss->getSpaceInformation());
  og::PathGeometric path(other->getSpaceInformation());
  EXPECT_THROW(planner.setWarmStartPath(path), std::invalid_argument);
}

TEST(AMRRTstarOmpl, SpacesWithoutPlanarBoundsAreRejected) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  AMRRTstar planner(si);
  planner.setProblemDefinition(pdef);
  EXPECT_THROW(planner.setup(), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
