#include "drive_simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <memory>
#include <stdexcept>

#include "amrrt/scene/collision_world.hpp"

namespace amrrt::drive {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Points of `line` every `spacing` metres over [s0, s1] (both ends included).
std::vector<Vec2> sample_line(const ReferenceLine& line, double s0, double s1, double spacing) {
  std::vector<Vec2> points;
  s0 = std::clamp(s0, 0.0, line.length());
  s1 = std::clamp(s1, s0, line.length());
  const int n = std::max(1, static_cast<int>(std::ceil((s1 - s0) / spacing)));
  for (int i = 0; i <= n; ++i) points.push_back(line.point_at(s0 + (s1 - s0) * i / n));
  return points;
}

double lateral_error(const ReferenceLine& line, const Vec2& p) {
  return (line.point_at(line.project(p)) - p).norm();
}

// v and a of a trajectory at time t (linear between samples; held outside).
std::pair<double, double> reference_at(const std::vector<TrajectoryPoint>& traj, double t) {
  if (traj.empty()) return {0.0, 0.0};
  if (t <= traj.front().t) return {traj.front().v, traj.front().a};
  for (size_t i = 1; i < traj.size(); ++i) {
    if (t > traj[i].t) continue;
    const double u = (t - traj[i - 1].t) / std::max(traj[i].t - traj[i - 1].t, 1e-12);
    return {traj[i - 1].v + u * (traj[i].v - traj[i - 1].v), traj[i - 1].a};
  }
  return {traj.back().v, traj.back().a};
}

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

double pure_pursuit_steering(const DynamicBicycleParams& car, const Pose2& cg_pose, const ReferenceLine& path,
                             double lookahead) {
  const Vec2 rear = cg_pose.position() - car.cg_to_rear * heading_vector(cg_pose.heading);
  const Vec2 target = path.point_at(path.project(rear) + lookahead);
  const Vec2 d = target - rear;
  const double alpha = wrap_angle(std::atan2(d.y(), d.x()) - cg_pose.heading);
  const double distance = std::max(d.norm(), 1e-6);
  const double steering = std::atan(2.0 * car.wheelbase() * std::sin(alpha) / distance);
  return std::clamp(steering, -car.max_steering, car.max_steering);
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
  const auto box = [](const Footprint& f, const Pose2& p) {
    return OrientedBox{p.to_world(f.center_offset), f.length, f.width, p.heading}.corners();
  };
  if (a.is_disk() || b.is_disk()) throw std::invalid_argument("footprint_gap: rectangles only");
  const auto ca = box(a, pa), cb = box(b, pb);
  if (boxes_overlap(ca, cb)) return 0.0;
  double gap = kInf;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      gap = std::min(gap, point_segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      gap = std::min(gap, point_segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return gap;
}

namespace {

class Drive {
 public:
  Drive(const Scene& course, const DriveConfig& config)
      : course_(course), c_(config), car_(DynamicBicycleParams::passenger_car()), world_(course) {
    if (course.dynamic_obstacles.empty())
      throw std::invalid_argument("run_drive: the course has no lead car");
    if (course.robot.is_disk()) throw std::invalid_argument("run_drive: the ego must be a rectangle");
    lead_ = course.dynamic_obstacles.front();
    std::vector<Vec2> lane;
    for (const auto& w : lead_.trajectory.waypoints) lane.push_back(w.pose.position());
    if (lane.size() < 2)
      throw std::invalid_argument("run_drive: the lead car needs waypoints along its lane");
    const ReferenceLine lane_line(lane);
    const double s0 = lane_line.project(course.start.position()),
                 s1 = lane_line.project(course.goal.position());
    route_ = std::make_unique<ReferenceLine>(sample_line(lane_line, s0, s1, 0.25));
    path_ = std::make_unique<ReferenceLine>(*route_);

    MotionPlannerConfig speed;
    speed.speed.st_rrt.limits = {c_.speed_limit, -c_.max_deceleration, c_.max_acceleration, 1.0};
    speed.speed.st_rrt.cost.expected_speed = c_.target_speed;
    speed.speed.st_rrt.seed = c_.seed;
    speed.speed.danger_distance = c_.danger_distance + c_.planning_margin;
    speed.speed.segments = 1;
    speed.speed.time_step = 0.1;
    speed.speed.s_step = 0.1;
    speed_planner_ = std::make_unique<MotionPlanner>(speed);

    MotionPlannerConfig path = speed;
    path.path.iterations = 1500;
    path.path.seed = c_.seed;
    path.path.clearance_margin = 0.1;
    path.smoothing.distance_field_resolution = 0.2;
    path.smoothing.influence_distance = 1.0;
    path.smoothing.control_point_spacing = 2.0;
    path.vehicle = KinematicBicycleParams{car_.wheelbase(), car_.max_steering};
    path_planner_ = std::make_unique<MotionPlanner>(path);
  }

  DriveResult run(double time_limit) {
    DriveResult r;
    r.route = route_->vertices();
    state_.body = DynamicState{course_.start.x, course_.start.y, course_.start.heading, 0.0, 0.0};
    r.min_gap = kInf;
    const int steps_per_cycle = static_cast<int>(std::lround(c_.cycle / c_.sim_step));
    const double end_time = time_limit > 0.0 ? std::min(time_limit, c_.max_time) : c_.max_time;
    double t = 0.0, last_attempt = -kInf, applied_a = 0.0;
    Pose2 lead_before = lead_.trajectory.pose_at(-c_.cycle);
    MotionPlan plan;
    for (int cycle = 0; t < end_time; ++cycle) {
      CycleRecord rec;
      rec.t = t;
      rec.ego = state_.body.pose();
      rec.v = state_.v;
      const Pose2 lead_now = lead_.trajectory.pose_at(t);
      rec.lead = lead_now;
      // Observation: pose and the velocity over the last cycle; prediction at constant velocity.
      const Vec2 lead_velocity = (lead_now.position() - lead_before.position()) / c_.cycle;
      lead_before = lead_now;
      const std::vector<DynamicObstacle> predicted{
          predict_constant_velocity(lead_.name, lead_.footprint, lead_now, lead_velocity, t)};

      const Stopwatch clock;
      if (lateral_error(*path_, state_.body.pose().position()) > c_.off_track) {
        rejoin_route();
        rec.path_replanned = true;
        ++r.path_replans;
        r.planned_paths.push_back(path_->vertices());
      }
      plan_speed(t, applied_a, predicted, plan);
      const bool blocked = is_blocked(plan, lead_now, t);
      if (blocked && !overtaking_ && t - last_attempt >= c_.overtake_attempt_period) {
        last_attempt = t;
        ++r.overtake_attempts;
        if (plan_overtake(lead_now, lead_velocity, t)) {
          rec.path_replanned = true;
          ++r.path_replans;
          r.planned_paths.push_back(path_->vertices());
          plan_speed(t, applied_a, predicted, plan);
        }
      }
      rec.planning = clock.elapsed();
      rec.planned_v = reference_at(plan.trajectory, t + c_.cycle).first;
      rec.phase = phase(blocked);

      // Drive one cycle.
      for (int k = 0; k < steps_per_cycle; ++k) {
        const auto [v_ref, a_ref] = reference_at(plan.trajectory, t);
        const double a =
            std::clamp(a_ref + c_.speed_gain * (v_ref - state_.v), -c_.max_deceleration, c_.max_acceleration);
        const double lookahead = std::max(c_.lookahead_min, c_.lookahead_time * state_.v);
        rec.steering = pure_pursuit_steering(car_, state_.body.pose(), *path_, lookahead);
        state_ = step_car(car_, state_, a, rec.steering, c_.sim_step, c_.speed_limit, c_.dynamic_min_speed);
        if (v_ref <= 0.0 && state_.v < 0.05) state_.v = 0.0;  // holding brake at rest
        applied_a = a;
        t += c_.sim_step;
        if (k % 2 == 1) {  // safety checks every 10 ms
          const Pose2 ego = state_.body.pose();
          if (!world_.is_valid(ego)) r.collision = true;
          r.min_gap = std::min(
              r.min_gap, footprint_gap(course_.robot, ego, lead_.footprint, lead_.trajectory.pose_at(t)));
          r.max_speed = std::max(r.max_speed, std::hypot(state_.v, state_.body.vy));
        }
      }
      rec.gap = footprint_gap(course_.robot, rec.ego, lead_.footprint, rec.lead);
      r.cycles.push_back(rec);
      if (r.collision) break;
      const double to_goal = (state_.body.pose().position() - course_.goal.position()).norm();
      if (to_goal <= course_.goal_tolerance && state_.v == 0.0) {
        r.reached_goal = true;
        break;
      }
    }
    r.time = t;
    return r;
  }

 private:
  // Wall and thread-CPU stopwatch.
  class Stopwatch {
   public:
    Stopwatch() : wall_(std::chrono::steady_clock::now()), cpu_(cpu_ms()) {}
    StageTime elapsed() const {
      return {std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_).count(),
              cpu_ms() - cpu_};
    }

   private:
    static double cpu_ms() {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
    }
    std::chrono::steady_clock::time_point wall_;
    double cpu_;
  };

  double ego_s() const { return path_->project(state_.body.pose().position()); }

  void plan_speed(double t, double applied_a, const std::vector<DynamicObstacle>& predicted,
                  MotionPlan& plan) {
    const double s = ego_s();
    const std::vector<Vec2> window = sample_line(*path_, s, s + c_.speed_window, 0.25);
    if ((window.back() - window.front()).norm() < 0.3) {  // at the end of the path: stay at rest
      plan.trajectory = {TrajectoryPoint{t, 0.0, window.back().x(), window.back().y(), 0.0, 0.0, 0.0, 0.0}};
      return;
    }
    const double v = std::min(state_.v, c_.speed_limit);
    const double a = std::clamp(applied_a, -c_.max_deceleration, c_.max_acceleration);
    speed_planner_->plan_speed(window, course_.robot, SpeedPlanStart{t, 0.0, v, a}, predicted, plan);
  }

  // The lead car is ahead on the current path (within the speed window) and the plan keeps the
  // ego below blocked_ratio of the target speed at the end of the horizon.
  bool is_blocked(const MotionPlan& plan, const Pose2& lead, double t) const {
    const double s_lead = path_->project(lead.position());
    const bool on_path = (path_->point_at(s_lead) - lead.position()).norm() < 1.5;
    const double ahead = s_lead - ego_s();
    if (!on_path || ahead <= 0.0 || ahead > c_.speed_window) return false;
    return plan.status != MotionPlanStatus::Ok ||
           reference_at(plan.trajectory, t + 4.9).first < c_.blocked_ratio * c_.target_speed;
  }

  Phase phase(bool blocked) const {
    const double s = ego_s();
    if (path_->length() - s < 8.0) return Phase::Stop;
    if (overtaking_ && s < merge_s_) return Phase::Overtake;
    if (path_->max_abs_curvature(std::max(0.0, s - 2.0), s + 4.0) > 0.05) return Phase::Turn;
    if (blocked) return Phase::Follow;
    return Phase::Cruise;
  }

  // Back to the route: straight to the route 5 m ahead of the ego's projection, then along it.
  void rejoin_route() {
    const Vec2 p = state_.body.pose().position();
    const double s = route_->project(p) + 5.0;
    std::vector<Vec2> points{p};
    for (const Vec2& q : sample_line(*route_, s, route_->length(), 0.25)) points.push_back(q);
    path_ = std::make_unique<ReferenceLine>(points);
    overtaking_ = false;
  }

  // AM-RRT* + B-spline from the ego through the adjacent lane back to the route ahead of the
  // lead car, in a window of the map with the lead car's predicted positions blocked.
  bool plan_overtake(const Pose2& lead, const Vec2& lead_velocity, double t) {
    const double s_lead = route_->project(lead.position());
    const double s_merge = s_lead + c_.overtake_ahead;
    const double s_ego = route_->project(state_.body.pose().position());
    if (s_merge > route_->length() - 5.0) return false;
    // Straight stretch only: overtaking in a turn is not attempted.
    if (route_->max_abs_curvature(s_ego, s_merge + 5.0) > 1e-3) return false;
    // The lead car's predicted positions while the ego passes: from its rear now to its front
    // when the ego reaches the merge point at the target speed.
    const double pass_time = (s_merge - s_ego) / c_.target_speed;
    const Vec2 dir = heading_vector(lead.heading);
    const double travel = lead_velocity.norm() * pass_time;
    const double half_length = 0.5 * lead_.footprint.length + c_.planning_margin;
    const Vec2 centre = lead.to_world(lead_.footprint.center_offset) + 0.5 * travel * dir;
    StaticObstacle blocker{OrientedBox{centre, 2.0 * half_length + travel,
                                       lead_.footprint.width + 2.0 * c_.planning_margin, lead.heading},
                           "lead_car_predicted"};
    // Window: the route stretch, widened by two lanes, clipped to the map.
    Bounds2 window{Vec2::Constant(kInf), Vec2::Constant(-kInf)};
    for (const Vec2& q : sample_line(*route_, s_ego - 5.0, s_merge + 8.0, 1.0)) {
      window.min = window.min.cwiseMin(q - Vec2::Constant(7.0));
      window.max = window.max.cwiseMax(q + Vec2::Constant(7.0));
    }
    window.min = window.min.cwiseMax(course_.bounds.min);
    window.max = window.max.cwiseMin(course_.bounds.max);
    std::vector<StaticObstacle> obstacles = course_.obstacles;
    obstacles.push_back(blocker);
    auto world =
        std::make_shared<const CollisionWorld>(window, Footprint::disk(c_.planning_radius), obstacles);
    const Pose2 start = state_.body.pose();
    const Pose2 goal = route_->pose_at(s_merge);
    if (!world->is_valid(start) || !world->is_valid(goal)) return false;
    const MotionPlan overtake = path_planner_->plan(world, start, goal, 0.5, {}, t, state_.v);
    // Only the path matters here (NoSafeSpeed still has one): the speed is replanned on it next.
    if (overtake.status != MotionPlanStatus::Ok && overtake.status != MotionPlanStatus::NoSafeSpeed)
      return false;
    std::vector<Vec2> points = overtake.optimized_path;
    for (const Vec2& q : sample_line(*route_, route_->project(points.back()) + 0.5, route_->length(), 0.25))
      points.push_back(q);
    const ReferenceLine candidate(points);
    // The car's rectangle along the new path must clear the static obstacles.
    for (double s = 0.0; s <= candidate.length(); s += 0.5)
      if (!world_.is_valid(candidate.pose_at(s))) return false;
    path_ = std::make_unique<ReferenceLine>(candidate);
    merge_s_ = candidate.project(route_->point_at(s_merge));
    overtaking_ = true;
    return true;
  }

  const Scene& course_;
  DriveConfig c_;
  DynamicBicycleParams car_;
  CollisionWorld world_;
  DynamicObstacle lead_;
  std::unique_ptr<ReferenceLine> route_, path_;
  std::unique_ptr<MotionPlanner> speed_planner_, path_planner_;
  CarState state_;
  bool overtaking_ = false;
  double merge_s_ = 0.0;
};

}  // namespace

DriveResult run_drive(const Scene& course, const DriveConfig& config, double time_limit) {
  Drive drive(course, config);
  return drive.run(time_limit);
}

}  // namespace amrrt::drive
