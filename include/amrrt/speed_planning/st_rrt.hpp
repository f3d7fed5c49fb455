#pragma once
/// @file
/// The s-t RRT of the paper's section 3.3 (Eq. 17-18): a tree of speed states (t, s, v)
/// grown forward in time from the start state within the planning horizon, in the free
/// part of the s-t plane, with constant-acceleration edges.
///
/// - Sampling never enters the kinematically unreachable region: t is drawn in (t0, t_end]
///   and s between the full-braking and full-acceleration envelopes from the start state
///   (a tighter set than Eq. 17's cone s - s0 <= v_max (t - t0), which it lies inside), and
///   below the last point from which the robot can still stop before the end of the path.
/// - Each edge is connect_speed_states(): the constant acceleration that lands exactly on the
///   sample (or braking to rest there and waiting), kept only when a_min <= a <= a_max and
///   0 <= v <= v_env(s) hold along the whole edge (v_env: the braking envelope of the whole
///   path, speed_envelope.hpp, which keeps v_max and v |kappa| <= omega_max and leaves a way
///   to rest at the path's end within them, however far beyond the horizon the next curve is),
///   and the edge is free in the StObstacleSpace (exact per slice window). When no neighbour
///   lands on a sample, the nearest one steers toward it with its acceleration clamped to the
///   limits (kinodynamic RRT extension).
/// - RRT* where it pays: the new node takes the cheapest of its `neighbours` nearest feasible
///   parents; neighbours later in time that have no children are rewired through it when that
///   is cheaper (nodes with children keep their parent, because rewiring would change their
///   speed and so invalidate their subtrees).
/// - Goal connection: from the root and from every new node closing manoeuvres are tried:
///   change speed at the full limit to a target and hold it to the horizon, for the targets
///   expected speed and v_max (both capped by the yaw-rate limit on the stretch ahead), the
///   current speed, and rest (brake at a_min and wait); and the time-optimal motion from the
///   node (SpeedEnvelope::fastest_motion), once under the envelope capped at the expected speed
///   and once under the envelope itself, waiting at the path's end if it arrives there. On a
///   road without moving obstacles the first of these makes the chained profile nearly
///   time-optimal (docs/speed-planning.md gives the figures).
/// - Refinement: once a goal is reached, a share `refine_bias` of the samples is drawn near
///   the best profile so far (s ~ N(s_best(t), refine_spread)), where rewiring pays most.
/// - Goal nodes must also be able to brake to rest before the obstacle region of the last
///   slice (can_stop_safely()).
/// - Goal: a node at the horizon t_end. Cost: the summed piece_cost() (speed deviation,
///   acceleration, jerk, obstacle proximity). Among the 16 cheapest goal nodes, the profile is
///   the one whose cost plus that of its continuation (the time-optimal motion under the envelope
///   capped at the expected speed, for one more horizon) is lowest: the horizon's cost alone
///   prefers profiles that leave the braking for the path's end to the next horizon.
/// - No goal node: status NoSafeProfile with braking_profile(), never presented as safe. From
///   a start below the envelope the time-optimal motion is always within the limits, so
///   without obstacles in the s-t space there is always a goal node.
///
/// Deterministic: the same inputs and seed give the same result (std::mt19937_64, an iteration
/// count and a convergence rule that depend on the samples only, no clocks), unless a StopCondition ends the
/// sampling early (StRrtResult::stopped: the best goal node so far, else the braking profile). Units: metres,
/// seconds.

#include <cstdint>
#include <vector>

#include "amrrt/scene/stop_condition.hpp"
#include "amrrt/speed_planning/speed_envelope.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"

namespace amrrt {

struct StRrtConfig {
  SpeedLimits limits;
  SpeedCostWeights cost;
  int iterations = 250;  ///< most samples drawn, >= 0
  /// Convergence rule: once a goal node exists, sampling ends after `stall_iterations` samples in
  /// a row that did not lower the best goal's cost below (1 - stall_tolerance) x its cost at the
  /// last such improvement. So at least min(stall_iterations, iterations) samples are drawn.
  /// In [0, 1e4]; 0 turns the rule off (always `iterations` samples).
  int stall_iterations = 100;
  double stall_tolerance = 0.001;  ///< relative, in [0, 1)
  double goal_bias = 0.15;         ///< probability of sampling on the horizon, in [0, 1]
  double max_edge_duration = 1.5;  ///< s, > 0: longest edge of a sampled connection
  /// Probability of sampling near the best profile found so far (refinement), in [0, 1].
  double refine_bias = 0.3;
  double refine_spread = 1.0;  ///< m: standard deviation of s around the best profile, > 0
  int neighbours = 10;         ///< candidates for choose-parent and rewiring, >= 1
  double metric_speed = 4.0;   ///< m/s: the s-t metric is hypot(ds, metric_speed * dt), > 0
  std::uint64_t seed = 1;
};

/// The search tree, for pictures and statistics.
struct StRrtTree {
  struct Node {
    SpeedState state;
    int parent = -1;    ///< -1 for the root
    double cost = 0.0;  ///< cost from the root
    SpeedEdge edge;     ///< from the parent (empty for the root)
    int children = 0;
  };
  std::vector<Node> nodes;
};

struct StRrtResult {
  SpeedProfile profile;
  StRrtTree tree;
  int goal_nodes = 0;    ///< nodes that reached the horizon
  bool stopped = false;  ///< the StopCondition ended the sampling before config.iterations samples
  int samples = 0;       ///< samples drawn (< config.iterations when the convergence rule ended it)
};

/// Plans a speed profile along space.path() from `start` to the horizon space.t_end().
/// Preconditions: start.t == space.config().t_begin (within 1e-9), start.s in
/// [s_begin, s_end], 0 <= start.v <= v_max.
/// @throws std::invalid_argument for a violated precondition or a config value out of range.
StRrtResult plan_speed_st_rrt(const StObstacleSpace& space, const SpeedState& start,
                              const StRrtConfig& config, const StopCondition& stop = {});

/// The same with the envelopes it would build, given (a caller chaining horizons builds them once):
/// `envelope` = SpeedEnvelope(space.path(), config.limits), `cruise` = the same capped at
/// max(config.cost.expected_speed, 1e-3). Precondition: they are those of space.path(); same throws.
StRrtResult plan_speed_st_rrt(const StObstacleSpace& space, const SpeedState& start,
                              const StRrtConfig& config, const SpeedEnvelope& envelope,
                              const SpeedEnvelope& cruise, const StopCondition& stop = {});

}  // namespace amrrt
