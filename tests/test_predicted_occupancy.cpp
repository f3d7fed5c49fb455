// predicted_occupancy: the sampled times, the positions of a constant-velocity obstacle computed
// here from its start and velocity, the inflation, the speed filter and the option checks.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <variant>

#include "amrrt/pipeline/predicted_occupancy.hpp"

namespace amrrt {
namespace {

DynamicObstacle moving(const std::string& name, Footprint footprint, Vec2 start, Vec2 velocity) {
  DynamicObstacle o;
  o.name = name;
  o.footprint = footprint;
  o.trajectory.kind = Trajectory::Kind::ConstantVelocity;
  o.trajectory.start = Pose2{start.x(), start.y(), std::atan2(velocity.y(), velocity.x())};
  o.trajectory.velocity = velocity;
  return o;
}

TEST(PredictedOccupancy, SlowDiskAtMultiplesOfTheStepGrownByTheInflation) {
  OccupancyOptions options;  // horizon 5 s, step 1 s, max speed 2 m/s, inflation 1 m
  const auto occupancy =
      predicted_occupancy({moving("lead", Footprint::disk(0.5), {10.0, 2.0}, {1.0, 0.0})}, 2.4, options);
  // Times 2, 3, ..., 9: from floor(t) over horizon + 2 steps.
  ASSERT_EQ(occupancy.size(), 8u);
  for (std::size_t k = 0; k < occupancy.size(); ++k) {
    const auto* circle = std::get_if<Circle>(&occupancy[k].shape);
    ASSERT_NE(circle, nullptr);
    const double time = 2.0 + static_cast<double>(k);
    EXPECT_NEAR(circle->center.x(), 10.0 + time, 1e-12) << k;
    EXPECT_NEAR(circle->center.y(), 2.0, 1e-12) << k;
    EXPECT_DOUBLE_EQ(circle->radius, 1.5);
    EXPECT_EQ(occupancy[k].name.rfind("lead@", 0), 0u);
  }
  // The same shapes while t moves within one step.
  const auto later =
      predicted_occupancy({moving("lead", Footprint::disk(0.5), {10.0, 2.0}, {1.0, 0.0})}, 2.9, options);
  ASSERT_EQ(later.size(), occupancy.size());
  EXPECT_EQ(std::get<Circle>(later.front().shape).center, std::get<Circle>(occupancy.front().shape).center);
}

TEST(PredictedOccupancy, RectangleKeepsItsHeadingAndOffsetAndFastObstaclesAreLeftOut) {
  OccupancyOptions options;
  options.inflation = 0.25;
  const Footprint car = Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0));
  const auto occupancy = predicted_occupancy(
      {moving("car", car, {0.0, 0.0}, {0.0, 1.0}), moving("fast", car, {0.0, 5.0}, {3.0, 0.0})}, 0.0,
      options);
  ASSERT_EQ(occupancy.size(), 8u);                              // only the slow car
  const auto& box = std::get<OrientedBox>(occupancy[3].shape);  // t = 3 s: rear axle at (0, 3)
  EXPECT_NEAR(box.heading, M_PI / 2, 1e-12);
  EXPECT_NEAR(box.center.x(), 0.0, 1e-12);
  EXPECT_NEAR(box.center.y(), 3.0 + 1.35, 1e-12);
  EXPECT_DOUBLE_EQ(box.length, 5.0);
  EXPECT_DOUBLE_EQ(box.width, 2.3);
}

TEST(PredictedOccupancy, RejectsOptionsOutOfRange) {
  const std::vector<DynamicObstacle> none;
  for (const auto& change :
       {+[](OccupancyOptions& o) { o.horizon = 0.0; }, +[](OccupancyOptions& o) { o.step = -1.0; },
        +[](OccupancyOptions& o) { o.step = 1e-9; },  // 5e9 samples
        +[](OccupancyOptions& o) { o.max_speed = std::nan(""); },
        +[](OccupancyOptions& o) { o.inflation = -0.1; }}) {
    OccupancyOptions options;
    change(options);
    EXPECT_THROW(predicted_occupancy(none, 0.0, options), std::invalid_argument);
  }
}

}  // namespace
}  // namespace amrrt
