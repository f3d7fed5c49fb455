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
/// just the control points, which would let segments cut corners).
///
/// Clearance d: the robot is covered by disks (footprint_cover.hpp; one disk for a disk robot,
/// n disks along the axis of a rectangle) placed at the curve's position and heading, and
/// d = min_k (field(C(u) + R(theta(u)) c_k) - r_k), with field the ObstacleDistanceField and
/// theta(u) = atan2(C'(u)); its gradient includes the heading's dependence on C'(u). The
/// repulsive potential is the dimensionless
///
///     phi(d) = (d0 / d - 1)^2   for d_c <= d < d0,   0 for d >= d0,
///
/// continued below d_c = d0 / 10 by its second-order Taylor polynomial at d_c, so that it stays
/// finite, convex and C^2 inside obstacles (where the initial curve may start). Gradients are
/// analytic.
///
/// Curvature limit: with max_curvature set, |kappa| <= kappa_max (1 - curvature_margin) is a
/// hard inequality constraint at four points per segment, besides the penalty K. The default
/// solver is an augmented Lagrangian (the PHR method of NLopt's AUGLAG, with sparse constraint
/// gradients) around NLopt's LD_LBFGS, chosen by measurement: on a car lane it met the limit as
/// LD_SLSQP and LD_MMA did, in far less time (those, and NLopt's own AUGLAG, take dense
/// constraints x variables gradients; LD_MMA was the slowest and is not offered). The result's
/// curvature is measured afterwards on 20 samples per segment.
///
/// After optimizing, the curve is verified exactly (BSplineOptimizer::verify) and its curvature
/// measured; if either fails the optimization is repeated with a larger lambda, denser control
/// points and a larger curvature margin. A colliding curve is never returned, and one over the
/// curvature limit only with an outcome that says so.
///
/// Units: metres, radians, 1/metres, seconds. World frame. NLopt stays in the .cpp.

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/path_optimization/bspline.hpp"
#include "amrrt/path_optimization/obstacle_distance_field.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/footprint_cover.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt {

/// The NLopt gradient algorithms for the unconstrained energy (no curvature limit). The default
/// was chosen by measurement, see docs/path-optimization.md.
enum class BSplineSolver { Lbfgs, TruncatedNewton, Mma, Slsqp };

/// Name of a solver, e.g. "LD_LBFGS".
std::string to_string(BSplineSolver solver);

/// The solvers of the energy under the hard curvature constraint: an augmented Lagrangian
/// (outer multiplier updates as NLopt's AUGLAG) around NLopt's LD_LBFGS, or NLopt's LD_SLSQP
/// with the constraints directly.
enum class BSplineConstrainedSolver { AugmentedLagrangianLbfgs, Slsqp };

/// Name of a constrained solver, e.g. "augmented_lagrangian+LD_LBFGS".
std::string to_string(BSplineConstrainedSolver solver);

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
  /// Covering disks of a rectangle robot (footprint_cover's n, 0 derives it, at most 1000).
  int footprint_disks = 0;
  /// kappa_max, 1/m, > 0: a hard limit on |kappa| (constraint) plus the penalty K above it;
  /// none: curvature is free.
  std::optional<double> max_curvature;
  /// w_kappa, dimensionless, >= 0: the whole curve at 2 kappa_max costs w_kappa, about as much as
  /// w_kappa / 2 times the input length of extra length.
  double curvature_weight = 1.0;
  /// The constraint is |kappa| <= kappa_max (1 - curvature_margin) at four points per segment,
  /// so that the curve's peaks between them stay within kappa_max; in [0, 0.5). Each retry
  /// doubles it (up to 0.5). The default is what a car's first attempt needs at 2 m control
  /// spacing (docs/pipeline.md).
  double curvature_margin = 0.06;
  BSplineSolver solver = BSplineSolver::Lbfgs;  ///< without a curvature limit
  /// With a curvature limit.
  BSplineConstrainedSolver constrained_solver = BSplineConstrainedSolver::AugmentedLagrangianLbfgs;
  /// Objective evaluations per attempt, >= 1 (the augmented Lagrangian: per inner solve, and ten
  /// times this over all of them).
  int max_evaluations = 300;
  double relative_tolerance = 1e-5;  ///< NLopt ftol_rel on E
  /// Largest chord-versus-curve deviation allowed in verify, metres (> 0); it is also the
  /// clearance the verified curve keeps at least.
  double verification_tolerance = 0.002;
  int max_attempts = 3;         ///< optimizations tried before returning the input, >= 1
  double lambda_growth = 4.0;   ///< lambda factor per retry, >= 1
  double spacing_shrink = 0.5;  ///< control spacing factor per retry, in (0, 1]
  /// Wall-clock budget of one optimize call over all attempts and their verification, seconds
  /// (> 0; infinity: none). NLopt stops at it, and no attempt starts after it.
  double time_limit = std::numeric_limits<double>::infinity();
};

/// Which result BSplineOptimizer::optimize returned.
enum class SmoothingOutcome {
  Optimized,            ///< the first attempt verified collision-free (and within the curvature limit)
  OptimizedAfterRetry,  ///< a later attempt (larger lambda, more control points) verified so
  /// Collision-free curves were found but each exceeds max_curvature somewhere: the one with the
  /// smallest peak |kappa| is returned (peak_curvature says by how much).
  CurvatureLimitNotMet,
  ReturnedInput,  ///< no attempt verified collision-free: the (collision-free) input is returned
  /// No attempt verified and the input polyline itself collides (each edge at its own heading,
  /// turning in place at the nodes): nothing safe to return, the path is empty.
  InputInCollision,
  /// The time limit ran out (or the caller's StopCondition stopped it) before an attempt met every
  /// requirement: the best collision-free curve so far (over the curvature limit) when there is one, else the
  /// input, or nothing when the input collides (see input_collision_free).
  TimeLimitReached,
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
  /// The verified (collision-free) curve; empty when none was found.
  std::optional<BSpline2d> spline;
  /// A collision-free polyline: the verified chord end points on the curve (each chord was
  /// checked exactly with CollisionWorld::is_motion_valid), or the input path; empty when
  /// neither is collision-free.
  std::vector<Vec2> path;
  /// Largest |kappa| of the returned curve on 20 samples per segment (analytic), 1/m; 0 without one.
  double peak_curvature = 0.0;
  /// A curve is returned and no curvature limit is set or peak_curvature <= max_curvature.
  bool within_curvature_limit = false;
  bool input_collision_free = false;  ///< the input passed the polyline check of InputInCollision
  bool time_limit_reached = false;    ///< the time limit or the StopCondition stopped a solve or an attempt
  int attempts = 0;                   ///< optimizations run
  int evaluations = 0;                ///< objective evaluations over all attempts
  double lambda = 0.0;                ///< lambda of the returned curve (of the last attempt otherwise)
  BSplineEnergy initial_energy;       ///< E of the last attempt's initial control points
  BSplineEnergy final_energy;         ///< E of the last attempt's optimized control points
  std::string solver_status;          ///< NLopt's result of the last attempt, e.g. "FTOL_REACHED"
};

/// The optimizer of one collision world. Thread safety: const members may run concurrently.
class BSplineOptimizer {
 public:
  /// Builds the distance field of `world` (which must outlive the optimizer), exact within
  /// influence_distance + the largest cover radius (+ 3 cells) of the obstacles; with
  /// `updatable_field`, with what set_world's updates need (as keep_field_updatable). `stop` bounds the
  /// field's build.
  /// @throws std::invalid_argument for a null world or an option out of its documented range;
  /// ObstacleDistanceField::Stopped when `stop` stopped the field's build.
  BSplineOptimizer(std::shared_ptr<const CollisionWorld> world, BSplineOptimizerOptions options = {},
                   const StopCondition& stop = {}, bool updatable_field = false);

  /// Makes this the optimizer of `world` (the same options), as BSplineOptimizer(world, options()) would
  /// be: the distance field is updated from the current world's (ObstacleDistanceField::update, only
  /// around the obstacles that differ), unless the robot differs. The first call rebuilds the field
  /// with what later updates need (a one-off plan does not pay for that state). @throws
  /// std::invalid_argument for a null world.
  void set_world(std::shared_ptr<const CollisionWorld> world);

  /// Builds the distance field again with what set_world's updates need, unless it has it already, so
  /// that the first set_world is an update too (a stack that will change the world calls this once,
  /// outside its cycles; MotionPlanner::prepare does). @throws ObstacleDistanceField::Stopped when
  /// `stop` stopped the build (the field is then unchanged).
  void keep_field_updatable(const StopCondition& stop = {});

  const BSplineOptimizerOptions& options() const { return options_; }
  const ObstacleDistanceField& distance_field() const { return field_; }
  /// The disks the clearance of the potential is measured with (body frame).
  const std::vector<CoverDisk>& cover() const { return cover_; }

  /// Smooths a path (start first, goal last). Headings, when given, are the directions the
  /// curve leaves the start and arrives at the goal with; each is optional on its own, and a
  /// free end keeps the direction of the path's first (last) edge. Never throws on a path that
  /// collides: the outcome says what was returned.
  /// @throws std::invalid_argument for a path of fewer than two distinct points or a non-finite value.
  /// `stop` (a deadline, a cancel flag) is polled before every attempt and at every objective
  /// evaluation: once it says stop, the result is what the time limit gives (TimeLimitReached:
  /// the best verified curve so far, else the input), never an unverified curve.
  /// `start_curvature` (1/m, with a start heading; e.g. a replanning vehicle's current curvature): the
  /// curve's curvature at the start, clamped to the attempt's constraint bound kappa_max (1 - margin)
  /// when a curvature limit is set (ControlPointOptions::start_curvature); the heading lead is then
  /// a third of the first interior point's distance (the curvature does not change within centimetres).
  /// @throws std::invalid_argument also for a start curvature without a start heading.
  BSplineOptimizationResult optimize(const std::vector<Vec2>& path, std::optional<double> start_heading = {},
                                     std::optional<double> goal_heading = {}, const StopCondition& stop = {},
                                     std::optional<double> start_curvature = {}) const;

  /// E at the given control points (all of them, phantoms included), with weight `lambda` and
  /// reference length l = `reference_length` (metres; optimize uses the input path's length);
  /// when `gradient` is not null it receives dE/dP_i (1/m) for every control point, each taken as
  /// an independent variable. @throws std::invalid_argument for fewer than 4 control points or
  /// a reference length that is not positive and finite.
  BSplineEnergy energy(const std::vector<Vec2>& control_points, double lambda, double reference_length,
                       std::vector<Vec2>* gradient = nullptr) const;

  /// The clearance of the cover at the pose the curve gives at position `point` with velocity
  /// `velocity` (= C'(u), heading atan2(velocity)): min_k field(point + R c_k) - r_k, metres,
  /// with its gradients in the point and the velocity when asked. @pre velocity != 0 for a
  /// rectangle robot.
  double cover_clearance(const Vec2& point, const Vec2& velocity, Vec2* gradient_point = nullptr,
                         Vec2* gradient_velocity = nullptr) const;

  /// The dimensionless repulsive potential phi(d) and its derivative d phi / d d (1/m) at
  /// clearance d (metres).
  double potential(double clearance, double* derivative = nullptr) const;

  /// Largest |kappa| of the curve on `samples_per_segment` evenly spaced parameters per
  /// segment (ends included), from its analytic curvature, 1/m.
  static double peak_curvature(const BSpline2d& spline, int samples_per_segment = 20);

  /// True when the curve is collision-free: every segment is cut into chords short enough
  /// that the curve stays within options().verification_tolerance of each chord (the chord
  /// interpolation error is at most (du)^2 / 8 * max|C''|), and each chord is checked exactly
  /// with CollisionWorld::is_motion_valid, keeping a margin of that deviation bound (plus, for
  /// a rectangle robot, its bounding radius times the bound (du)^2 / 8 * max|theta''| on the
  /// heading's deviation from the chord's uniformly turning one). The robot heading at each
  /// chord end is the curve's heading. When `chord_points` is not null it receives the chord
  /// end points (the curve's start first).
  bool verify(const BSpline2d& spline, std::vector<Vec2>* chord_points = nullptr) const;

 private:
  std::shared_ptr<const CollisionWorld> world_;
  BSplineOptimizerOptions options_;
  std::vector<CoverDisk> cover_;
  ObstacleDistanceField field_;
  // Gauss-Legendre rule on [0, 1] with the basis and its derivatives at its nodes.
  std::vector<double> quadrature_weights_;
  std::vector<std::array<double, 4>> basis_, basis_d1_, basis_d2_;
};

}  // namespace amrrt
