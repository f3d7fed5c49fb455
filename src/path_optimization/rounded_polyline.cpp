#include "amrrt/path_optimization/rounded_polyline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "support/checked_int.hpp"

namespace amrrt {
namespace {

// Halvings of a corner's tangent length before it is left sharp (1/256 of the longest).
constexpr int kMaxHalvings = 8;
constexpr double kMinTurn = 1e-9;
constexpr double kMaxStepTurn = 0.05;  // rad between arc samples

Vec2 left_normal(const Vec2& u) { return {-u.y(), u.x()}; }
double direction(const Vec2& u) { return std::atan2(u.y(), u.x()); }

// The arc of a corner at `vertex` between unit directions u_in and u_out (signed turn), with tangent
// length `tangent`: samples from its entry to its exit point, at most `spacing` apart, and the arc's
// signed curvature.
struct Arc {
  std::vector<Pose2> poses;
  double curvature = 0.0;
};

// Samples of an arc after its entry: at most `spacing` and kMaxStepTurn apart. A chord's direction is
// within half a step's turn of the arc's tangent at its samples.
int arc_steps(double turn, double radius, double spacing) {
  return std::max(
      1, detail::checked_int(std::ceil(std::abs(turn) * std::max(radius / spacing, 1.0 / kMaxStepTurn)),
                             "rounded_polyline: steps of an arc"));
}

// The radius of the arc tangent to both sides of a corner turning by `turn` (signed) at `tangent` from it.
double corner_radius(double turn, double tangent) { return tangent / std::tan(0.5 * std::abs(turn)); }

Arc corner_arc(const Vec2& vertex, const Vec2& u_in, double turn, double tangent, double spacing) {
  const double radius = corner_radius(turn, tangent);
  const Vec2 entry = vertex - tangent * u_in;
  const double side = turn > 0.0 ? 1.0 : -1.0;
  const Vec2 normal = side * left_normal(u_in);  // towards the centre
  const double heading0 = direction(u_in);
  const int steps = arc_steps(turn, radius, spacing);
  Arc arc;
  arc.curvature = side / radius;
  for (int j = 0; j <= steps; ++j) {
    // From the entry point, r sin(a) along and r (1 - cos(a)) = 2 r sin^2(a / 2) across: exact also for
    // a huge radius (a nearly straight corner), where centre + r (cos, sin) would cancel.
    const double a = std::abs(turn) * j / steps, half = std::sin(0.5 * a);
    const Vec2 p = entry + radius * std::sin(a) * u_in + 2.0 * radius * half * half * normal;
    arc.poses.push_back({p.x(), p.y(), heading0 + side * a});
  }
  return arc;
}

bool arc_free(const CollisionWorld& world, const Arc& arc) {
  for (std::size_t j = 1; j < arc.poses.size(); ++j)
    if (!world.is_motion_valid(arc.poses[j - 1], arc.poses[j])) return false;
  return true;
}

// The path's points without repeats, checked as round_corners documents.
std::vector<Vec2> distinct_points(const std::vector<Vec2>& path, double spacing) {
  if (path.size() < 2) throw std::invalid_argument("round_corners: the path needs at least two points");
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("round_corners: spacing must be positive and finite");
  std::vector<Vec2> p;
  for (const Vec2& q : path) {
    if (!q.allFinite()) throw std::invalid_argument("round_corners: a path point is not finite");
    if (p.empty() || (q - p.back()).norm() > 1e-12) p.push_back(q);
  }
  return p;
}

// The corner at p[i]: the unit directions in and out, the signed turn and the first tangent length.
struct Corner {
  Vec2 u_in, u_out;
  double turn = 0.0, tangent = 0.0;
  bool roundable() const { return std::abs(turn) >= kMinTurn && std::abs(turn) < M_PI - 1e-6; }
};

Corner corner_at(const std::vector<Vec2>& p, std::size_t i) {
  const Vec2 d_in = p[i] - p[i - 1], d_out = p[i + 1] - p[i];
  Corner c{d_in.normalized(), d_out.normalized()};
  c.turn = std::atan2(cross(c.u_in, c.u_out), c.u_in.dot(c.u_out));
  c.tangent = 0.5 * std::min(d_in.norm(), d_out.norm());
  return c;
}

}  // namespace

RoundingEstimate estimate_rounding(const CollisionWorld& world, const std::vector<Vec2>& path, double spacing,
                                   const StopCondition& clock, std::size_t timed_checks) {
  const std::vector<Vec2> p = distinct_points(path, spacing);
  RoundingEstimate estimate;
  std::vector<Pose2> timed;  // the first arcs' samples, in order, until timed_checks + 1
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Corner c = corner_at(p, i);
    if (!c.roundable()) continue;
    estimate.first_arc_checks +=
        static_cast<std::size_t>(arc_steps(c.turn, corner_radius(c.turn, c.tangent), spacing));
    if (timed.size() <= timed_checks) {
      const Arc arc = corner_arc(p[i], c.u_in, c.turn, c.tangent, spacing);
      timed.insert(timed.end(), arc.poses.begin(), arc.poses.end());
    }
  }
  if (timed.size() < 2 || timed_checks == 0) return estimate;
  const std::size_t checks = std::min(timed_checks, timed.size() - 1);
  const auto begin = clock.now();
  for (std::size_t j = 1; j <= checks; ++j) (void)world.is_motion_valid(timed[j - 1], timed[j]);
  estimate.seconds_per_check =
      std::chrono::duration<double>(clock.now() - begin).count() / static_cast<double>(checks);
  return estimate;
}

RoundedPolyline round_corners(const CollisionWorld& world, const std::vector<Vec2>& path, double spacing) {
  const std::vector<Vec2> p = distinct_points(path, spacing);
  RoundedPolyline out;
  out.points.push_back(p.front());
  out.curvature.push_back(0.0);
  const std::size_t n = p.size();
  if (n < 2) return out;

  // Each corner's turn, its arc's tangent length (0: sharp or no corner) and the arc itself.
  std::vector<double> turns(n, 0.0), tangent(n, 0.0);
  std::vector<Arc> arcs(n);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Corner c = corner_at(p, i);
    const double turn = turns[i] = c.turn;
    if (std::abs(turn) < kMinTurn) continue;
    double t = c.tangent;
    for (int k = 0; k <= kMaxHalvings && c.roundable(); ++k, t *= 0.5) {
      Arc arc = corner_arc(p[i], c.u_in, turn, t, spacing);
      if (arc_free(world, arc)) {
        tangent[i] = t;
        arcs[i] = std::move(arc);
        break;
      }
    }
    if (tangent[i] > 0.0)
      ++out.rounded_corners;
    else
      ++out.sharp_corners;
  }

  // Straight from the current last sample to `to`, samples at most `spacing` apart.
  const auto line_to = [&](const Vec2& to, double end_curvature) {
    const Vec2 from = out.points.back();
    if ((to - from).norm() < 1e-9) {  // arcs of neighbouring corners meet here
      if (std::abs(end_curvature) > std::abs(out.curvature.back())) out.curvature.back() = end_curvature;
      return;
    }
    const int steps =
        std::max(1, detail::checked_int(std::ceil((to - from).norm() / spacing), "rounded_polyline: steps"));
    for (int j = 1; j <= steps; ++j) {
      out.points.push_back(from + (to - from) * (static_cast<double>(j) / steps));
      out.curvature.push_back(j == steps ? end_curvature : 0.0);
    }
  };
  for (std::size_t i = 1; i < n; ++i) {
    if (i + 1 == n) {
      line_to(p[i], 0.0);
    } else if (tangent[i] > 0.0) {
      const Arc& arc = arcs[i];
      line_to(arc.poses.front().position(), arc.curvature);
      for (std::size_t j = 1; j < arc.poses.size(); ++j) {
        out.points.push_back(arc.poses[j].position());
        out.curvature.push_back(arc.curvature);
      }
    } else {
      line_to(p[i], std::abs(turns[i]) < kMinTurn ? 0.0 : std::copysign(kSharpCornerCurvature, turns[i]));
    }
  }
  return out;
}

}  // namespace amrrt
