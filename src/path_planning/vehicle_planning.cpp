#include "amrrt/path_planning/vehicle_planning.hpp"

#include <ompl/base/spaces/RealVectorBounds.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {
namespace ob = ompl::base;

namespace {

constexpr double kStraightCurvature = 1e-12;  // 1/m: below this a piece is a straight line
// Arcs are never chorded over more than this turn, so the chord's heading interpolation (the
// shortest way) is the arc's own and the footprint bound below holds.
constexpr double kMaxChordTurn = M_PI / 4.0;
// Poses merged into one chord of a polyline, at most (bounds the quadratic merge cost).
constexpr std::size_t kMaxPolylineRun = 32;

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("VehiclePlanningOptions." + field + " " + what);
}

Pose2 pose_of(const ob::State* state) {
  const auto* s = state->as<ob::SE2StateSpace::StateType>();
  return {s->getX(), s->getY(), s->getYaw()};
}

double mod_two_pi(double angle) {
  const double r = std::fmod(angle, 2.0 * M_PI);
  return r < 0.0 ? r + 2.0 * M_PI : r;
}

// The shortest forward Dubins path (Dubins 1957; the six words LSL, RSR, LSR, RSL, RLR, LRL in
// the normalized form of Shkel & Lumelsky 2001, radius 1). Written here instead of calling
// OMPL's DubinsStateSpace::dubins because Debian's libompl keeps its internal asserts, and one
// of them (a consistency check in dubinsLSR/RSL) aborts the process on rare, valid inputs.
// Every candidate is verified by integrating it to its end pose, so a numerically degenerate
// word can never be returned.
struct DubinsWord {
  int turn[3];     // +1 left, 0 straight, -1 right
  double t, p, q;  // normalized piece lengths (radius 1)
  double length() const { return t + p + q; }
};

// The verified shortest word, or none (no word reaches `to`: numerically degenerate input).
std::optional<DubinsWord> shortest_dubins_word(const Pose2& from, const Pose2& to, double radius) {
  const double dx = (to.x - from.x) / radius, dy = (to.y - from.y) / radius;
  const double d = std::hypot(dx, dy);
  const double theta = d > 0.0 ? std::atan2(dy, dx) : 0.0;
  const double alpha = mod_two_pi(from.heading - theta), beta = mod_two_pi(to.heading - theta);
  const double sa = std::sin(alpha), sb = std::sin(beta), ca = std::cos(alpha), cb = std::cos(beta);
  const double cab = std::cos(alpha - beta);
  // A fixed array: this runs for every neighbour distance of the tree (hundreds per iteration).
  std::array<DubinsWord, 6> words;
  std::size_t count = 0;
  const auto push = [&](DubinsWord w) { words[count++] = w; };
  double sq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);  // LSL
  // With a vanishing straight piece, LSL and RSR are one turn and atan2(0, 0) is arbitrary:
  // give the whole turn to the first arc.
  constexpr double kNoStraight = 1e-7;  // normalized length; below the end check's 1e-6
  if (sq >= -kNoStraight * kNoStraight) {
    const double tmp = std::atan2(cb - ca, d + sa - sb);
    if (sq < kNoStraight * kNoStraight)
      push({{1, 0, 1}, mod_two_pi(beta - alpha), 0.0, 0.0});
    else
      push({{1, 0, 1}, mod_two_pi(tmp - alpha), std::sqrt(sq), mod_two_pi(beta - tmp)});
  }
  sq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);  // RSR
  if (sq >= -kNoStraight * kNoStraight) {
    const double tmp = std::atan2(ca - cb, d - sa + sb);
    if (sq < kNoStraight * kNoStraight)
      push({{-1, 0, -1}, mod_two_pi(alpha - beta), 0.0, 0.0});
    else
      push({{-1, 0, -1}, mod_two_pi(alpha - tmp), std::sqrt(sq), mod_two_pi(tmp - beta)});
  }
  sq = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);  // LSR
  if (sq >= 0.0) {
    const double p = std::sqrt(sq);
    const double tmp = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
    push({{1, 0, -1}, mod_two_pi(tmp - alpha), p, mod_two_pi(tmp - beta)});
  }
  sq = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);  // RSL
  if (sq >= 0.0) {
    const double p = std::sqrt(sq);
    const double tmp = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
    push({{-1, 0, 1}, mod_two_pi(alpha - tmp), p, mod_two_pi(beta - tmp)});
  }
  double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;  // RLR
  if (std::abs(c) <= 1.0) {
    const double p = mod_two_pi(2.0 * M_PI - std::acos(c));
    const double t = mod_two_pi(alpha - std::atan2(ca - cb, d - sa + sb) + p / 2.0);
    push({{-1, 1, -1}, t, p, mod_two_pi(alpha - beta - t + p)});
  }
  c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;  // LRL
  if (std::abs(c) <= 1.0) {
    const double p = mod_two_pi(2.0 * M_PI - std::acos(c));
    const double t = mod_two_pi(-alpha - std::atan2(ca - cb, d + sa - sb) + p / 2.0);
    push({{1, -1, 1}, t, p, mod_two_pi(beta - alpha - t + p)});
  }
  // Shortest first; the first word that integrates to `to` wins (usually the first). Insertion
  // sort of at most six: std::sort here trips GCC 12's -Warray-bounds in the sanitizer build.
  for (std::size_t i = 1; i < count; ++i)
    for (std::size_t j = i; j > 0 && words[j].length() < words[j - 1].length(); --j)
      std::swap(words[j], words[j - 1]);
  const double tolerance = 1e-6 * std::max(1.0, radius);
  for (std::size_t i = 0; i < count; ++i) {
    const DubinsWord& w = words[i];
    Pose2 at = from;
    const double pieces[3] = {w.t, w.p, w.q};
    for (int j = 0; j < 3; ++j)
      if (pieces[j] > 0.0) at = ArcSegment{at, w.turn[j] / radius, pieces[j] * radius}.end();
    if ((at.position() - to.position()).norm() <= tolerance &&
        std::abs(wrap_angle(at.heading - to.heading)) <= 1e-6)
      return w;
  }
  return std::nullopt;
}

ArcPath shortest_dubins(const Pose2& from, const Pose2& to, double radius) {
  ArcPath path;
  const std::optional<DubinsWord> word = shortest_dubins_word(from, to, radius);
  if (!word) return path;
  Pose2 at = from;
  const double pieces[3] = {word->t, word->p, word->q};
  for (int i = 0; i < 3; ++i) {
    if (!(pieces[i] > 0.0)) continue;
    path.push_back(ArcSegment{at, word->turn[i] / radius, pieces[i] * radius});
    at = path.back().end();
  }
  return path;
}

// Arc length of `path` at which the first invalid chord starts, or a negative number when the
// whole path is valid.
//
// Why a chord with margin R theta^2 / 8 covers its arc: parametrize the arc piece of turn theta
// and the chord between its ends by the same u in [0, 1]. The arc's heading is psi_0 + u theta,
// and so is the chord's (CollisionWorld turns the heading uniformly the shortest way, and
// theta <= kMaxChordTurn < pi). So at every u the footprint on the arc is the footprint on the
// chord translated by e(u) = p_arc(u) - p_chord(u). e is the error of linear interpolation of
// p_arc, which vanishes at u = 0 and 1, and |p_arc''(u)| = R theta^2 (centripetal acceleration
// at unit parameter speed R theta). For any unit vector n, n.e(u) is a scalar with the same
// zeros and |(n.e)''| <= R theta^2, so |n.e(u)| <= u (1 - u) R theta^2 / 2 <= R theta^2 / 8;
// choosing n along e(u) gives |e(u)| <= R theta^2 / 8. Hence every footprint on the arc lies
// within R theta^2 / 8 of a footprint on the chord, and a chord that keeps that margin from all
// obstacles and walls proves the arc free. (R theta^2 / 8 is also at least the sagitta
// R (1 - cos(theta / 2)), and there is no separate heading-interpolation error term because the
// headings agree exactly at equal u.)
//
// `clearance` (metres, >= 0) is added to every margin: the footprint must then also keep that
// distance from everything along the arcs.
double first_invalid_arc_length(const CollisionWorld& world, const ArcPath& path, double max_chord_margin,
                                double clearance = 0.0) {
  double travelled = 0.0;
  for (const ArcSegment& piece : path) {
    const double abs_curvature = std::abs(piece.curvature);
    if (abs_curvature < kStraightCurvature) {
      if (!world.is_motion_valid(piece.start, piece.end(), clearance)) return travelled;
    } else {
      const double radius = 1.0 / abs_curvature;
      const double turn = abs_curvature * piece.length;
      const double chord_turn_limit = std::min(kMaxChordTurn, std::sqrt(8.0 * max_chord_margin / radius));
      const int chords = std::max(1, static_cast<int>(std::ceil(turn / chord_turn_limit)));
      const double chord_turn = turn / chords;
      const double margin = radius * chord_turn * chord_turn / 8.0 + clearance;
      Pose2 a = piece.start;
      for (int i = 1; i <= chords; ++i) {
        const Pose2 b = piece.pose_at(piece.length * i / chords);
        if (!world.is_motion_valid(a, b, margin)) return travelled + piece.length * (i - 1) / chords;
        a = b;
      }
    }
    travelled += piece.length;
  }
  return -1.0;
}

// Deviation of poses[i..j] from the chord poses[i] -> poses[j] at equal parameter, metres:
// position error plus `lever` x heading error. Both the polyline and the chord are linear in u
// between the samples, so the largest deviation is at a sample.
double run_margin(const std::vector<Pose2>& poses, std::size_t i, std::size_t j, double lever) {
  const Pose2& a = poses[i];
  const Pose2& b = poses[j];
  const double turn = wrap_angle(b.heading - a.heading);
  double margin = 0.0;
  double heading = a.heading;  // unwrapped heading along the run
  for (std::size_t k = i + 1; k < j; ++k) {
    heading += wrap_angle(poses[k].heading - poses[k - 1].heading);
    const double u = static_cast<double>(k - i) / static_cast<double>(j - i);
    const Vec2 on_chord = (1.0 - u) * a.position() + u * b.position();
    const double deviation =
        (poses[k].position() - on_chord).norm() + lever * std::abs(heading - (a.heading + u * turn));
    margin = std::max(margin, deviation);
  }
  return margin;
}

// Index of the pose where the first invalid chord starts, or -1 when the polyline is valid.
long first_invalid_pose(const CollisionWorld& world, const std::vector<Pose2>& poses,
                        double max_chord_margin) {
  if (poses.empty()) return -1;
  if (poses.size() == 1) return world.is_valid(poses.front()) ? -1 : 0;
  // A disk is unchanged by rotation about its centre: the heading error does not move it.
  const double lever = world.robot().is_disk() ? 0.0 : world.robot().bounding_radius();
  std::size_t i = 0;
  while (i + 1 < poses.size()) {
    std::size_t j = i + 1;
    double margin = 0.0;
    while (j + 1 < poses.size() && j + 1 - i <= kMaxPolylineRun) {
      const double next = run_margin(poses, i, j + 1, lever);
      if (next > max_chord_margin) break;
      ++j;
      margin = next;
    }
    if (!world.is_motion_valid(poses[i], poses[j], margin)) return static_cast<long>(i);
    i = j;
  }
  return -1;
}

}  // namespace

void VehiclePlanningOptions::validate() const {
  require(kinematic.wheelbase > 0.0 && std::isfinite(kinematic.wheelbase), "kinematic.wheelbase",
          "must be > 0");
  require(kinematic.max_steering > 0.0 && kinematic.max_steering < M_PI / 2.0, "kinematic.max_steering",
          "must be in (0, pi/2)");
  require(dynamic.mass > 0.0 && dynamic.yaw_inertia > 0.0 && dynamic.cg_to_front > 0.0 &&
              dynamic.cg_to_rear > 0.0 && dynamic.front_cornering_stiffness > 0.0 &&
              dynamic.rear_cornering_stiffness > 0.0,
          "dynamic", "must have positive mass, inertia, axle distances and cornering stiffnesses");
  require(dynamic.max_steering > 0.0 && dynamic.max_steering < M_PI / 2.0, "dynamic.max_steering",
          "must be in (0, pi/2)");
  require(speed > 0.0 && std::isfinite(speed), "speed", "must be > 0");
  require(max_chord_margin > 0.0 && std::isfinite(max_chord_margin), "max_chord_margin", "must be > 0");
  require(planning_steering_fraction > 0.0 && planning_steering_fraction <= 1.0, "planning_steering_fraction",
          "must be in (0, 1]");
  require(simulation_step > 0.0 && std::isfinite(simulation_step), "simulation_step", "must be > 0");
  require(lateral_gain >= 0.0 && std::isfinite(lateral_gain), "lateral_gain", "must be >= 0");
  require(heading_gain >= 0.0 && std::isfinite(heading_gain), "heading_gain", "must be >= 0");
  require(max_tracking_error > 0.0 && std::isfinite(max_tracking_error), "max_tracking_error", "must be > 0");
}

Vec2 dynamic_steady_state(const DynamicBicycleParams& p, double vx, double steering) {
  if (!(vx > 0.0)) throw std::invalid_argument("dynamic_steady_state: vx must be > 0");
  // dynamic_derivative's v_y and omega rows are linear in (v_y, omega) for a fixed steering:
  // with c = cos(steering), a = L_f, b = L_r:
  //   m dv_y/dt = c F_f + F_r - m vx omega,   I_z domega/dt = a c F_f - b F_r,
  //   F_f = C_f (steering - (v_y + a omega) / vx),   F_r = -C_r (v_y - b omega) / vx.
  const double c = std::cos(steering), a = p.cg_to_front, b = p.cg_to_rear;
  const double cf = p.front_cornering_stiffness, cr = p.rear_cornering_stiffness;
  Eigen::Matrix2d A;
  A << -(c * cf + cr) / vx, -(c * cf * a - cr * b) / vx - p.mass * vx, -(a * c * cf - b * cr) / vx,
      -(a * a * c * cf + b * b * cr) / vx;
  const Eigen::Vector2d rhs(-c * cf * steering, -a * c * cf * steering);
  return A.partialPivLu().solve(rhs);
}

double dynamic_steady_state_curvature(const DynamicBicycleParams& p, double vx, double steering) {
  const Vec2 s = dynamic_steady_state(p, vx, steering);
  return s.y() / std::hypot(vx, s.x() - p.cg_to_rear * s.y());
}

Pose2 rear_axle_pose(const DynamicBicycleParams& p, const DynamicState& s) {
  return {s.x - p.cg_to_rear * std::cos(s.yaw), s.y - p.cg_to_rear * std::sin(s.yaw), s.yaw};
}

double rear_axle_course(const DynamicBicycleParams& p, double vx, const DynamicState& s) {
  return wrap_angle(s.yaw + std::atan2(s.vy - p.cg_to_rear * s.yaw_rate, vx));
}

DynamicState dynamic_state_at_rear_axle(const DynamicBicycleParams& p, double vx, const Pose2& course,
                                        double lateral_speed, double yaw_rate) {
  DynamicState d;
  d.vy = lateral_speed;
  d.yaw_rate = yaw_rate;
  d.yaw = wrap_angle(course.heading - std::atan2(lateral_speed - p.cg_to_rear * yaw_rate, vx));
  d.x = course.x + p.cg_to_rear * std::cos(d.yaw);
  d.y = course.y + p.cg_to_rear * std::sin(d.yaw);
  return d;
}

double dynamic_steady_state_steering(const DynamicBicycleParams& p, double vx, double curvature) {
  const double target = std::abs(curvature);
  double lo = 0.0, hi = p.max_steering;
  if (dynamic_steady_state_curvature(p, vx, hi) < target)
    throw std::invalid_argument("dynamic_steady_state_steering: curvature " + std::to_string(curvature) +
                                " 1/m needs more than the steering limit");
  while (hi - lo > 1e-12) {
    const double mid = 0.5 * (lo + hi);
    (dynamic_steady_state_curvature(p, vx, mid) < target ? lo : hi) = mid;
  }
  return std::copysign(0.5 * (lo + hi), curvature);
}

double planning_turning_radius(const VehiclePlanningOptions& options) {
  options.validate();
  if (options.model == VehicleModelKind::Kinematic) return options.kinematic.min_turning_radius();
  const double steering = options.planning_steering_fraction * options.dynamic.max_steering;
  return 1.0 / dynamic_steady_state_curvature(options.dynamic, options.speed, steering);
}

Pose2 ArcSegment::pose_at(double s) const {
  const double h = start.heading;
  if (std::abs(curvature) < kStraightCurvature)
    return {start.x + s * std::cos(h), start.y + s * std::sin(h), h};
  const double h1 = h + curvature * s;
  return {start.x + (std::sin(h1) - std::sin(h)) / curvature,
          start.y - (std::cos(h1) - std::cos(h)) / curvature, wrap_angle(h1)};
}

ArcPath dubins_arc_path(const Pose2& from, const Pose2& to, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("dubins_arc_path: radius must be > 0");
  return shortest_dubins(from, to, radius);
}

double arc_path_length(const ArcPath& path) {
  double length = 0.0;
  for (const ArcSegment& piece : path) length += piece.length;
  return length;
}

namespace {
// The piece holding arc length s (the later one at a junction) and s relative to its start.
std::pair<const ArcSegment*, double> locate(const ArcPath& path, double s) {
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (s < path[i].length || i + 1 == path.size()) return {&path[i], std::clamp(s, 0.0, path[i].length)};
    s -= path[i].length;
  }
  return {nullptr, 0.0};
}
}  // namespace

Pose2 arc_path_pose_at(const ArcPath& path, double s) {
  const auto [piece, local] = locate(path, std::max(s, 0.0));
  return piece == nullptr ? Pose2{} : piece->pose_at(local);
}

double arc_path_curvature_at(const ArcPath& path, double s) {
  const auto [piece, local] = locate(path, std::max(s, 0.0));
  (void)local;
  return piece == nullptr ? 0.0 : piece->curvature;
}

std::vector<Pose2> sample_arc_path(const ArcPath& path, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("sample_arc_path: spacing must be > 0");
  std::vector<Pose2> poses;
  if (path.empty()) return poses;
  for (const ArcSegment& piece : path) {
    const int steps = std::max(1, static_cast<int>(std::ceil(piece.length / spacing)));
    if (poses.empty()) poses.push_back(piece.start);
    for (int i = 1; i <= steps; ++i) poses.push_back(piece.pose_at(piece.length * i / steps));
  }
  return poses;
}

bool check_arc_path(const CollisionWorld& world, const ArcPath& path, double max_chord_margin) {
  return first_invalid_arc_length(world, path, max_chord_margin) < 0.0;
}

bool check_pose_polyline(const CollisionWorld& world, const std::vector<Pose2>& poses,
                         double max_chord_margin) {
  return first_invalid_pose(world, poses, max_chord_margin) < 0;
}

TrackedDrive track_arc_path(const VehiclePlanningOptions& options, const ArcPath& reference,
                            const DynamicState& start) {
  const DynamicBicycleParams& p = options.dynamic;
  const double vx = options.speed, dt = options.simulation_step;
  TrackedDrive drive;
  drive.track.push_back(start);
  drive.poses.push_back(rear_axle_pose(p, start));
  const double length = arc_path_length(reference);
  if (reference.empty() || length <= 0.0) return drive;
  // Feed-forward steering per piece: the model's steady-state steering for its curvature.
  const double reachable = dynamic_steady_state_curvature(p, vx, p.max_steering);
  // Feed-forward steering per piece, and the tracked point's course minus yaw in that steady turn.
  std::vector<double> feed_forward, steady_slip;
  for (const ArcSegment& piece : reference) {
    if (std::abs(piece.curvature) > reachable) {
      drive.steering_exceeded = true;  // even the steady turn would need more than delta_max
      return drive;
    }
    feed_forward.push_back(dynamic_steady_state_steering(p, vx, piece.curvature));
    const Vec2 steady = dynamic_steady_state(p, vx, feed_forward.back());
    steady_slip.push_back(std::atan2(steady.x() - p.cg_to_rear * steady.y(), vx));
  }

  // Generous step budget: the CG moves at least vx per second along its heading.
  const auto max_steps = static_cast<std::size_t>(std::ceil(3.0 * length / (vx * dt))) + 100;
  double s = 0.0;  // arc length of the tracked point's projection on the reference
  DynamicState state = start;
  for (std::size_t step = 0;; ++step) {
    // Project the tracked point on the reference (Gauss-Newton on the tangent, from the last projection).
    const Vec2 point = drive.poses.back().position();
    Pose2 ref{};
    for (int it = 0; it < 3; ++it) {
      ref = arc_path_pose_at(reference, s);
      const Vec2 tangent(std::cos(ref.heading), std::sin(ref.heading));
      s = std::clamp(s + tangent.dot(point - ref.position()), 0.0, length);
    }
    ref = arc_path_pose_at(reference, s);
    const Vec2 error = point - ref.position();
    drive.max_tracking_error = std::max(drive.max_tracking_error, error.norm());
    if (drive.max_tracking_error > options.max_tracking_error) {
      drive.error_exceeded = true;
      break;
    }
    if (s >= length || step >= max_steps) {
      if (s < length) drive.error_exceeded = true;  // never reached the end
      break;
    }
    const Vec2 normal(-std::sin(ref.heading), std::cos(ref.heading));
    const double lateral_error = normal.dot(error);
    std::size_t piece = 0;
    for (double rest = s; piece + 1 < reference.size() && rest >= reference[piece].length; ++piece)
      rest -= reference[piece].length;
    // Heading error from the yaw plus the piece's steady slip, not from the course itself: the
    // course moves with the slip angle while the turn builds up, the yaw is smooth.
    const double heading_error = wrap_angle(state.yaw + steady_slip[piece] - ref.heading);
    const double demand =
        feed_forward[piece] - options.lateral_gain * lateral_error - options.heading_gain * heading_error;
    drive.max_abs_steering = std::max(drive.max_abs_steering, std::abs(demand));
    // The actuator saturates at delta_max; the tracking-error bound decides whether that was acceptable.
    const double steering = std::clamp(demand, -p.max_steering, p.max_steering);
    drive.steering.push_back(steering);
    const double course_before = rear_axle_course(p, vx, state);
    state = dynamic_step(p, state, vx, steering, dt);
    drive.track.push_back(state);
    drive.poses.push_back(rear_axle_pose(p, state));
    // Curvature of the tracked point's path over the step: course change over distance.
    const double moved =
        (drive.poses.back().position() - drive.poses[drive.poses.size() - 2].position()).norm();
    const double turned = std::abs(wrap_angle(rear_axle_course(p, vx, state) - course_before));
    drive.max_curvature = std::max(drive.max_curvature, moved > 0.0 ? turned / moved : 0.0);
  }
  return drive;
}

namespace {

using TreeState = VehicleStateSpace::StateType;

// Relative slack of the per-edge tracking bound (see VehicleMotionValidator in the header).
constexpr double kEdgeBoundSlack = 1e-4;
// Per component (m, rad, m/s, rad/s): a re-simulated carried state this close to the stored one
// counts as unchanged, and the re-simulation of its subtree stops there (header comment).
constexpr double kCarriedStateTolerance = 1e-9;

// The carried numbers of a tree state, in one value.
struct CarriedState {
  double lateral_speed = 0.0;
  double yaw_rate = 0.0;
  double axle_offset_x = 0.0;
  double axle_offset_y = 0.0;
  double course_offset = 0.0;
};

CarriedState carried_of(const TreeState& s) {
  return {s.lateral_speed, s.yaw_rate, s.axle_offset_x, s.axle_offset_y, s.course_offset};
}

void store_carried(const CarriedState& c, TreeState* s) {
  s->lateral_speed = c.lateral_speed;
  s->yaw_rate = c.yaw_rate;
  s->axle_offset_x = c.axle_offset_x;
  s->axle_offset_y = c.axle_offset_y;
  s->course_offset = c.course_offset;
}

// The carried numbers that put the dynamic state `driven` at the reference pose `at`.
CarriedState carried_at(const VehiclePlanningOptions& options, const Pose2& at, const DynamicState& driven) {
  const Pose2 axle = rear_axle_pose(options.dynamic, driven);
  return {driven.vy, driven.yaw_rate, axle.x - at.x, axle.y - at.y,
          wrap_angle(rear_axle_course(options.dynamic, options.speed, driven) - at.heading)};
}

DynamicState dynamic_state_of(const VehiclePlanningOptions& options, const Pose2& at, const CarriedState& c) {
  const Pose2 axle_course{at.x + c.axle_offset_x, at.y + c.axle_offset_y,
                          wrap_angle(at.heading + c.course_offset)};
  return dynamic_state_at_rear_axle(options.dynamic, options.speed, axle_course, c.lateral_speed, c.yaw_rate);
}

bool nearly_equal(const CarriedState& a, const CarriedState& b) {
  return std::max({std::abs(a.lateral_speed - b.lateral_speed), std::abs(a.yaw_rate - b.yaw_rate),
                   std::abs(a.axle_offset_x - b.axle_offset_x), std::abs(a.axle_offset_y - b.axle_offset_y),
                   std::abs(wrap_angle(a.course_offset - b.course_offset))}) <= kCarriedStateTolerance;
}

// The options of one edge's drive: the tracking bound less its slack.
VehiclePlanningOptions edge_drive_options(const VehiclePlanningOptions& options) {
  VehiclePlanningOptions edge = options;
  edge.max_tracking_error = (1.0 - kEdgeBoundSlack) * options.max_tracking_error;
  return edge;
}

// Drives `reference` from `start` with the edge options into `drive`; returns the index of the
// first sample that breaks a bound or starts a colliding chord of the track, or -1.
long first_unacceptable_sample(const CollisionWorld& world, const VehiclePlanningOptions& edge_options,
                               const ArcPath& reference, const DynamicState& start, TrackedDrive& drive) {
  drive = track_arc_path(edge_options, reference, start);
  if (!drive.feasible()) return static_cast<long>(drive.track.size()) - 1;
  return first_invalid_pose(world, drive.poses, edge_options.max_chord_margin);
}

// Re-drives the subtree of `root` from root's new carried state `root_state`, depth first in
// child order, not below descendants whose new state is nearly_equal to the stored one. With
// `updates` null: false as soon as a re-driven edge is no longer acceptable (its reference
// clearance does not depend on the state and is not re-checked), else true. Otherwise every
// edge is re-driven the same way (no checks) and the descendants' new states are appended to
// `updates`, parents before children; nothing is written, so the comparisons see the old states.
bool resimulate_subtree(const CollisionWorld& world, const VehiclePlanningOptions& edge_options,
                        double radius, const TreeState& root, const CarriedState& root_state,
                        std::vector<std::pair<TreeState*, CarriedState>>* updates) {
  if (root.tree_children().empty() || nearly_equal(root_state, carried_of(root))) return true;
  std::vector<std::pair<const TreeState*, CarriedState>> pending{{&root, root_state}};
  TrackedDrive drive;
  while (!pending.empty()) {
    const auto [node, state] = pending.back();
    pending.pop_back();
    const Pose2 at = pose_of(node);
    const DynamicState start = dynamic_state_of(edge_options, at, state);
    for (TreeState* child : node->tree_children()) {
      const Pose2 child_pose = pose_of(child);
      const ArcPath reference = shortest_dubins(at, child_pose, radius);
      if (updates == nullptr) {
        if (first_unacceptable_sample(world, edge_options, reference, start, drive) >= 0) return false;
      } else {
        drive = track_arc_path(edge_options, reference, start);
      }
      const CarriedState next = carried_at(edge_options, child_pose, drive.track.back());
      if (updates != nullptr) updates->emplace_back(child, next);
      if (!nearly_equal(next, carried_of(*child)) && !child->tree_children().empty())
        pending.emplace_back(child, next);
    }
  }
  return true;
}

}  // namespace

VehicleStateSpace::VehicleStateSpace(double turning_radius) : ob::DubinsStateSpace(turning_radius) {
  if (!(turning_radius > 0.0) || !std::isfinite(turning_radius))
    throw std::invalid_argument("VehicleStateSpace: turning radius must be > 0");
  setName("Vehicle" + getName());
}

double VehicleStateSpace::distance(const ob::State* state1, const ob::State* state2) const {
  const std::optional<DubinsWord> word = shortest_dubins_word(pose_of(state1), pose_of(state2), rho_);
  return word ? word->length() * rho_ : 0.0;
}

void VehicleStateSpace::interpolate(const ob::State* from, const ob::State* to, double t,
                                    ob::State* state) const {
  const ArcPath path = shortest_dubins(pose_of(from), pose_of(to), rho_);
  const Pose2 p = arc_path_pose_at(path, std::clamp(t, 0.0, 1.0) * arc_path_length(path));
  auto* out = state->as<ob::SE2StateSpace::StateType>();
  out->setXY(p.x, p.y);
  out->setYaw(p.heading);
}

ob::State* VehicleStateSpace::allocState() const {
  auto* state = new StateType;
  allocStateComponents(state);
  return state;
}

void VehicleStateSpace::freeState(ob::State* state) const {
  auto* s = static_cast<StateType*>(state);
  if (s->tree_parent_ != nullptr) {
    auto& siblings = s->tree_parent_->tree_children_;
    siblings.erase(std::find(siblings.begin(), siblings.end(), s));
  }
  for (StateType* child : s->tree_children_) child->tree_parent_ = nullptr;
  for (unsigned int i = 0; i < componentCount_; ++i) components_[i]->freeState(s->components[i]);
  delete[] s->components;
  delete s;
}

void VehicleStateSpace::copyState(ob::State* destination, const ob::State* source) const {
  ob::DubinsStateSpace::copyState(destination, source);
  auto* d = static_cast<StateType*>(destination);
  const auto* s = static_cast<const StateType*>(source);
  store_carried(carried_of(*s), d);
}

DynamicState to_dynamic_state(const VehiclePlanningOptions& options, const ob::State* state) {
  return dynamic_state_of(options, pose_of(state), carried_of(*static_cast<const TreeState*>(state)));
}

VehicleMotionValidator::VehicleMotionValidator(const ob::SpaceInformationPtr& si,
                                               std::shared_ptr<const CollisionWorld> world,
                                               const VehiclePlanningOptions& options)
    : ob::MotionValidator(si), world_(std::move(world)), options_(options) {
  if (!world_) throw std::invalid_argument("VehicleMotionValidator: world must not be null");
  options_.validate();
  const auto* space = dynamic_cast<const VehicleStateSpace*>(si->getStateSpace().get());
  if (space == nullptr)
    throw std::invalid_argument("VehicleMotionValidator: the state space must be a VehicleStateSpace");
  radius_ = space->turning_radius();
}

TrackedDrive VehicleMotionValidator::drive(const ob::State* s1, const ob::State* s2) const {
  const ArcPath reference = shortest_dubins(pose_of(s1), pose_of(s2), radius_);
  return track_arc_path(options_, reference, to_dynamic_state(options_, s1));
}

bool VehicleMotionValidator::check(const ob::State* s1, const ob::State* s2, double* valid_fraction) const {
  const ArcPath reference = shortest_dubins(pose_of(s1), pose_of(s2), radius_);
  const double length = arc_path_length(reference);
  if (options_.model == VehicleModelKind::Kinematic) {
    const double invalid_at = first_invalid_arc_length(*world_, reference, options_.max_chord_margin);
    if (invalid_at < 0.0) return true;
    if (valid_fraction) *valid_fraction = length > 0.0 ? invalid_at / length : 0.0;
    return false;
  }
  // Dynamic: (1) the reference must keep max_tracking_error from everything, so that any drive
  // that stays within the bound of it (the end-to-end re-simulation of drive_path included) is
  // collision-free for a disk robot; (2) this edge's own drive from s1's carried state must stay
  // within the bound; (3) that drive's track is checked itself (covers the heading of rectangles).
  const double reference_invalid_at =
      first_invalid_arc_length(*world_, reference, options_.max_chord_margin, options_.max_tracking_error);
  if (reference_invalid_at >= 0.0) {
    if (valid_fraction) *valid_fraction = length > 0.0 ? reference_invalid_at / length : 0.0;
    return false;
  }
  const VehiclePlanningOptions edge_options = edge_drive_options(options_);
  TrackedDrive tracked;
  const long invalid_at =
      first_unacceptable_sample(*world_, edge_options, reference, to_dynamic_state(options_, s1), tracked);
  if (invalid_at >= 0) {
    if (valid_fraction) {
      // Fraction of the way along the reference where the track stopped being acceptable.
      const Vec2 at = tracked.poses[static_cast<std::size_t>(invalid_at)].position();
      const double travelled = (at - tracked.poses.front().position()).norm();
      *valid_fraction = length > 0.0 ? std::min(1.0, travelled / length) : 0.0;
    }
    return false;
  }
  // (4) A tree node as s2 (a rewiring candidate): its subtree, re-driven from the state s2 would get.
  const auto& target = *static_cast<const TreeState*>(s2);
  if (resimulate_subtree(*world_, edge_options, radius_, target,
                         carried_at(options_, pose_of(s2), tracked.track.back()), nullptr))
    return true;
  if (valid_fraction) *valid_fraction = 1.0;
  return false;
}

bool VehicleMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const bool ok = check(s1, s2, nullptr);
  (ok ? valid_ : invalid_)++;
  return ok;
}

bool VehicleMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                         std::pair<ob::State*, double>& last_valid) const {
  double fraction = 0.0;
  const bool ok = check(s1, s2, &fraction);
  if (!ok) {
    last_valid.second = fraction;
    if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, fraction, last_valid.first);
  }
  (ok ? valid_ : invalid_)++;
  return ok;
}

void VehicleMotionValidator::commit_edge(const ob::State* parent, ob::State* child) const {
  if (options_.model != VehicleModelKind::Dynamic) return;
  const auto* p = static_cast<const TreeState*>(parent);
  auto* c = static_cast<TreeState*>(child);
  for (const TreeState* ancestor = p; ancestor != nullptr; ancestor = ancestor->tree_parent_)
    if (ancestor == c)
      throw std::invalid_argument("VehicleMotionValidator::commit_edge: the parent is the child or below it");
  if (c->tree_parent_ != nullptr) {
    auto& siblings = c->tree_parent_->tree_children_;
    siblings.erase(std::find(siblings.begin(), siblings.end(), c));
  }
  c->tree_parent_ = p;
  p->tree_children_.push_back(c);
  // The same drives as check() made, so that what was checked is what is stored.
  const VehiclePlanningOptions edge_options = edge_drive_options(options_);
  const TrackedDrive tracked =
      track_arc_path(edge_options, shortest_dubins(pose_of(parent), pose_of(child), radius_),
                     to_dynamic_state(options_, parent));
  const CarriedState end = carried_at(options_, pose_of(child), tracked.track.back());
  std::vector<std::pair<TreeState*, CarriedState>> updates;
  resimulate_subtree(*world_, edge_options, radius_, *c, end, &updates);
  store_carried(end, c);
  for (const auto& [node, state] : updates) store_carried(state, node);
}

ob::SpaceInformationPtr make_vehicle_space_information(const Scene& scene,
                                                       std::shared_ptr<const CollisionWorld> world,
                                                       const VehiclePlanningOptions& options) {
  if (!world) throw std::invalid_argument("make_vehicle_space_information: world must not be null");
  auto space = std::make_shared<VehicleStateSpace>(planning_turning_radius(options));
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, scene.bounds.min.x());
  bounds.setLow(1, scene.bounds.min.y());
  bounds.setHigh(0, scene.bounds.max.x());
  bounds.setHigh(1, scene.bounds.max.y());
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<WorldValidityChecker>(si, world));
  si->setMotionValidator(std::make_shared<VehicleMotionValidator>(si, world, options));
  si->setup();
  return si;
}

std::shared_ptr<AMRRTstar> make_vehicle_amrrt_star(const ob::SpaceInformationPtr& si,
                                                   std::shared_ptr<const CollisionWorld> world) {
  auto validator = std::dynamic_pointer_cast<const VehicleMotionValidator>(si->getMotionValidator());
  if (!validator)
    throw std::invalid_argument(
        "make_vehicle_amrrt_star: the motion validator must be a VehicleMotionValidator");
  auto planner = std::make_shared<AMRRTstar>(si, std::move(world));
  // Table 2 (docs/vehicle-planning-table2.md) is measured with OMPL's k-nearest neighbourhood.
  planner->set_use_k_nearest(true);
  planner->set_edge_committed_callback(
      [validator](const ob::State* parent, ob::State* child) { validator->commit_edge(parent, child); });
  return planner;
}

DrivenPath drive_path(const CollisionWorld& world, const VehiclePlanningOptions& options,
                      const std::vector<Pose2>& states) {
  options.validate();
  DrivenPath out;
  const double radius = planning_turning_radius(options);
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    const ArcPath edge = dubins_arc_path(states[i], states[i + 1], radius);
    out.reference.insert(out.reference.end(), edge.begin(), edge.end());
  }
  if (options.model == VehicleModelKind::Kinematic) {
    double max_curvature = 0.0;
    for (const ArcSegment& piece : out.reference)
      max_curvature = std::max(max_curvature, std::abs(piece.curvature));
    out.max_abs_steering = std::atan(options.kinematic.wheelbase * max_curvature);
    out.feasible = out.max_abs_steering <= options.kinematic.max_steering * (1.0 + 1e-9);
    out.poses = out.reference.empty()
                    ? states
                    : sample_arc_path(out.reference, options.speed * options.simulation_step);
    out.collision_free = check_arc_path(world, out.reference, options.max_chord_margin);
  } else {
    DynamicState start;
    if (!states.empty())
      start = dynamic_state_at_rear_axle(options.dynamic, options.speed, states.front(), 0.0, 0.0);
    const TrackedDrive tracked = track_arc_path(options, out.reference, start);
    out.poses = tracked.poses;
    out.max_abs_steering = tracked.max_abs_steering;
    out.max_tracking_error = tracked.max_tracking_error;
    out.feasible = tracked.feasible();
    out.collision_free = check_pose_polyline(world, out.poses, options.max_chord_margin);
  }
  for (const Pose2& pose : out.poses) out.positions.push_back(pose.position());
  return out;
}

}  // namespace amrrt
