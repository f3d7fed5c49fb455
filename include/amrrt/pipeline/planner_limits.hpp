#pragma once
/// @file
/// Documented maxima of MotionPlannerConfig (docs/scene-format.md, "planner"): beyond them a
/// stage would allocate without bound or run far past any budget. MotionPlannerConfig::validate()
/// and the `planner:` parser reject values outside them, naming the field.

namespace amrrt {

inline constexpr unsigned kMaxPathIterations = 100000000;  ///< path.iterations
inline constexpr double kMaxPathTimeLimit = 86400.0;       ///< path.time_limit, seconds (one day)
inline constexpr double kMaxSpeedHorizon = 1e4;            ///< speed.horizon, seconds
/// Smallest speed.s_step (m), speed.sample_step (s) and speed.path_spacing (m).
inline constexpr double kMinSpeedStep = 1e-3;
/// Most samples of the output trajectory: segments x horizon / sample_step (segments 0 counts as
/// kMaxSpeedSegments).
inline constexpr double kMaxTrajectorySamples = 1e6;
/// Most s-t RRT samples per horizon (speed.iterations); the cost grows faster than linearly
/// (docs/reliability.md).
inline constexpr int kMaxSpeedIterations = 10000;
/// Largest speed (v_max, expected_speed, m/s), acceleration (|a_min|, a_max, m/s^2) and yaw rate
/// (omega_max, rad/s) of the speed planner.
inline constexpr double kMaxSpeedLimit = 1e3;

}  // namespace amrrt
