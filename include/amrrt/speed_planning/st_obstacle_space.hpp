#pragma once
/// @file
/// The obstacle space of speed planning in the s-t plane (the paper's Eq. 15-16): the set of
/// (s, t) where the robot's footprint placed at rho(s) on the reference path comes within
/// `danger_distance` of an obstacle's footprint at time t. Dynamic obstacles move along their
/// predicted trajectories; static obstacles hold for all t. Distances are those of the 2-D
/// geometry core, exact up to round-off (shapes split into convex parts; docs/architecture.md,
/// "Exactness"), the same the collision world uses: disks, boxes and convex parts of
/// polygons, each distance closed-form.
///
/// Precomputation. Time is cut into slices t_k = t_begin + k * time_step (k = 0..K, the last
/// at or after t_begin + horizon) and s into samples s_j = s_begin + j * s_step. For each
/// slice and obstacle the occupied samples are found (a distance query per sample, most of
/// them skipped: bounding and inscribed circles decide far and deep samples, and a Lipschitz
/// bound on distance along s lets one query decide its neighbours) and merged into occupied
/// s-intervals [s_j - s_step/2, s_j + s_step/2]. A slice stands for the times within half a
/// time step of t_k, a sample for the arcs within half an s-step of s_j. To stay
/// conservative between them, sample j of slice k is occupied when
///   distance(robot at s_j, obstacle at t_k) < danger_distance + D_k + R_j + 1 nm,
/// where D_k is the largest displacement of any point of the obstacle over [t_k - dt/2,
/// t_k + dt/2] and R_j = s_step/2 * (1 + r_robot * max|kappa| near s_j) bounds the
/// displacement of any point of the robot's footprint over half an s-step (r_robot: its
/// bounding radius; the nanometre covers round-off). Hence a point (s, t) reported free
/// truly keeps danger_distance; a point reported occupied may be free by up to D_k + R_j (about 0.2 m for a 5
/// m/s obstacle with the defaults).
///
/// Units: metres and seconds. Thread safety: all const member functions may be called
/// concurrently.

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "amrrt/scene/scene.hpp"
#include "amrrt/speed_planning/reference_line.hpp"

namespace amrrt {

/// Extent and resolution of an StObstacleSpace.
struct StSpaceConfig {
  double t_begin = 0.0;     ///< seconds, first slice time (the planning start)
  double horizon = 5.0;     ///< seconds covered after t_begin, > 0
  double time_step = 0.05;  ///< seconds between slices, > 0
  double s_begin = 0.0;     ///< metres, first s sample (the robot's start on the path)
  double s_end = 20.0;      ///< metres, last s considered, > s_begin (clamped to the path's length)
  double s_step = 0.05;     ///< metres between s samples, > 0
  /// The danger distance d_danger of Eq. 16, metres, >= 0. The paper gives no value; 0.5 m
  /// leaves room for tracking error of a robot driving at 2-4 m/s.
  double danger_distance = 0.5;
  /// Where the robot can be. Set, slice k is swept only over the s a motion from (s_begin, t_begin)
  /// at speed v_begin within [a_min, a_max] and [0, v_max] reaches within half a slice of t_k
  /// (between full braking and full acceleration), widened by `margin` metres on each side and, at
  /// the last slice, by the stopping distance v_max^2 / (2 |a_min|) ahead; the rest of the slice is
  /// unknown (is_free false, no intervals, s_gap blind to it). Every motion within those limits
  /// from that start, and the stop after it at the last slice, lie in the known part, so what such
  /// motions read is the same as without `reach`; only less is swept.
  struct Reach {
    double v_begin = 0.0;  ///< m/s, >= 0
    double v_max = 1.0;    ///< m/s, > 0
    double a_min = -1.0;   ///< m/s^2, < 0
    double a_max = 1.0;    ///< m/s^2, > 0
    double margin = 0.0;   ///< m, >= 0
  };
  std::optional<Reach> reach;  ///< none: every slice is swept over [s_begin, s_end]
};

/// Caps on the precomputation's size (memory about 160 bytes per s sample and 50 per slice; work
/// about one distance query per slice, obstacle and sample in the worst case).
inline constexpr double kMaxStSlices = 1e5;   ///< horizon / time_step + 1
inline constexpr double kMaxStSamples = 1e5;  ///< (s_end - s_begin) / s_step + 1, s_end clamped to the path
inline constexpr double kMaxStCells = 1e7;    ///< slices x samples

class StObstacleSpace {
 public:
  /// An occupied s-interval of one obstacle in one slice (closed).
  struct Interval {
    double s_lo = 0.0;
    double s_hi = 0.0;
    int obstacle = 0;  ///< dynamic obstacle i is i; static obstacle j is dynamic.size() + j
  };

  /// Precomputes the occupied intervals of every slice.
  /// @throws std::invalid_argument for a config value out of range, slice or sample counts above
  ///         the caps kMaxStSlices, kMaxStSamples, kMaxStCells (the message says which field to
  ///         change), a footprint or obstacle with non-positive size, or a value outside the ranges
  ///         of amrrt/scene/input_limits.hpp (the message names the field).
  StObstacleSpace(const ReferenceLine& path, const Footprint& robot,
                  const std::vector<StaticObstacle>& obstacles,
                  const std::vector<DynamicObstacle>& dynamic_obstacles, const StSpaceConfig& config);
  /// The same on a shared path (a caller chaining horizons along one path shares it instead of
  /// copying it per space). @throws as above, and std::invalid_argument for a null path.
  StObstacleSpace(std::shared_ptr<const ReferenceLine> path, const Footprint& robot,
                  const std::vector<StaticObstacle>& obstacles,
                  const std::vector<DynamicObstacle>& dynamic_obstacles, const StSpaceConfig& config);
  ~StObstacleSpace();
  StObstacleSpace(StObstacleSpace&&) noexcept;
  StObstacleSpace& operator=(StObstacleSpace&&) noexcept;

  const StSpaceConfig& config() const;
  const ReferenceLine& path() const;
  /// Last slice time, >= t_begin + horizon.
  double t_end() const;
  /// Last s considered (config s_end clamped to the path length).
  double s_end() const;

  /// True when the robot at rho(s) keeps danger_distance from every obstacle at time t.
  /// Outside [s_begin, s_end] x [t_begin - dt/2, t_end + dt/2] nothing is known: false.
  bool is_free(double s, double t) const;
  /// True when every point of the straight s-t segment (s0, t0) -> (s1, t1) is free.
  bool is_segment_free(double s0, double t0, double s1, double t1) const;
  /// True when the motion s(t) = s0 + v0 (t - t0) + a (t - t0)^2 / 2, t in [t0, t0 + duration],
  /// is free at every instant (each slice's window is checked against the whole s-range the
  /// motion covers in it, so nothing is sampled). Precondition: speed >= 0 over the motion.
  bool is_constant_acceleration_free(double t0, double s0, double v0, double a, double duration) const;
  /// Exact distance (metres) from the robot at rho(s) to the nearest obstacle at time t,
  /// 0 when they overlap, +infinity without obstacles. No precomputed data: any s, t.
  double distance(double s, double t) const;
  /// Distance along s (metres) from s to the nearest occupied interval of t's slice; 0 inside
  /// one, +infinity when the slice is empty or t is outside the slices.
  double s_gap(double s, double t) const;

  /// Number of slices (K + 1) and the time of slice k.
  int slice_count() const;
  double slice_time(int k) const;
  /// Occupied intervals of slice k, per obstacle (for pictures), sorted by s_lo.
  /// @throws std::out_of_range unless 0 <= k < slice_count().
  const std::vector<Interval>& obstacle_intervals(int k) const;
  /// True when some slice has an occupied interval (an obstacle comes within danger_distance).
  bool has_obstacle_region() const;
  /// Number of distance queries the precomputation made (a cost figure).
  std::size_t precompute_queries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amrrt
