// The drivability oracle (drivability_oracle.hpp): its own 2-D geometry, dense footprint samples,
// finite differences. Deliberately shares no predicate with the library it judges.
#include "drivability_oracle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace amrrt::oracle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Curvature reported for a fold back onto itself (three points on one line, the middle one outside).
constexpr double kFoldCurvature = 1e9;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
double turn(double from, double to) { return std::remainder(to - from, 2.0 * M_PI); }

double point_segment_dist(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + u * ab)).norm();
}

// Closed segments [a, b] and [c, d] share a point (collinear overlaps included).
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(d - c, a - c), d2 = cross2(d - c, b - c);
  const double d3 = cross2(b - a, c - a), d4 = cross2(b - a, d - a);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto within = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && within(c, d, a)) || (d2 == 0 && within(c, d, b)) || (d3 == 0 && within(a, b, c)) ||
         (d4 == 0 && within(a, b, d));
}

// Crossing-number containment (interior; the boundary is caught by the edge tests of the callers).
bool inside(const std::vector<Vec2>& poly, const Vec2& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
      in = !in;
  }
  return in;
}

double boundary_dist(const std::vector<Vec2>& poly, const Vec2& p) {
  double d = kInf;
  for (size_t i = 0; i < poly.size(); ++i)
    d = std::min(d, point_segment_dist(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

// Signed distance of a point to a polygon's region: negative inside.
double signed_dist(const std::vector<Vec2>& poly, const Vec2& p) {
  const double d = boundary_dist(poly, p);
  return inside(poly, p) ? -d : d;
}

double polygon_polygon_clearance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  bool meet = false;
  double gap = kInf;
  for (size_t i = 0; i < a.size() && !meet; ++i)
    for (size_t j = 0; j < b.size(); ++j) {
      const Vec2 &p = a[i], &q = a[(i + 1) % a.size()], &r = b[j], &s = b[(j + 1) % b.size()];
      if (segments_meet(p, q, r, s)) {
        meet = true;
        break;
      }
      gap = std::min({gap, point_segment_dist(p, r, s), point_segment_dist(r, p, q)});
    }
  double depth = 0.0;  // deepest vertex of one inside the other
  for (const Vec2& p : a)
    if (inside(b, p)) depth = std::max(depth, boundary_dist(b, p));
  for (const Vec2& p : b)
    if (inside(a, p)) depth = std::max(depth, boundary_dist(a, p));
  if (meet || depth > 0.0) return -depth;
  return gap;
}

// A shape as either a circle or a polygon.
struct Placed {
  bool circle = false;
  Vec2 center = Vec2::Zero();
  double radius = 0.0;
  std::vector<Vec2> vertices;
  Vec2 bound_center = Vec2::Zero();
  double bound_radius = 0.0;
};

std::vector<Vec2> box_corners(const Vec2& c, double length, double width, double heading) {
  const Vec2 u(std::cos(heading), std::sin(heading)), v(-u.y(), u.x());
  const Vec2 hu = 0.5 * length * u, hv = 0.5 * width * v;
  return {c - hu - hv, c + hu - hv, c + hu + hv, c - hu + hv};
}

void bound(Placed& s) {
  if (s.circle) {
    s.bound_center = s.center;
    s.bound_radius = s.radius;
    return;
  }
  Vec2 lo = s.vertices[0], hi = s.vertices[0];
  for (const Vec2& p : s.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  s.bound_center = 0.5 * (lo + hi);
  for (const Vec2& p : s.vertices) s.bound_radius = std::max(s.bound_radius, (p - s.bound_center).norm());
}

Placed place_shape(const Shape& shape) {
  Placed s;
  if (const auto* c = std::get_if<Circle>(&shape)) {
    s.circle = true;
    s.center = c->center;
    s.radius = c->radius;
  } else if (const auto* b = std::get_if<OrientedBox>(&shape)) {
    s.vertices = box_corners(b->center, b->length, b->width, b->heading);
  } else {
    s.vertices = std::get<Polygon>(shape).vertices;
  }
  bound(s);
  return s;
}

Placed place_footprint(const Footprint& f, const Pose2& pose) {
  Placed s;
  if (f.kind == Footprint::Kind::Disk) {
    s.circle = true;
    s.center = pose.position();
    s.radius = f.radius;
  } else {
    const double c = std::cos(pose.heading), sn = std::sin(pose.heading);
    const Vec2 centre(pose.x + c * f.center_offset.x() - sn * f.center_offset.y(),
                      pose.y + sn * f.center_offset.x() + c * f.center_offset.y());
    s.vertices = box_corners(centre, f.length, f.width, pose.heading);
  }
  bound(s);
  return s;
}

double clearance(const Placed& a, const Placed& b) {
  if (a.circle && b.circle) return (a.center - b.center).norm() - a.radius - b.radius;
  if (a.circle) return signed_dist(b.vertices, a.center) - a.radius;
  if (b.circle) return signed_dist(a.vertices, b.center) - b.radius;
  return polygon_polygon_clearance(a.vertices, b.vertices);
}

double bounds_clearance(const Placed& s, const Bounds2& b) {
  auto wall = [&](const Vec2& p, double r) {
    return std::min({p.x() - b.min.x(), b.max.x() - p.x(), p.y() - b.min.y(), b.max.y() - p.y()}) - r;
  };
  if (s.circle) return wall(s.center, s.radius);
  double d = kInf;
  for (const Vec2& p : s.vertices) d = std::min(d, wall(p, 0.0));
  return d;
}

// Records one sample of a quantity.
void note(Check& check, double value, bool violated, double where) {
  if (violated) ++check.violations;
  if (value > check.worst) {
    check.worst = value;
    check.where = where;
  }
}
void record(Check& check, double value, double limit, double where) {
  note(check, value, value > limit, where);
}

// The scene's static obstacles, placed once.
struct StaticScene {
  std::vector<Placed> shapes;
  std::vector<std::string> names;
  explicit StaticScene(const Scene& scene) {
    for (const StaticObstacle& o : scene.obstacles) {
      shapes.push_back(place_shape(o.shape));
      names.push_back(o.name.empty() ? "obstacle" : o.name);
    }
  }
};

// Footprint at `pose` against the static scene: records penetration (minus clearance) in `check`.
void check_static_pose(const Scene& scene, const StaticScene& world, const Pose2& pose, double where,
                       Check& check) {
  const Placed robot = place_footprint(scene.robot, pose);
  double worst_clear = bounds_clearance(robot, scene.bounds);
  std::string hit = "bounds";
  for (size_t i = 0; i < world.shapes.size(); ++i) {
    const Placed& o = world.shapes[i];
    if ((o.bound_center - robot.bound_center).norm() - o.bound_radius - robot.bound_radius > kClearanceCap)
      continue;
    const double c = clearance(robot, o);
    if (c < worst_clear) {
      worst_clear = c;
      hit = world.names[i];
    }
  }
  worst_clear = std::min(worst_clear, kClearanceCap);
  if (worst_clear <= 0.0) ++check.violations;
  if (-worst_clear > check.worst) {
    check.worst = -worst_clear;
    check.where = where;
    check.what = hit;
  }
}

// The judged polyline: distinct vertices, cumulative arc length, segment directions.
struct Polyline {
  std::vector<Vec2> p;
  std::vector<double> s;        // arc length at each vertex
  std::vector<double> heading;  // direction of segment k (p[k] -> p[k+1])

  explicit Polyline(const std::vector<Vec2>& points) {
    for (const Vec2& q : points)
      if (p.empty() || (q - p.back()).norm() > 1e-9) p.push_back(q);
    if (p.size() < 2) throw std::invalid_argument("check_motion: the path needs two distinct points");
    s.push_back(0.0);
    for (size_t k = 0; k + 1 < p.size(); ++k) {
      const Vec2 d = p[k + 1] - p[k];
      s.push_back(s.back() + d.norm());
      heading.push_back(std::atan2(d.y(), d.x()));
    }
  }
  double length() const { return s.back(); }
  size_t segment_at(double arc) const {  // the segment containing arc (the later one at a vertex)
    const auto it = std::upper_bound(s.begin(), s.end(), arc);
    const size_t k = it == s.begin() ? 0 : size_t(it - s.begin()) - 1;
    return std::min(k, heading.size() - 1);
  }
  Pose2 pose_at(double arc) const {
    const size_t k = segment_at(arc);
    const double u = std::clamp((arc - s[k]) / (s[k + 1] - s[k]), 0.0, 1.0);
    const Vec2 q = p[k] + u * (p[k + 1] - p[k]);
    return {q.x(), q.y(), heading[k]};
  }
};

// Arc length of each trajectory sample by monotone projection onto the polyline, and its distance.
void project(const Polyline& line, const std::vector<TrajectoryPoint>& traj, std::vector<double>& arc,
             std::vector<double>& dist) {
  size_t k0 = 0;
  double s_prev = 0.0;
  for (size_t i = 0; i < traj.size(); ++i) {
    const Vec2 q(traj[i].x, traj[i].y);
    const double reach =
        i == 0 ? 0.5 : 0.5 + (std::abs(traj[i].v) + std::abs(traj[i - 1].v)) * (traj[i].t - traj[i - 1].t);
    double best = kInf, best_s = s_prev;
    size_t best_k = k0;
    for (size_t k = k0; k + 1 < line.p.size() && line.s[k] <= s_prev + reach; ++k) {
      const Vec2 a = line.p[k], d = line.p[k + 1] - a;
      const double u = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      const double e = (q - (a + u * d)).norm();
      if (e < best - 1e-12) {
        best = e;
        best_s = line.s[k] + u * (line.s[k + 1] - line.s[k]);
        best_k = k;
      }
    }
    arc.push_back(best_s);
    dist.push_back(best);
    k0 = best_k;
    s_prev = best_s;
  }
}

void check_static_path(const Scene& scene, const Polyline& line, double s_end, DrivabilityReport& r) {
  const StaticScene world(scene);
  for (size_t k = 0; k + 1 < line.p.size() && line.s[k] <= s_end; ++k) {
    if (k > 0) {  // turn through the corner at vertex k
      const double dtheta = turn(line.heading[k - 1], line.heading[k]);
      const int steps = int(std::ceil(std::abs(dtheta) / kAngleStep));
      for (int j = 1; j < steps; ++j) {
        const Pose2 pose{line.p[k].x(), line.p[k].y(), line.heading[k - 1] + dtheta * j / steps};
        check_static_pose(scene, world, pose, line.s[k], r.static_collision);
        ++r.footprint_samples;
      }
    }
    const double seg_end = std::min(line.s[k + 1], s_end);
    const int steps = std::max(1, int(std::ceil((seg_end - line.s[k]) / kSampleSpacing)));
    for (int j = 0; j <= steps; ++j) {
      const double u = (seg_end - line.s[k]) / (line.s[k + 1] - line.s[k]) * j / steps;
      const Vec2 q = line.p[k] + u * (line.p[k + 1] - line.p[k]);
      check_static_pose(scene, world, {q.x(), q.y(), line.heading[k]},
                        line.s[k] + u * (line.s[k + 1] - line.s[k]), r.static_collision);
      ++r.footprint_samples;
    }
  }
}

void check_dynamic(const Scene& scene, const Polyline& line, const std::vector<TrajectoryPoint>& traj,
                   const std::vector<double>& arc, DrivabilityReport& r) {
  if (scene.dynamic_obstacles.empty()) return;
  auto at = [&](double s, double t) {
    const Placed robot = place_footprint(scene.robot, line.pose_at(s));
    for (const DynamicObstacle& o : scene.dynamic_obstacles) {
      const double c = clearance(robot, place_footprint(o.footprint, o.trajectory.pose_at(t)));
      if (c <= 0.0) ++r.dynamic_collision.violations;
      if (-c > r.dynamic_collision.worst || r.dynamic_collision.what.empty()) {
        r.dynamic_collision.worst = -c;
        r.dynamic_collision.where = t;
        r.dynamic_collision.what = o.name.empty() ? "dynamic obstacle" : o.name;
      }
    }
  };
  r.dynamic_collision.worst = -kInf;
  at(arc[0], traj[0].t);
  for (size_t i = 0; i + 1 < traj.size(); ++i) {
    const double ds = arc[i + 1] - arc[i], dt = traj[i + 1].t - traj[i].t;
    const double dtheta = std::abs(turn(line.pose_at(arc[i]).heading, line.pose_at(arc[i + 1]).heading));
    const int n = std::max({1, int(std::ceil(std::abs(ds) / kSampleSpacing)), int(std::ceil(dt / kTimeStep)),
                            int(std::ceil(dtheta / kAngleStep))});
    for (int j = 1; j <= n; ++j) at(arc[i] + ds * j / n, traj[i].t + dt * j / n);
  }
}

// Curvature and yaw rate at the polyline's vertices, cusps on its directions.
void check_curve(const Polyline& line, const std::vector<TrajectoryPoint>& traj,
                 const std::vector<double>& arc, double s_end, const Limits& limits, DrivabilityReport& r) {
  const size_t n = line.p.size();
  // Highest speed at each vertex over the trajectory intervals covering it (v^2 linear in s).
  std::vector<double> speed(n, 0.0);
  for (size_t i = 0; i + 1 < traj.size(); ++i) {
    const double lo = std::min(arc[i], arc[i + 1]), hi = std::max(arc[i], arc[i + 1]);
    const auto first = std::lower_bound(line.s.begin(), line.s.end(), lo - 1e-9);
    for (auto it = first; it != line.s.end() && *it <= hi + 1e-9; ++it) {
      double v = std::max(traj[i].v, traj[i + 1].v);
      if (hi - lo > 1e-12) {
        const double u = std::clamp((*it - arc[i]) / (arc[i + 1] - arc[i]), 0.0, 1.0);
        v = std::sqrt(std::max(
            0.0, traj[i].v * traj[i].v + u * (traj[i + 1].v * traj[i + 1].v - traj[i].v * traj[i].v)));
      }
      double& slot = speed[size_t(it - line.s.begin())];
      slot = std::max(slot, v);
    }
  }
  const double kappa_limit =
      limits.max_curvature ? *limits.max_curvature * (1.0 + kRelativeTolerance) + kAbsoluteTolerance : kInf;
  const double omega_limit = limits.omega_max * (1.0 + kRelativeTolerance) + kAbsoluteTolerance;
  for (size_t k = 1; k + 1 < n && line.s[k] <= s_end; ++k) {
    const Vec2 b = line.p[k];
    const Vec2 a = b + (line.p[k - 1] - b) * std::min(1.0, kMaxCurvatureLeg / (line.s[k] - line.s[k - 1]));
    const Vec2 c = b + (line.p[k + 1] - b) * std::min(1.0, kMaxCurvatureLeg / (line.s[k + 1] - line.s[k]));
    const double denom = (b - a).norm() * (c - b).norm() * (c - a).norm();
    const double kappa = denom > 1e-300 ? 2.0 * std::abs(cross2(b - a, c - b)) / denom : kFoldCurvature;
    record(r.curvature, kappa, kappa_limit, line.s[k]);
    record(r.yaw_rate, speed[k] * kappa, omega_limit, line.s[k]);
  }
  for (size_t k = 0; k + 1 < line.heading.size() && line.s[k] <= s_end; ++k)
    for (size_t j = k + 1;
         j < line.heading.size() && line.s[j] - line.s[k + 1] <= kCuspWindow && line.s[j] <= s_end; ++j)
      record(r.cusp, std::abs(turn(line.heading[k], line.heading[j])), kCuspAngle, line.s[k + 1]);
}

void check_samples(const Scene& scene, const Polyline& line, const std::vector<TrajectoryPoint>& traj,
                   const std::vector<double>& arc, const std::vector<double>& dist, const Limits& limits,
                   const CheckOptions& options, DrivabilityReport& r) {
  const double tol = 1.0 + kRelativeTolerance;
  for (size_t i = 0; i < traj.size(); ++i) {
    const TrajectoryPoint& p = traj[i];
    note(r.speed, std::max(p.v - limits.v_max, -p.v),
         p.v > limits.v_max * tol + kAbsoluteTolerance || p.v < -kAbsoluteTolerance, p.t);
    record(r.off_path, dist[i], kOffPathTolerance, p.t);
    // Direction of travel at the sample: the segment there, or either one at a vertex.
    const size_t k = line.segment_at(arc[i]);
    double dev = std::abs(turn(line.heading[k], p.heading));
    if (k > 0 && std::abs(arc[i] - line.s[k]) < 1e-9)
      dev = std::min(dev, std::abs(turn(line.heading[k - 1], p.heading)));
    record(r.heading, dev, kHeadingTolerance, p.t);
    if (i + 1 == traj.size()) break;
    const TrajectoryPoint& q = traj[i + 1];
    const double dt = q.t - p.t, ds = arc[i + 1] - arc[i];
    record(r.cusp, -ds > kOffPathTolerance ? M_PI : 0.0, kCuspAngle, arc[i]);
    if (!(dt > 1e-9)) continue;
    const double a = (q.v - p.v) / dt;
    const double a_hi = limits.a_max * tol + kAbsoluteTolerance,
                 a_lo = limits.a_min * tol - kAbsoluteTolerance;
    note(r.acceleration, std::max(a - limits.a_max, limits.a_min - a), a > a_hi || a < a_lo, p.t);
    record(r.speed_consistency, std::abs(ds / dt - 0.5 * (p.v + q.v)), kSpeedConsistencyTolerance, p.t);
  }
  record(r.start_heading, std::abs(turn(scene.start.heading, line.heading[0])), kHeadingTolerance, 0.0);
  if (options.end) {
    const double gap = std::hypot(traj.back().x - scene.goal.x, traj.back().y - scene.goal.y);
    record(r.end, gap, scene.goal_tolerance + kEndTolerance, traj.back().t);
  }
}

void append(std::string& out, const char* name, const Check& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, " %s %zu (%.4g)", name, c.violations, c.worst);
  out += buf;
}

}  // namespace

Limits limits_of(const MotionPlannerConfig& config) {
  Limits l;
  const SpeedLimits& s = config.speed.st_rrt.limits;
  l.v_max = s.v_max;
  l.a_min = s.a_min;
  l.a_max = s.a_max;
  l.omega_max = s.omega_max;
  if (config.vehicle)
    l.max_curvature = config.vehicle->max_curvature();
  else
    l.max_curvature = config.smoothing.max_curvature;
  return l;
}

bool DrivabilityReport::ok() const {
  for (const Check* c : {&static_collision, &dynamic_collision, &curvature, &yaw_rate, &acceleration, &speed,
                         &speed_consistency, &off_path, &heading, &cusp, &end})
    if (c->violations) return false;
  return true;
}

std::string DrivabilityReport::summary() const {
  std::string out;
  append(out, "collision", static_collision);
  append(out, "dynamic", dynamic_collision);
  append(out, "kappa", curvature);
  append(out, "yaw_rate", yaw_rate);
  append(out, "accel", acceleration);
  append(out, "speed", speed);
  append(out, "speed_consistency", speed_consistency);
  append(out, "off_path", off_path);
  append(out, "heading", heading);
  append(out, "start_heading", start_heading);
  append(out, "cusp", cusp);
  append(out, "end", end);
  return out.substr(1);
}

DrivabilityReport check_motion(const Scene& scene, const std::vector<Vec2>& path,
                               const std::vector<TrajectoryPoint>& trajectory, const Limits& limits,
                               const CheckOptions& options) {
  if (trajectory.empty()) throw std::invalid_argument("check_motion: empty trajectory");
  const Polyline line(path);
  std::vector<double> arc, dist;
  project(line, trajectory, arc, dist);
  DrivabilityReport r;
  r.static_collision.worst = -kInf;
  r.acceleration.worst = -kInf;
  r.arc_length = *std::max_element(arc.begin(), arc.end());
  check_static_path(scene, line, r.arc_length, r);
  if (options.dynamic_obstacles) check_dynamic(scene, line, trajectory, arc, r);
  check_curve(line, trajectory, arc, r.arc_length, limits, r);
  check_samples(scene, line, trajectory, arc, dist, limits, options, r);
  return r;
}

Check check_static_poses(const Scene& scene, const std::vector<Pose2>& poses) {
  const StaticScene world(scene);
  Check check;
  check.worst = -kInf;
  for (size_t i = 0; i < poses.size(); ++i) check_static_pose(scene, world, poses[i], double(i), check);
  return check;
}

double footprint_clearance(const Footprint& robot, const Pose2& pose, const Shape& obstacle) {
  return clearance(place_footprint(robot, pose), place_shape(obstacle));
}

double footprint_bounds_clearance(const Footprint& robot, const Pose2& pose, const Bounds2& bounds) {
  return bounds_clearance(place_footprint(robot, pose), bounds);
}

}  // namespace amrrt::oracle
