#pragma once
/// @file
/// Uniform cubic B-spline curves in the plane (paper section 3.2, Eq. 7-10), header-only on Eigen.
///
/// A curve with control points P_0 .. P_{n-1} (n >= 4) has n - 3 segments. The curve parameter
/// u runs over [0, n - 3]; on segment j = floor(u) (the last segment also takes u = n - 3) with
/// local parameter t = u - j in [0, 1],
///
///     C(u) = f_0(t) P_j + f_1(t) P_{j+1} + f_2(t) P_{j+2} + f_3(t) P_{j+3},        (Eq. 8)
///
/// with the basis of Eq. 10. This is the paper's Eq. 8-9 with its control points renumbered
/// from 0 (the paper's phi_{-1} is P_0 here) and s * sigma = u. Derivatives are with respect
/// to u (metres per unit parameter); heading and curvature are geometric and do not depend on
/// the parametrisation.
///
/// Units: metres and radians, world frame (x right, y up, headings counter-clockwise from +x).
/// Templated on the scalar so that the same code evaluates with double, float or an automatic
/// differentiation type; `BSpline2d` is the double instance every stage uses.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace amrrt {

/// The four uniform cubic B-spline basis functions of Eq. 10 and their derivatives in t.
/// For every t they sum to 1 (partition of unity); their derivatives sum to 0.
template <typename Scalar>
struct CubicBSplineBasis {
  /// f_0 .. f_3 at local parameter t in [0, 1].
  static std::array<Scalar, 4> values(const Scalar& t) {
    const Scalar s = Scalar(1) - t, t2 = t * t, t3 = t2 * t;
    return {s * s * s / Scalar(6), (Scalar(3) * t3 - Scalar(6) * t2 + Scalar(4)) / Scalar(6),
            (-Scalar(3) * t3 + Scalar(3) * t2 + Scalar(3) * t + Scalar(1)) / Scalar(6), t3 / Scalar(6)};
  }
  /// d f_k / dt.
  static std::array<Scalar, 4> first_derivatives(const Scalar& t) {
    const Scalar s = Scalar(1) - t, t2 = t * t;
    return {-s * s / Scalar(2), (Scalar(3) * t2 - Scalar(4) * t) / Scalar(2),
            (-Scalar(3) * t2 + Scalar(2) * t + Scalar(1)) / Scalar(2), t2 / Scalar(2)};
  }
  /// d^2 f_k / dt^2.
  static std::array<Scalar, 4> second_derivatives(const Scalar& t) {
    return {Scalar(1) - t, Scalar(3) * t - Scalar(2), Scalar(1) - Scalar(3) * t, t};
  }
};

/// A planar uniform cubic B-spline (see the file comment for the parametrisation).
template <typename Scalar>
class UniformCubicBSpline {
 public:
  using Point = Eigen::Matrix<Scalar, 2, 1>;

  /// @throws std::invalid_argument for fewer than 4 control points or a non-finite coordinate.
  explicit UniformCubicBSpline(std::vector<Point> control_points)
      : control_points_(std::move(control_points)) {
    if (control_points_.size() < 4)
      throw std::invalid_argument("UniformCubicBSpline: needs at least 4 control points, got " +
                                  std::to_string(control_points_.size()));
    for (size_t i = 0; i < control_points_.size(); ++i) {
      using std::isfinite;
      if (!isfinite(control_points_[i].x()) || !isfinite(control_points_[i].y()))
        throw std::invalid_argument("UniformCubicBSpline: control point " + std::to_string(i) +
                                    " is not finite");
    }
  }

  const std::vector<Point>& control_points() const { return control_points_; }
  /// Number of polynomial segments, n - 3.
  int num_segments() const { return static_cast<int>(control_points_.size()) - 3; }
  /// Upper end of the parameter domain [0, num_segments()].
  Scalar max_parameter() const { return Scalar(num_segments()); }

  /// The segment index j and local parameter t of u; u is clamped to [0, max_parameter()].
  std::pair<int, Scalar> segment_of(const Scalar& u) const {
    using std::floor;
    const Scalar clamped = std::clamp(u, Scalar(0), max_parameter());
    int j = static_cast<int>(floor(clamped));
    j = std::min(j, num_segments() - 1);
    return {j, clamped - Scalar(j)};
  }

  /// C(u), metres. u is clamped to the domain.
  Point position(const Scalar& u) const { return combine(u, CubicBSplineBasis<Scalar>::values); }
  /// dC/du, metres per unit parameter.
  Point first_derivative(const Scalar& u) const {
    return combine(u, CubicBSplineBasis<Scalar>::first_derivatives);
  }
  /// d^2C/du^2, metres per unit parameter squared.
  Point second_derivative(const Scalar& u) const {
    return combine(u, CubicBSplineBasis<Scalar>::second_derivatives);
  }

  /// Direction of travel at u, radians in (-pi, pi]. Where the curve is momentarily stationary
  /// (dC/du = 0, a cusp) the direction of d^2C/du^2 is used, which is the limit of the tangent
  /// as u approaches from above.
  Scalar heading(const Scalar& u) const {
    using std::atan2;
    const Point d = first_derivative(u);
    if (d.squaredNorm() > Scalar(0)) return atan2(d.y(), d.x());
    const Point dd = second_derivative(u);
    return atan2(dd.y(), dd.x());
  }

  /// Signed curvature at u, 1/metres, positive when turning counter-clockwise. Where the curve
  /// is stationary (dC/du = 0) the curvature is unbounded: +infinity is returned.
  Scalar curvature(const Scalar& u) const {
    using std::pow;
    const Point d = first_derivative(u), dd = second_derivative(u);
    const Scalar speed2 = d.squaredNorm();
    if (!(speed2 > Scalar(0))) return std::numeric_limits<Scalar>::infinity();
    const Scalar cross = d.x() * dd.y() - d.y() * dd.x();
    return cross / pow(speed2, Scalar(1.5));
  }

  /// Bound on |d^2C/du^2| over segment j: the second derivative is linear in t there, so its
  /// norm is largest at an end of the segment. @pre 0 <= j < num_segments().
  Scalar max_second_derivative_on_segment(int j) const {
    const auto& p = control_points_;
    const Point at_start = p[j] - Scalar(2) * p[j + 1] + p[j + 2];
    const Point at_end = p[j + 1] - Scalar(2) * p[j + 2] + p[j + 3];
    using std::max;
    return max(at_start.norm(), at_end.norm());
  }

  /// Arc length of the curve between parameters u0 <= u1 (clamped to the domain), metres,
  /// by 8-point Gauss-Legendre quadrature on every sub-interval of at most 1/4 segment
  /// (relative error about 1e-9 on smooth stretches; larger, up to about 1e-6, where the curve
  /// is nearly stationary, because |dC/du| is not smooth there).
  Scalar arc_length(const Scalar& u0, const Scalar& u1) const {
    const Scalar a = std::clamp(u0, Scalar(0), max_parameter()),
                 b = std::clamp(u1, Scalar(0), max_parameter());
    if (!(b > a)) return Scalar(0);
    using std::ceil;
    const int pieces = std::max(1, static_cast<int>(ceil((b - a) * Scalar(kPiecesPerSegment))));
    const Scalar h = (b - a) / Scalar(pieces);
    Scalar total(0);
    for (int i = 0; i < pieces; ++i) total += speed_integral(a + Scalar(i) * h, a + Scalar(i + 1) * h);
    return total;
  }
  /// Arc length of the whole curve, metres.
  Scalar arc_length() const { return arc_length(Scalar(0), max_parameter()); }

  /// Parameters u_0 = 0 < u_1 < ... < u_m = max_parameter() such that the arc length between
  /// consecutive ones is `spacing` metres, except the last interval, which is the remainder
  /// (in (0, spacing]; a remainder below 1e-9 m merges into the previous interval).
  /// Each u_i is found by Newton steps on the arc-length function, safeguarded by bisection,
  /// to within 1e-10 m of arc length.
  /// @throws std::invalid_argument for a spacing that is not positive and finite.
  std::vector<Scalar> arc_length_parameters(const Scalar& spacing) const {
    using std::isfinite;
    if (!(spacing > Scalar(0)) || !isfinite(spacing))
      throw std::invalid_argument(
          "UniformCubicBSpline::arc_length_parameters: spacing must be positive and finite");
    // Cumulative arc length at the quarter-segment knots gives a bracket for every target.
    const int pieces = num_segments() * kPiecesPerSegment;
    const Scalar h = max_parameter() / Scalar(pieces);
    std::vector<Scalar> knot_length(pieces + 1, Scalar(0));
    for (int i = 0; i < pieces; ++i)
      knot_length[i + 1] = knot_length[i] + speed_integral(Scalar(i) * h, Scalar(i + 1) * h);
    const Scalar total = knot_length.back();

    std::vector<Scalar> params{Scalar(0)};
    for (int k = 1;; ++k) {
      const Scalar target = Scalar(k) * spacing;
      if (!(target < total - Scalar(1e-9))) break;
      const int piece = static_cast<int>(std::upper_bound(knot_length.begin(), knot_length.end(), target) -
                                         knot_length.begin()) -
                        1;
      Scalar lo = Scalar(piece) * h, hi = Scalar(piece + 1) * h;
      const Scalar piece_start = lo, base = knot_length[piece];
      Scalar u = lo + (hi - lo) * (target - base) / (knot_length[piece + 1] - base);
      for (int iter = 0; iter < 60; ++iter) {
        const Scalar error = base + speed_integral(piece_start, u) - target;
        if (error > Scalar(0))
          hi = u;
        else
          lo = u;
        using std::abs;
        if (abs(error) < Scalar(1e-10)) break;
        const Scalar speed = first_derivative(u).norm();
        Scalar next = speed > Scalar(0) ? u - error / speed : (lo + hi) / Scalar(2);
        if (!(next > lo && next < hi)) next = (lo + hi) / Scalar(2);
        u = next;
      }
      params.push_back(u);
    }
    params.push_back(max_parameter());
    return params;
  }

  /// Points of the curve at the parameters of arc_length_parameters(spacing): the first is
  /// C(0), the last C(max_parameter()), consecutive points `spacing` metres apart along the
  /// curve (the last interval is the remainder). @throws std::invalid_argument as there.
  std::vector<Point> resample(const Scalar& spacing) const {
    std::vector<Point> points;
    for (const Scalar& u : arc_length_parameters(spacing)) points.push_back(position(u));
    return points;
  }

 private:
  static constexpr int kPiecesPerSegment = 4;

  template <typename BasisFn>
  Point combine(const Scalar& u, BasisFn basis) const {
    const auto [j, t] = segment_of(u);
    const std::array<Scalar, 4> f = basis(t);
    return f[0] * control_points_[j] + f[1] * control_points_[j + 1] + f[2] * control_points_[j + 2] +
           f[3] * control_points_[j + 3];
  }

  // Integral of |dC/du| over [a, b] by 8-point Gauss-Legendre. Used on sub-intervals of at most
  // a quarter segment, where the integrand is smooth unless the curve has a cusp.
  Scalar speed_integral(const Scalar& a, const Scalar& b) const {
    static constexpr std::array<double, 4> nodes = {0.1834346424956498, 0.5255324099163290,
                                                    0.7966664774136267, 0.9602898564975363};
    static constexpr std::array<double, 4> weights = {0.3626837833783620, 0.3137066458778873,
                                                      0.2223810344533745, 0.1012285362903763};
    const Scalar mid = (a + b) / Scalar(2), half = (b - a) / Scalar(2);
    Scalar sum(0);
    for (size_t i = 0; i < nodes.size(); ++i) {
      sum += Scalar(weights[i]) * (first_derivative(mid - half * Scalar(nodes[i])).norm() +
                                   first_derivative(mid + half * Scalar(nodes[i])).norm());
    }
    return sum * half;
  }

  std::vector<Point> control_points_;
};

/// The double-precision spline every stage uses.
using BSpline2d = UniformCubicBSpline<double>;

/// How a path becomes control points (paper Eq. 7: the control points are the path's nodes;
/// here optionally spread evenly along it instead, densified, and clamped at the ends).
struct ControlPointOptions {
  /// Longest distance between consecutive control points, metres (> 0): longer path edges get
  /// evenly spaced extra points, so that the curve can bend along them and follow them closely.
  double max_spacing = 0.5;
  /// true: the interior control points are spread at equal arc length along the whole path
  /// (ceil(length / max_spacing) pieces), dropping the nodes themselves, so that clusters of
  /// close nodes (common in RRT* paths) do not make near-stationary kinks in the curve.
  /// false: the path's nodes are kept (Eq. 7) and only edges longer than max_spacing are cut.
  bool equal_spacing = true;
  /// Heading the curve must leave the start with, radians; none leaves it free.
  std::optional<double> start_heading;
  /// Curvature the curve must leave the start with, 1/m, positive turning left; used only with a
  /// start_heading (none or 0: the mirrored phantom's zero curvature). The three first control
  /// points are then fixed from position, heading and curvature (C''(0) = kappa |C'(0)|^2 normal).
  std::optional<double> start_curvature;
  /// Heading the curve must arrive at the goal with, radians; none leaves it free.
  std::optional<double> goal_heading;
  /// Distance from the start (goal) of the control point placed along a given heading, metres
  /// (> 0); it is reduced to a third of the first (last) edge when that is shorter, so that it
  /// does not overtake the next node.
  double heading_lead = 0.25;
};

/// Clamped control points for a path and which of them an optimizer may move.
///
/// The points are [2 S - Q_1, S, Q_1, ..., Q_k, G, 2 G - Q_k] where S is the start, G the goal
/// and Q the densified interior points. With the mirrored ("phantom") end points the curve
/// interpolates S at u = 0 and G at u = max, leaves S towards Q_1 and arrives at G from Q_k,
/// with zero curvature at both ends: C(0) = (P_0 + 4 P_1 + P_2) / 6 = S, C'(0) = (P_2 - P_0)/2.
/// Where a heading is given, Q_1 (or Q_k) is a point `heading_lead` along it and is fixed.
/// With a start curvature too, the first three points are placed so that the curve starts at S
/// in that heading with that curvature (start_fixed; the first phantom is then not a mirror).
struct ClampedControlPoints {
  std::vector<Eigen::Vector2d> points;  ///< all control points, phantoms included (size >= 4)
  /// free[i]: the optimizer may move points[i]. The phantoms, S, G and heading points are not free.
  std::vector<bool> free;
  /// points[0..2] set from a start curvature (ControlPointOptions::start_curvature): not mirrored.
  bool start_fixed = false;

  /// Recomputes the two phantom points from their neighbours after interior points moved.
  void update_phantoms() {
    const size_t n = points.size();
    if (!start_fixed) points[0] = 2.0 * points[1] - points[2];
    points[n - 1] = 2.0 * points[n - 2] - points[n - 3];
  }
};

/// Builds clamped control points from a path's nodes (start first, goal last).
/// Consecutive duplicate nodes (closer than 1e-9 m) are merged.
/// @throws std::invalid_argument for a path with fewer than two distinct nodes, a non-finite
/// coordinate or heading, or a non-positive max_spacing or heading_lead.
inline ClampedControlPoints clamped_control_points(const std::vector<Eigen::Vector2d>& path,
                                                   const ControlPointOptions& options = {}) {
  using Vec = Eigen::Vector2d;
  if (!(options.max_spacing > 0.0) || !std::isfinite(options.max_spacing))
    throw std::invalid_argument("clamped_control_points: max_spacing must be positive and finite");
  if (!(options.heading_lead > 0.0) || !std::isfinite(options.heading_lead))
    throw std::invalid_argument("clamped_control_points: heading_lead must be positive and finite");
  for (const auto& h : {options.start_heading, options.goal_heading})
    if (h && !std::isfinite(*h)) throw std::invalid_argument("clamped_control_points: heading is not finite");
  if (options.start_curvature && !std::isfinite(*options.start_curvature))
    throw std::invalid_argument("clamped_control_points: start_curvature is not finite");
  std::vector<Vec> nodes;
  for (size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite())
      throw std::invalid_argument("clamped_control_points: path node " + std::to_string(i) +
                                  " is not finite");
    if (nodes.empty() || (path[i] - nodes.back()).norm() > 1e-9) nodes.push_back(path[i]);
  }
  if (nodes.size() < 2)
    throw std::invalid_argument("clamped_control_points: the path needs at least two distinct nodes");

  std::vector<Vec> dense{nodes.front()};
  if (options.equal_spacing) {
    double total = 0.0;
    for (size_t i = 1; i < nodes.size(); ++i) total += (nodes[i] - nodes[i - 1]).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(total / options.max_spacing)));
    const double step = total / pieces;
    size_t edge = 1;
    double edge_start = 0.0;
    for (int k = 1; k < pieces; ++k) {
      const double target = k * step;
      while (edge + 1 < nodes.size() && edge_start + (nodes[edge] - nodes[edge - 1]).norm() < target) {
        edge_start += (nodes[edge] - nodes[edge - 1]).norm();
        ++edge;
      }
      const double length = (nodes[edge] - nodes[edge - 1]).norm();
      const double fraction = std::clamp((target - edge_start) / length, 0.0, 1.0);
      dense.push_back(nodes[edge - 1] + fraction * (nodes[edge] - nodes[edge - 1]));
    }
    dense.push_back(nodes.back());
  } else {
    // Every edge longer than max_spacing is cut into equal pieces.
    for (size_t i = 1; i < nodes.size(); ++i) {
      const Vec a = nodes[i - 1], b = nodes[i];
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / options.max_spacing)));
      for (int k = 1; k <= pieces; ++k) dense.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
    }
  }

  ClampedControlPoints result;
  auto push = [&result](const Vec& p, bool is_free) {
    result.points.push_back(p);
    result.free.push_back(is_free);
  };
  const Vec start = dense.front(), goal = dense.back();
  push(start, false);  // phantom, set by update_phantoms
  push(start, false);
  if (options.start_heading) {
    const double lead = std::min(options.heading_lead, (dense[1] - start).norm() / 3.0);
    const Vec tangent(std::cos(*options.start_heading), std::sin(*options.start_heading));
    push(start + lead * tangent, false);
    if (options.start_curvature && *options.start_curvature != 0.0) {
      // C(0) = (P0 + 4 P1 + P2) / 6 = S, C'(0) = (P2 - P0) / 2 = lead T, C''(0) = P0 - 2 P1 + P2 = A
      // with A = kappa lead^2 N: kappa(0) = cross(C', C'') / |C'|^3 = kappa.
      const Vec a = *options.start_curvature * lead * lead * Vec(-tangent.y(), tangent.x());
      result.points[0] = start + a / 3.0 - lead * tangent;
      result.points[1] = start - a / 6.0;
      result.points[2] = start + a / 3.0 + lead * tangent;
      result.start_fixed = true;
    }
  }
  for (size_t i = 1; i + 1 < dense.size(); ++i) push(dense[i], true);
  if (options.goal_heading) {
    const double lead = std::min(options.heading_lead, (goal - dense[dense.size() - 2]).norm() / 3.0);
    push(goal - lead * Vec(std::cos(*options.goal_heading), std::sin(*options.goal_heading)), false);
  }
  push(goal, false);
  push(goal, false);  // phantom
  result.update_phantoms();
  return result;
}

}  // namespace amrrt
