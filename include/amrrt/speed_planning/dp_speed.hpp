#pragma once
/// @file
/// The baseline: an Apollo-style dynamic-programming speed search over an s-t grid
/// (Apollo's "DP speed optimizer", here with the same limits, edges and cost as the s-t RRT).
///
/// The grid has columns t_i = t0 + i * time_step up to the horizon (the last column at
/// space.t_end()) and rows s_j = s0 + j * s_step up to the obstacle space's s_end and the
/// end of the path. As in Apollo, a grid point stores only the best cost to reach it and the
/// speed and acceleration it was reached with (the state is (t, s); the speed comes from the
/// best predecessor, so the search is greedy in speed rather than exact). Column i+1 is
/// reached from each finite point of column i through connect_speed_states() (constant
/// acceleration landing on the grid point, or braking to rest there) to every row the limits
/// and the path's braking envelope (speed_envelope.hpp) allow; edges must be free in the StObstacleSpace. The
/// cheapest point of the last column, by the summed piece_cost(), gives the profile; none reachable gives
/// NoSafeProfile with braking_profile().
///
/// Deterministic, no randomness. Units: metres, seconds.

#include "amrrt/speed_planning/speed_profile.hpp"

namespace amrrt {

struct DpSpeedConfig {
  SpeedLimits limits;
  SpeedCostWeights cost;
  double time_step = 0.5;  ///< s between grid columns, > 0
  double s_step = 0.05;    ///< m between grid rows, > 0
};

struct DpSpeedResult {
  SpeedProfile profile;
  long long edges_evaluated = 0;  ///< connections tried (a cost figure)
};

/// Plans along space.path() from `start` to space.t_end(). Preconditions as plan_speed_st_rrt.
/// @throws std::invalid_argument for a violated precondition or a config value out of range.
DpSpeedResult plan_speed_dp(const StObstacleSpace& space, const SpeedState& start,
                            const DpSpeedConfig& config);

}  // namespace amrrt
