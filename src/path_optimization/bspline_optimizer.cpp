#include "amrrt/path_optimization/bspline_optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>

#include "control_point_solver.hpp"
#include "support/checked_int.hpp"
#include "support/enum_names.hpp"

namespace amrrt {
namespace {

// Gauss-Legendre nodes and weights on [0, 1], by Newton's method on the Legendre polynomial.
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.assign(n, 0.0);
  weights.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = x;  // P_0, P_1, recurred up to P_n
      for (int k = 2; k <= n; ++k) {
        const double pk = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = pk;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / dp;
      x -= step;
      if (std::abs(step) < 1e-15) break;
    }
    nodes[i] = 0.5 * (1.0 - x);
    weights[i] = 1.0 / ((1.0 - x * x) * dp * dp);  // 2 / ((1 - x^2) P'^2), halved for [0, 1]
  }
}

Pose2 pose_on(const BSpline2d& spline, double u) {
  const Vec2 p = spline.position(u);
  return {p.x(), p.y(), spline.heading(u)};
}

}  // namespace

// ---- names -------------------------------------------------------------------------------

// The names in the enumerators' declaration order (support::enum_name).
std::string to_string(BSplineSolver solver) {
  static constexpr const char* kNames[] = {"LD_LBFGS", "LD_TNEWTON_PRECOND_RESTART", "LD_MMA", "LD_SLSQP"};
  return support::enum_name(kNames, solver);
}

std::string to_string(BSplineConstrainedSolver solver) {
  static constexpr const char* kNames[] = {"augmented_lagrangian+LD_LBFGS", "LD_SLSQP"};
  return support::enum_name(kNames, solver);
}

std::string to_string(SmoothingOutcome outcome) {
  static constexpr const char* kNames[] = {
      "optimized",      "optimized_after_retry", "curvature_limit_not_met",
      "returned_input", "input_in_collision",    "time_limit_reached"};
  return support::enum_name(kNames, outcome);
}

// ---- BSplineOptimizer --------------------------------------------------------------------

namespace {
const BSplineOptimizerOptions& checked(const BSplineOptimizerOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("BSplineOptimizerOptions: ") + what);
  };
  require(o.lambda >= 0.0 && std::isfinite(o.lambda), "lambda must be >= 0 and finite");
  require(o.influence_distance > 0.0 && std::isfinite(o.influence_distance),
          "influence_distance must be > 0");
  require(o.control_point_spacing > 0.0 && std::isfinite(o.control_point_spacing),
          "control_point_spacing must be > 0");
  require(o.heading_lead > 0.0 && std::isfinite(o.heading_lead), "heading_lead must be > 0");
  require(o.quadrature_points >= 2 && o.quadrature_points <= 8, "quadrature_points must be in 2..8");
  require(o.distance_field_resolution > 0.0, "distance_field_resolution must be > 0");
  require(o.footprint_disks >= 0 && o.footprint_disks <= 1000, "footprint_disks must be in 0..1000");
  require(!o.max_curvature || (*o.max_curvature > 0.0 && std::isfinite(*o.max_curvature)),
          "max_curvature must be > 0 and finite");
  require(o.curvature_weight >= 0.0 && std::isfinite(o.curvature_weight), "curvature_weight must be >= 0");
  require(o.curvature_margin >= 0.0 && o.curvature_margin < 0.5, "curvature_margin must be in [0, 0.5)");
  require(o.max_evaluations >= 1, "max_evaluations must be >= 1");
  require(o.relative_tolerance >= 0.0, "relative_tolerance must be >= 0");
  require(o.verification_tolerance > 0.0 && std::isfinite(o.verification_tolerance),
          "verification_tolerance must be > 0");
  require(o.max_attempts >= 1, "max_attempts must be >= 1");
  require(o.lambda_growth >= 1.0 && std::isfinite(o.lambda_growth), "lambda_growth must be >= 1");
  require(o.spacing_shrink > 0.0 && o.spacing_shrink <= 1.0, "spacing_shrink must be in (0, 1]");
  require(o.time_limit > 0.0, "time_limit must be > 0");
  return o;
}

// The distance beyond which the field's values do not matter: the potential is 0 once every
// disk's clearance exceeds d0; the interpolation stencil reaches two cells further.
double field_band(const BSplineOptimizerOptions& o, const std::vector<CoverDisk>& cover) {
  double radius = 0.0;
  for (const CoverDisk& disk : cover) radius = std::max(radius, disk.radius);
  return o.influence_distance + radius + 3.0 * o.distance_field_resolution;
}
}  // namespace

BSplineOptimizer::BSplineOptimizer(std::shared_ptr<const CollisionWorld> world,
                                   BSplineOptimizerOptions options, const StopCondition& stop,
                                   bool updatable_field)
    : world_(world ? std::move(world) : throw std::invalid_argument("BSplineOptimizer: the world is null")),
      options_(checked(options)),
      cover_(footprint_cover(world_->robot(), options_.footprint_disks)),
      field_(*world_, options_.distance_field_resolution, field_band(options_, cover_), updatable_field,
             stop) {
  std::vector<double> nodes;
  gauss_legendre(options_.quadrature_points, nodes, quadrature_weights_);
  for (double t : nodes) {
    basis_.push_back(CubicBSplineBasis<double>::values(t));
    basis_d1_.push_back(CubicBSplineBasis<double>::first_derivatives(t));
    basis_d2_.push_back(CubicBSplineBasis<double>::second_derivatives(t));
  }
}
void BSplineOptimizer::set_world(std::shared_ptr<const CollisionWorld> world) {
  if (!world) throw std::invalid_argument("BSplineOptimizer: the world is null");
  const Footprint &now = world_->robot(), &next = world->robot();
  const bool same_robot = now.is_disk() == next.is_disk() && now.radius == next.radius &&
                          now.length == next.length && now.width == next.width &&
                          now.center_offset == next.center_offset;
  if (!same_robot) {
    *this = BSplineOptimizer(std::move(world), options_);
    return;
  }
  field_.update(*world_, *world);
  world_ = std::move(world);
}

void BSplineOptimizer::keep_field_updatable(const StopCondition& stop) {
  if (!field_.updatable())
    field_ = ObstacleDistanceField(*world_, options_.distance_field_resolution, field_band(options_, cover_),
                                   true, stop);
}

double BSplineOptimizer::potential(double clearance, double* derivative) const {
  // phi = (d0 / d - 1)^2 in the relative clearance x = d / d0: phi = (1/x - 1)^2.
  const double d0 = options_.influence_distance, xc = 0.1;
  const double x = clearance / d0;
  double phi = 0.0, dphi_dx = 0.0;
  if (x < 1.0) {
    if (x >= xc) {
      const double r = 1.0 / x - 1.0;
      phi = r * r;
      dphi_dx = -2.0 * r / (x * x);
    } else {
      // Second-order Taylor continuation at x_c: finite, convex and C^2 inside obstacles.
      const double rc = 1.0 / xc - 1.0, xc2 = xc * xc;
      const double phi_c = rc * rc, dphi_c = -2.0 * rc / xc2,
                   ddphi_c = 2.0 / (xc2 * xc2) + 4.0 * rc / (xc2 * xc);
      const double delta = x - xc;
      phi = phi_c + dphi_c * delta + 0.5 * ddphi_c * delta * delta;
      dphi_dx = dphi_c + ddphi_c * delta;
    }
  }
  const double dphi = dphi_dx / d0;
  if (derivative) *derivative = dphi;
  return phi;
}

BSplineEnergy BSplineOptimizer::energy(const std::vector<Vec2>& cp, double lambda, double reference_length,
                                       std::vector<Vec2>* gradient) const {
  if (cp.size() < 4) throw std::invalid_argument("BSplineOptimizer::energy: needs at least 4 control points");
  if (!(reference_length > 0.0) || !std::isfinite(reference_length))
    throw std::invalid_argument("BSplineOptimizer::energy: the reference length must be positive and finite");
  const double length_weight = 1.0 / (reference_length * reference_length);
  const int segments = static_cast<int>(cp.size()) - 3;
  const double n_seg = segments;
  const bool with_curvature = options_.max_curvature.has_value() && options_.curvature_weight > 0.0;
  const double kappa_max = options_.max_curvature.value_or(0.0);
  if (gradient) gradient->assign(cp.size(), Vec2::Zero());

  BSplineEnergy e;
  for (int j = 0; j < segments; ++j) {
    for (size_t q = 0; q < quadrature_weights_.size(); ++q) {
      const auto &f = basis_[q], &f1 = basis_d1_[q];
      const double w = quadrature_weights_[q];
      const Vec2 point = f[0] * cp[j] + f[1] * cp[j + 1] + f[2] * cp[j + 2] + f[3] * cp[j + 3];
      const Vec2 velocity = f1[0] * cp[j] + f1[1] * cp[j + 1] + f1[2] * cp[j + 2] + f1[3] * cp[j + 3];

      // L: |dC/ds|^2 = N^2 |dC/du|^2 integrated over ds = du / N.
      e.length += n_seg * w * velocity.squaredNorm();
      Vec2 clearance_gradient = Vec2::Zero(), clearance_velocity_gradient = Vec2::Zero();
      const double clearance = cover_clearance(point, velocity, gradient ? &clearance_gradient : nullptr,
                                               gradient ? &clearance_velocity_gradient : nullptr);
      double dphi = 0.0;
      e.potential += w / n_seg * potential(clearance, gradient ? &dphi : nullptr);

      const double potential_scale = lambda * w / n_seg * dphi;
      Vec2 grad_velocity =
          length_weight * 2.0 * n_seg * w * velocity + potential_scale * clearance_velocity_gradient;
      const Vec2 grad_point = potential_scale * clearance_gradient;
      Vec2 grad_acceleration = Vec2::Zero();

      if (with_curvature) {
        const auto& f2 = basis_d2_[q];
        const Vec2 acceleration = f2[0] * cp[j] + f2[1] * cp[j + 1] + f2[2] * cp[j + 2] + f2[3] * cp[j + 3];
        if (velocity.squaredNorm() > 1e-12) {
          Vec2 dk_dv, dk_da;
          const double kappa = detail::curvature_of(velocity, acceleration, gradient ? &dk_dv : nullptr,
                                                    gradient ? &dk_da : nullptr);
          const double excess = std::abs(kappa) / kappa_max - 1.0;  // relative: K is scale-free
          if (excess > 0.0) {
            e.curvature += w / n_seg * excess * excess;
            if (gradient) {
              const double scale =
                  options_.curvature_weight * w / n_seg * 2.0 * excess * (kappa > 0 ? 1.0 : -1.0) / kappa_max;
              grad_velocity += scale * dk_dv;
              grad_acceleration = scale * dk_da;
            }
          }
        }
      }
      if (gradient) {
        const auto& f2 = basis_d2_[q];
        for (int k = 0; k < 4; ++k)
          (*gradient)[j + k] += f[k] * grad_point + f1[k] * grad_velocity + f2[k] * grad_acceleration;
      }
    }
  }
  e.total = length_weight * e.length + lambda * e.potential +
            (with_curvature ? options_.curvature_weight * e.curvature : 0.0);
  return e;
}

double BSplineOptimizer::cover_clearance(const Vec2& point, const Vec2& velocity, Vec2* gradient_point,
                                         Vec2* gradient_velocity) const {
  const bool want_gradient = gradient_point || gradient_velocity;
  const double speed = velocity.norm();
  // Body axes at the curve's heading (heading 0 where the curve is stationary).
  const Vec2 forward = speed > 0.0 ? Vec2(velocity / speed) : Vec2(1.0, 0.0);
  const Vec2 left(-forward.y(), forward.x());
  double best = std::numeric_limits<double>::infinity();
  Vec2 best_gradient = Vec2::Zero(), best_turn = Vec2::Zero();
  for (const CoverDisk& disk : cover_) {
    const Vec2 offset = disk.center.x() * forward + disk.center.y() * left;
    Vec2 g = Vec2::Zero();
    const double d = field_.distance(point + offset, want_gradient ? &g : nullptr) - disk.radius;
    if (d < best) {
      best = d;
      best_gradient = g;
      best_turn = disk.center.x() * left - disk.center.y() * forward;  // d offset / d theta
    }
  }
  if (gradient_point) *gradient_point = best_gradient;
  if (gradient_velocity) {
    // theta = atan2(v): d theta / d v = left / |v|.
    *gradient_velocity = speed > 0.0 ? Vec2(best_gradient.dot(best_turn) / speed * left) : Vec2::Zero();
  }
  return best;
}

double BSplineOptimizer::peak_curvature(const BSpline2d& spline, int samples_per_segment) {
  double peak = 0.0;
  const int samples = spline.num_segments() * std::max(1, samples_per_segment);
  for (int i = 0; i <= samples; ++i)
    peak = std::max(peak, std::abs(spline.curvature(spline.max_parameter() * i / samples)));
  return peak;
}

bool BSplineOptimizer::verify(const BSpline2d& spline, std::vector<Vec2>* chord_points) const {
  const Footprint& robot = world_->robot();
  // A disk centred on the reference point does not change when it turns.
  const double rho = robot.is_disk() ? 0.0 : robot.bounding_radius();
  const double tolerance = options_.verification_tolerance;
  const std::vector<Vec2>& cp = spline.control_points();
  if (chord_points) chord_points->assign(1, spline.position(0.0));

  // Checks the chord over [ua, ub] of a segment with |C''| <= m2 and |C'''| <= m3; halves it
  // while the heading's deviation from the chord's uniform turn moves the footprint too far.
  std::function<bool(double, double, double, double, int)> chord_ok = [&](double ua, double ub, double m2,
                                                                          double m3, int depth) {
    const double du = ub - ua;
    double margin = du * du * m2 / 8.0;
    if (rho > 0.0) {
      // |C'| >= slowest on the chord; theta'' = cross(C', C''') / |C'|^2 - 2 cross(C', C'') (C'.C'')
      // / |C'|^4, so |theta''| <= m3 / slowest + 2 m2^2 / slowest^2, and the heading differs from
      // its linear interpolation by at most du^2 / 8 times that.
      const double slowest =
          std::min(spline.first_derivative(ua).norm(), spline.first_derivative(ub).norm()) - 0.5 * du * m2;
      const double heading_error = slowest > 0.0
                                       ? du * du / 8.0 * (m3 / slowest + 2.0 * m2 * m2 / (slowest * slowest))
                                       : std::numeric_limits<double>::infinity();
      if (rho * heading_error > tolerance) {
        if (depth >= 12) return false;
        const double mid = 0.5 * (ua + ub);
        return chord_ok(ua, mid, m2, m3, depth + 1) && chord_ok(mid, ub, m2, m3, depth + 1);
      }
      margin += rho * heading_error;  // a body point within rho of the reference moves that far
    }
    if (!world_->is_motion_valid(pose_on(spline, ua), pose_on(spline, ub), margin)) return false;
    if (chord_points) chord_points->push_back(spline.position(ub));
    return true;
  };

  for (int j = 0; j < spline.num_segments(); ++j) {
    const double m2 = spline.max_second_derivative_on_segment(j);
    const double m3 = (cp[j + 3] - 3.0 * cp[j + 2] + 3.0 * cp[j + 1] - cp[j]).norm();
    const int chords = std::max(
        1, detail::checked_int(std::ceil(std::sqrt(m2 / (8.0 * tolerance))), "bspline_optimizer: chords"));
    for (int k = 0; k < chords; ++k)
      if (!chord_ok(j + static_cast<double>(k) / chords, j + static_cast<double>(k + 1) / chords, m2, m3, 0))
        return false;
  }
  return true;
}

namespace {

// The input as the fallback is driven: each edge at its own heading, turning in place at the
// nodes (from the start heading, when given, at the first).
bool polyline_collision_free(const CollisionWorld& world, const std::vector<Vec2>& nodes,
                             std::optional<double> start_heading) {
  double previous_heading =
      start_heading.value_or(std::atan2(nodes[1].y() - nodes[0].y(), nodes[1].x() - nodes[0].x()));
  for (size_t i = 1; i < nodes.size(); ++i) {
    const Vec2 d = nodes[i] - nodes[i - 1];
    const double heading = std::atan2(d.y(), d.x());
    const Pose2 turned{nodes[i - 1].x(), nodes[i - 1].y(), heading};
    if (!world.is_motion_valid({nodes[i - 1].x(), nodes[i - 1].y(), previous_heading}, turned) ||
        !world.is_motion_valid(turned, {nodes[i].x(), nodes[i].y(), heading}))
      return false;
    previous_heading = heading;
  }
  return true;
}

}  // namespace

BSplineOptimizationResult BSplineOptimizer::optimize(const std::vector<Vec2>& path,
                                                     std::optional<double> start_heading,
                                                     std::optional<double> goal_heading,
                                                     const StopCondition& stop,
                                                     std::optional<double> start_curvature) const {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  auto remaining = [&] {
    return options_.time_limit - std::chrono::duration<double>(Clock::now() - started).count();
  };
  std::vector<Vec2> nodes;
  for (const Vec2& p : path) {
    if (!p.allFinite()) throw std::invalid_argument("BSplineOptimizer::optimize: a path point is not finite");
    if (nodes.empty() || (p - nodes.back()).norm() > 1e-9) nodes.push_back(p);
  }
  if (nodes.size() < 2)
    throw std::invalid_argument("BSplineOptimizer::optimize: the path needs at least two distinct points");
  for (const auto& h : {start_heading, goal_heading})
    if (h && !std::isfinite(*h))
      throw std::invalid_argument("BSplineOptimizer::optimize: a heading is not finite");
  if (start_curvature && (!start_heading || !std::isfinite(*start_curvature)))
    throw std::invalid_argument(
        "BSplineOptimizer::optimize: start_curvature must be finite, with a start heading");
  double reference_length = 0.0;  // the input's length: L / reference_length^2 is scale-free
  for (size_t i = 1; i < nodes.size(); ++i) reference_length += (nodes[i] - nodes[i - 1]).norm();

  BSplineOptimizationResult result;
  result.input_collision_free = polyline_collision_free(*world_, nodes, start_heading);
  const std::optional<double> kappa_max = options_.max_curvature;
  std::optional<BSpline2d> best;  // collision-free but over the curvature limit, smallest peak
  std::vector<Vec2> best_chords;
  double best_peak = std::numeric_limits<double>::infinity(), best_lambda = 0.0;

  double spacing = options_.control_point_spacing, lambda = options_.lambda;
  double margin = options_.curvature_margin;
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    if (remaining() <= 0.0 || stop.should_stop()) {
      result.time_limit_reached = true;
      break;
    }
    if (attempt > 0) {
      spacing *= options_.spacing_shrink;
      lambda *= options_.lambda_growth;
      margin = std::min(0.5, std::max(2.0 * margin, 0.01));
    }
    ControlPointOptions cp_options;
    cp_options.max_spacing = spacing;
    cp_options.equal_spacing = options_.equal_control_spacing;
    cp_options.start_heading = start_heading;
    cp_options.goal_heading = goal_heading;
    // A curve that must continue a curvature leaves as fast (|C'(0)|) as its first interior points
    // allow, about a third of the spacing: with a short lead its curvature would change within
    // centimetres of the start as the next free point bends it.
    cp_options.heading_lead =
        start_curvature ? std::max(options_.heading_lead, spacing) : options_.heading_lead;
    // The constraint at u = 0 depends on fixed points only: beyond its bound no solve could meet it.
    if (start_curvature)
      cp_options.start_curvature =
          kappa_max ? std::clamp(*start_curvature, -*kappa_max * (1.0 - margin), *kappa_max * (1.0 - margin))
                    : *start_curvature;
    ClampedControlPoints control = clamped_control_points(nodes, cp_options);

    result.initial_energy = energy(control.points, lambda, reference_length);
    const detail::ControlPointSolve solve = detail::solve_control_points(
        *this, world_->bounds(), control, lambda, reference_length, kappa_max.value_or(0.0) * (1.0 - margin),
        std::max(remaining(), 1e-6), stop);
    result.solver_status = solve.status;
    result.time_limit_reached = result.time_limit_reached || solve.time_limit_reached;
    result.attempts = attempt + 1;
    result.evaluations += solve.evaluations;
    result.lambda = lambda;
    result.final_energy = energy(control.points, lambda, reference_length);

    BSpline2d spline(control.points);
    std::vector<Vec2> chords;
    if (!verify(spline, &chords)) continue;
    const double peak = peak_curvature(spline);
    if (!kappa_max || peak <= *kappa_max) {
      result.outcome = attempt == 0 ? SmoothingOutcome::Optimized : SmoothingOutcome::OptimizedAfterRetry;
      result.spline = std::move(spline);
      result.path = std::move(chords);
      result.peak_curvature = peak;
      result.within_curvature_limit = true;
      return result;
    }
    if (peak < best_peak) {
      best = std::move(spline);
      best_chords = std::move(chords);
      best_peak = peak;
      best_lambda = lambda;
    }
  }
  if (best) {
    result.outcome = result.time_limit_reached ? SmoothingOutcome::TimeLimitReached
                                               : SmoothingOutcome::CurvatureLimitNotMet;
    result.spline = std::move(best);
    result.path = std::move(best_chords);
    result.peak_curvature = best_peak;
    result.lambda = best_lambda;
    return result;
  }
  result.outcome = result.time_limit_reached     ? SmoothingOutcome::TimeLimitReached
                   : result.input_collision_free ? SmoothingOutcome::ReturnedInput
                                                 : SmoothingOutcome::InputInCollision;
  if (result.input_collision_free) result.path = path;
  return result;
}

}  // namespace amrrt
