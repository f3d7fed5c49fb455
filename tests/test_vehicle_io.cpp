#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

// A valid scene; `vehicle_block` is appended as its last top-level entry (lines 6 onwards).
std::string scene_with(const std::string& vehicle_block) {
  return "bounds: {min: [0, 0], max: [6, 6]}\n"
         "robot:\n"
         "  footprint: {type: disk, radius: 0.1}\n"
         "start: {x: 0.5, y: 0.5, heading: 0}\n"
         "goal: {x: 5.5, y: 5.5, heading: 0}\n" +
         vehicle_block;
}

// Expects parse_vehicle and parse_scene to throw an InputError for `field` at `line` whose
// message contains `needle`.
void expect_error(const std::string& block, const std::string& field, int line, const std::string& needle) {
  const std::string text = scene_with(block);
  for (int pass = 0; pass < 2; ++pass) {
    try {
      if (pass == 0)
        parse_vehicle(text, "car.yaml");
      else
        parse_scene(text, "car.yaml", "");
      ADD_FAILURE() << "no error for field " << field << " (pass " << pass << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "car.yaml");
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(e.message().find(needle), std::string::npos) << e.what();
    }
  }
}

TEST(VehicleBlock, AbsentGivesNothing) {
  EXPECT_FALSE(parse_vehicle(scene_with(""), "car.yaml").has_value());
}

TEST(VehicleBlock, KinematicReadsItsFields) {
  const auto v = parse_vehicle(
      scene_with("vehicle: {model: kinematic, wheelbase: 0.4, max_steering: 0.5, speed: 2}\n"), "car.yaml");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->model, VehicleConfig::Model::Kinematic);
  EXPECT_EQ(v->kinematic.wheelbase, 0.4);
  EXPECT_EQ(v->kinematic.max_steering, 0.5);
  EXPECT_EQ(v->speed, 2.0);
}

TEST(VehicleBlock, KinematicDefaultsComeFromThePreset) {
  const auto v =
      parse_vehicle(scene_with("vehicle: {model: kinematic, preset: passenger_car}\n"), "car.yaml");
  ASSERT_TRUE(v);
  EXPECT_DOUBLE_EQ(v->kinematic.wheelbase, 2.7);
  EXPECT_EQ(v->kinematic.max_steering, 0.6);
  EXPECT_EQ(v->speed, 1.0);
}

TEST(VehicleBlock, DynamicTakesThePresetAndOverrides) {
  const auto v = parse_vehicle(
      scene_with("vehicle:\n  model: dynamic\n  preset: passenger_car\n  mass: 1500\n  max_steering: 0.5\n"
                 "  speed: 10\n"),
      "car.yaml");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->model, VehicleConfig::Model::Dynamic);
  EXPECT_EQ(v->dynamic.mass, 1500.0);
  EXPECT_EQ(v->dynamic.yaw_inertia, DynamicBicycleParams::passenger_car().yaw_inertia);
  EXPECT_EQ(v->dynamic.max_steering, 0.5);
  EXPECT_EQ(v->speed, 10.0);
  const auto scale = parse_vehicle(scene_with("vehicle: {model: dynamic}\n"), "car.yaml");
  ASSERT_TRUE(scale);
  EXPECT_EQ(scale->dynamic.front_cornering_stiffness,
            DynamicBicycleParams::scale_car().front_cornering_stiffness);
}

TEST(VehicleBlockErrors, NotAMapping) { expect_error("vehicle: 3\n", "vehicle", 6, "expected a mapping"); }
TEST(VehicleBlockErrors, MissingModel) {
  expect_error("vehicle: {wheelbase: 0.3}\n", "vehicle.model", 6, "missing");
}
TEST(VehicleBlockErrors, UnknownModel) {
  expect_error("vehicle: {model: tricycle}\n", "vehicle.model", 6, "unknown value 'tricycle'");
}
TEST(VehicleBlockErrors, UnknownPreset) {
  expect_error("vehicle: {model: dynamic, preset: truck}\n", "vehicle.preset", 6, "unknown value 'truck'");
}
TEST(VehicleBlockErrors, NonPositiveWheelbase) {
  expect_error("vehicle:\n  model: kinematic\n  wheelbase: -0.33\n", "vehicle.wheelbase", 8, "must be > 0");
}
TEST(VehicleBlockErrors, SteeringInDegrees) {
  expect_error("vehicle:\n  model: kinematic\n  max_steering: 45\n", "vehicle.max_steering", 8, "(0, pi/2)");
}
TEST(VehicleBlockErrors, DynamicSteeringNotANumber) {
  expect_error("vehicle:\n  model: dynamic\n  max_steering: '0.5'\n", "vehicle.max_steering", 8, "number");
}
TEST(VehicleBlockErrors, ZeroSpeed) {
  expect_error("vehicle:\n  model: dynamic\n  speed: 0\n", "vehicle.speed", 8, "must be > 0");
}
TEST(VehicleBlockErrors, ZeroMass) {
  expect_error("vehicle:\n  model: dynamic\n  mass: 0\n", "vehicle.mass", 8, "> 0");
}
TEST(VehicleBlockErrors, NegativeYawInertia) {
  expect_error("vehicle:\n  model: dynamic\n  yaw_inertia: -1\n", "vehicle.yaw_inertia", 8, "> 0");
}
TEST(VehicleBlockErrors, CgToFrontNotANumber) {
  expect_error("vehicle:\n  model: dynamic\n  cg_to_front: far\n", "vehicle.cg_to_front", 8, "number");
}
TEST(VehicleBlockErrors, ZeroCgToRear) {
  expect_error("vehicle:\n  model: dynamic\n  cg_to_rear: 0\n", "vehicle.cg_to_rear", 8, "> 0");
}
TEST(VehicleBlockErrors, NegativeFrontCorneringStiffness) {
  expect_error("vehicle:\n  model: dynamic\n  front_cornering_stiffness: -94\n",
               "vehicle.front_cornering_stiffness", 8, "> 0");
}
TEST(VehicleBlockErrors, NanRearCorneringStiffness) {
  expect_error("vehicle:\n  model: dynamic\n  rear_cornering_stiffness: .nan\n",
               "vehicle.rear_cornering_stiffness", 8, "finite");
}
TEST(VehicleBlockErrors, DynamicFieldOnAKinematicCar) {
  expect_error("vehicle:\n  model: kinematic\n  mass: 3\n", "vehicle.mass", 8, "unknown key 'mass'");
}
TEST(VehicleBlockErrors, WheelbaseOnADynamicCar) {
  expect_error("vehicle:\n  model: dynamic\n  wheelbase: 0.3\n", "vehicle.wheelbase", 8,
               "unknown key 'wheelbase'");
}

TEST(VehicleBlockErrors, HugeMassIsOutOfTheDocumentedRange) {
  expect_error("vehicle:\n  model: dynamic\n  mass: 1e300\n", "vehicle.mass", 8, "out of range");
}
TEST(VehicleBlockErrors, HugeCorneringStiffnessIsOutOfTheDocumentedRange) {
  expect_error("vehicle:\n  model: dynamic\n  rear_cornering_stiffness: 1e12\n", "vehicle.rear_cornering_stiffness", 8,
               "out of range");
}

}  // namespace
}  // namespace amrrt
