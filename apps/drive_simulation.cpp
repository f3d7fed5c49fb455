#include "drive_simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <variant>

#include "amrrt/path_planning/arc_path.hpp"
#include "amrrt/path_planning/path_tracker.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "support/checked_int.hpp"

namespace amrrt::drive {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Metres between the tracking reference's pieces (MotionPlanner's tracking check uses the same).
constexpr double kTrackingPiece = 0.25;
// Metres below which consecutive trajectory points are one point of the tracking reference.
constexpr double kSamePoint = 0.01;

bool boxes_overlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  // Separating axis theorem on the four edge normals.
  for (const auto* poly : {&a, &b}) {
    for (int i = 0; i < 4; ++i) {
      const Vec2 edge = (*poly)[(i + 1) % 4] - (*poly)[i];
      const Vec2 axis(-edge.y(), edge.x());
      double amin = kInf, amax = -kInf, bmin = kInf, bmax = -kInf;
      for (const Vec2& p : a) amin = std::min(amin, p.dot(axis)), amax = std::max(amax, p.dot(axis));
      for (const Vec2& p : b) bmin = std::min(bmin, p.dot(axis)), bmax = std::max(bmax, p.dot(axis));
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

std::array<Vec2, 4> box_corners(const Footprint& f, const Pose2& p) {
  return OrientedBox{p.to_world(f.center_offset), f.length, f.width, p.heading}.corners();
}

// The oracle's own point tests (not CollisionWorld's): closed shapes.
bool in_box(const OrientedBox& b, const Vec2& p) {
  const Vec2 d = p - b.center;
  const double c = std::cos(b.heading), s = std::sin(b.heading);
  return std::abs(c * d.x() + s * d.y()) <= 0.5 * b.length &&
         std::abs(-s * d.x() + c * d.y()) <= 0.5 * b.width;
}

// Winding number of the polygon around p (non-zero: inside).
bool in_polygon(const std::vector<Vec2>& v, const Vec2& p) {
  int winding = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    const double side = (b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y());
    if (a.y() <= p.y() && b.y() > p.y() && side > 0.0) ++winding;
    if (a.y() > p.y() && b.y() <= p.y() && side < 0.0) --winding;
  }
  return winding != 0;
}

bool in_shape(const Shape& shape, const Vec2& p) {
  if (const auto* c = std::get_if<Circle>(&shape)) return (p - c->center).norm() <= c->radius;
  if (const auto* b = std::get_if<OrientedBox>(&shape)) return in_box(*b, p);
  return in_polygon(std::get<Polygon>(shape).vertices, p);
}

// The points of a shape tested against the ego's rectangle: a polygon's vertices, 64 of a circle.
std::vector<Vec2> outline_points(const Shape& shape) {
  const auto* c = std::get_if<Circle>(&shape);
  if (!c) return shape_vertices(shape);
  std::vector<Vec2> points;
  for (int k = 0; k < 64; ++k) points.push_back(c->center + c->radius * heading_vector(2.0 * M_PI * k / 64));
  return points;
}

// Points along the rectangle's boundary, at most `spacing` apart.
std::vector<Vec2> boundary_samples(const std::array<Vec2, 4>& corners, double spacing) {
  std::vector<Vec2> points;
  for (int i = 0; i < 4; ++i) {
    const Vec2 &a = corners[i], &b = corners[(i + 1) % 4];
    const int n =
        std::max(1, detail::checked_int(std::ceil((b - a).norm() / spacing), "drive_simulation: n"));
    for (int k = 0; k < n; ++k) points.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return points;
}

}  // namespace

std::string to_string(Phase phase) {
  switch (phase) {
    case Phase::Cruise:
      return "cruise";
    case Phase::Follow:
      return "follow";
    case Phase::Overtake:
      return "overtake";
    case Phase::Turn:
      return "turn";
    case Phase::Stop:
      return "stop";
  }
  return "unknown";
}

CarState step_car(const DynamicBicycleParams& car, const CarState& state, double acceleration,
                  double steering, double dt, double v_max, double min_dynamic_speed) {
  CarState next = state;
  const double delta = std::clamp(steering, -car.max_steering, car.max_steering);
  if (state.v >= min_dynamic_speed) {
    next.body = dynamic_step(car, state.body, state.v, delta, dt);
  } else {
    // Kinematic bicycle about the CG: slip angle beta = atan(L_r tan(delta) / L).
    const double L = car.wheelbase();
    const double beta = std::atan(car.cg_to_rear * std::tan(delta) / L);
    const double yaw_rate = state.v * std::cos(beta) * std::tan(delta) / L;
    next.body.x += state.v * std::cos(state.body.yaw + beta) * dt;
    next.body.y += state.v * std::sin(state.body.yaw + beta) * dt;
    next.body.yaw = wrap_angle(state.body.yaw + yaw_rate * dt);
    next.body.vy = state.v * std::sin(beta);
    next.body.yaw_rate = yaw_rate;
  }
  next.v = std::clamp(state.v + acceleration * dt, 0.0, v_max);
  return next;
}

DynamicObstacle predict_constant_velocity(const std::string& name, const Footprint& footprint,
                                          const Pose2& observed, const Vec2& velocity, double t) {
  DynamicObstacle o;
  o.name = name;
  o.footprint = footprint;
  o.trajectory.kind = Trajectory::Kind::ConstantVelocity;
  o.trajectory.start_time = t;
  o.trajectory.start = observed;
  o.trajectory.velocity = velocity;
  return o;
}

double footprint_gap(const Footprint& a, const Pose2& pa, const Footprint& b, const Pose2& pb) {
  if (a.is_disk() || b.is_disk()) throw std::invalid_argument("footprint_gap: rectangles only");
  const auto ca = box_corners(a, pa), cb = box_corners(b, pb);
  if (boxes_overlap(ca, cb)) return 0.0;
  double gap = kInf;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      gap = std::min(gap, point_segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      gap = std::min(gap, point_segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return gap;
}

bool footprint_hits(const Footprint& footprint, const Pose2& pose, const Shape& shape, double spacing) {
  if (footprint.is_disk()) throw std::invalid_argument("footprint_hits: rectangles only");
  const auto corners = box_corners(footprint, pose);
  for (const Vec2& p : boundary_samples(corners, spacing))
    if (in_shape(shape, p)) return true;
  const OrientedBox own{pose.to_world(footprint.center_offset), footprint.length, footprint.width,
                        pose.heading};
  for (const Vec2& p : outline_points(shape))
    if (in_box(own, p)) return true;
  return false;
}

namespace {

// The planner's frame: the rear axle, L_r behind the CG along the heading.
Pose2 behind(const Pose2& p, double distance) {
  return {p.x - distance * std::cos(p.heading), p.y - distance * std::sin(p.heading), p.heading};
}

class Drive {
 public:
  Drive(const Scene& course, const MotionPlannerConfig& planner, const DriveConfig& config)
      : course_(course), c_(config), car_(DynamicBicycleParams::passenger_car()) {
    if (course.dynamic_obstacles.empty())
      throw std::invalid_argument("run_drive: the course has no lead car");
    if (course.robot.is_disk()) throw std::invalid_argument("run_drive: the ego must be a rectangle");
    if (course.occupancy) throw std::invalid_argument("run_drive: occupancy-grid courses are not supported");
    if (!planner.vehicle) throw std::invalid_argument("run_drive: the planner has no vehicle");
    for (const DynamicObstacle& o : course.dynamic_obstacles)
      if (o.footprint.is_disk()) throw std::invalid_argument("run_drive: the other cars must be rectangles");
    car_.max_steering = planner.vehicle->max_steering;
    lr_ = car_.cg_to_rear;

    ReplannerConfig replan;
    replan.planner = planner;
    replan.planner.speed.st_rrt.limits.v_max = c_.speed_limit;
    replan.planner.speed.st_rrt.limits.a_min = -c_.max_deceleration;
    replan.planner.speed.st_rrt.limits.a_max = c_.max_acceleration;
    replan.planner.speed.st_rrt.cost.expected_speed = c_.target_speed;
    replan.planner.speed.st_rrt.seed = c_.seed;
    replan.planner.speed.danger_distance = c_.danger_distance + c_.planning_margin;
    replan.planner.path.seed = c_.seed;
    replan.latency = c_.cycle;
    replan.cycle_budget = c_.cycle_budget;
    replan.slow_obstacles.around_budget = c_.around_budget;
    // The scene's rectangle about the rear axle, padded (file comment).
    Footprint robot = course.robot;
    robot.center_offset.x() += lr_;
    robot.length += 2.0 * c_.footprint_padding;
    robot.width += 2.0 * c_.footprint_padding;
    // The Replanner aims at half the course's goal tolerance: the tracking error (a few centimetres)
    // then cannot leave a car that stopped at the end of its path outside the region it is judged by.
    goal_ =
        ReplanGoal{behind(course.goal, lr_), 0.5 * course.goal_tolerance, course.goal_heading_constrained};
    accepted_tolerance_ = course.goal_tolerance;
    replanner_ = std::make_unique<Replanner>(replan, course.bounds, robot, course.obstacles, goal_);
    // The controller's gain per metre of lateral error scales with the car, as in MotionPlanner's
    // tracking check (VehiclePlanningOptions' 5 rad/m is tuned for the 1:10 car).
    lateral_gain_ = 5.0 * DynamicBicycleParams::scale_car().wheelbase() / car_.wheelbase();
  }

  DriveResult run(double time_limit) {
    DriveResult r;
    state_.body = DynamicState{course_.start.x, course_.start.y, course_.start.heading, 0.0, 0.0};
    r.min_gap = kInf;
    const int steps_per_cycle =
        detail::checked_int(std::round(c_.cycle / c_.sim_step), "drive_simulation: steps_per_cycle");
    const double end_time = time_limit > 0.0 ? std::min(time_limit, c_.max_time) : c_.max_time;
    const auto& others = course_.dynamic_obstacles;
    const DynamicObstacle& lead = others.front();
    std::vector<Pose2> seen_before;
    for (const DynamicObstacle& o : others) seen_before.push_back(o.trajectory.pose_at(-c_.cycle));
    double t = 0.0, applied_a = 0.0, steering = 0.0;
    std::vector<TrajectoryPoint> trajectory;
    for (int cycle = 0; t < end_time; ++cycle) {
      CycleRecord rec;
      rec.t = t;
      rec.ego = state_.body.pose();
      rec.v = state_.v;
      rec.lead = lead.trajectory.pose_at(t);
      // Observation: pose and the velocity over the last cycle; prediction at constant velocity.
      std::vector<DynamicObstacle> predicted;
      for (std::size_t i = 0; i < others.size(); ++i) {
        const Pose2 now = others[i].trajectory.pose_at(t);
        const Vec2 velocity = (now.position() - seen_before[i].position()) / c_.cycle;
        seen_before[i] = now;
        predicted.push_back(predict_constant_velocity(others[i].name, others[i].footprint, now, velocity, t));
      }

      const Pose2 axle = behind(state_.body.pose(), lr_);
      ReplanRequest request;
      request.ego = EgoState{axle.x,    axle.y, axle.heading, std::tan(steering) / car_.wheelbase(), state_.v,
                             applied_a, t};
      request.predictions = predicted;
      const ReplanResult plan = replanner_->cycle(request);
      rec.planning = plan.total_time;
      rec.status = to_string(plan.status);
      rec.message = plan.message;
      if (!plan.trajectory.empty()) {
        trajectory = plan.trajectory;
        follow(plan);
      }
      rec.path_replanned = plan.full_plan && plan.full_plan->status != MotionPlanStatus::InvalidStart &&
                           !plan.path_reused && !plan.path.empty() &&
                           (plan.status == ReplanStatus::Ok || plan.status == ReplanStatus::NoSafeSpeed);
      if (rec.path_replanned) {
        ++r.path_replans;
        r.planned_paths.push_back(plan.path);
      }
      rec.planned_v = trajectory.empty() ? 0.0 : trajectory_point_at(trajectory, t + c_.cycle).v;

      // Drive one cycle.
      for (int k = 0; k < steps_per_cycle; ++k) {
        double v_ref = 0.0, a_ref = 0.0;
        if (!trajectory.empty()) {
          const TrajectoryPoint ref = trajectory_point_at(trajectory, t);
          v_ref = ref.v;
          a_ref = ref.a;
        }
        const double a =
            std::clamp(a_ref + c_.speed_gain * (v_ref - state_.v), -c_.max_deceleration, c_.max_acceleration);
        steering = steer();
        state_ = step_car(car_, state_, a, steering, c_.sim_step, c_.speed_limit, c_.dynamic_min_speed);
        if (v_ref <= 0.0 && state_.v < 0.05) state_.v = 0.0;  // holding brake at rest
        applied_a = a;
        t += c_.sim_step;
        check(r, t);
        if (r.collision) break;
      }
      rec.steering = steering;
      rec.gap = footprint_gap(course_.robot, rec.ego, lead.footprint, rec.lead);
      rec.phase = phase(rec, lead);
      r.cycles.push_back(rec);
      if (r.collision) break;
      const Pose2 at = behind(state_.body.pose(), lr_);
      if ((at.position() - goal_.pose.position()).norm() <= accepted_tolerance_ + 1e-9 && state_.v == 0.0) {
        r.reached_goal = true;
        break;
      }
    }
    r.time = t;
    return r;
  }

 private:
  // The tracker's reference: the trajectory's points up to the stitch time, then the path from the
  // stitch point on (each with its curvature).
  void follow(const ReplanResult& plan) {
    std::vector<Vec2> points;
    std::vector<double> curvature;
    const auto add = [&](const Vec2& p, double kappa) {
      if (!points.empty() && (p - points.back()).norm() < kSamePoint) return;
      points.push_back(p);
      curvature.push_back(kappa);
    };
    for (const TrajectoryPoint& p : plan.trajectory)
      if (p.t < plan.stitch_time || plan.path.size() < 2) add(Vec2(p.x, p.y), p.curvature);
    for (std::size_t i = 0; i < plan.path.size(); ++i)
      add(plan.path[i], plan.path_curvature.empty() ? 0.0 : plan.path_curvature[i]);
    ArcPath reference = arc_path_through(points, curvature, kTrackingPiece);
    if (reference.empty()) return;  // at rest on one point: the last reference stays
    tracker_ = std::make_unique<ArcPathTracker>(car_, std::move(reference), lateral_gain_, kHeadingGain);
  }

  double steer() {
    if (!tracker_) return 0.0;
    tracker_->project(behind(state_.body.pose(), lr_).position());
    // Below the dynamic model's range the feed-forward of its slowest steady turn is close enough.
    const std::optional<double> demand =
        tracker_->steering_demand(state_.body.yaw, std::max(state_.v, c_.dynamic_min_speed));
    // A turn the steady state cannot hold: full lock towards it, the replanner's next path corrects.
    const double steering =
        demand ? *demand : std::copysign(car_.max_steering, tracker_->reference().front().curvature);
    return std::clamp(steering, -car_.max_steering, car_.max_steering);
  }

  // The oracle, the gap to the lead car and the speed at time t.
  void check(DriveResult& r, double t) {
    const Pose2 ego = state_.body.pose();
    const auto corners = box_corners(course_.robot, ego);
    for (const Vec2& p : corners)
      if (!course_.bounds.contains(p)) r.collision = true, r.collision_with = "bounds";
    for (const StaticObstacle& o : course_.obstacles)
      if (!r.collision && footprint_hits(course_.robot, ego, o.shape, c_.oracle_spacing))
        r.collision = true, r.collision_with = o.name;
    for (const DynamicObstacle& o : course_.dynamic_obstacles)
      if (!r.collision &&
          footprint_hits(course_.robot, ego, o.footprint.at(o.trajectory.pose_at(t)), c_.oracle_spacing))
        r.collision = true, r.collision_with = o.name;
    if (r.collision && r.collision_time < 0.0) r.collision_time = t;
    const DynamicObstacle& lead = course_.dynamic_obstacles.front();
    const Pose2 lead_pose = lead.trajectory.pose_at(t);
    r.min_gap = std::min(r.min_gap, footprint_gap(course_.robot, ego, lead.footprint, lead_pose));
    r.max_speed = std::max(r.max_speed, std::hypot(state_.v, state_.body.vy));
    // Overtaken: the ego's rear ahead of the lead car's front along its heading, beside its track.
    if (r.overtake_time < 0.0) {
      const Vec2 d = state_.body.pose().position() - lead_pose.position();
      const Vec2 along = heading_vector(lead_pose.heading);
      const double ahead = d.dot(along) - (0.5 * course_.robot.length - course_.robot.center_offset.x()) -
                           (0.5 * lead.footprint.length + lead.footprint.center_offset.x());
      if (ahead > 0.0 && std::abs(d.x() * along.y() - d.y() * along.x()) > 0.5 * kLaneWidth)
        r.overtake_time = t;
    }
  }

  // Stage of Fig. 7 at the end of a cycle.
  Phase phase(const CycleRecord& rec, const DynamicObstacle& lead) const {
    if ((rec.ego.position() - course_.goal.position()).norm() < kStopDistance) return Phase::Stop;
    const Vec2 d = rec.ego.position() - rec.lead.position();
    const Vec2 along = heading_vector(rec.lead.heading);
    const double ahead = d.dot(along), beside = std::abs(d.x() * along.y() - d.y() * along.x());
    const double reach = 0.5 * (course_.robot.length + lead.footprint.length) + kLaneWidth;
    if (beside > 0.5 * kLaneWidth && ahead > -reach && ahead < reach) return Phase::Overtake;
    if (tracker_ &&
        std::abs(arc_path_curvature_at(tracker_->reference(), tracker_->projection().s)) > kTurnCurvature)
      return Phase::Turn;
    if (beside <= 0.5 * kLaneWidth && ahead < 0.0 && ahead > -kFollowDistance &&
        rec.planned_v < kFollowShare * c_.target_speed)
      return Phase::Follow;
    return Phase::Cruise;
  }

  static constexpr double kHeadingGain = 1.0;      // VehiclePlanningOptions' heading gain
  static constexpr double kLaneWidth = 3.5;        // m, the course's lanes
  static constexpr double kStopDistance = 8.0;     // m from the goal: the stopping stage
  static constexpr double kTurnCurvature = 0.08;   // 1/m of the followed path (corners: 0.11)
  static constexpr double kFollowDistance = 20.0;  // m behind the lead car within which it is followed
  static constexpr double kFollowShare = 0.85;     // planned speed below this share of the target

  const Scene& course_;
  DriveConfig c_;
  DynamicBicycleParams car_;
  double lr_ = 0.0, lateral_gain_ = 0.0;
  ReplanGoal goal_;
  double accepted_tolerance_ = 0.0;  // metres: the course's goal tolerance the drive is judged by
  std::unique_ptr<Replanner> replanner_;
  std::unique_ptr<ArcPathTracker> tracker_;
  CarState state_;
};

}  // namespace

DriveResult run_drive(const Scene& course, const MotionPlannerConfig& planner, const DriveConfig& config,
                      double time_limit) {
  Drive drive(course, planner, config);
  return drive.run(time_limit);
}

}  // namespace amrrt::drive
