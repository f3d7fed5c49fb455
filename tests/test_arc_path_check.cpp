// Tests of arc_path_check.hpp against brute-force sampling and a dense pose check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "amrrt/path_planning/arc_path_check.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "vehicle_test_support.hpp"

namespace amrrt {
namespace {

using namespace vehicle_test;

// The bound behind check_arc_path: an arc point and the chord point at the same parameter are
// at most R theta^2 / 8 apart (brute force over parameters).
TEST(CheckArcPath, ChordDeviationIsBoundedByRThetaSquaredOverEight) {
  for (const double radius : {0.2, 1.0, 5.0})
    for (const double turn : {0.05, 0.3, M_PI / 4}) {
      const ArcSegment arc{{0.3, -0.2, 0.4}, 1.0 / radius, radius * turn};
      const Vec2 a = arc.start.position(), b = arc.end().position();
      double worst = 0.0;
      for (int k = 0; k <= 1000; ++k) {
        const double u = k / 1000.0;
        worst = std::max(worst, (arc.pose_at(u * arc.length).position() - ((1 - u) * a + u * b)).norm());
      }
      EXPECT_LE(worst, radius * turn * turn / 8.0 + 1e-12);
      EXPECT_GE(worst, radius * (1 - std::cos(turn / 2)) - 1e-12);  // the sagitta is reached
    }
}

TEST(CheckPosePolyline, AgreesWithADenseCheck) {
  const Scene scene = open_scene({{Circle{Vec2(0.0, 0.62), 0.1}, "bump"}});
  const CollisionWorld world(scene);
  // Circles of radius 0.5 around the origin, sampled every 1 cm: the robot (r 0.05) passes
  // 0.62 - 0.1 - 0.55 = -0.03 m into the obstacle for radius 0.5 and clears it for radius 0.4.
  for (const double radius : {0.5, 0.4}) {
    std::vector<Pose2> poses;
    for (int k = 0; k <= 314; ++k) {
      const double t = k * 0.01 / radius;
      poses.push_back({radius * std::cos(t), radius * std::sin(t), t + M_PI / 2});
    }
    EXPECT_EQ(check_pose_polyline(world, poses, 0.002), dense_free(world, poses)) << radius;
  }
}

}  // namespace
}  // namespace amrrt
