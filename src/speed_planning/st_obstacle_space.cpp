#include "amrrt/speed_planning/st_obstacle_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "amrrt/scene/input_limits.hpp"
#include "geometry/convex_decomposition.hpp"
#include "geometry/planar_distance.hpp"
#include "support/checked_int.hpp"

namespace amrrt {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The distances are exact up to round-off (geometry/planar_distance.hpp); occupancy thresholds
// carry this much extra for it.
constexpr double kRoundOffMargin = 1e-9;

using geometry::ConvexPart;

// A planar shape as convex parts, with the circles that bound it from outside (about the pose's
// reference point) and from inside (about `inner_offset`), which decide most samples without a
// distance query.
struct Body {
  std::optional<Footprint> footprint;  // a moving body: its parts follow its pose
  std::vector<ConvexPart> parts;       // a static body: its parts in the world frame
  double outer_radius = 0.0;           // about the reference point
  Vec2 inner_offset = Vec2::Zero();    // centre of an inscribed disk, body frame
  double inner_radius = -1.0;          // < 0: no inscribed disk known (non-convex polygon)

  // A rectangle footprint as a geometry::Box at `pose` (the distance between two of them costs a
  // fifth of the polygons' distance); none for a disk or a static body.
  std::optional<geometry::Box> box_at(const Pose2& pose) const {
    if (!footprint || footprint->is_disk()) return std::nullopt;
    geometry::Box box;
    box.center = pose.to_world(footprint->center_offset);
    box.axis = heading_vector(pose.heading);
    box.half_length = 0.5 * footprint->length;
    box.half_width = 0.5 * footprint->width;
    return box;
  }

  // The parts, world frame, with the body's reference point at `pose`.
  std::vector<ConvexPart> parts_at(const Pose2& pose) const {
    return footprint ? geometry::convex_parts(footprint->at(pose), "footprint") : parts;
  }
};

// Distance between the robot's part and a body's parts, 0 when they overlap.
double parts_distance(const ConvexPart& robot, const std::vector<ConvexPart>& body) {
  double best = kInfinity;
  for (const ConvexPart& part : body) best = std::min(best, geometry::signed_distance(robot, part));
  return std::max(0.0, best);
}

Body footprint_body(const Footprint& f, const std::string& what) {
  Body b;
  if (f.is_disk()) {
    if (!(f.radius > 0.0))
      throw std::invalid_argument("StObstacleSpace: " + what + " disk radius must be > 0");
    b.inner_radius = f.radius;
  } else {
    if (!(f.length > 0.0) || !(f.width > 0.0))
      throw std::invalid_argument("StObstacleSpace: " + what + " rectangle length and width must be > 0");
    b.inner_offset = f.center_offset;
    b.inner_radius = 0.5 * std::min(f.length, f.width);
  }
  b.footprint = f;
  b.outer_radius = f.bounding_radius();
  return b;
}

// A static obstacle as a Body posed at `pose` (its reference point).
std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The documented ranges (amrrt/scene/input_limits.hpp): beyond them sample counts overflow.
void check_ranges(const Footprint& robot, const std::vector<StaticObstacle>& obstacles,
                  const std::vector<DynamicObstacle>& dynamic_obstacles) {
  std::optional<limits::RangeViolation> violation = limits::range_violation(robot, "robot");
  for (size_t i = 0; i < obstacles.size() && !violation; ++i)
    violation = limits::range_violation(obstacles[i].shape, "obstacles[" + std::to_string(i) + "]");
  for (size_t i = 0; i < dynamic_obstacles.size() && !violation; ++i)
    violation = limits::range_violation(dynamic_obstacles[i], "dynamic_obstacles[" + std::to_string(i) + "]");
  if (violation)
    throw std::invalid_argument("StObstacleSpace: " + violation->field + " " + violation->message);
}

Body static_body(const StaticObstacle& obstacle, size_t index, Pose2& pose) {
  const std::string what = "obstacles[" + std::to_string(index) + "]";
  Body b;
  if (const auto* circle = std::get_if<Circle>(&obstacle.shape)) {
    if (!(circle->radius > 0.0))
      throw std::invalid_argument("StObstacleSpace: " + what + " radius must be > 0");
    b.outer_radius = b.inner_radius = circle->radius;
    pose = {circle->center.x(), circle->center.y(), 0.0};
  } else if (const auto* box = std::get_if<OrientedBox>(&obstacle.shape)) {
    if (!(box->length > 0.0) || !(box->width > 0.0))
      throw std::invalid_argument("StObstacleSpace: " + what + " length and width must be > 0");
    b.outer_radius = 0.5 * std::hypot(box->length, box->width);
    b.inner_radius = 0.5 * std::min(box->length, box->width);
    pose = {box->center.x(), box->center.y(), box->heading};
  } else {
    const auto& vertices = std::get<Polygon>(obstacle.shape).vertices;
    if (!is_simple_polygon(vertices))
      throw std::invalid_argument("StObstacleSpace: " + what + " polygon is not simple");
    Vec2 centre = Vec2::Zero();
    for (const Vec2& p : vertices) centre += p;
    centre /= static_cast<double>(vertices.size());
    for (const Vec2& p : vertices) b.outer_radius = std::max(b.outer_radius, (p - centre).norm());
    pose = {centre.x(), centre.y(), 0.0};
  }
  b.parts = geometry::convex_parts(obstacle.shape, "StObstacleSpace: " + what);
  return b;
}

// Largest displacement of any point of a body with bounding radius r over [t_lo, t_hi]
// relative to its placement at t_ref. Trajectories are piecewise linear in time, so the
// bound (position change plus r times heading change) peaks at the window ends or a knot.
double max_displacement(const Trajectory& trajectory, double r, double t_ref, double t_lo, double t_hi) {
  std::vector<double> times{t_lo, t_hi};
  if (trajectory.kind == Trajectory::Kind::ConstantVelocity) {
    times.push_back(trajectory.start_time);
  } else {
    for (const auto& w : trajectory.waypoints) times.push_back(w.t);
  }
  const Pose2 ref = trajectory.pose_at(t_ref);
  double worst = 0.0;
  for (double t : times) {
    if (t < t_lo || t > t_hi) continue;
    const Pose2 p = trajectory.pose_at(t);
    worst = std::max(
        worst, (p.position() - ref.position()).norm() + r * std::abs(wrap_angle(p.heading - ref.heading)));
  }
  return worst;
}

}  // namespace

struct StObstacleSpace::Impl {
  std::shared_ptr<const ReferenceLine> line;  // shared with the caller's other spaces (no copy per horizon)
  const ReferenceLine& path;
  StSpaceConfig config;
  double s_end = 0.0;
  int slices = 0;
  int samples = 0;
  // |d distance / d s| <= 1 + r_robot |kappa| for the robot moving along the path: r_robot, and
  // per sample the largest |kappa| within half an s-step of it, as a sparse table of range maxima
  // (level l holds the maxima of 2^l samples from each one), so that a skip over straight road
  // is not shortened by a curve elsewhere on the path.
  double robot_radius = 0.0;
  std::vector<std::vector<double>> curvature_max;
  Body robot;
  std::vector<Body> dynamic_bodies;
  std::vector<DynamicObstacle> dynamic;
  std::vector<Body> static_bodies;
  std::vector<Pose2> static_poses;
  std::vector<std::vector<Interval>> per_obstacle;  // per slice
  std::vector<std::vector<Interval>> merged;        // per slice: disjoint, sorted
  std::vector<double> window_lo, window_hi;         // per slice: the s it knows (StSpaceConfig::reach)
  // Per slice, for range_free: the known s-range with its 1e-9 round-off allowance, and the lowest
  // interval's start (+infinity without one), side by side.
  struct Known {
    double lo = 0.0, hi = 0.0, first = kInfinity;
  };
  std::vector<Known> slice_known;
  std::size_t queries = 0;

  // Per s sample: the robot's placement, the centre of its inscribed disk (world frame) and the
  // inflation R_j; its convex part only once a distance query needs it (most samples are decided by
  // the circles), `part_ready` saying which are made.
  std::vector<Pose2> robot_poses;
  std::vector<Vec2> robot_inner;
  std::vector<geometry::Box> robot_boxes;  // per sample, for a rectangle robot
  std::vector<ConvexPart> robot_parts;
  std::vector<char> part_ready;
  std::vector<double> robot_inflation;
  double max_inflation = 0.0;
  std::vector<char> occupied;  // scratch of sweep(), one flag per sample

  explicit Impl(std::shared_ptr<const ReferenceLine> p) : line(std::move(p)), path(*line) {}

  const ConvexPart& robot_part(int j) {
    const auto i = static_cast<size_t>(j);
    if (!part_ready[i]) {
      robot_parts[i] = std::move(robot.parts_at(robot_poses[i]).front());
      part_ready[i] = 1;
    }
    return robot_parts[i];
  }

  double sample_s(int j) const { return config.s_begin + j * config.s_step; }
  // Clamped before the conversion to -1 or `slices` (both outside the known slices): a time far past
  // the horizon overflowed the int (to INT_MIN on x86, which made a segment to t = 1e300 "free").
  int slice_of(double t) const {
    const double k = std::floor((t - config.t_begin) / config.time_step + 0.5);
    return k >= 0.0 ? (k < slices ? static_cast<int>(k) : slices) : -1;
  }
  double slice_t(int k) const { return config.t_begin + k * config.time_step; }
  // A count of samples to step over, as an int: clamped before the conversion, since a far obstacle
  // or a huge velocity would overflow it (NaN steps to the end too).
  int samples_in(double count) const {
    return count < static_cast<double>(samples) ? static_cast<int>(count) : samples;
  }

  // Largest |kappa| over samples [a, b] (a <= b < samples).
  double curvature_between(int a, int b) const {
    int level = 0;
    while ((2 << level) <= b - a + 1) ++level;
    const std::vector<double>& row = curvature_max[static_cast<size_t>(level)];
    return std::max(row[static_cast<size_t>(a)], row[static_cast<size_t>(b - (1 << level) + 1)]);
  }
  // Samples after j over which the distance to a body cannot change by `margin` (metres, >= 0): the
  // largest n with n s_step (1 + r_robot max|kappa| over samples j..j+n) <= margin (found from the
  // curvature over the most samples any n can span).
  int samples_within(int j, double margin) const {
    const double ds = config.s_step;
    const int widest = samples_in(std::floor(margin / ds));  // the distance may change 1 m per metre
    if (widest <= 0) return 0;
    const int last = std::min(samples - 1, j + widest);
    const double lipschitz = 1.0 + robot_radius * curvature_between(j, last);
    return samples_in(std::floor(margin / (lipschitz * ds) - 1e-9));
  }

  // Marks the occupied samples in [first, last] of one body placed at `pose` (inflated by `extra`)
  // and appends its intervals.
  void sweep(const Body& body, const Pose2& pose, double extra, int obstacle, int first, int last,
             std::vector<Interval>& out) {
    // Two rectangles: their boxes' distance; else the convex parts'.
    const std::optional<geometry::Box> box = robot_boxes.empty() ? std::nullopt : body.box_at(pose);
    const std::vector<ConvexPart> parts = box ? std::vector<ConvexPart>{} : body.parts_at(pose);
    const Vec2 reference = pose.position();
    const Vec2 inner = pose.to_world(body.inner_offset);
    const double ds = config.s_step;
    const double base = config.danger_distance + kRoundOffMargin + extra;
    const double th_min = base + 0.5 * ds;
    const double th_max = base + max_inflation;
    const int end = last + 1;
    std::fill(occupied.begin() + first, occupied.begin() + end, 0);
    int j = first;
    while (j < end) {
      const Pose2& rp = robot_poses[static_cast<size_t>(j)];
      const double lower = (rp.position() - reference).norm() - robot.outer_radius - body.outer_radius;
      if (lower >= th_max) {
        j += 1 + samples_within(j, lower - th_max);
        continue;
      }
      if (body.inner_radius >= 0.0) {
        const double upper = std::max(0.0, (robot_inner[static_cast<size_t>(j)] - inner).norm() -
                                               robot.inner_radius - body.inner_radius);
        if (upper < th_min) {
          const int run = 1 + samples_within(j, th_min - upper);
          for (int m = 0; m < run && j + m < end; ++m) occupied[static_cast<size_t>(j + m)] = 1;
          j += std::max(1, run);
          continue;
        }
      }
      const double d = box ? geometry::boxes_distance(robot_boxes[static_cast<size_t>(j)], *box)
                           : parts_distance(robot_part(j), parts);
      ++queries;
      if (d >= th_max) {
        j += 1 + samples_within(j, d - th_max);
      } else if (d < th_min) {
        const int run = 1 + samples_within(j, th_min - d);
        for (int m = 0; m < run && j + m < end; ++m) occupied[static_cast<size_t>(j + m)] = 1;
        j += std::max(1, run);
      } else {
        occupied[static_cast<size_t>(j)] = d < base + robot_inflation[static_cast<size_t>(j)];
        ++j;
      }
    }
    for (int a = first; a < end;) {
      if (!occupied[static_cast<size_t>(a)]) {
        ++a;
        continue;
      }
      int b = a;
      while (b + 1 < end && occupied[static_cast<size_t>(b + 1)]) ++b;
      out.push_back({sample_s(a) - 0.5 * ds, sample_s(b) + 0.5 * ds, obstacle});
      a = b + 1;
    }
  }

  // True when [s_lo, s_hi] (s_lo <= s_hi) meets no occupied interval of slice k.
  bool range_free(int k, double s_lo, double s_hi) const {
    if (k < 0 || k >= slices) return false;
    const Known& known = slice_known[static_cast<size_t>(k)];
    if (s_lo < known.lo || s_hi > known.hi) return false;
    if (s_hi < known.first) return true;  // below every interval (the usual case, no search)
    const auto& list = merged[static_cast<size_t>(k)];
    // First interval whose end reaches s_lo; it is the only candidate that can start before s_hi.
    const auto it = std::lower_bound(list.begin(), list.end(), s_lo,
                                     [](const Interval& in, double s) { return in.s_hi < s; });
    return it == list.end() || it->s_lo > s_hi;
  }
};

StObstacleSpace::StObstacleSpace(const ReferenceLine& path, const Footprint& robot,
                                 const std::vector<StaticObstacle>& obstacles,
                                 const std::vector<DynamicObstacle>& dynamic_obstacles,
                                 const StSpaceConfig& config)
    : StObstacleSpace(std::make_shared<const ReferenceLine>(path), robot, obstacles, dynamic_obstacles,
                      config) {}

StObstacleSpace::StObstacleSpace(std::shared_ptr<const ReferenceLine> shared_path, const Footprint& robot,
                                 const std::vector<StaticObstacle>& obstacles,
                                 const std::vector<DynamicObstacle>& dynamic_obstacles,
                                 const StSpaceConfig& config) {
  if (!shared_path) throw std::invalid_argument("StObstacleSpace: the path is null");
  impl_ = std::make_unique<Impl>(std::move(shared_path));
  Impl& m = *impl_;
  const ReferenceLine& path = m.path;
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("StSpaceConfig: " + what);
  };
  require(std::isfinite(config.t_begin), "t_begin must be finite");
  require(config.horizon > 0.0 && std::isfinite(config.horizon), "horizon must be > 0");
  require(config.time_step > 0.0 && config.time_step <= config.horizon, "time_step must be in (0, horizon]");
  require(config.s_step > 0.0 && std::isfinite(config.s_step), "s_step must be > 0");
  require(config.danger_distance >= 0.0 && std::isfinite(config.danger_distance),
          "danger_distance must be >= 0");
  require(config.s_begin >= 0.0 && config.s_begin < path.length(), "s_begin must be in [0, path length)");
  require(config.s_end > config.s_begin, "s_end must be > s_begin");
  if (const auto& r = config.reach) {
    require(r->v_begin >= 0.0 && std::isfinite(r->v_begin), "reach.v_begin must be finite and >= 0");
    require(r->v_max > 0.0 && std::isfinite(r->v_max), "reach.v_max must be finite and > 0");
    require(r->a_min < 0.0 && std::isfinite(r->a_min), "reach.a_min must be finite and < 0");
    require(r->a_max > 0.0 && std::isfinite(r->a_max), "reach.a_max must be finite and > 0");
    require(r->margin >= 0.0 && std::isfinite(r->margin), "reach.margin must be finite and >= 0");
  }
  require(limits::within(config.t_begin, limits::kMaxTime),
          "t_begin is out of range: |t_begin| must be <= 1e6 s");
  // Memory and work grow with the slice and sample counts: estimated before anything is allocated.
  const double s_end = std::min(config.s_end, path.length());
  const double slices = std::ceil(config.horizon / config.time_step - 1e-9) + 1.0;
  const double samples = std::ceil((s_end - config.s_begin) / config.s_step - 1e-9) + 1.0;
  // The messages are built only for a violated cap (formatting them costs more than a small space).
  if (!(slices <= kMaxStSlices))
    require(false, "time_step " + text(config.time_step) + " s over the horizon " + text(config.horizon) +
                       " s gives " + text(slices) + " slices (at most " + text(kMaxStSlices) +
                       "): raise time_step or shorten horizon");
  if (!(samples <= kMaxStSamples))
    require(false, "s_step " + text(config.s_step) + " m over " + text(s_end - config.s_begin) +
                       " m of path gives " + text(samples) + " s samples (at most " + text(kMaxStSamples) +
                       "): raise s_step or lower s_end");
  if (!(slices * samples <= kMaxStCells))
    require(false, "time_step and s_step give " + text(slices) + " slices x " + text(samples) +
                       " s samples (at most " + text(kMaxStCells) +
                       " in all): raise s_step or time_step, or shorten the horizon or s_end");
  check_ranges(robot, obstacles, dynamic_obstacles);
  m.config = config;
  m.s_end = s_end;
  m.slices = static_cast<int>(slices);
  m.samples = static_cast<int>(samples);
  m.robot = footprint_body(robot, "robot");
  m.robot_radius = m.robot.outer_radius;
  for (size_t i = 0; i < dynamic_obstacles.size(); ++i)
    m.dynamic_bodies.push_back(
        footprint_body(dynamic_obstacles[i].footprint, "dynamic_obstacles[" + std::to_string(i) + "]"));
  m.dynamic = dynamic_obstacles;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    Pose2 pose;
    m.static_bodies.push_back(static_body(obstacles[i], i, pose));
    m.static_poses.push_back(pose);
  }

  const double ds = config.s_step;
  const auto sample_count = static_cast<size_t>(m.samples);
  m.robot_poses.reserve(sample_count);
  m.robot_inner.reserve(sample_count);
  m.robot_inflation.reserve(sample_count);
  m.robot_parts.resize(sample_count);
  m.part_ready.assign(sample_count, 0);
  m.occupied.assign(sample_count, 0);
  m.curvature_max.emplace_back().reserve(sample_count);
  for (int j = 0; j < m.samples; ++j) {
    const double s = m.sample_s(j);
    const Pose2 pose = path.pose_at(s);
    m.robot_poses.push_back(pose);
    m.robot_inner.push_back(pose.to_world(m.robot.inner_offset));
    if (const auto box = m.robot.box_at(pose)) m.robot_boxes.push_back(*box);
    const double kappa = path.max_abs_curvature(s - 0.5 * ds, s + 0.5 * ds);
    m.robot_inflation.push_back(0.5 * ds * (1.0 + m.robot.outer_radius * kappa));
    m.curvature_max.front().push_back(kappa);
  }
  m.max_inflation = *std::max_element(m.robot_inflation.begin(), m.robot_inflation.end());
  for (size_t width = 2; width <= static_cast<size_t>(m.samples); width *= 2) {
    const std::vector<double>& below = m.curvature_max.back();
    std::vector<double> row(static_cast<size_t>(m.samples) - width + 1);
    for (size_t i = 0; i < row.size(); ++i) row[i] = std::max(below[i], below[i + width / 2]);
    m.curvature_max.push_back(std::move(row));
  }

  std::vector<Interval> static_intervals;
  for (size_t i = 0; i < m.static_bodies.size(); ++i)
    m.sweep(m.static_bodies[i], m.static_poses[i], 0.0, static_cast<int>(dynamic_obstacles.size() + i), 0,
            m.samples - 1, static_intervals);

  m.per_obstacle.resize(static_cast<size_t>(m.slices));
  m.slice_known.reserve(static_cast<size_t>(m.slices));
  m.merged.resize(static_cast<size_t>(m.slices));
  m.window_lo.assign(static_cast<size_t>(m.slices), config.s_begin);
  m.window_hi.assign(static_cast<size_t>(m.slices), s_end);
  for (int k = 0; k < m.slices; ++k) {
    auto& list = m.per_obstacle[static_cast<size_t>(k)];
    const double t = m.slice_t(k);
    if (config.reach) {
      const StSpaceConfig::Reach& r = *config.reach;
      const double u_lo = std::max(0.0, (k - 0.5) * config.time_step), u_hi = (k + 0.5) * config.time_step;
      // Full braking and full acceleration from (s_begin, v_begin) bound every motion within the limits.
      const double stop = r.v_begin / -r.a_min;
      const double behind =
          u_lo < stop ? r.v_begin * u_lo + 0.5 * r.a_min * u_lo * u_lo : 0.5 * r.v_begin * stop;
      const double rise = std::max(0.0, (r.v_max - r.v_begin) / r.a_max);
      const double ahead = u_hi < rise
                               ? r.v_begin * u_hi + 0.5 * r.a_max * u_hi * u_hi
                               : r.v_begin * rise + 0.5 * r.a_max * rise * rise + r.v_max * (u_hi - rise);
      const double stopping = k == m.slices - 1 ? r.v_max * r.v_max / (-2.0 * r.a_min) : 0.0;
      m.window_lo[static_cast<size_t>(k)] = std::max(config.s_begin, config.s_begin + behind - r.margin);
      m.window_hi[static_cast<size_t>(k)] = std::min(s_end, config.s_begin + ahead + stopping + r.margin);
    }
    const int first = detail::clamped_int(
        std::floor((m.window_lo[static_cast<size_t>(k)] - config.s_begin) / ds), 0, m.samples - 1);
    const int last = detail::clamped_int(
        std::ceil((m.window_hi[static_cast<size_t>(k)] - config.s_begin) / ds), first, m.samples - 1);
    for (size_t i = 0; i < m.dynamic.size(); ++i) {
      const Trajectory& trajectory = m.dynamic[i].trajectory;
      const double extra = max_displacement(trajectory, m.dynamic_bodies[i].outer_radius, t,
                                            t - 0.5 * config.time_step, t + 0.5 * config.time_step);
      m.sweep(m.dynamic_bodies[i], trajectory.pose_at(t), extra, static_cast<int>(i), first, last, list);
    }
    list.insert(list.end(), static_intervals.begin(), static_intervals.end());
    std::sort(list.begin(), list.end(), [](const Interval& a, const Interval& b) { return a.s_lo < b.s_lo; });
    auto& merged = m.merged[static_cast<size_t>(k)];
    for (const Interval& in : list) {
      if (!merged.empty() && in.s_lo <= merged.back().s_hi) {
        merged.back().s_hi = std::max(merged.back().s_hi, in.s_hi);
      } else {
        merged.push_back(in);
      }
    }
    m.slice_known.push_back({m.window_lo[static_cast<size_t>(k)] - 1e-9,
                             m.window_hi[static_cast<size_t>(k)] + 1e-9,
                             merged.empty() ? kInfinity : merged.front().s_lo});
  }
}

StObstacleSpace::~StObstacleSpace() = default;
StObstacleSpace::StObstacleSpace(StObstacleSpace&&) noexcept = default;
StObstacleSpace& StObstacleSpace::operator=(StObstacleSpace&&) noexcept = default;

const StSpaceConfig& StObstacleSpace::config() const { return impl_->config; }
const ReferenceLine& StObstacleSpace::path() const { return impl_->path; }
double StObstacleSpace::t_end() const { return impl_->slice_t(impl_->slices - 1); }
double StObstacleSpace::s_end() const { return impl_->s_end; }
int StObstacleSpace::slice_count() const { return impl_->slices; }
double StObstacleSpace::slice_time(int k) const { return impl_->slice_t(k); }
std::size_t StObstacleSpace::precompute_queries() const { return impl_->queries; }
bool StObstacleSpace::has_obstacle_region() const {
  return std::any_of(impl_->merged.begin(), impl_->merged.end(),
                     [](const auto& slice) { return !slice.empty(); });
}

const std::vector<StObstacleSpace::Interval>& StObstacleSpace::obstacle_intervals(int k) const {
  if (k < 0 || k >= impl_->slices)
    throw std::out_of_range("StObstacleSpace::obstacle_intervals: slice " + std::to_string(k));
  return impl_->per_obstacle[static_cast<size_t>(k)];
}

bool StObstacleSpace::is_free(double s, double t) const {
  return impl_->range_free(impl_->slice_of(t), s, s);
}

bool StObstacleSpace::is_segment_free(double s0, double t0, double s1, double t1) const {
  if (t1 < t0) {
    std::swap(s0, s1);
    std::swap(t0, t1);
  }
  const Impl& m = *impl_;
  const double half = 0.5 * m.config.time_step;
  for (int k = m.slice_of(t0), k_last = m.slice_of(t1); k <= k_last; ++k) {
    const double ta = std::max(t0, m.slice_t(k) - half), tb = std::min(t1, m.slice_t(k) + half);
    auto s_at = [&](double t) { return t1 > t0 ? s0 + (s1 - s0) * (t - t0) / (t1 - t0) : s0; };
    double sa = s_at(ta), sb = t1 > t0 ? s_at(tb) : s1;
    if (sa > sb) std::swap(sa, sb);
    if (!m.range_free(k, sa, sb)) return false;
  }
  return true;
}

bool StObstacleSpace::is_constant_acceleration_free(double t0, double s0, double v0, double a,
                                                    double duration) const {
  const Impl& m = *impl_;
  const double half = 0.5 * m.config.time_step;
  const double t1 = t0 + duration;
  auto s_at = [&](double t) { return s0 + v0 * (t - t0) + 0.5 * a * (t - t0) * (t - t0); };
  const int k_first = m.slice_of(t0), k_last = m.slice_of(t1);
  if (k_first < 0 || k_last >= m.slices) return false;  // some slice of it is outside the known ones
  for (int k = k_first; k <= k_last; ++k) {
    const double ta = std::max(t0, m.slice_t(k) - half), tb = std::min(t1, m.slice_t(k) + half);
    // The speed is >= 0, so s is non-decreasing and spans [s(ta), s(tb)] in this window.
    const double sa = s_at(ta);
    if (!m.range_free(k, sa, std::max(sa, s_at(tb)))) return false;
  }
  return true;
}

double StObstacleSpace::distance(double s, double t) const {
  const Impl& m = *impl_;
  const Pose2 pose = m.path.pose_at(s);
  const ConvexPart robot = m.robot.parts_at(pose).front();
  double best = kInfinity;
  for (size_t i = 0; i < m.dynamic.size(); ++i)
    best = std::min(best,
                    parts_distance(robot, m.dynamic_bodies[i].parts_at(m.dynamic[i].trajectory.pose_at(t))));
  for (const Body& body : m.static_bodies) best = std::min(best, parts_distance(robot, body.parts));
  return best;
}

double StObstacleSpace::s_gap(double s, double t) const {
  const Impl& m = *impl_;
  const int k = m.slice_of(t);
  if (k < 0 || k >= m.slices) return kInfinity;
  const auto& list = m.merged[static_cast<size_t>(k)];
  const auto it =
      std::lower_bound(list.begin(), list.end(), s, [](const Interval& in, double x) { return in.s_hi < x; });
  double gap = kInfinity;
  if (it != list.end()) gap = std::max(0.0, it->s_lo - s);
  if (it != list.begin()) gap = std::min(gap, s - std::prev(it)->s_hi);
  return gap;
}

}  // namespace amrrt
