// The `planner:` block of a scene file: values reach the config, and every malformed field is
// an InputError naming the file, the field and the line.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <tuple>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

// A valid scene; the planner block is appended at line 7.
const std::string kScene =
    "name: t\n"
    "bounds: {min: [0, 0], max: [6, 6]}\n"
    "robot:\n"
    "  footprint: {type: disk, radius: 0.1}\n"
    "start: {x: 0.5, y: 0.5, heading: 0}\n"
    "goal: {x: 5.5, y: 5.5, heading: 0, tolerance: 0.05}\n";

TEST(MotionPlannerConfig, NoPlannerBlockGivesTheDefaults) {
  const MotionPlannerConfig c = parse_motion_planner_config(kScene, "t.yaml");
  const MotionPlannerConfig d;
  EXPECT_EQ(c.path.iterations, d.path.iterations);
  EXPECT_EQ(c.path.seed, d.path.seed);
  EXPECT_EQ(c.smoothing.lambda, d.smoothing.lambda);
  EXPECT_EQ(c.speed.st_rrt.limits.v_max, d.speed.st_rrt.limits.v_max);
  EXPECT_FALSE(c.vehicle.has_value());
}

// The documented defaults of planner.path's potential keys (docs/scene-format.md), which differ from
// AM-RRT*'s own PotentialParams{} in mode and probability.
TEST(MotionPlannerConfig, DefaultPotentialIsTheDocumentedOne) {
  const PotentialParams p = parse_motion_planner_config(kScene, "t.yaml").path.potential;
  EXPECT_EQ(p.k_goal, 1.0);
  EXPECT_EQ(p.k_vor, 1.0);
  EXPECT_EQ(p.step_length, 0.05);
  EXPECT_EQ(p.max_steps, 4);
  EXPECT_EQ(p.attraction_probability, 0.1);
  EXPECT_EQ(p.clearance_margin, 0.02);
  EXPECT_EQ(p.mode, PotentialParams::VoronoiMode::Local);
  EXPECT_EQ(p.clearance_exponent, PotentialParams{}.clearance_exponent);
  EXPECT_FALSE(p.planar_ellipse_sampling);  // the pipeline keeps OMPL's informed sampler
}

TEST(MotionPlannerConfig, EveryBlockReachesTheConfig) {
  const std::string text =
      kScene +
      "planner:\n"
      "  path: {iterations: 123, time_limit: 0.5, seed: 7, range: 0.8, goal_bias: 0.1,\n"
      "         rewire_factor: 1.5, k_goal: 2, k_vor: 3, step_length: 0.1, max_steps: 2,\n"
      "         attraction_probability: 0.3, clearance_margin: 0.05, voronoi: literal}\n"
      "  optimize: false\n"
      "  smoothing: {lambda: 20, influence_distance: 0.4, max_curvature: 0.25, solver: mma,\n"
      "              curvature_margin: 0.1, time_limit: 0.2}\n"
      "  speed: {v_max: 3, a_min: -2, a_max: 0.5, omega_max: 0.7, expected_speed: 1.9,\n"
      "          iterations: 99, seed: 5, horizon: 12, danger_distance: 1.5}\n"
      "vehicle: {model: kinematic, wheelbase: 2.7, max_steering: 0.6}\n";
  const MotionPlannerConfig c = parse_motion_planner_config(text, "t.yaml");
  EXPECT_EQ(c.path.iterations, 123u);
  EXPECT_EQ(c.path.time_limit, 0.5);
  EXPECT_EQ(c.path.seed, 7u);
  EXPECT_EQ(c.path.range, 0.8);
  EXPECT_EQ(c.path.rewire_factor, 1.5);
  EXPECT_EQ(c.path.potential.k_goal, 2.0);
  EXPECT_EQ(c.path.potential.k_vor, 3.0);
  EXPECT_EQ(c.path.potential.step_length, 0.1);
  EXPECT_EQ(c.path.potential.max_steps, 2);
  EXPECT_EQ(c.path.potential.attraction_probability, 0.3);
  EXPECT_EQ(c.path.potential.clearance_margin, 0.05);
  EXPECT_EQ(c.path.potential.mode, PotentialParams::VoronoiMode::Literal);
  EXPECT_FALSE(c.optimize);
  EXPECT_EQ(c.smoothing.lambda, 20.0);
  ASSERT_TRUE(c.smoothing.max_curvature.has_value());
  EXPECT_EQ(*c.smoothing.max_curvature, 0.25);
  EXPECT_EQ(c.smoothing.solver, BSplineSolver::Mma);
  EXPECT_EQ(c.smoothing.curvature_margin, 0.1);
  EXPECT_EQ(c.smoothing.time_limit, 0.2);
  EXPECT_EQ(c.speed.st_rrt.limits.v_max, 3.0);
  EXPECT_EQ(c.speed.st_rrt.limits.a_min, -2.0);
  EXPECT_EQ(c.speed.st_rrt.cost.expected_speed, 1.9);
  EXPECT_EQ(c.speed.st_rrt.iterations, 99);
  EXPECT_EQ(c.speed.st_rrt.seed, 5u);
  EXPECT_EQ(c.speed.horizon, 12.0);
  EXPECT_EQ(c.speed.danger_distance, 1.5);
  ASSERT_TRUE(c.vehicle.has_value());
  EXPECT_EQ(c.vehicle->wheelbase, 2.7);
  EXPECT_EQ(c.vehicle->max_steering, 0.6);
}

TEST(MotionPlannerConfig, DynamicVehicleBlockBoundsCurvatureByItsWheelbase) {
  const std::string text = kScene + "vehicle: {model: dynamic, preset: passenger_car, max_steering: 0.5}\n";
  const MotionPlannerConfig c = parse_motion_planner_config(text, "t.yaml");
  ASSERT_TRUE(c.vehicle.has_value());
  EXPECT_DOUBLE_EQ(c.vehicle->wheelbase, 1.08 + 1.62);
  EXPECT_EQ(c.vehicle->max_steering, 0.5);
}

TEST(MotionPlannerConfig, MalformedVehicleBlockNamesItsField) {
  const std::string text = kScene + "vehicle: {model: kinematic, wheelbase: -1}\n";
  try {
    parse_motion_planner_config(text, "t.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "vehicle.wheelbase");
    EXPECT_EQ(e.file(), "t.yaml");
  }
}

TEST(MotionPlannerConfig, LoadSceneAcceptsThePlannerBlock) {
  const std::string path = ::testing::TempDir() + "amrrt_planner_block.yaml";
  {
    std::ofstream f(path);
    f << kScene << "planner:\n  path: {iterations: 50}\n";
  }
  EXPECT_NO_THROW(load_scene(path));
  EXPECT_EQ(load_motion_planner_config(path).path.iterations, 50u);
  std::remove(path.c_str());
}

TEST(MotionPlannerConfig, UnreadableFileNamesIt) {
  try {
    load_motion_planner_config("/nonexistent/scene.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/scene.yaml");
    EXPECT_NE(e.message().find("cannot read"), std::string::npos) << e.what();
  }
}

struct BadField {
  const char* name;
  const char* block;   // appended after the scene, starting on line 7
  const char* field;   // expected InputError::field()
  int line;            // expected InputError::line()
  const char* phrase;  // expected in InputError::message()
};

class MalformedPlannerField : public ::testing::TestWithParam<BadField> {};

TEST_P(MalformedPlannerField, IsAnInputErrorWithFileFieldAndLine) {
  const BadField& bad = GetParam();
  try {
    parse_motion_planner_config(kScene + bad.block, "scene.yaml");
    FAIL() << "no error for " << bad.block;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "scene.yaml") << e.what();
    EXPECT_EQ(e.field(), bad.field) << e.what();
    EXPECT_EQ(e.line(), bad.line) << e.what();
    EXPECT_NE(e.message().find(bad.phrase), std::string::npos) << e.what();
  }
}

const BadField kBadFields[] = {
    {"BlockNotAMapping", "planner: [1, 2]\n", "planner", 7, "expected a mapping"},
    {"UnknownBlockKey", "planner:\n  paths: {}\n", "planner.paths", 8, "unknown key 'paths'"},
    {"DuplicateKey", "planner:\n  optimize: true\n  optimize: false\n", "planner.optimize", 9,
     "duplicate key"},
    {"UnknownPathKey", "planner:\n  path: {iteration: 5}\n", "planner.path.iteration", 8, "unknown key"},
    {"ZeroIterations", "planner:\n  path:\n    iterations: 0\n", "planner.path.iterations", 9,
     "integer in [1,"},
    {"QuotedIterations", "planner:\n  path: {iterations: \"100\"}\n", "planner.path.iterations", 8,
     "quoted string"},
    {"FractionalIterations", "planner:\n  path: {iterations: 2.5}\n", "planner.path.iterations", 8,
     "expected an integer"},
    {"NegativeTimeLimit", "planner:\n  path: {time_limit: -1}\n", "planner.path.time_limit", 8,
     "must be in (0, 86400]"},
    {"ZeroSeed", "planner:\n  path: {seed: 0}\n", "planner.path.seed", 8, "integer in [1,"},
    {"GoalBiasAboveOne", "planner:\n  path: {goal_bias: 1.5}\n", "planner.path.goal_bias", 8, "in [0, 1]"},
    {"RewireFactorBelowOne", "planner:\n  path: {rewire_factor: 0.5}\n", "planner.path.rewire_factor", 8,
     ">= 1"},
    {"AttractionProbabilityOne", "planner:\n  path: {attraction_probability: 1}\n",
     "planner.path.attraction_probability", 8, "in [0, 1)"},
    {"NegativeMaxSteps", "planner:\n  path: {max_steps: -1}\n", "planner.path.max_steps", 8,
     "integer in [0,"},
    {"UnknownVoronoiMode", "planner:\n  path: {voronoi: fancy}\n", "planner.path.voronoi", 8,
     "unknown value 'fancy'"},
    {"OptimizeNotBoolean", "planner:\n  optimize: maybe\n", "planner.optimize", 8, "expected a boolean"},
    {"NegativeLambda", "planner:\n  smoothing: {lambda: -1}\n", "planner.smoothing.lambda", 8, ">= 0"},
    {"ZeroMaxCurvature", "planner:\n  smoothing: {max_curvature: 0}\n", "planner.smoothing.max_curvature", 8,
     "> 0"},
    {"ZeroSmoothingTimeLimit", "planner:\n  smoothing: {time_limit: 0}\n", "planner.smoothing.time_limit", 8,
     "in (0, 86400]"},
    {"HalfCurvatureMargin", "planner:\n  smoothing: {curvature_margin: 0.5}\n",
     "planner.smoothing.curvature_margin", 8, "in [0, 0.5)"},
    {"UnknownSolver", "planner:\n  smoothing: {solver: newton}\n", "planner.smoothing.solver", 8,
     "unknown value"},
    {"ZeroVmax", "planner:\n  speed: {v_max: 0}\n", "planner.speed.v_max", 8, "must be in (0, 1000]"},
    {"PositiveAmin", "planner:\n  speed: {a_min: 0.5}\n", "planner.speed.a_min", 8, "in [-1000, 0)"},
    {"NanDangerDistance", "planner:\n  speed: {danger_distance: .nan}\n", "planner.speed.danger_distance", 8,
     "finite"},
    {"ExpectedAboveVmax", "planner:\n  speed:\n    v_max: 2\n    expected_speed: 3\n",
     "planner.speed.expected_speed", 10, "exceeds v_max"},
    {"SpeedNotAMapping", "planner:\n  speed: 3\n", "planner.speed", 8, "expected a mapping"},
    {"VehicleInsidePlannerBlock", "planner:\n  vehicle: {wheelbase: 2.7, max_steering: 0.6}\n",
     "planner.vehicle", 8, "unknown key"},
};

INSTANTIATE_TEST_SUITE_P(Fields, MalformedPlannerField, ::testing::ValuesIn(kBadFields),
                         [](const ::testing::TestParamInfo<BadField>& info) { return info.param.name; });

TEST(MotionPlannerConfigVehicle, ConstructorNamesAVehicleOutOfRange) {
  for (const auto& [wheelbase, steering, field] :
       {std::tuple{1e9, 0.5, "vehicle.wheelbase"}, std::tuple{2.7, 1.6, "vehicle.max_steering"}}) {
    MotionPlannerConfig config;
    config.vehicle = KinematicBicycleParams{wheelbase, steering};
    try {
      MotionPlanner planner(config);
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("MotionPlannerConfig.") + field), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace amrrt
