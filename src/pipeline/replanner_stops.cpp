#include "replanner_stops.hpp"

#include <algorithm>
#include <cmath>

namespace amrrt::replan {

namespace {

Shape grown_footprint(const Footprint& f, const Pose2& at, double grow) {
  if (f.is_disk()) return Circle{at.position(), f.radius + grow};
  return OrientedBox{at.to_world(f.center_offset), f.length + 2.0 * grow, f.width + 2.0 * grow, at.heading};
}

// How far (metres) `f` moving between two poses sweeps beyond its footprint at the first, at most.
double swept_beyond(const Footprint& f, const Pose2& a, const Pose2& b) {
  return (b.position() - a.position()).norm() +
         std::abs(wrap_angle(b.heading - a.heading)) * f.bounding_radius();
}

// `bounds` widened to hold the box [lo, hi] with `room` to spare.
Bounds2 widened_bounds(Bounds2 bounds, const Vec2& lo, const Vec2& hi, double room) {
  bounds.min = bounds.min.cwiseMin(lo) - Vec2::Constant(room);
  bounds.max = bounds.max.cwiseMax(hi) + Vec2::Constant(room);
  return bounds;
}

}  // namespace

double predicted_motion(const DynamicObstacle& obstacle, double t, double horizon) {
  constexpr double kSampleStep = 0.5;
  const Pose2 start = obstacle.trajectory.pose_at(t);
  double moved = 0.0;
  for (double dt = kSampleStep; dt < horizon + kSampleStep; dt += kSampleStep)
    moved = std::max(moved, swept_beyond(obstacle.footprint, start,
                                         obstacle.trajectory.pose_at(t + std::min(dt, horizon))));
  return moved;
}

bool standing_is_safe(const Bounds2& bounds, const Footprint& robot, const Pose2& pose, double t,
                      const std::vector<DynamicObstacle>& predictions, double horizon,
                      double danger_distance) {
  constexpr double kStep = 0.1;
  std::vector<StaticObstacle> samples;
  for (const DynamicObstacle& obstacle : predictions) {
    for (double dt = 0.0; dt <= horizon + 1e-9; dt += kStep) {
      const Pose2 at = obstacle.trajectory.pose_at(t + dt),
                  next = obstacle.trajectory.pose_at(t + dt + kStep);
      samples.push_back(
          {grown_footprint(obstacle.footprint, at, 0.5 * swept_beyond(obstacle.footprint, at, next)),
           obstacle.name});
    }
  }
  if (samples.empty()) return true;
  const double room = danger_distance + robot.bounding_radius() + 1.0;
  return CollisionWorld(widened_bounds(bounds, pose.position(), pose.position(), room), robot, samples)
      .is_valid(pose, danger_distance);
}

std::optional<double> standing_obstacle_stop(const ReferenceLine& line, const Bounds2& bounds,
                                             const Footprint& robot, double from_s, double until_s, double t,
                                             const std::vector<DynamicObstacle>& predictions, double horizon,
                                             double danger_distance, double grid_offset) {
  constexpr double kProbe = 0.25, kResolution = 0.01;
  until_s = std::min(until_s, line.length());
  if (!(until_s > from_s)) return std::nullopt;
  std::vector<StaticObstacle> still;
  for (const DynamicObstacle& obstacle : predictions) {
    const double moved = predicted_motion(obstacle, t, horizon);
    if (moved <= kStandingStill)
      still.push_back(
          {grown_footprint(obstacle.footprint, obstacle.trajectory.pose_at(t), moved), obstacle.name});
  }
  if (still.empty()) return std::nullopt;
  Vec2 lo = line.pose_at(from_s).position(), hi = lo;
  for (double s = from_s; s < until_s + kProbe; s += kProbe) {
    const Vec2 p = line.pose_at(std::min(s, until_s)).position();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const CollisionWorld world(widened_bounds(bounds, lo, hi, danger_distance + robot.bounding_radius() + 1.0),
                             robot, still);
  const auto free = [&](double s) { return world.is_valid(line.pose_at(s), danger_distance); };
  if (!free(from_s)) return std::nullopt;
  // Grid points s = k x kResolution - grid_offset: the same stop from every cycle along the same path.
  const auto grid = [&](double k) { return k * kResolution - grid_offset; };
  const double step = std::round(kProbe / kResolution);
  double clear = std::floor((from_s + grid_offset) / kResolution);  // free (at or behind from_s)
  for (double k = clear + step;; k += step) {
    const bool last = grid(k) >= until_s;
    if (!free(std::min(grid(k), until_s))) {
      double blocked = k;  // bisection between the last free probe and the first blocked one
      while (blocked - clear > 1.0) {
        const double middle = std::floor(0.5 * (clear + blocked));
        (free(grid(middle)) ? clear : blocked) = middle;
      }
      return std::max(from_s, grid(clear));
    }
    if (last) return std::nullopt;
    clear = k;
  }
}

void path_until(const std::vector<Vec2>& path, const std::vector<double>& curvature, double s,
                std::vector<Vec2>& out, std::vector<double>& out_curvature) {
  out = {path.front()};
  out_curvature.clear();
  if (!curvature.empty()) out_curvature.push_back(curvature.front());
  double at = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double length = (path[i] - path[i - 1]).norm();
    if (at + length >= s) {
      const double w = length > 0.0 ? (s - at) / length : 1.0;
      out.push_back(path[i - 1] + w * (path[i] - path[i - 1]));
      if (!curvature.empty())
        out_curvature.push_back(curvature[i - 1] + w * (curvature[i] - curvature[i - 1]));
      return;
    }
    at += length;
    out.push_back(path[i]);
    if (!curvature.empty()) out_curvature.push_back(curvature[i]);
  }
}

}  // namespace amrrt::replan
