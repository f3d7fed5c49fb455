#pragma once
/// @file
/// The closed-loop drive of amrrt_drive (the paper's on-site test, Fig. 6-7), as functions that
/// tests can call: the ego car simulated with the 5-DOF dynamic bicycle (vehicle_model.hpp),
/// steered by pure pursuit along its current path, its speed following the planned v(t); a lead
/// car replayed from the scene's first dynamic obstacle and seen only through its observed
/// state, predicted at constant velocity; speed replanning every cycle (MotionPlanner::plan_speed
/// along the next `speed_window` metres of the path) and path replanning (MotionPlanner::plan,
/// AM-RRT* + B-spline) when the lane is blocked by the slower car or the ego is off track.
///
/// The route is the lead car's lane: the polyline of its waypoints from the projection of the
/// ego's start to the projection of the goal. An overtaking path runs from the ego through the
/// adjacent lane to the route `overtake_ahead` metres ahead of the lead car, and then follows the
/// route; it is planned in a window of the map around that stretch, with the lead car's
/// predicted positions over the manoeuvre as a static obstacle and the ego as a disk of
/// `planning_radius`, and accepted only when the car's rectangle along it is clear of the static
/// obstacles.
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
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt::drive {

struct DriveConfig {
  double target_speed = 7.0 / 3.6;  ///< m/s, the expected speed of the speed planner
  double speed_limit = 8.0 / 3.6;   ///< m/s, v_max
  double max_acceleration = 1.0;    ///< m/s^2
  double max_deceleration = 1.5;    ///< m/s^2 (> 0)
  /// d_danger, m: the gap to the lead car must stay above it. Cars in adjacent lanes (3.5 m lanes,
  /// 1.8 m wide cars) pass at a 1.7 m gap, so d_danger plus the margin must stay below that.
  double danger_distance = 0.8;
  double planning_margin = 0.4;          ///< m added to d_danger when planning (tracking error)
  double cycle = 0.1;                    ///< s between replanning cycles (10 Hz)
  double sim_step = 0.005;               ///< s, RK4 step
  double dynamic_min_speed = 1.0;        ///< m/s: the dynamic model below it would be stiff
  double lookahead_min = 3.0;            ///< m, pure pursuit
  double lookahead_time = 1.5;           ///< s: lookahead = max(lookahead_min, lookahead_time * v)
  double speed_gain = 2.0;               ///< 1/s, speed controller feedback on v_ref - v
  double speed_window = 25.0;            ///< m of path ahead given to the speed planner
  double off_track = 1.0;                ///< m of lateral error that triggers path replanning
  double blocked_ratio = 0.85;           ///< planned speed below this share of the target: blocked
  double overtake_attempt_period = 1.0;  ///< s between overtaking path plans while blocked
  double overtake_ahead = 50.0;          ///< m ahead of the lead car where the overtaking path rejoins
  double planning_radius = 1.1;          ///< m, disk of the ego in overtaking path planning
  double max_time = 150.0;               ///< s of simulated time before giving up
  std::uint32_t seed = 1;                ///< AM-RRT* seed of the path plans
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

/// Pure pursuit from the rear axle (CG - L_r along the heading) to the point of `path`
/// `lookahead` metres beyond the rear axle's projection; clamped to +-car.max_steering.
double pure_pursuit_steering(const DynamicBicycleParams& car, const Pose2& cg_pose, const ReferenceLine& path,
                             double lookahead);

/// The constant-velocity prediction from an observed pose and world-frame velocity at time `t`.
DynamicObstacle predict_constant_velocity(const std::string& name, const Footprint& footprint,
                                          const Pose2& observed, const Vec2& velocity, double t);

/// Gap between two footprints placed at poses, metres (0 when they overlap).
double footprint_gap(const Footprint& a, const Pose2& pa, const Footprint& b, const Pose2& pb);

/// One replanning cycle's record.
struct CycleRecord {
  double t = 0.0;
  Pose2 ego;
  double v = 0.0;         ///< m/s
  double steering = 0.0;  ///< rad
  Pose2 lead;
  double gap = 0.0;  ///< m, footprint gap to the lead car
  Phase phase = Phase::Cruise;
  double planned_v = 0.0;  ///< m/s, v_ref of the new plan one cycle ahead
  bool path_replanned = false;
  StageTime planning;  ///< this cycle's planning time (speed, and path when replanned)
};

struct DriveResult {
  bool reached_goal = false;
  bool collision = false;  ///< the ego's rectangle touched a static obstacle or the walls
  double min_gap = 0.0;    ///< m, smallest gap to the lead car (checked every 10 ms)
  double max_speed = 0.0;  ///< m/s
  double time = 0.0;       ///< s simulated
  int path_replans = 0;    ///< accepted path plans (overtaking or rejoining)
  int overtake_attempts = 0;
  std::vector<CycleRecord> cycles;
  std::vector<Vec2> route;                       ///< the lane route
  std::vector<std::vector<Vec2>> planned_paths;  ///< each accepted replanned path
};

/// Runs the drive on `course` (its robot must be a rectangle; dynamic_obstacles[0] is the lead
/// car) until the ego stops within the goal tolerance, collides, or max_time passes.
/// `time_limit` < max_time shortens it (tests). @throws std::invalid_argument for a course without
/// a lead car or with a disk robot.
DriveResult run_drive(const Scene& course, const DriveConfig& config, double time_limit = -1.0);

}  // namespace amrrt::drive
