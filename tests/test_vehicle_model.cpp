#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {
namespace {

TEST(KinematicBicycle, ConstantSteeringTracesCircleOfRadiusLOverTanDelta) {
  KinematicBicycleParams p;
  p.wheelbase = 0.33;
  const double delta = 0.3, v = 1.0, dt = 0.01;
  const double radius = p.wheelbase / std::tan(delta);
  const Vec2 centre(0.0, radius);  // start at origin heading +x, turning left
  KinematicState s;
  for (int i = 0; i < 500; ++i) {
    s = kinematic_step(p, s, v, delta, dt);
    EXPECT_NEAR((s.position() - centre).norm(), radius, 1e-8) << "step " << i;
  }
  // Heading advances at v / R.
  EXPECT_NEAR(wrap_angle(s.heading - 5.0 * v / radius), 0.0, 1e-8);
}

TEST(KinematicBicycle, SteeringIsClampedToTheLimit) {
  KinematicBicycleParams p;
  p.max_steering = 0.2;
  const KinematicState a = kinematic_step(p, {}, 1.0, 1.0, 0.1);
  const KinematicState b = kinematic_step(p, {}, 1.0, 0.2, 0.1);
  EXPECT_DOUBLE_EQ(a.heading, b.heading);
  EXPECT_NEAR(p.max_curvature(), std::tan(0.2) / p.wheelbase, 1e-15);
  EXPECT_NEAR(p.min_turning_radius() * p.max_curvature(), 1.0, 1e-12);
}

TEST(DynamicBicycle, ScaleCarStiffnessFollowsTheStatedFormula) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  EXPECT_NEAR(p.front_cornering_stiffness, 94.3, 0.5);
  EXPECT_NEAR(p.rear_cornering_stiffness, 101.1, 0.5);
  EXPECT_GT(p.understeer_gradient(), 0.0);  // the F1TENTH car understeers slightly
}

// Simulates the dynamic model until it reaches steady state and returns the yaw rate.
double steady_yaw_rate(const DynamicBicycleParams& p, double vx, double delta) {
  DynamicState s;
  for (int i = 0; i < 20000; ++i) s = dynamic_step(p, s, vx, delta, 1e-3);
  return s.yaw_rate;
}

TEST(DynamicBicycle, SteadyStateYawRateMatchesLinearBicycleGain) {
  for (const DynamicBicycleParams& p :
       {DynamicBicycleParams::scale_car(), DynamicBicycleParams::passenger_car()}) {
    for (double vx : {0.5, 2.0, 4.0}) {
      const double delta = 0.01;  // small angle: cos(delta) = 1 - 5e-5
      const double expected = p.steady_state_yaw_rate_gain(vx) * delta;
      EXPECT_NEAR(steady_yaw_rate(p, vx, delta), expected, 1e-4 * std::abs(expected)) << "vx " << vx;
    }
  }
}

// Largest distance between the dynamic model's CG track and the kinematic model's CG track
// over the same 1.5 m of travel at constant steering.
double track_deviation(double vx) {
  const DynamicBicycleParams dp = DynamicBicycleParams::scale_car();
  KinematicBicycleParams kp;
  kp.wheelbase = dp.wheelbase();
  const double delta = 0.1, dt = 0.2e-3;
  DynamicState d;
  KinematicState k{-dp.cg_to_rear, 0.0, 0.0};  // rear axle behind the CG
  double worst = 0.0;
  for (int i = 0, n = static_cast<int>(1.5 / vx / dt); i < n; ++i) {
    d = dynamic_step(dp, d, vx, delta, dt);
    k = kinematic_step(kp, k, vx, delta, dt);
    const Vec2 kinematic_cg = k.to_world({dp.cg_to_rear, 0.0});
    worst = std::max(worst, (d.pose().position() - kinematic_cg).norm());
  }
  return worst;
}

TEST(DynamicBicycle, LowSpeedPathApproachesKinematicPath) {
  const double slow = track_deviation(0.2), medium = track_deviation(1.0), fast = track_deviation(3.0);
  EXPECT_LT(slow, medium);
  EXPECT_LT(medium, fast);
  EXPECT_LT(slow, 0.01);  // within 1 cm over 1.5 m of travel
}

TEST(DynamicBicycle, RejectsNonPositiveLongitudinalSpeed) {
  EXPECT_THROW(dynamic_step(DynamicBicycleParams::scale_car(), {}, 0.0, 0.1, 0.01), std::invalid_argument);
}

// VehicleConfig built in code: each field out of its documented range is named (an independent
// list of bad values per field, not the checker's own constants).
TEST(VehicleConfigRanges, DefaultsAndPresetsAreInRange) {
  VehicleConfig config;
  EXPECT_FALSE(limits::range_violation(config, "vehicle"));
  config.model = VehicleConfig::Model::Dynamic;
  EXPECT_FALSE(limits::range_violation(config, "vehicle"));
  config.dynamic = DynamicBicycleParams::passenger_car();
  EXPECT_NO_THROW(validate(config));
}

template <typename Set>
void expect_named(VehicleConfig::Model model, const std::string& field, Set set, std::vector<double> bad) {
  for (const double value : bad) {
    VehicleConfig config;
    config.model = model;
    set(config, value);
    const auto violation = limits::range_violation(config, "vehicle");
    ASSERT_TRUE(violation) << field << " = " << value;
    EXPECT_EQ(violation->field, field) << value;
    try {
      validate(config);
      ADD_FAILURE() << field << " = " << value << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field + " ", 0), 0u) << e.what();
    }
  }
}

TEST(VehicleConfigRanges, EachFieldOutOfRangeIsNamed) {
  using M = VehicleConfig::Model;
  const double nan = std::nan(""), inf = INFINITY;
  expect_named(M::Kinematic, "vehicle.wheelbase", [](VehicleConfig& c, double v) { c.kinematic.wheelbase = v; },
               {0.0, -1.0, 1e-9, 1e6, nan, inf});
  expect_named(M::Kinematic, "vehicle.max_steering",
               [](VehicleConfig& c, double v) { c.kinematic.max_steering = v; }, {0.0, -0.1, M_PI / 2, 30.0, nan});
  expect_named(M::Kinematic, "vehicle.speed", [](VehicleConfig& c, double v) { c.speed = v; },
               {0.0, -1.0, 1e-4, 1e4, nan, inf});
  expect_named(M::Dynamic, "vehicle.mass", [](VehicleConfig& c, double v) { c.dynamic.mass = v; },
               {0.0, -3.0, 1e7, nan, inf});
  expect_named(M::Dynamic, "vehicle.yaw_inertia", [](VehicleConfig& c, double v) { c.dynamic.yaw_inertia = v; },
               {0.0, -1.0, 1e9, nan});
  expect_named(M::Dynamic, "vehicle.cg_to_front", [](VehicleConfig& c, double v) { c.dynamic.cg_to_front = v; },
               {0.0, -0.1, 1e6, nan});
  expect_named(M::Dynamic, "vehicle.cg_to_rear", [](VehicleConfig& c, double v) { c.dynamic.cg_to_rear = v; },
               {0.0, 2e5, nan});
  expect_named(M::Dynamic, "vehicle.front_cornering_stiffness",
               [](VehicleConfig& c, double v) { c.dynamic.front_cornering_stiffness = v; }, {0.0, -5.0, 1e9, nan});
  expect_named(M::Dynamic, "vehicle.rear_cornering_stiffness",
               [](VehicleConfig& c, double v) { c.dynamic.rear_cornering_stiffness = v; }, {0.0, 1e9, inf});
  expect_named(M::Dynamic, "vehicle.max_steering", [](VehicleConfig& c, double v) { c.dynamic.max_steering = v; },
               {0.0, 2.0, nan});
  expect_named(M::Dynamic, "vehicle.speed", [](VehicleConfig& c, double v) { c.speed = v; }, {0.0, 1e5});
}

TEST(VehicleConfigRanges, OnlyTheChosenModelIsChecked) {
  VehicleConfig config;
  config.dynamic.mass = -1.0;  // unused by a kinematic car, as in the scene file
  EXPECT_FALSE(limits::range_violation(config, "vehicle"));
  config.model = VehicleConfig::Model::Dynamic;
  EXPECT_TRUE(limits::range_violation(config, "vehicle"));
}

}  // namespace
}  // namespace amrrt
