#pragma once
/// @file
/// Path optimization with a uniform cubic B-spline (paper section 3.2, Eq. 11-13), solved with
/// NLopt, with a collision-free guarantee.
///
/// The planner's polyline becomes clamped control points (bspline.hpp: its nodes, densified,
/// with mirrored end points so that the curve starts at the start and ends at the goal). The
/// free control points then minimize the paper's energy in a scale-free form,
///
///     E = L / l^2 + lambda * P (+ w_kappa * K),                                    (Eq. 11)
///     L = integral_0^1 |dC/ds|^2 ds,                                               (Eq. 12)
///     P = integral_0^1 phi(d(C(s))) ds,                                            (Eq. 13)
///     K = integral_0^1 max(0, |kappa(s)| / kappa_max - 1)^2 ds   (optional, beyond the paper),
///
/// where s = u / (number of segments) in [0, 1] is the normalised curve parameter and l is the
/// length of the input path (the reference length). L is the squared length for a uniformly
/// parametrised curve, so L / l^2 is about (curve length / input length)^2; P is the mean
/// potential along the curve. All three terms are dimensionless and independent of the number
/// of control points, so E, and the optimal shape, do not change when the scene, the path and
/// every length option are scaled by one factor. Locally, a detour of delta metres costs about
/// 2 delta / l, and a metre of curve at potential phi costs lambda phi / l: the trade-off lambda
/// sets is the same on a short path and on a long one (with the unnormalised L of the paper it
/// weakens as 1 / length^2). All integrals use Gauss-Legendre quadrature on every segment (not
/// just the control points, which would let segments cut corners). d is the robot's clearance
/// estimated from an obstacle distance field (ObstacleDistanceField) minus the robot's bounding
/// radius, and the repulsive potential is the dimensionless
///
///     phi(d) = (d0 / d - 1)^2   for d_c <= d < d0,   0 for d >= d0,
///
/// continued below d_c = d0 / 10 by its second-order Taylor polynomial at d_c, so that it stays
/// finite, convex and C^2 inside obstacles (where the initial curve may start). Gradients are
/// analytic. After optimizing, the curve is verified exactly (BSplineOptimizer::verify); if
/// that fails the optimization is repeated with a larger lambda and denser control points, and
/// as a last resort the input path is returned. A colliding curve is never returned.
///
/// Units: metres, radians, 1/metres. World frame. NLopt stays in the .cpp.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/path_optimization/bspline.hpp"
#include "amrrt/scene/collision_world.hpp"

namespace amrrt {

/// A Euclidean distance field of a collision world: CollisionWorld::point_clearance sampled on a
/// square grid over the bounds (plus two cells of padding) and interpolated by bicubic
/// Catmull-Rom splines, so that the value is continuous with a continuous gradient. Exact at
/// the grid nodes; between them the error is of the order of the resolution squared times
/// the curvature of the distance function (larger at concave corners and on the medial axis).
/// Outside the grid the value decreases with the distance from the grid.
class ObstacleDistanceField {
 public:
  /// Samples the world at `resolution_m` spacing (> 0).
  /// @throws std::invalid_argument for a non-positive resolution or one giving over 4e7 nodes.
  ObstacleDistanceField(const CollisionWorld& world, double resolution_m);

  /// Interpolated signed point clearance at p, metres; writes its gradient when asked.
  double distance(const Vec2& p, Vec2* gradient = nullptr) const;

  double resolution() const { return resolution_; }

 private:
  double node(int ix, int iy) const { return values_[static_cast<size_t>(iy) * nx_ + ix]; }

  Vec2 origin_;  // world position of node (0, 0)
  double resolution_;
  int nx_ = 0, ny_ = 0;
  std::vector<double> values_;  // row-major, y rows
};

/// The NLopt gradient algorithms the optimizer can use (all unconstrained, the energy has no
/// constraints). The default was chosen by measurement, see docs/path-optimization.md.
enum class BSplineSolver { Lbfgs, TruncatedNewton, Mma, Slsqp };

/// Name of a solver, e.g. "LD_LBFGS".
std::string to_string(BSplineSolver solver);

/// Settings of BSplineOptimizer. Lengths in metres.
struct BSplineOptimizerOptions {
  /// Weight of the potential term P (Eq. 11), dimensionless, >= 0. A metre of curve at
  /// clearance d0 / 2 (phi = 1) costs as much as lambda / 2 metres of extra length. The default
  /// is the largest of {0.1, 0.25, 0.5, 1, 2} whose curves are at most 1.05 x the length of OMPL's
  /// PathSimplifier output on all five benchmark scenes (docs/path-optimization.md).
  double lambda = 0.25;
  double influence_distance = 0.3;          ///< d0: clearance beyond which obstacles do not repel, > 0
  double control_point_spacing = 0.5;       ///< ControlPointOptions::max_spacing of the first attempt, > 0
  bool equal_control_spacing = true;        ///< ControlPointOptions::equal_spacing
  double heading_lead = 0.25;               ///< ControlPointOptions::heading_lead, > 0
  int quadrature_points = 4;                ///< Gauss-Legendre nodes per segment, 2..8
  double distance_field_resolution = 0.05;  ///< grid spacing of the ObstacleDistanceField, > 0
  /// kappa_max, 1/m, > 0: curvature above it is penalised (term K); none disables the term.
  std::optional<double> max_curvature;
  /// w_kappa, dimensionless, >= 0: the whole curve at 2 kappa_max costs w_kappa, about as much as
  /// w_kappa / 2 times the input length of extra length.
  double curvature_weight = 1.0;
  BSplineSolver solver = BSplineSolver::Lbfgs;
  int max_evaluations = 300;         ///< NLopt maxeval per attempt, >= 1
  double relative_tolerance = 1e-5;  ///< NLopt ftol_rel on E
  /// Largest chord-versus-curve deviation allowed in verify, metres (> 0); it is also the
  /// clearance the verified curve keeps at least.
  double verification_tolerance = 0.002;
  int max_attempts = 3;         ///< optimizations tried before returning the input, >= 1
  double lambda_growth = 4.0;   ///< lambda factor per retry, >= 1
  double spacing_shrink = 0.5;  ///< control spacing factor per retry, in (0, 1]
};

/// Which result BSplineOptimizer::optimize returned.
enum class SmoothingOutcome {
  Optimized,            ///< the first optimization verified collision-free
  OptimizedAfterRetry,  ///< a later attempt (larger lambda, more control points) verified
  ReturnedInput,        ///< no attempt verified: the input path is returned unchanged
};

/// Name of an outcome, e.g. "optimized".
std::string to_string(SmoothingOutcome outcome);

/// The value of E and its parts at some control points.
struct BSplineEnergy {
  double total = 0.0;      ///< E = L / l^2 + lambda P + w_kappa K, dimensionless
  double length = 0.0;     ///< L, m^2 (not divided by l^2)
  double potential = 0.0;  ///< P, dimensionless mean of phi
  double curvature = 0.0;  ///< K, dimensionless (0 when disabled)
};

/// What optimize returns.
struct BSplineOptimizationResult {
  SmoothingOutcome outcome = SmoothingOutcome::ReturnedInput;
  /// The verified curve; empty when the input was returned.
  std::optional<BSpline2d> spline;
  /// A collision-free polyline: the verified chord end points on the curve (each chord was
  /// checked exactly with CollisionWorld::is_motion_valid), or the input path.
  std::vector<Vec2> path;
  int attempts = 0;              ///< optimizations run
  int evaluations = 0;           ///< objective evaluations over all attempts
  double lambda = 0.0;           ///< lambda of the returned curve (of the last attempt otherwise)
  BSplineEnergy initial_energy;  ///< E of the last attempt's initial control points
  BSplineEnergy final_energy;    ///< E of the last attempt's optimized control points
  std::string solver_status;     ///< NLopt's result of the last attempt, e.g. "FTOL_REACHED"
};

/// The optimizer of one collision world. Thread safety: const members may run concurrently.
class BSplineOptimizer {
 public:
  /// Builds the distance field of `world` (which must outlive the optimizer).
  /// @throws std::invalid_argument for an option out of its documented range.
  BSplineOptimizer(std::shared_ptr<const CollisionWorld> world, BSplineOptimizerOptions options = {});

  const BSplineOptimizerOptions& options() const { return options_; }
  const ObstacleDistanceField& distance_field() const { return field_; }

  /// Smooths a collision-free path (start first, goal last). Headings, when given, are the
  /// directions the curve leaves the start and arrives at the goal with.
  /// @throws std::invalid_argument for a path of fewer than two distinct points, a non-finite
  /// value, or an input path that is itself not collision-free (then nothing safe can be returned).
  BSplineOptimizationResult optimize(const std::vector<Vec2>& path, std::optional<double> start_heading = {},
                                     std::optional<double> goal_heading = {}) const;

  /// E at the given control points (all of them, phantoms included), with weight `lambda` and
  /// reference length l = `reference_length` (metres; optimize uses the input path's length);
  /// when `gradient` is not null it receives dE/dP_i (1/m) for every control point, each taken as
  /// an independent variable. @throws std::invalid_argument for fewer than 4 control points or
  /// a reference length that is not positive and finite.
  BSplineEnergy energy(const std::vector<Vec2>& control_points, double lambda, double reference_length,
                       std::vector<Vec2>* gradient = nullptr) const;

  /// The dimensionless repulsive potential phi(d) and its derivative d phi / d d (1/m) at
  /// clearance d (metres).
  double potential(double clearance, double* derivative = nullptr) const;

  /// True when the curve is collision-free: every segment is cut into chords short enough
  /// that the curve stays within options().verification_tolerance of each chord (the chord
  /// interpolation error is at most (du)^2 / 8 * max|C''|), and each chord is checked exactly
  /// with CollisionWorld::is_motion_valid, keeping a margin of that deviation bound (plus, for
  /// a rectangle robot, its bounding radius times a bound on the heading deviation). The robot
  /// heading at each chord end is the curve's heading. When `chord_points` is not null it
  /// receives the chord end points (the curve's start first).
  bool verify(const BSpline2d& spline, std::vector<Vec2>* chord_points = nullptr) const;

 private:
  std::shared_ptr<const CollisionWorld> world_;
  BSplineOptimizerOptions options_;
  ObstacleDistanceField field_;
  double robot_radius_;  // bounding radius of the footprint, subtracted from the point clearance
  // Gauss-Legendre rule on [0, 1] with the basis and its derivatives at its nodes.
  std::vector<double> quadrature_weights_;
  std::vector<std::array<double, 4>> basis_, basis_d1_, basis_d2_;
};

}  // namespace amrrt
