#pragma once
/// @file
/// What the speed planners share: the vehicle's limits, the cost of a speed profile, and
/// the profile itself as a chain of constant-acceleration pieces with its samples.
///
/// A profile is s(t) along the reference path, t in [t_begin, t_begin + horizon]; its pieces
/// are constant-acceleration motions, so s, v are exact everywhere (no sampling), and a is
/// piecewise constant (jerk is impulsive at the joints; the reported max jerk is the change
/// of a between consecutive 0.1 s samples divided by 0.1 s).
///
/// Units: metres, seconds, m/s, m/s^2, rad/s.

#include <optional>
#include <string>
#include <vector>

#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"

namespace amrrt {

/// Kinematic limits along the path (the constraints of section 3.3), defaults from the paper
/// except omega_max, which the paper leaves open.
struct SpeedLimits {
  double v_max = 4.0;      ///< m/s, > 0; speeds lie in [0, v_max] (no reversing)
  double a_min = -1.0;     ///< m/s^2, < 0 (strongest braking)
  double a_max = 1.0;      ///< m/s^2, > 0
  double omega_max = 1.0;  ///< rad/s, > 0: yaw rate v * |kappa(s)| must stay below it
};

/// Weights of the profile cost (documented in full at piece_cost()).
struct SpeedCostWeights {
  double expected_speed = 2.5;  ///< m/s, the speed the robot should drive at (paper: 2.5)
  double speed = 1.0;           ///< per (m/s)^2 s of deviation from expected_speed
  double acceleration = 0.2;    ///< per (m/s^2)^2 s
  double jerk = 0.2;            ///< per (m/s^2)^2 of acceleration change at a joint
  double proximity = 4.0;       ///< per s spent with the nearest obstacle region at the comfort gap
  double comfort_gap = 4.0;     ///< metres along s: closer than this to an obstacle region costs
};

/// A constant-acceleration motion along the path.
struct SpeedPiece {
  double t0 = 0.0;        ///< start time, s
  double s0 = 0.0;        ///< start arc length, m
  double v0 = 0.0;        ///< start speed, m/s
  double a = 0.0;         ///< acceleration, m/s^2
  double duration = 0.0;  ///< s, >= 0

  double t1() const { return t0 + duration; }
  double s_at(double t) const {
    const double u = t - t0;
    return s0 + v0 * u + 0.5 * a * u * u;
  }
  double v_at(double t) const { return v0 + a * (t - t0); }
  double s1() const { return s_at(t1()); }
  double v1() const { return v_at(t1()); }
};

/// The robot's longitudinal state at the start of planning.
struct SpeedState {
  double t = 0.0;  ///< s
  double s = 0.0;  ///< m along the path
  double v = 0.0;  ///< m/s, in [0, v_max]
  double a = 0.0;  ///< m/s^2, the acceleration just applied (for the jerk cost)
};

enum class SpeedStatus {
  Ok,             ///< the profile keeps danger_distance over the whole horizon, within limits
  NoSafeProfile,  ///< nothing safe was found; the profile is the best braking profile, NOT safe
};
std::string to_string(SpeedStatus status);

/// One output sample.
struct SpeedSample {
  double t = 0.0, s = 0.0, v = 0.0, a = 0.0;
  Pose2 pose;  ///< rho(s): x(t), y(t), heading(t)
};

/// A planned speed profile.
struct SpeedProfile {
  SpeedStatus status = SpeedStatus::NoSafeProfile;
  std::vector<SpeedPiece> pieces;    ///< contiguous, from the start state to the horizon
  std::vector<SpeedSample> samples;  ///< every 0.1 s from the start to the horizon
  double cost = 0.0;                 ///< total cost (piece_cost summed), Ok profiles only
  /// NoSafeProfile: first time (s) at which the profile enters the obstacle space; NaN if never.
  double first_conflict_time = 0.0;

  /// @pre pieces is not empty (for these two and the queries below).
  double t_begin() const { return pieces.front().t0; }
  double t_end() const { return pieces.back().t1(); }
  /// The piece active at time t (the last one for t beyond the end, the first before the start).
  /// @throws std::logic_error for an empty profile (so do s_at, v_at and a_at).
  const SpeedPiece& piece_at(double t) const;
  double s_at(double t) const { return piece_at(t).s_at(t); }
  double v_at(double t) const { return piece_at(t).v_at(t); }
  double a_at(double t) const { return piece_at(t).a; }
};

/// A tree or DP edge: one constant-acceleration piece, or a braking piece that ends at rest
/// followed by a rest piece.
struct SpeedEdge {
  std::vector<SpeedPiece> pieces;
  double end_v() const { return pieces.back().v1(); }
  double end_a() const { return pieces.back().a; }
};

class SpeedEnvelope;  // speed_envelope.hpp

/// The edge from `from` to the point (t_to, s_to), t_to > from.t, s_to >= from.s: the
/// constant acceleration that lands there, or, if that would reverse, braking to rest exactly
/// at s_to and waiting there. nullopt unless `envelope` admits every piece (the acceleration
/// limits, v >= 0 and v <= v_env(s), which keeps v_max and the yaw-rate limit and leaves a way
/// to the path's end within them).
std::optional<SpeedEdge> connect_speed_states(const SpeedState& from, double t_to, double s_to,
                                              const SpeedEnvelope& envelope);

/// True when every piece of the edge is free in the obstacle space.
bool edge_is_free(const SpeedEdge& edge, const StObstacleSpace& space);

/// Terminal safety of a profile's end state: braking at a_min from `end` (s, v) comes to rest
/// without entering the obstacle region of the last slice (obstacles are taken as frozen
/// beyond the horizon; the check reaches as far as the space's s_end). Without it, a profile
/// could end the horizon too fast to stop before a static obstacle just beyond it.
bool can_stop_safely(const SpeedState& end, const SpeedLimits& limits, const StObstacleSpace& space);

/// Cost of one piece that follows acceleration `previous_a`:
///   speed * integral (v - expected_speed)^2 dt       (0 while at rest at the end of the path)
/// + acceleration * a^2 * duration + jerk * (a - previous_a)^2
/// + proximity * integral max(0, 1 - gap / comfort_gap)^2 dt,
/// gap = StObstacleSpace::s_gap (the along-path gap to the nearest obstacle region), the last
/// integral by the midpoint rule on sub-steps of at most 0.25 s.
double piece_cost(const SpeedPiece& piece, double previous_a, const SpeedCostWeights& weights,
                  const StObstacleSpace& space);

/// piece_cost where no obstacle region is near (the proximity term 0); resting counts as at the
/// end of the path from `path_length` (metres) on.
double unobstructed_piece_cost(const SpeedPiece& piece, double previous_a, const SpeedCostWeights& weights,
                               double path_length);

/// Builds the samples (every `step` seconds from the first piece's start to the last's end,
/// the end always included) with poses from the path.
std::vector<SpeedSample> sample_pieces(const std::vector<SpeedPiece>& pieces, const ReferenceLine& path,
                                       double step = 0.1);

/// The fallback when no safe profile exists: among constant decelerations a_min, 3/4, 1/2
/// and 1/4 of a_min (each to rest, then waiting until `t_end`) that keep below the braking
/// envelope of space.path() (SpeedEnvelope, end speed 0), the one that enters the obstacle
/// space latest (strongest braking on ties). Braking at a_min from below the envelope stays
/// below it, so from such a start the profile keeps every limit; from above it, braking at
/// a_min is all that is left. A robot at rest stays at rest (it never moves into an obstacle); a
/// moving one that every candidate takes into the obstacle space (one parked on it) stops in the
/// shortest distance within the limits, v^2 / (2 |a_min|). Status NoSafeProfile, never Ok.
SpeedProfile braking_profile(const SpeedState& start, double t_end, const SpeedLimits& limits,
                             const StObstacleSpace& space);

/// First time at which the pieces enter the obstacle space (slice resolution), NaN if never.
double first_conflict_time(const std::vector<SpeedPiece>& pieces, const StObstacleSpace& space);

/// Checks a planner's start state against the space: start.t == t_begin (within 1e-9),
/// start.s in [s_begin, s_end], 0 <= start.v <= v_max. @throws std::invalid_argument naming
/// `planner` and the violated condition.
void validate_speed_start(const StObstacleSpace& space, const SpeedState& start, const SpeedLimits& limits,
                          const std::string& planner);

/// @throws std::invalid_argument when a limit or weight is out of range (names the field).
void validate(const SpeedLimits& limits, const SpeedCostWeights& weights);

}  // namespace amrrt
