#include "amrrt/path_optimization/path_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace amrrt {

std::vector<Vec2> resample_polyline(const std::vector<Vec2>& polyline, double spacing) {
  if (polyline.empty()) throw std::invalid_argument("resample_polyline: the polyline is empty");
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("resample_polyline: spacing must be positive and finite");
  for (size_t i = 0; i < polyline.size(); ++i)
    if (!polyline[i].allFinite())
      throw std::invalid_argument("resample_polyline: point " + std::to_string(i) + " is not finite");

  double total = 0.0;
  for (size_t i = 1; i < polyline.size(); ++i) total += (polyline[i] - polyline[i - 1]).norm();
  std::vector<Vec2> out{polyline.front()};
  if (total <= 1e-9) return out;

  // Walk the edges once; `edge_start` is the arc length at polyline[edge].
  size_t edge = 1;
  double edge_start = 0.0;
  for (int k = 1;; ++k) {
    const double target = k * spacing;
    if (!(target < total - 1e-9)) break;
    double edge_length = (polyline[edge] - polyline[edge - 1]).norm();
    while (edge_start + edge_length < target && edge + 1 < polyline.size()) {
      edge_start += edge_length;
      ++edge;
      edge_length = (polyline[edge] - polyline[edge - 1]).norm();
    }
    const double fraction =
        edge_length > 0.0 ? std::clamp((target - edge_start) / edge_length, 0.0, 1.0) : 0.0;
    out.push_back(polyline[edge - 1] + fraction * (polyline[edge] - polyline[edge - 1]));
  }
  out.push_back(polyline.back());
  return out;
}

PathMetrics compute_path_metrics(const std::vector<Vec2>& polyline, const CollisionWorld* world,
                                 double spacing) {
  const std::vector<Vec2> points = resample_polyline(polyline, spacing);
  PathMetrics m;
  m.spacing = spacing;
  for (size_t i = 1; i < polyline.size(); ++i) m.length += (polyline[i] - polyline[i - 1]).norm();

  double total_turn = 0.0, curvature_sum = 0.0;
  int curvature_count = 0;
  for (size_t i = 1; i + 1 < points.size(); ++i) {
    const Vec2 in = points[i] - points[i - 1], out = points[i + 1] - points[i];
    const double turn = std::abs(std::atan2(cross(in, out), in.dot(out)));  // in [0, pi]
    total_turn += turn;
    m.max_heading_change = std::max(m.max_heading_change, turn);
    if (turn > 0.5 * M_PI) {
      ++m.cusps;
      continue;
    }
    // Menger curvature: the inverse radius of the circle through the three points.
    const double chord = (points[i + 1] - points[i - 1]).norm();
    const double kappa = chord > 0.0 ? 2.0 * std::sin(turn) / chord : 0.0;
    m.max_curvature = std::max(m.max_curvature, kappa);
    curvature_sum += kappa;
    ++curvature_count;
  }
  m.mean_curvature = curvature_count > 0 ? curvature_sum / curvature_count : 0.0;
  m.angle_over_length = m.length > 0.0 ? total_turn / m.length : 0.0;

  if (world != nullptr) {
    double min_clearance = std::numeric_limits<double>::infinity(), clearance_sum = 0.0;
    double heading = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      if (i + 1 < points.size()) {
        const Vec2 d = points[i + 1] - points[i];
        heading = std::atan2(d.y(), d.x());
      }
      const double c = world->clearance(Pose2{points[i].x(), points[i].y(), heading});
      min_clearance = std::min(min_clearance, c);
      clearance_sum += c;
    }
    m.min_clearance = min_clearance;
    m.mean_clearance = clearance_sum / static_cast<double>(points.size());
  }
  return m;
}

}  // namespace amrrt
