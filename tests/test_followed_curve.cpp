// The checks MotionPlanner runs on the curve it follows (src/pipeline/followed_curve.hpp): the dynamic
// tracking check covers what the trajectory drives, in a bounded number of simulation steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "pipeline/followed_curve.hpp"

namespace amrrt {
namespace {

constexpr double kCarWheelbase = 2.7, kCarSteering = 0.6;

// A straight along x from 0 to `length`, then (when hairpin) a 1 m radius turn no car can take.
SampledCurve straight_then_hairpin(double length, bool hairpin) {
  SampledCurve curve;
  for (double x = 0.0; x <= length + 1e-9; x += 0.1) {
    curve.points.emplace_back(x, 0.0);
    curve.curvature.push_back(0.0);
  }
  if (hairpin)
    for (int k = 1; k <= 30; ++k) {
      const double a = 0.1 * k;
      curve.points.emplace_back(length + std::sin(a), 1.0 - std::cos(a));
      curve.curvature.push_back(1.0);
    }
  return curve;
}

// A trajectory along the curve's first `driven` metres at constant speed v, then at rest.
std::vector<TrajectoryPoint> constant_speed(double driven, double v) {
  std::vector<TrajectoryPoint> trajectory;
  for (int i = 0; i <= 100; ++i) {
    TrajectoryPoint p;
    p.s = driven * i / 100.0;
    p.x = p.s;
    p.v = i < 100 ? v : 0.0;
    p.t = v > 0.0 ? p.s / v : 0.0;
    trajectory.push_back(p);
  }
  return trajectory;
}

const KinematicBicycleParams kCar{kCarWheelbase, kCarSteering};

TEST(TrackingCheck, ACrawlAlongALongCurveTakesABoundedNumberOfSteps) {
  // At 2 cm/s each step is a share of the tyres' time constant at that speed (~0.1 ms): 200 m would
  // take ~1e8 steps. The bound is ~1e5 (the check drives faster than the crawl, never slower).
  const SampledCurve curve = straight_then_hairpin(200.0, false);
  std::size_t steps = 0;
  const std::optional<double> error = tracking_error(curve, kCar, constant_speed(200.0, 0.02), &steps);
  ASSERT_TRUE(error.has_value());
  // A straight line from its start pose: no error but the last step past the end (a few mm).
  EXPECT_LT(*error, 0.01);
  EXPECT_GT(steps, 1000u);
  EXPECT_LE(steps, 110000u);
}

TEST(TrackingCheck, OnlyThePartTheTrajectoryDrivesIsChecked) {
  // The hairpin beyond 30 m needs more than the steering limit at any speed: driven, the check
  // reports the drive infeasible; a trajectory that stops at 25 m never reaches it.
  const SampledCurve curve = straight_then_hairpin(30.0, true);
  EXPECT_FALSE(tracking_error(curve, kCar, constant_speed(30.0 + 3.0, 2.0)).has_value());
  std::size_t steps = 0;
  const std::optional<double> error = tracking_error(curve, kCar, constant_speed(25.0, 2.0), &steps);
  ASSERT_TRUE(error.has_value());
  EXPECT_LT(*error, 1e-3);
  EXPECT_GT(steps, 0u);
}

}  // namespace
}  // namespace amrrt
