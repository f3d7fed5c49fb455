#pragma once
// Independent checks for the speed-planning tests: exact 2-D distances between footprints
// (no FCL) and a checker that walks a profile every 0.01 s.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "amrrt/scene/geometry.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"
#include "amrrt/speed_planning/speed_scenarios.hpp"

namespace amrrt::speed_test {

// Distance between two shapes (circles, boxes, simple polygons), 0 when they overlap.
inline double shape_distance(const Shape& a, const Shape& b) {
  const auto* ca = std::get_if<Circle>(&a);
  const auto* cb = std::get_if<Circle>(&b);
  if (ca && cb) return std::max(0.0, (ca->center - cb->center).norm() - ca->radius - cb->radius);
  auto polygon_point = [](const std::vector<Vec2>& v, const Vec2& p) {
    if (polygon_contains(v, p)) return 0.0;
    double d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < v.size(); ++i)
      d = std::min(d, point_segment_distance(p, v[i], v[(i + 1) % v.size()]));
    return d;
  };
  if (ca || cb) {
    const Circle& c = ca ? *ca : *cb;
    return std::max(0.0, polygon_point(shape_vertices(ca ? b : a), c.center) - c.radius);
  }
  const auto va = shape_vertices(a), vb = shape_vertices(b);
  for (size_t i = 0; i < va.size(); ++i)
    for (size_t j = 0; j < vb.size(); ++j)
      if (segments_intersect(va[i], va[(i + 1) % va.size()], vb[j], vb[(j + 1) % vb.size()])) return 0.0;
  if (polygon_contains(va, vb[0]) || polygon_contains(vb, va[0])) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& p : va) d = std::min(d, polygon_point(vb, p));
  for (const Vec2& p : vb) d = std::min(d, polygon_point(va, p));
  return d;
}

// Distance from the robot at rho(s) to the nearest obstacle of the scenario at time t.
inline double exact_distance(const SpeedScenario& sc, double s, double t) {
  const Shape robot = sc.robot.at(sc.path.pose_at(s));
  double d = std::numeric_limits<double>::infinity();
  for (const auto& o : sc.dynamic_obstacles)
    d = std::min(d, shape_distance(robot, o.footprint.at(o.trajectory.pose_at(t))));
  for (const auto& o : sc.obstacles) d = std::min(d, shape_distance(robot, o.shape));
  return d;
}

struct ProfileCheck {
  double min_distance = std::numeric_limits<double>::infinity();
  int limit_violations = 0;
  std::string first_problem;
};

// Walks the profile every 0.01 s: continuity of s and v, 0 <= v <= v_max, a within limits
// (both the reported one and finite differences of v), v |kappa| <= omega_max, and the exact
// distance to every obstacle at its true position.
inline ProfileCheck check_profile(const SpeedProfile& profile, const SpeedScenario& sc, const SpeedLimits& l,
                                  double t_end) {
  ProfileCheck out;
  auto flag = [&](const std::string& what, double t) {
    if (out.limit_violations++ == 0) out.first_problem = what + " at t=" + std::to_string(t);
  };
  const double tol = 1e-6;
  for (size_t i = 1; i < profile.pieces.size(); ++i) {
    const SpeedPiece &p = profile.pieces[i - 1], &q = profile.pieces[i];
    if (std::abs(p.t1() - q.t0) > tol || std::abs(p.s1() - q.s0) > tol || std::abs(p.v1() - q.v0) > tol)
      flag("discontinuous pieces", q.t0);
  }
  if (std::abs(profile.t_begin() - sc.start.t) > tol ||
      std::abs(profile.s_at(sc.start.t) - sc.start.s) > tol ||
      std::abs(profile.v_at(sc.start.t) - sc.start.v) > tol)
    flag("does not start at the start state", sc.start.t);
  if (profile.t_end() < t_end - tol) flag("ends before the horizon", profile.t_end());
  const double h = 0.01;
  const int n = static_cast<int>(std::round((t_end - sc.start.t) / h));
  for (int i = 0; i <= n; ++i) {
    const double t = sc.start.t + i * h;
    const double s = profile.s_at(t), v = profile.v_at(t), a = profile.a_at(t);
    if (v < -tol || v > l.v_max + tol) flag("speed out of [0, v_max]", t);
    if (a < l.a_min - tol || a > l.a_max + tol) flag("acceleration out of limits", t);
    if (v * std::abs(sc.path.curvature_at(s)) > l.omega_max + tol) flag("yaw rate above omega_max", t);
    if (i < n) {
      const double t2 = t + h;
      const double dv = (profile.v_at(t2) - v) / h, dsv = (profile.s_at(t2) - s) / h;
      if (dv < l.a_min - tol || dv > l.a_max + tol) flag("finite-difference acceleration out of limits", t);
      if (dsv < -tol || dsv > l.v_max + tol) flag("finite-difference speed out of limits", t);
    }
    out.min_distance = std::min(out.min_distance, exact_distance(sc, s, t));
  }
  return out;
}

}  // namespace amrrt::speed_test

namespace amrrt::speed_test {

// The Fig. 5 situations on a straight 40 m road along +x, disk robot r = 0.4.
inline SpeedScenario road_scenario(const std::string& name, double v0) {
  return {name, ReferenceLine({Vec2(0, 0), Vec2(40, 0)}), Footprint::disk(0.4), {}, {}, {0.0, 0.0, v0, 0.0}};
}

inline DynamicObstacle moving_box(double x, double y, double heading, Vec2 velocity, double length = 4.0,
                                  double width = 1.8) {
  DynamicObstacle o;
  o.name = "car";
  o.footprint = Footprint::rectangle(length, width);
  o.trajectory.start = {x, y, heading};
  o.trajectory.velocity = velocity;
  return o;
}

inline SpeedScenario free_scenario() { return road_scenario("free", 0.0); }

inline SpeedScenario follow_scenario() {
  SpeedScenario sc = road_scenario("follow", 2.0);
  sc.dynamic_obstacles.push_back(moving_box(7.0, 0.0, 0.0, Vec2(1.0, 0.0)));
  return sc;
}

inline SpeedScenario crossing_scenario() {
  SpeedScenario sc = road_scenario("crossing", 2.5);
  sc.dynamic_obstacles.push_back(moving_box(9.0, -10.0, M_PI / 2.0, Vec2(0.0, 4.0)));
  return sc;
}

inline SpeedScenario static_scenario() {
  SpeedScenario sc = road_scenario("static", 2.5);
  sc.obstacles.push_back({OrientedBox{Vec2(8.0, 0.0), 1.0, 2.0, 0.0}, "block"});
  return sc;
}

// A car closing from behind at 6 m/s on a robot at rest: with a_max = 1 it cannot escape.
inline SpeedScenario from_behind_scenario() {
  SpeedScenario sc = road_scenario("from_behind", 0.0);
  sc.start.s = 0.0;
  sc.dynamic_obstacles.push_back(moving_box(-6.0, 0.0, 0.0, Vec2(6.0, 0.0)));
  return sc;
}

}  // namespace amrrt::speed_test
