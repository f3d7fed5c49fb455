#pragma once
/// @file
/// The closed-loop drive of amrrt_drive (the paper's on-site test, Fig. 6-7), as functions that
/// tests can call. Only the library's API plans and steers:
///  - every `cycle` seconds amrrt::Replanner (pipeline/replanner.hpp) gets the ego state and the
///    moving obstacles' predictions, and returns the trajectory to follow: stitched, speed replanned
///    along the kept path, or a new path (around a slow or stopped lead car when its predicted
///    occupancy blocks the lane: that is where the overtaking comes from);
///  - the ego car is simulated with the 5-DOF dynamic bicycle (vehicle_model.hpp), steered by the
///    library's tracker (ArcPathTracker, path_planning/path_tracker.hpp) along the trajectory's
///    path, its speed following the trajectory's v(t) and a(t);
///  - the other cars are replayed from the scene's dynamic obstacles and seen only through their
///    observed state, predicted at constant velocity.
///
/// Frames: the planner and the tracker work on the rear axle (the kinematic bicycle's reference point),
/// the scene's robot footprint is about the centre of gravity; the Replanner therefore gets the same
/// rectangle referred to the rear axle (centre offset + L_r along the body x axis), grown by
/// `footprint_padding` on every side, and the goal moved L_r back along its heading.
///
/// Safety is judged by an oracle independent of the planner's collision checker: at every simulation
/// step the ego's rectangle is sampled along its boundary every `oracle_spacing` metres and each sample
/// is tested against every obstacle's true shape (moving cars at their true pose at that time), and
/// each obstacle's vertices against the ego's rectangle.
///
/// Integration: RK4 at `sim_step`. The linear tyre model's lateral modes have eigenvalues of about
/// (C_f + C_r) / (m v_x) (270 1/s for the passenger car at 1 m/s), so the dynamic model runs only
/// at v >= `dynamic_min_speed` with a step of 5 ms (RK4 is stable to |lambda| dt < 2.78); below it
/// (starting and stopping) the kinematic bicycle about the centre of gravity is used.
/// Units: metres, seconds, radians, m/s.

#include <cstdint>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt::drive {

struct DriveConfig {
  double target_speed = 7.0 / 3.6;  ///< m/s, the expected speed of the speed planner
  double speed_limit = 8.0 / 3.6;   ///< m/s, v_max
  double max_acceleration = 1.0;    ///< m/s^2
  double max_deceleration = 1.5;    ///< m/s^2 (> 0)
  /// d_danger, m: the gap to another car must stay above it. Cars in adjacent lanes (3.5 m lanes,
  /// 1.8 m wide cars) pass at a 1.7 m gap, so d_danger plus the margin must stay below that.
  double danger_distance = 0.8;
  double planning_margin = 0.4;  ///< m added to d_danger when planning (tracking error)
  /// m added around the car's rectangle for planning (the tracking error's margin, as Nav2's
  /// footprint_padding); the oracle checks the rectangle itself.
  double footprint_padding = 0.15;
  double cycle = 0.1;              ///< s between Replanner calls (10 Hz)
  double cycle_budget = 0.1;       ///< s of wall time a Replanner call may take (its deadline)
  double around_budget = 0.012;    ///< s, ReplannerConfig::slow_obstacles.around_budget
  double sim_step = 0.005;         ///< s, RK4 step
  double dynamic_min_speed = 1.0;  ///< m/s: the dynamic model below it would be stiff
  double speed_gain = 2.0;         ///< 1/s, speed controller feedback on v_ref - v
  double oracle_spacing = 0.02;    ///< m between the oracle's samples of the ego's boundary
  double max_time = 150.0;         ///< s of simulated time before giving up
  std::uint32_t seed = 1;          ///< AM-RRT* and s-t RRT seed
};

/// The driving stages of Fig. 7.
enum class Phase { Cruise, Follow, Overtake, Turn, Stop };
std::string to_string(Phase phase);

/// Ego state: the dynamic bicycle's state plus the longitudinal speed.
struct CarState {
  DynamicState body;
  double v = 0.0;  ///< m/s, longitudinal (body x)
};

/// One step of `dt`: speed v + a dt (clamped to [0, v_max]), the dynamic model at
/// v >= min_dynamic_speed, else the kinematic bicycle about the CG.
CarState step_car(const DynamicBicycleParams& car, const CarState& state, double acceleration,
                  double steering, double dt, double v_max, double min_dynamic_speed);

/// The constant-velocity prediction from an observed pose and world-frame velocity at time `t`.
DynamicObstacle predict_constant_velocity(const std::string& name, const Footprint& footprint,
                                          const Pose2& observed, const Vec2& velocity, double t);

/// Gap between two rectangular footprints placed at poses, metres (0 when they overlap).
double footprint_gap(const Footprint& a, const Pose2& pa, const Footprint& b, const Pose2& pb);

/// The oracle of the file comment for one obstacle shape: true when the rectangle `footprint` at
/// `pose` overlaps `shape` (boundary samples every `spacing` metres; the shape's vertices, or 64
/// points of a circle, against the rectangle).
bool footprint_hits(const Footprint& footprint, const Pose2& pose, const Shape& shape, double spacing);

/// One replanning cycle's record.
struct CycleRecord {
  double t = 0.0;
  Pose2 ego;              ///< the scene's reference point (centre of gravity)
  double v = 0.0;         ///< m/s
  double steering = 0.0;  ///< rad, the last command of the cycle
  Pose2 lead;
  double gap = 0.0;  ///< m, footprint gap to the lead car
  Phase phase = Phase::Cruise;
  double planned_v = 0.0;       ///< m/s, v_ref of the new trajectory one cycle ahead
  bool path_replanned = false;  ///< the trajectory follows a new path (a full replan)
  std::string status;           ///< the Replanner's status
  std::string message;          ///< and its message
  StageTime planning;           ///< the Replanner call's time
};

struct DriveResult {
  bool reached_goal = false;
  bool collision = false;      ///< the oracle found an overlap (then the drive stops)
  std::string collision_with;  ///< the obstacle's name ("bounds" for the map's edge)
  double collision_time = -1.0;
  double min_gap = 0.0;    ///< m, smallest gap to the lead car (every simulation step)
  double max_speed = 0.0;  ///< m/s
  double time = 0.0;       ///< s simulated
  /// s when the ego's rear first passed the lead car's front beside it (rear axle more than a lane
  /// half width off its track); negative when it never did.
  double overtake_time = -1.0;
  int path_replans = 0;  ///< cycles whose trajectory follows a new path
  std::vector<CycleRecord> cycles;
  std::vector<std::vector<Vec2>> planned_paths;  ///< each new path (rear axle)
};

/// Runs the drive on `course` (its robot a rectangle; dynamic_obstacles[0] the lead car, the others
/// replayed too) with the Replanner's pipeline `planner` (its speed limits, d_danger and seeds are set
/// from `config`) until the ego stops within the goal tolerance, collides, or max_time passes.
/// `time_limit` < max_time shortens it (tests). @throws std::invalid_argument for a course without a
/// lead car, with a disk robot or an occupancy grid, or without a vehicle in `planner`.
DriveResult run_drive(const Scene& course, const MotionPlannerConfig& planner, const DriveConfig& config,
                      double time_limit = -1.0);

}  // namespace amrrt::drive
