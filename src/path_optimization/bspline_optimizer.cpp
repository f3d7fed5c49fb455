#include "amrrt/path_optimization/bspline_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>
#include <utility>

namespace amrrt {
namespace {

// Catmull-Rom weights of the four nodes around a cell (at -1, 0, 1, 2) for local t in [0, 1].
std::array<double, 4> catmull_rom(double t) {
  const double t2 = t * t, t3 = t2 * t;
  return {0.5 * (-t3 + 2.0 * t2 - t), 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0), 0.5 * (-3.0 * t3 + 4.0 * t2 + t),
          0.5 * (t3 - t2)};
}
std::array<double, 4> catmull_rom_derivative(double t) {
  const double t2 = t * t;
  return {0.5 * (-3.0 * t2 + 4.0 * t - 1.0), 0.5 * (9.0 * t2 - 10.0 * t), 0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
          0.5 * (3.0 * t2 - 2.0 * t)};
}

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

nlopt::algorithm to_nlopt(BSplineSolver solver) {
  switch (solver) {
    case BSplineSolver::Lbfgs:
      return nlopt::LD_LBFGS;
    case BSplineSolver::TruncatedNewton:
      return nlopt::LD_TNEWTON_PRECOND_RESTART;
    case BSplineSolver::Mma:
      return nlopt::LD_MMA;
    case BSplineSolver::Slsqp:
      return nlopt::LD_SLSQP;
  }
  throw std::invalid_argument("unknown BSplineSolver");
}

std::string nlopt_result_name(nlopt::result r) {
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(r));
  return name ? name : "UNKNOWN";
}

// What the NLopt objective needs: the optimizer, the clamped control points being moved and
// which of them the variables are.
struct Problem {
  const BSplineOptimizer* optimizer;
  ClampedControlPoints* control;
  std::vector<size_t> free_index;
  double lambda;
  double reference_length;
  int evaluations = 0;
  std::vector<Vec2> gradient;  // scratch, one per control point

  void unpack(const double* x) {
    for (size_t k = 0; k < free_index.size(); ++k)
      control->points[free_index[k]] = Vec2(x[2 * k], x[2 * k + 1]);
    control->update_phantoms();
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& problem = *static_cast<Problem*>(data);
  ++problem.evaluations;
  problem.unpack(x);
  const BSplineEnergy e = problem.optimizer->energy(
      problem.control->points, problem.lambda, problem.reference_length, grad ? &problem.gradient : nullptr);
  if (grad) {
    // The phantoms P_0 = 2 P_1 - P_2 and P_{n-1} = 2 P_{n-2} - P_{n-3} follow their neighbours.
    std::vector<Vec2>& g = problem.gradient;
    const size_t last = g.size() - 1;
    std::vector<Vec2> chained = g;
    chained[2] -= g[0];
    chained[last - 2] -= g[last];
    for (size_t k = 0; 2 * k < n; ++k) {
      grad[2 * k] = chained[problem.free_index[k]].x();
      grad[2 * k + 1] = chained[problem.free_index[k]].y();
    }
  }
  return e.total;
}

}  // namespace

// ---- ObstacleDistanceField ---------------------------------------------------------------

ObstacleDistanceField::ObstacleDistanceField(const CollisionWorld& world, double resolution_m)
    : resolution_(resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    throw std::invalid_argument("ObstacleDistanceField: resolution must be positive and finite");
  constexpr int kPadding = 2;
  const Bounds2& b = world.bounds();
  const double cells_x = std::ceil(b.width() / resolution_m), cells_y = std::ceil(b.height() / resolution_m);
  if ((cells_x + 2 * kPadding + 1) * (cells_y + 2 * kPadding + 1) > 4e7)
    throw std::invalid_argument("ObstacleDistanceField: resolution too fine for the bounds (over 4e7 nodes)");
  nx_ = static_cast<int>(cells_x) + 2 * kPadding + 1;
  ny_ = static_cast<int>(cells_y) + 2 * kPadding + 1;
  origin_ = b.min - Vec2::Constant(kPadding * resolution_m);
  values_.resize(static_cast<size_t>(nx_) * ny_);
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix)
      values_[static_cast<size_t>(iy) * nx_ + ix] =
          world.point_clearance(origin_ + resolution_m * Vec2(ix, iy));
}

double ObstacleDistanceField::distance(const Vec2& p, Vec2* gradient) const {
  // Cells whose four-node stencil lies inside the grid: local coordinates [1, n - 2].
  const Vec2 local = (p - origin_) / resolution_;
  const Vec2 clamped(std::clamp(local.x(), 1.0, nx_ - 2.0), std::clamp(local.y(), 1.0, ny_ - 2.0));
  const int cx = std::min(static_cast<int>(clamped.x()), nx_ - 3);
  const int cy = std::min(static_cast<int>(clamped.y()), ny_ - 3);
  const double tx = clamped.x() - cx, ty = clamped.y() - cy;
  const auto wx = catmull_rom(tx), wy = catmull_rom(ty);
  double value = 0.0;
  Vec2 grad = Vec2::Zero();
  if (gradient) {
    const auto dwx = catmull_rom_derivative(tx), dwy = catmull_rom_derivative(ty);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const double v = node(cx - 1 + i, cy - 1 + j);
        value += wx[i] * wy[j] * v;
        grad.x() += dwx[i] * wy[j] * v;
        grad.y() += wx[i] * dwy[j] * v;
      }
    grad /= resolution_;
  } else {
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) value += wx[i] * wy[j] * node(cx - 1 + i, cy - 1 + j);
  }
  // Beyond the grid: the value at the nearest grid point minus the distance to it.
  const Vec2 outside = (local - clamped) * resolution_;
  const double beyond = outside.norm();
  if (beyond > 0.0) {
    value -= beyond;
    if (gradient) {
      if (local.x() != clamped.x()) grad.x() = 0.0;
      if (local.y() != clamped.y()) grad.y() = 0.0;
      grad -= outside / beyond;
    }
  }
  if (gradient) *gradient = grad;
  return value;
}

// ---- names -------------------------------------------------------------------------------

std::string to_string(BSplineSolver solver) {
  switch (solver) {
    case BSplineSolver::Lbfgs:
      return "LD_LBFGS";
    case BSplineSolver::TruncatedNewton:
      return "LD_TNEWTON_PRECOND_RESTART";
    case BSplineSolver::Mma:
      return "LD_MMA";
    case BSplineSolver::Slsqp:
      return "LD_SLSQP";
  }
  return "unknown";
}

std::string to_string(SmoothingOutcome outcome) {
  switch (outcome) {
    case SmoothingOutcome::Optimized:
      return "optimized";
    case SmoothingOutcome::OptimizedAfterRetry:
      return "optimized_after_retry";
    case SmoothingOutcome::ReturnedInput:
      return "returned_input";
  }
  return "unknown";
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
  require(!o.max_curvature || (*o.max_curvature > 0.0 && std::isfinite(*o.max_curvature)),
          "max_curvature must be > 0 and finite");
  require(o.curvature_weight >= 0.0 && std::isfinite(o.curvature_weight), "curvature_weight must be >= 0");
  require(o.max_evaluations >= 1, "max_evaluations must be >= 1");
  require(o.relative_tolerance >= 0.0, "relative_tolerance must be >= 0");
  require(o.verification_tolerance > 0.0 && std::isfinite(o.verification_tolerance),
          "verification_tolerance must be > 0");
  require(o.max_attempts >= 1, "max_attempts must be >= 1");
  require(o.lambda_growth >= 1.0 && std::isfinite(o.lambda_growth), "lambda_growth must be >= 1");
  require(o.spacing_shrink > 0.0 && o.spacing_shrink <= 1.0, "spacing_shrink must be in (0, 1]");
  return o;
}
}  // namespace

BSplineOptimizer::BSplineOptimizer(std::shared_ptr<const CollisionWorld> world,
                                   BSplineOptimizerOptions options)
    : world_(world ? std::move(world) : throw std::invalid_argument("BSplineOptimizer: the world is null")),
      options_(checked(options)),
      field_(*world_, options_.distance_field_resolution),
      robot_radius_(world_->robot().bounding_radius()) {
  std::vector<double> nodes;
  gauss_legendre(options_.quadrature_points, nodes, quadrature_weights_);
  for (double t : nodes) {
    basis_.push_back(CubicBSplineBasis<double>::values(t));
    basis_d1_.push_back(CubicBSplineBasis<double>::first_derivatives(t));
    basis_d2_.push_back(CubicBSplineBasis<double>::second_derivatives(t));
  }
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
      Vec2 distance_gradient = Vec2::Zero();
      const double clearance =
          field_.distance(point, gradient ? &distance_gradient : nullptr) - robot_radius_;
      double dphi = 0.0;
      e.potential += w / n_seg * potential(clearance, gradient ? &dphi : nullptr);

      Vec2 grad_velocity = length_weight * 2.0 * n_seg * w * velocity;
      const Vec2 grad_point = lambda * w / n_seg * dphi * distance_gradient;
      Vec2 grad_acceleration = Vec2::Zero();

      if (with_curvature) {
        const auto& f2 = basis_d2_[q];
        const Vec2 acceleration = f2[0] * cp[j] + f2[1] * cp[j + 1] + f2[2] * cp[j + 2] + f2[3] * cp[j + 3];
        const double speed2 = velocity.squaredNorm();
        if (speed2 > 1e-12) {
          const double c = cross(velocity, acceleration);
          const double kappa = c / std::pow(speed2, 1.5);
          const double excess = std::abs(kappa) / kappa_max - 1.0;  // relative: K is scale-free
          if (excess > 0.0) {
            e.curvature += w / n_seg * excess * excess;
            if (gradient) {
              // d kappa / d velocity and d kappa / d acceleration for kappa = c / |v|^3.
              const double scale =
                  options_.curvature_weight * w / n_seg * 2.0 * excess * (kappa > 0 ? 1.0 : -1.0) / kappa_max;
              const Vec2 dc_dv(acceleration.y(), -acceleration.x()), dc_da(-velocity.y(), velocity.x());
              const Vec2 dk_dv = dc_dv / std::pow(speed2, 1.5) - 3.0 * c / std::pow(speed2, 2.5) * velocity;
              const Vec2 dk_da = dc_da / std::pow(speed2, 1.5);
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

bool BSplineOptimizer::verify(const BSpline2d& spline, std::vector<Vec2>* chord_points) const {
  const Footprint& robot = world_->robot();
  // A disk centred on the reference point does not change when it turns.
  const double turn_radius = robot.is_disk() ? 0.0 : robot.bounding_radius();
  const double tolerance = options_.verification_tolerance;
  if (chord_points) chord_points->assign(1, spline.position(0.0));

  // Checks the chord over [ua, ub] of a segment whose |C''| is at most m2; splits it when the
  // heading bound of a turning rectangle needs a shorter chord.
  std::function<bool(double, double, double, int)> chord_ok = [&](double ua, double ub, double m2,
                                                                  int depth) {
    const double du = ub - ua;
    double margin = du * du * m2 / 8.0;
    if (turn_radius > 0.0) {
      const double slowest =
          std::min(spline.first_derivative(ua).norm(), spline.first_derivative(ub).norm()) - 0.5 * du * m2;
      const double turn_bound = slowest > 0.0 ? du * m2 / slowest : std::numeric_limits<double>::infinity();
      if (turn_bound > 0.25) {
        if (depth >= 12) return false;
        const double mid = 0.5 * (ua + ub);
        return chord_ok(ua, mid, m2, depth + 1) && chord_ok(mid, ub, m2, depth + 1);
      }
      // The interpolated heading stays within 2 * turn_bound of the curve's.
      margin += 2.0 * turn_bound * turn_radius;
    }
    if (!world_->is_motion_valid(pose_on(spline, ua), pose_on(spline, ub), margin)) return false;
    if (chord_points) chord_points->push_back(spline.position(ub));
    return true;
  };

  for (int j = 0; j < spline.num_segments(); ++j) {
    const double m2 = spline.max_second_derivative_on_segment(j);
    const int chords = std::max(1, static_cast<int>(std::ceil(std::sqrt(m2 / (8.0 * tolerance)))));
    for (int k = 0; k < chords; ++k)
      if (!chord_ok(j + static_cast<double>(k) / chords, j + static_cast<double>(k + 1) / chords, m2, 0))
        return false;
  }
  return true;
}

BSplineOptimizationResult BSplineOptimizer::optimize(const std::vector<Vec2>& path,
                                                     std::optional<double> start_heading,
                                                     std::optional<double> goal_heading) const {
  // The input must be safe to fall back on: each edge at its own heading, turning in place at nodes.
  double reference_length = 0.0;  // the input's length: L / reference_length^2 is scale-free
  {
    std::vector<Vec2> nodes;
    for (const Vec2& p : path) {
      if (!p.allFinite())
        throw std::invalid_argument("BSplineOptimizer::optimize: a path point is not finite");
      if (nodes.empty() || (p - nodes.back()).norm() > 1e-9) nodes.push_back(p);
    }
    if (nodes.size() < 2)
      throw std::invalid_argument("BSplineOptimizer::optimize: the path needs at least two distinct points");
    double previous_heading =
        start_heading.value_or(std::atan2(nodes[1].y() - nodes[0].y(), nodes[1].x() - nodes[0].x()));
    for (size_t i = 1; i < nodes.size(); ++i) {
      const Vec2 d = nodes[i] - nodes[i - 1];
      const double heading = std::atan2(d.y(), d.x());
      const Pose2 turned{nodes[i - 1].x(), nodes[i - 1].y(), heading};
      if (!world_->is_motion_valid({nodes[i - 1].x(), nodes[i - 1].y(), previous_heading}, turned) ||
          !world_->is_motion_valid(turned, {nodes[i].x(), nodes[i].y(), heading}))
        throw std::invalid_argument("BSplineOptimizer::optimize: the input path collides on edge " +
                                    std::to_string(i - 1) + " (nothing safe to return)");
      previous_heading = heading;
      reference_length += d.norm();
    }
  }

  BSplineOptimizationResult result;
  double spacing = options_.control_point_spacing, lambda = options_.lambda;
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    if (attempt > 0) {
      spacing *= options_.spacing_shrink;
      lambda *= options_.lambda_growth;
    }
    ControlPointOptions cp_options;
    cp_options.max_spacing = spacing;
    cp_options.equal_spacing = options_.equal_control_spacing;
    cp_options.start_heading = start_heading;
    cp_options.goal_heading = goal_heading;
    cp_options.heading_lead = options_.heading_lead;
    ClampedControlPoints control = clamped_control_points(path, cp_options);

    Problem problem{this, &control, {}, lambda, reference_length, 0, {}};
    std::vector<double> x;
    for (size_t i = 0; i < control.points.size(); ++i)
      if (control.free[i]) {
        problem.free_index.push_back(i);
        x.push_back(control.points[i].x());
        x.push_back(control.points[i].y());
      }
    const std::vector<Vec2> initial_points = control.points;
    result.initial_energy = energy(initial_points, lambda, reference_length);
    result.solver_status = "NO_FREE_POINTS";
    if (!x.empty()) {
      nlopt::opt solver(to_nlopt(options_.solver), static_cast<unsigned>(x.size()));
      if (options_.solver == BSplineSolver::Lbfgs) solver.set_vector_storage(10);
      const Bounds2& b = world_->bounds();
      std::vector<double> lower(x.size()), upper(x.size());
      for (size_t k = 0; k < x.size(); k += 2) {
        lower[k] = b.min.x(), lower[k + 1] = b.min.y();
        upper[k] = b.max.x(), upper[k + 1] = b.max.y();
      }
      solver.set_lower_bounds(lower);
      solver.set_upper_bounds(upper);
      solver.set_min_objective(objective, &problem);
      solver.set_maxeval(options_.max_evaluations);
      solver.set_ftol_rel(options_.relative_tolerance);
      double best = 0.0;
      try {
        result.solver_status = nlopt_result_name(solver.optimize(x, best));
      } catch (const nlopt::roundoff_limited&) {
        result.solver_status = "ROUNDOFF_LIMITED";  // x holds the best point found
      } catch (const std::exception& error) {
        result.solver_status = std::string("FAILED: ") + error.what();
      }
      problem.unpack(x.data());
      // A failed solve may leave x anywhere; then fall back to the initial control points,
      // which verify may still accept.
      if (!std::isfinite(energy(control.points, lambda, reference_length).total))
        control.points = initial_points;
    }
    result.attempts = attempt + 1;
    result.evaluations += problem.evaluations;
    result.lambda = lambda;
    result.final_energy = energy(control.points, lambda, reference_length);

    BSpline2d spline(control.points);
    std::vector<Vec2> chords;
    if (verify(spline, &chords)) {
      result.outcome = attempt == 0 ? SmoothingOutcome::Optimized : SmoothingOutcome::OptimizedAfterRetry;
      result.spline = std::move(spline);
      result.path = std::move(chords);
      return result;
    }
  }
  result.outcome = SmoothingOutcome::ReturnedInput;
  result.path = path;
  return result;
}

}  // namespace amrrt
