#include "amrrt/path_planning/guided_dubins_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "guided_dubins_lattice.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

namespace {

using detail::Edge;
using detail::kInfinity;
using detail::Lattice;

// Metres between the guide's points searched for its bottleneck (a gap's narrowest point).
constexpr double kBottleneckStep = 0.05;

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("GuidedDubinsOptions." + field + ": must be " + rule);
}

// The guide as a function of arc length.
class Guide {
 public:
  explicit Guide(const std::vector<Vec2>& points) {
    for (const Vec2& p : points)
      if (points_.empty() || (p - points_.back()).norm() > 1e-9) points_.push_back(p);
    cumulative_.assign(1, 0.0);
    for (std::size_t i = 1; i < points_.size(); ++i)
      cumulative_.push_back(cumulative_.back() + (points_[i] - points_[i - 1]).norm());
  }
  double length() const { return cumulative_.back(); }
  Vec2 point_at(double s) const {
    if (points_.size() == 1) return points_.front();
    s = std::clamp(s, 0.0, length());
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
    const std::size_t i =
        std::min<std::size_t>(std::max<std::ptrdiff_t>(it - cumulative_.begin(), 1), points_.size() - 1);
    const double span = cumulative_[i] - cumulative_[i - 1];
    const double u = span > 0.0 ? (s - cumulative_[i - 1]) / span : 0.0;
    return points_[i - 1] + u * (points_[i] - points_[i - 1]);
  }
  // Direction of the guide over [s - half_window, s + half_window] (clipped to the guide).
  double tangent_at(double s, double half_window) const {
    const Vec2 d = point_at(s + half_window) - point_at(s - half_window);
    if (d.norm() > 1e-9) return std::atan2(d.y(), d.x());
    const Vec2 whole = points_.back() - points_.front();
    return std::atan2(whole.y(), whole.x());
  }

 private:
  std::vector<Vec2> points_;
  std::vector<double> cumulative_;
};

bool expired(const GuidedDubinsOptions& o) {
  return o.deadline && (o.clock ? o.clock() : std::chrono::steady_clock::now()) > *o.deadline;
}

// Candidates of one station: lateral offsets along the normal times heading offsets, valid ones only.
std::vector<Pose2> station_candidates(const CollisionWorld& world, const Vec2& base, double tangent,
                                      int lateral, double lateral_step, int headings, double heading_step) {
  std::vector<Pose2> out;
  const Vec2 normal(-std::sin(tangent), std::cos(tangent));
  for (int i = 0; i <= 2 * lateral; ++i) {
    // 0, +1, -1, +2, -2, ...: the guide itself first, so that ties go to it.
    const int offset = (i + 1) / 2 * (i % 2 == 1 ? 1 : -1);
    const Vec2 p = base + offset * lateral_step * normal;
    for (int j = 0; j <= 2 * headings; ++j) {
      const int turn = (j + 1) / 2 * (j % 2 == 1 ? 1 : -1);
      const Pose2 pose{p.x(), p.y(), wrap_angle(tangent + turn * heading_step)};
      if (world.is_valid(pose)) out.push_back(pose);
    }
  }
  return out;
}

// Dubins lengths of all edges that are short enough to be worth checking: no loops between
// interior stations (a loop costs 2 pi R), at most one at the start and at the goal, where the
// car's heading may point away from the route.
// False when the deadline passed (polled once per station: a station's edges take up to
// lookahead x candidates^2 Dubins solutions, milliseconds in the second pass).
bool build_edges(Lattice& lattice, double radius, const GuidedDubinsOptions& options) {
  const int lookahead = options.lookahead;
  const int stations = static_cast<int>(lattice.poses.size());
  lattice.lookahead = lookahead;
  lattice.edges.assign(stations, {});
  for (int k = 0; k < stations; ++k) {
    if (expired(options)) return false;
    lattice.edges[k].resize(lattice.poses[k].size());
    for (std::size_t c = 0; c < lattice.poses[k].size(); ++c) {
      const Pose2& from = lattice.poses[k][c];
      for (int j = k + 1; j <= std::min(k + lookahead, stations - 1); ++j) {
        const bool end_edge = k == 0 || j == stations - 1;
        for (std::size_t d = 0; d < lattice.poses[j].size(); ++d) {
          const Pose2& to = lattice.poses[j][d];
          const double straight = (to.position() - from.position()).norm();
          const double limit = end_edge ? straight + (2.0 * M_PI + 1.0) * radius : 1.5 * straight + radius;
          const double length = dubins_path_length(from, to, radius);
          if (length <= limit) lattice.edges[k][c].push_back(Edge{j, static_cast<int>(d), length, false});
        }
      }
    }
  }
  index_incoming(lattice);
  return true;
}

Edge& edge_between(Lattice& lattice, std::pair<int, int> from, std::pair<int, int> to) {
  for (Edge& e : lattice.edges[from.first][from.second])
    if (e.station == to.first && e.to == to.second) return e;
  throw std::logic_error("guided Dubins path: route edge missing");  // unreachable
}

// The guide's point of least clearance from the farthest station the start reaches through edges not
// rejected (the lattice's finite costs) to the farthest station an edge from it reaches: the
// footprint got no further, so what stopped it lies there. Stations are evenly spaced on the guide.
Vec2 bottleneck(const CollisionWorld& world, const Guide& guide, const Lattice& lattice) {
  const int stations = static_cast<int>(lattice.poses.size());
  int reached = 0;
  for (int k = 0; k < static_cast<int>(lattice.cost.size()); ++k)
    if (std::any_of(lattice.cost[k].begin(), lattice.cost[k].end(),
                    [](double c) { return std::isfinite(c); }))
      reached = k;
  const int beyond = std::min(reached + lattice.lookahead, stations - 1);
  const double from = guide.length() * reached / (stations - 1);
  const double to = guide.length() * beyond / (stations - 1);
  const int samples = std::max(
      1, detail::checked_int(std::ceil((to - from) / kBottleneckStep), "guided_dubins_path: samples"));
  Vec2 best = guide.point_at(from);
  double least = world.point_clearance(best);
  for (int i = 1; i <= samples; ++i) {
    const Vec2 p = guide.point_at(from + (to - from) * i / samples);
    const double clearance = world.point_clearance(p);
    if (clearance < least) {
      least = clearance;
      best = p;
    }
  }
  return best;
}

}  // namespace

void GuidedDubinsOptions::validate() const {
  require(std::isfinite(max_curvature) && max_curvature > 0.0, "max_curvature", "finite and > 0");
  require(std::isfinite(station_spacing) && station_spacing >= 0.0, "station_spacing", "finite and >= 0");
  require(lateral_offsets >= 0 && lateral_offsets <= 20, "lateral_offsets", "in [0, 20]");
  require(std::isfinite(lateral_step) && lateral_step >= 0.0, "lateral_step", "finite and >= 0");
  require(heading_offsets >= 0 && heading_offsets <= 20, "heading_offsets", "in [0, 20]");
  require(std::isfinite(heading_step) && heading_step > 0.0, "heading_step", "finite and > 0");
  require(lookahead >= 1 && lookahead <= 10, "lookahead", "in [1, 10]");
  require(std::isfinite(max_chord_margin) && max_chord_margin > 0.0, "max_chord_margin", "finite and > 0");
}

GuidedDubinsResult plan_guided_dubins_path(const CollisionWorld& world, const std::vector<Vec2>& guide_points,
                                           const Pose2& start, const Vec2& goal_position,
                                           std::optional<double> goal_heading,
                                           const GuidedDubinsOptions& options) {
  options.validate();
  if (guide_points.size() < 2)
    throw std::invalid_argument("plan_guided_dubins_path: the guide needs at least two points");
  const auto finite = [](const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); };
  if (!std::all_of(guide_points.begin(), guide_points.end(), finite) || !finite(goal_position) ||
      !std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.heading) ||
      (goal_heading && !std::isfinite(*goal_heading)))
    throw std::invalid_argument("plan_guided_dubins_path: inputs must be finite");

  GuidedDubinsResult result;
  if (!world.is_valid(start)) {
    result.message = "the start pose collides";
    return result;
  }
  const Guide guide(guide_points);
  const double radius = 1.0 / options.max_curvature;
  const double spacing = options.station_spacing > 0.0 ? options.station_spacing : 1.5 * radius;
  const Footprint& robot = world.robot();
  const double lateral_step = options.lateral_step > 0.0
                                  ? options.lateral_step
                                  : 0.25 * (robot.is_disk() ? 2.0 * robot.radius : robot.width);
  const int inner_stations = std::max(
      0, detail::checked_int(std::ceil(guide.length() / spacing), "guided_dubins_path: inner_stations") - 1);

  Lattice lattice;
  for (int pass = 1; pass <= 2 && !result.found; ++pass) {
    result.passes = pass;
    const int lateral = options.lateral_offsets * pass;
    const int headings = options.heading_offsets * pass;
    lattice = Lattice{};
    lattice.poses.push_back({start});
    for (int k = 1; k <= inner_stations; ++k) {
      if (expired(options)) {
        result.timed_out = true;
        result.message = "the deadline passed while placing stations";
        return result;
      }
      const double s = guide.length() * k / (inner_stations + 1);
      lattice.poses.push_back(station_candidates(world, guide.point_at(s), guide.tangent_at(s, 0.5 * spacing),
                                                 lateral, lateral_step, headings, options.heading_step));
    }
    if (goal_heading) {
      const Pose2 goal{goal_position.x(), goal_position.y(), *goal_heading};
      lattice.poses.push_back(world.is_valid(goal) ? std::vector<Pose2>{goal} : std::vector<Pose2>{});
    } else {
      lattice.poses.push_back(station_candidates(world, goal_position,
                                                 guide.tangent_at(guide.length(), 0.5 * spacing), 0,
                                                 lateral_step, headings + 1, options.heading_step));
    }
    if (lattice.poses.back().empty()) {
      result.message = "no goal pose is free for the footprint";
      return result;
    }
    if (!build_edges(lattice, radius, options)) {
      result.timed_out = true;
      result.message = "the deadline passed while building edges";
      return result;
    }

    // Lazy shortest path: check only the edges of the current best route; after a rejected edge
    // only what depends on it is solved again.
    detail::solve_lattice(lattice);
    while (true) {
      if (expired(options)) {
        result.timed_out = true;
        result.message = "the deadline passed while checking edges";
        return result;
      }
      const std::vector<std::pair<int, int>> route = detail::shortest_route(lattice);
      if (route.empty()) break;
      bool all_valid = true;
      for (std::size_t i = 0; i + 1 < route.size() && all_valid; ++i) {
        Edge& e = edge_between(lattice, route[i], route[i + 1]);
        if (e.verified) continue;
        const Pose2& from = lattice.poses[route[i].first][route[i].second];
        const Pose2& to = lattice.poses[route[i + 1].first][route[i + 1].second];
        ++result.arc_checks;
        if (check_arc_path(world, dubins_arc_path(from, to, radius), options.max_chord_margin)) {
          e.verified = true;
        } else {
          e.length = kInfinity;
          all_valid = false;
          detail::repair_lattice(lattice, route[i + 1]);
        }
      }
      if (!all_valid) continue;
      for (std::size_t i = 0; i + 1 < route.size(); ++i) {
        const ArcPath piece = dubins_arc_path(lattice.poses[route[i].first][route[i].second],
                                              lattice.poses[route[i + 1].first][route[i + 1].second], radius);
        result.path.insert(result.path.end(), piece.begin(), piece.end());
      }
      result.length = arc_path_length(result.path);
      result.found = true;
      break;
    }
  }
  if (!result.found) {
    result.message = "no curvature-bounded path along the guide";
    result.bottleneck = bottleneck(world, guide, lattice);
  }
  return result;
}

}  // namespace amrrt
