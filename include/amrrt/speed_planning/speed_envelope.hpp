#pragma once
/// @file
/// The look-ahead braking envelope of a reference path and the time-optimal speed profile
/// under it.
///
/// The speed cap of a curvature step (ReferenceLine::curvature_steps) is
/// min(v_max, speed_cap, omega_max / |kappa|) (kappa = 0 leaves v_max and speed_cap). The cap
/// c(s)^2 used here is continuous and piecewise linear in s, never above the steps' caps: at each
/// joint the lower of the two caps, linear in between; a step longer than 0.1 m keeps its own cap
/// between 5 cm ramps at its ends. (Under the staircase itself the time-optimal profile would
/// alternate full acceleration and full braking at every short step.) The envelope is the
/// backward pass of the cap at the braking limit a_min from `end_speed` at the path's end L:
///   v_env(s)^2 = min( end_speed^2 + 2 |a_min| (L - s),  min over s' >= s of c(s')^2 + 2 |a_min| (s' - s) ),
/// a speed at s from which the rest of the path can still be driven within v_max, the yaw-rate
/// limit and a_min, arriving at the end no faster than end_speed. A motion that keeps
/// v <= v_env everywhere can always be continued within the limits (braking at a_min from below
/// the envelope stays below it), so a chain of horizons that each keep it never gets stuck.
///
/// On each step v_env^2 is the minimum of two lines in s and a constant-acceleration piece has
/// v^2 linear in s, so admits() is exact by checking the ends of each step it overlaps.
///
/// The time-optimal profile is the forward pass from the start speed at a_max under the
/// envelope, v(s) = min(v_env(s), forward-accelerated speed): on every step the lowest of three
/// lines in v^2 (cap, braking, acceleration), so it is a chain of exact constant-acceleration
/// pieces, the fastest motion along the path within the limits and the cap (the classical
/// forward-backward pass).
///
/// Units: metres, seconds, m/s, m/s^2. Thread safety: const member functions may be called concurrently.

#include <limits>
#include <vector>

#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"

namespace amrrt {

class SpeedEnvelope {
 public:
  /// The envelope of `path` under `limits`, arriving at the end at `end_speed` (m/s, >= 0; capped
  /// by the last cap), with every speed capped also by `speed_cap` (m/s, > 0).
  /// @throws std::invalid_argument for limits out of range (validate()), a negative or non-finite
  ///         end_speed, or a speed_cap that is not > 0.
  SpeedEnvelope(const ReferenceLine& path, const SpeedLimits& limits, double end_speed = 0.0,
                double speed_cap = std::numeric_limits<double>::infinity());

  const SpeedLimits& limits() const { return limits_; }
  /// The path's length, metres.
  double length() const { return steps_.back().s_end; }
  /// v_env(s), m/s; s clamped to [0, length()].
  double speed_at(double s) const;
  /// True when the piece keeps a_min <= a <= a_max, duration >= 0, v >= 0 and v <= v_env(s)
  /// at every point (within 1e-9), and stays on the path (s1 <= length() + 1e-9).
  bool admits(const SpeedPiece& piece) const;
  /// The fastest motion from `from` (t, s, v; from.v <= speed_at(from.s) + 1e-9): the time-optimal
  /// profile from there, as constant-acceleration pieces, cut at `t_end` or ending where it
  /// arrives at the path's end. Empty when from.v is above the envelope or from.t >= t_end.
  std::vector<SpeedPiece> fastest_motion(const SpeedState& from,
                                         double t_end = std::numeric_limits<double>::infinity()) const;

 private:
  // On [s_begin, s_end]: v_env^2 = min(cap2(s), end2 + brake (s_end - s)), brake = 2 |a_min|,
  // cap2 linear from cap2_begin to cap2_end.
  struct Step {
    double s_begin = 0.0;
    double s_end = 0.0;
    double cap2_begin = 0.0;
    double cap2_end = 0.0;
    double end2 = 0.0;
    double cap2(double s) const;
    double envelope2(double s, double brake) const;
  };
  size_t step_index(double s) const;

  SpeedLimits limits_;
  std::vector<Step> steps_;
};

/// One horizon of the time-optimal motion from `from` up to `t_end`: cruise.fastest_motion (the
/// envelope capped at the expected speed), or envelope.fastest_motion when `from` is above the
/// cruise envelope, followed by a wait at rest when it arrives at the path's end before t_end.
/// Where nothing obstructs the horizon this is the fastest motion within the limits, so a chain
/// of such horizons is the time-optimal profile itself. Empty unless `envelope` admits every
/// piece (it must be the envelope of the limits with end speed 0; cruise the same path's).
std::vector<SpeedPiece> horizon_fastest_motion(const SpeedEnvelope& cruise, const SpeedEnvelope& envelope,
                                               const SpeedState& from, double t_end);

/// The time-optimal profile along `path` from s = 0, t = 0 at `v_start` to the end at
/// `v_end` (capped as SpeedEnvelope's end_speed) under `limits` and `speed_cap` (the issue's
/// bound uses the expected speed): status Ok, samples every 0.1 s, cost NaN (not a planned
/// profile). Its t_end() is the shortest duration of the path.
/// @throws std::invalid_argument as SpeedEnvelope, or when v_start is above v_env(0).
SpeedProfile time_optimal_profile(const ReferenceLine& path, const SpeedLimits& limits, double v_start,
                                  double v_end = 0.0,
                                  double speed_cap = std::numeric_limits<double>::infinity());

}  // namespace amrrt
