#include "replanner_stops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "amrrt/path_planning/arc_path.hpp"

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

namespace {

// The obstacles standing still from t over `horizon` (moving at most kStandingStill), each footprint at t
// grown by what it moves.
std::vector<StaticObstacle> standing_obstacles(const std::vector<DynamicObstacle>& predictions, double t,
                                               double horizon) {
  std::vector<StaticObstacle> still;
  for (const DynamicObstacle& obstacle : predictions) {
    const double moved = predicted_motion(obstacle, t, horizon);
    if (moved <= kStandingStill)
      still.push_back(
          {grown_footprint(obstacle.footprint, obstacle.trajectory.pose_at(t), moved), obstacle.name});
  }
  return still;
}

}  // namespace

std::optional<double> standing_obstacle_stop(const ReferenceLine& line, const Bounds2& bounds,
                                             const Footprint& robot, double from_s, double until_s, double t,
                                             const std::vector<DynamicObstacle>& predictions, double horizon,
                                             double danger_distance, double grid_offset) {
  constexpr double kProbe = 0.25, kResolution = 0.01;
  until_s = std::min(until_s, line.length());
  if (!(until_s > from_s)) return std::nullopt;
  const std::vector<StaticObstacle> still = standing_obstacles(predictions, t, horizon);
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

namespace {

// The points of a shape (a circle's as the corners of its bounding square, conservative here).
std::vector<Vec2> outline(const Shape& shape) {
  if (const auto* c = std::get_if<Circle>(&shape))
    return {c->center + Vec2(c->radius, c->radius), c->center + Vec2(c->radius, -c->radius),
            c->center + Vec2(-c->radius, c->radius), c->center - Vec2(c->radius, c->radius)};
  return shape_vertices(shape);
}

// The S-curve of pull_out_length from `start` (`side` +1 left, -1 right) and the straight run after it
// up to `run` metres ahead of start (along its heading), as poses at most 0.1 m of arc apart.
std::vector<Pose2> pull_out_poses(const Pose2& start, double offset, double kappa, int side, double run) {
  const double radius = 1.0 / kappa;
  // Each arc turns by `turn`; beyond two radii sideways, quarter circles and a sideways straight between.
  const double turn = offset >= 2.0 * radius ? 0.5 * M_PI : std::acos(1.0 - 0.5 * offset / radius);
  const double sideways = std::max(0.0, offset - 2.0 * radius);
  ArcPath path{ArcSegment{start, side * kappa, turn * radius}};
  if (sideways > 0.0) path.push_back(ArcSegment{path.back().end(), 0.0, sideways});
  path.push_back(ArcSegment{path.back().end(), -side * kappa, turn * radius});
  const Pose2 straight{path.back().end().x, path.back().end().y, start.heading};
  const double done = (straight.position() - start.position()).dot(heading_vector(start.heading));
  if (run > done) path.push_back(ArcSegment{straight, 0.0, run - done});
  return sample_arc_path(path, 0.1);
}

}  // namespace

double pull_out_length(double offset, double kappa) {
  const double radius = 1.0 / kappa;
  if (offset >= 2.0 * radius) return 2.0 * radius;
  return 2.0 * std::sqrt(std::max(0.0, offset * radius - 0.25 * offset * offset));
}

std::optional<double> pull_out_stop(const ReferenceLine& line, const CollisionWorld& world, double gap_s,
                                    double t, const std::vector<DynamicObstacle>& predictions, double horizon,
                                    double danger_distance, double kappa) {
  constexpr double kClearance = 0.1, kResolution = 0.01;
  // Gentler S-curves (more room, less heading at their middle) for where the sharpest one's swinging front
  // would leave a narrow lane: shares of kappa tried in turn.
  constexpr double kGentler[] = {1.0, 0.5, 1.0 / 3.0};
  const std::vector<StaticObstacle> still = standing_obstacles(predictions, t, horizon);
  if (still.empty() || !(kappa > 0.0)) return std::nullopt;
  // The robot's extent about its reference point: sideways (left, right) and behind it.
  const Footprint& robot = world.robot();
  const double robot_left = robot.is_disk() ? robot.radius : robot.center_offset.y() + 0.5 * robot.width;
  const double robot_right = robot.is_disk() ? robot.radius : 0.5 * robot.width - robot.center_offset.y();
  const double robot_behind = robot.is_disk() ? robot.radius : 0.5 * robot.length - robot.center_offset.x();
  const Pose2 gap = line.pose_at(gap_s);
  const double reach = 2.0 / (kGentler[2] * kappa) + 30.0;
  const CollisionWorld near(widened_bounds(world.bounds(), gap.position() - Vec2::Constant(reach),
                                           gap.position() + Vec2::Constant(reach), 1.0),
                            robot, still);
  for (const double share : kGentler) {
    const double curvature = share * kappa;
    for (const int side : {1, -1}) {
      // The sideways move from the gap's frame first; then from the start it gives, in that start's frame.
      double back = 0.0;
      Pose2 start = gap;
      double offset = 0.0, run = 0.0;
      for (int pass = 0; pass < 2; ++pass) {
        const Vec2 ahead = heading_vector(start.heading), left(-ahead.y(), ahead.x());
        double most_left = -std::numeric_limits<double>::infinity(), most_right = -most_left,
               farthest = most_left;
        for (const StaticObstacle& o : still)
          for (const Vec2& p : outline(o.shape)) {
            most_left = std::max(most_left, (p - start.position()).dot(left));
            most_right = std::min(most_right, (p - start.position()).dot(left));
            farthest = std::max(farthest, (p - start.position()).dot(ahead));
          }
        offset = side > 0 ? most_left + danger_distance + robot_right + kClearance
                          : -most_right + danger_distance + robot_left + kClearance;
        if (!(offset > 0.0)) return std::nullopt;  // already clear on that side: the gap does not block
        run = farthest + robot_behind + danger_distance + kClearance;
        if (pass == 1) break;
        // On the gap's 1 cm grid (the same stop from every cycle).
        back = std::ceil(pull_out_length(offset, curvature) / kResolution) * kResolution;
        start = gap_s - back >= 0.0 ? line.pose_at(gap_s - back)
                                    : Pose2{gap.x - back * ahead.x(), gap.y - back * ahead.y(), gap.heading};
      }
      const std::vector<Pose2> poses = pull_out_poses(start, offset, curvature, side, run);
      if (std::all_of(poses.begin(), poses.end(),
                      [&](const Pose2& p) { return world.is_valid(p) && near.is_valid(p, danger_distance); }))
        return gap_s - back;
    }
  }
  return std::nullopt;
}

std::vector<DynamicObstacle> standing_ones_moved(const std::vector<DynamicObstacle>& predictions, double t,
                                                 double horizon, const Vec2& by) {
  std::vector<DynamicObstacle> out = predictions;
  for (DynamicObstacle& o : out) {
    if (predicted_motion(o, t, horizon) > kStandingStill) continue;
    o.trajectory.start.x += by.x();
    o.trajectory.start.y += by.y();
    for (Trajectory::Waypoint& w : o.trajectory.waypoints) {
      w.pose.x += by.x();
      w.pose.y += by.y();
    }
  }
  return out;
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
