// Tests of steady_state.hpp: the dynamic bicycle's steady turns and rear-axle pose and course.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "amrrt/vehicle/steady_state.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {
namespace {

TEST(DynamicSteadyState, IsAnEquilibriumOfEquation6) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  for (const double steering : {-0.6, -0.2, 0.05, 0.3, 0.7}) {
    const Vec2 s = dynamic_steady_state(p, 1.0, steering);
    const DynamicState d = dynamic_derivative(p, DynamicState{0, 0, 0, s.x(), s.y()}, 1.0, steering);
    EXPECT_NEAR(d.vy, 0.0, 1e-10) << steering;
    EXPECT_NEAR(d.yaw_rate, 0.0, 1e-10) << steering;
  }
}

TEST(DynamicSteadyState, SmallSteeringMatchesTheLinearYawRateGain) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  for (const double vx : {0.5, 1.0, 3.0}) {
    const double steering = 1e-4;  // cos(steering) = 1 to 5e-9
    EXPECT_NEAR(dynamic_steady_state(p, vx, steering).y() / steering, p.steady_state_yaw_rate_gain(vx),
                1e-6 * p.steady_state_yaw_rate_gain(vx));
  }
}

TEST(DynamicSteadyState, SteeringInvertsCurvature) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  for (const double curvature : {-1.9, -0.5, 0.0, 0.8, 1.9}) {
    const double steering = dynamic_steady_state_steering(p, 1.0, curvature);
    EXPECT_NEAR(dynamic_steady_state_curvature(p, 1.0, steering), curvature, 1e-9);
  }
  EXPECT_THROW(dynamic_steady_state_steering(p, 1.0, 100.0), std::invalid_argument);
}

TEST(DynamicSteadyState, CurvatureIncreasesWithSteeringUpToTheLimits) {
  DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  double previous = 0.0;
  for (int k = 1; k <= 900; ++k) {  // up to 0.9 rad, beyond every steering limit used here
    const double curvature = dynamic_steady_state_curvature(p, 1.0, k * 1e-3);
    EXPECT_GT(curvature, previous) << k * 1e-3;
    previous = curvature;
  }
  EXPECT_NEAR(dynamic_steady_state_curvature(p, 1.0, -0.3), -dynamic_steady_state_curvature(p, 1.0, 0.3),
              1e-12);
}

// The rear axle is L_r behind the CG along the yaw; its velocity is the CG's minus omega x L_r.
TEST(RearAxle, PoseAndCourseRoundTripThroughDynamicStateAtRearAxle) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  const Pose2 axle{0.4, -1.2, 2.9};
  for (const double vy : {-0.2, 0.0, 0.15})
    for (const double omega : {-1.0, 0.0, 0.7}) {
      const DynamicState s = dynamic_state_at_rear_axle(p, 1.5, axle, vy, omega);
      EXPECT_EQ(s.vy, vy);
      EXPECT_EQ(s.yaw_rate, omega);
      const Pose2 back = rear_axle_pose(p, s);
      EXPECT_NEAR(back.x, axle.x, 1e-12);
      EXPECT_NEAR(back.y, axle.y, 1e-12);
      EXPECT_NEAR(rear_axle_course(p, 1.5, s), axle.heading, 1e-12);
      // Independent: the CG is cg_to_rear ahead of the axle along the yaw.
      EXPECT_NEAR(s.x - p.cg_to_rear * std::cos(s.yaw), axle.x, 1e-12);
      EXPECT_NEAR(s.y - p.cg_to_rear * std::sin(s.yaw), axle.y, 1e-12);
    }
}

TEST(DynamicSteadyState, ThrowsForANonPositiveSpeed) {
  const DynamicBicycleParams p = DynamicBicycleParams::scale_car();
  EXPECT_THROW(dynamic_steady_state(p, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(dynamic_steady_state_curvature(p, -1.0, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
