#pragma once
/// @file
/// One planner run of amrrt_bench_vehicle (Table 2 / Fig. 3) on a scene: steering-constrained
/// AM-RRT* (make_vehicle_amrrt_star, an iteration budget) or OMPL's control-based SST / RRT
/// propagating the same bicycle model (a time budget). Seeds are the caller's (ompl::RNG::setSeed
/// in a fresh process). Units: metres, seconds, radians; world frame.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::apps {

/// What one run gives: whether it solved the problem exactly, the wall time of solve() (s), the
/// tree size, and the path's states.
struct VehicleRun {
  bool solved = false;
  double time_s = NAN;
  double nodes = NAN;
  std::vector<Pose2> states;  // AM-RRT*: tree states; control: the propagated states
};

/// AM-RRT* with `iterations` iterations on make_vehicle_space_information(scene, world, v).
/// @throws std::invalid_argument for invalid options (make_vehicle_space_information).
VehicleRun run_vehicle_amrrt(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                             const VehiclePlanningOptions& v, unsigned iterations);

/// OMPL's control-based planner `planner_name` ("SST", anything else: RRT) for `seconds`, steering
/// in [-delta_max, delta_max] at v.speed; the states are the propagated ones, one per 2 cm step.
VehicleRun run_vehicle_control(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                               const VehiclePlanningOptions& v, const std::string& planner_name,
                               double seconds);

}  // namespace amrrt::apps
