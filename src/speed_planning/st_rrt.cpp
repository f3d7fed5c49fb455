#include "amrrt/speed_planning/st_rrt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "amrrt/speed_planning/speed_envelope.hpp"

namespace amrrt {

namespace {

using Node = StRrtTree::Node;
// Seconds by which a neighbour scan's time window exceeds its eligibility test (round-off).
constexpr double kWindowSlack = 1e-9;

class Search {
 public:
  Search(const StObstacleSpace& space, const SpeedState& start, const StRrtConfig& config,
         const SpeedEnvelope& envelope, const SpeedEnvelope& cruise_envelope, const StopCondition& stop)
      : stop_(stop),
        space_(space),
        path_(space.path()),
        config_(config),
        rng_(config.seed),
        t_end_(space.t_end()),
        stop_by_(space.path().length()),
        envelope_(envelope),
        cruise_envelope_(cruise_envelope) {
    tree_.nodes.push_back({start, -1, 0.0, {}, 0});
    by_time_.push_back(0);
  }

  StRrtResult run() {
    const SpeedState root = tree_.nodes.front().state;  // a copy: the node vector grows
    StRrtResult result;
    if (space_.is_free(root.s, root.t)) {
      try_closing_manoeuvres(0);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      std::normal_distribution<double> around(0.0, config_.refine_spread);
      Convergence convergence;
      for (int i = 0; i < config_.iterations; ++i) {
        if (stop_.should_stop()) {
          result.stopped = true;
          break;
        }
        if (converged(convergence, i)) break;
        result.samples = i + 1;
        const double t =
            unit(rng_) < config_.goal_bias ? t_end_ : root.t + (t_end_ - root.t) * (1.0 - unit(rng_));
        const auto [s_lo, s_hi] = reachable_s(t);
        if (s_hi < s_lo) continue;
        const bool refine = best_goal_ >= 0 && unit(rng_) < config_.refine_bias;
        const double s =
            refine ? std::clamp(best_s_at(t) + around(rng_), s_lo, s_hi) : s_lo + (s_hi - s_lo) * unit(rng_);
        if (!space_.is_free(s, t)) continue;
        const int added = extend(t, s);
        if (added < 0) continue;
        rewire(added);
        if (tree_.nodes[static_cast<size_t>(added)].state.t < t_end_) try_closing_manoeuvres(added);
      }
    }
    // Rewiring may have lowered a goal's cost after it was recorded: pick the best afresh.
    std::vector<std::pair<double, int>> goals;
    for (size_t i = 0; i < tree_.nodes.size(); ++i)
      if (is_valid_goal(static_cast<int>(i))) goals.emplace_back(tree_.nodes[i].cost, static_cast<int>(i));
    result.goal_nodes = static_cast<int>(goals.size());
    const int best = cheapest_with_continuation(goals);
    if (best < 0) {
      result.profile = braking_profile(root, t_end_, config_.limits, space_);
    } else {
      result.profile.status = SpeedStatus::Ok;
      result.profile.pieces = pieces_to(best);
      result.profile.samples = sample_pieces(result.profile.pieces, path_);
      result.profile.cost = tree_.nodes[static_cast<size_t>(best)].cost;
      result.profile.first_conflict_time = std::numeric_limits<double>::quiet_NaN();
    }
    result.tree = std::move(tree_);
    return result;
  }

 private:
  bool is_goal(const Node& n) const { return n.state.t >= t_end_ - 1e-9; }
  bool is_valid_goal(int n) const {
    const Node& node = tree_.nodes[static_cast<size_t>(n)];
    return is_goal(node) && can_stop_safely(node.state, config_.limits, space_);
  }

  std::vector<SpeedPiece> pieces_to(int n) const {
    std::vector<int> chain;
    for (; n > 0; n = tree_.nodes[static_cast<size_t>(n)].parent) chain.push_back(n);
    std::vector<SpeedPiece> pieces;
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const auto& edge = tree_.nodes[static_cast<size_t>(*it)].edge.pieces;
      pieces.insert(pieces.end(), edge.begin(), edge.end());
    }
    return pieces;
  }

  // Among the kContinued cheapest goals, the one whose cost plus that of its continuation is
  // lowest. A horizon's cost alone is myopic: a profile that leaves the braking for the end of
  // the path to the next horizon looks cheaper than one that brakes now and arrives sooner. The
  // continuation is the time-optimal motion under the cruise envelope for one more horizon
  // (piece_cost, so the same units; what lies beyond the s-t space is taken as free).
  int cheapest_with_continuation(std::vector<std::pair<double, int>>& goals) const {
    constexpr size_t kContinued = 16;
    const size_t count = std::min(kContinued, goals.size());
    std::partial_sort(goals.begin(), goals.begin() + static_cast<std::ptrdiff_t>(count), goals.end());
    int best = -1;
    double best_total = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < count; ++i) {
      const SpeedState& end = tree_.nodes[static_cast<size_t>(goals[i].second)].state;
      const double look_ahead = t_end_ + (t_end_ - tree_.nodes.front().state.t);
      auto continuation = cruise_envelope_.fastest_motion(end, look_ahead);
      if (continuation.empty()) continuation = envelope_.fastest_motion(end, look_ahead);
      const double total = goals[i].first + edge_cost(SpeedEdge{continuation}, end.a);
      if (total < best_total) {
        best_total = total;
        best = goals[i].second;
      }
    }
    return best;
  }

  // s of the best profile found so far at time t.
  double best_s_at(double t) const {
    const auto it = std::upper_bound(best_pieces_.begin(), best_pieces_.end(), t,
                                     [](double x, const SpeedPiece& p) { return x < p.t0; });
    return (it == best_pieces_.begin() ? best_pieces_.front() : *std::prev(it)).s_at(t);
  }

  // The best goal's cost at its last improvement by more than stall_tolerance, and when.
  struct Convergence {
    double reference = std::numeric_limits<double>::infinity();
    int since = 0;
  };
  // Updates `c` with the best goal before sample i; true when the convergence rule ends sampling.
  bool converged(Convergence& c, int i) const {
    if (config_.stall_iterations == 0 || best_goal_ < 0) return false;
    const double cost = tree_.nodes[static_cast<size_t>(best_goal_)].cost;
    if (cost < c.reference * (1.0 - config_.stall_tolerance)) {
      c.reference = cost;
      c.since = i;
      return false;
    }
    return i - c.since >= config_.stall_iterations;
  }

  // Records node n as the best goal when it is a valid, cheaper one.
  void consider_goal(int n) {
    if (!is_goal(tree_.nodes[static_cast<size_t>(n)])) return;
    if (best_goal_ >= 0 &&
        tree_.nodes[static_cast<size_t>(n)].cost >= tree_.nodes[static_cast<size_t>(best_goal_)].cost)
      return;
    if (!is_valid_goal(n)) return;
    best_goal_ = n;
    best_pieces_ = pieces_to(n);
  }

  // s-range reachable at time t from the root: between full braking and full acceleration,
  // and no further than the robot can go and still stop before the end of the path.
  std::pair<double, double> reachable_s(double t) const {
    const SpeedState& r = tree_.nodes.front().state;
    const SpeedLimits& l = config_.limits;
    const double u = t - r.t;
    const double stop_time = r.v / -l.a_min;
    const double s_lo = r.s + (u < stop_time ? r.v * u + 0.5 * l.a_min * u * u : r.v * stop_time / 2.0);
    const double accel_time = (l.v_max - r.v) / l.a_max;
    const double s_hi_free =
        r.s + (u < accel_time
                   ? r.v * u + 0.5 * l.a_max * u * u
                   : r.v * accel_time + 0.5 * l.a_max * accel_time * accel_time + l.v_max * (u - accel_time));
    return {s_lo, std::min({s_hi_free, space_.s_end(), stop_by_})};
  }

  double edge_cost(const SpeedEdge& edge, double previous_a) const {
    double cost = 0.0;
    for (const SpeedPiece& p : edge.pieces) {
      cost += piece_cost(p, previous_a, config_.cost, space_);
      previous_a = p.a;
    }
    return cost;
  }

  // Squared s-t distance (the square keeps the order and saves the root).
  double metric(const SpeedState& a, double t, double s) const {
    const double ds = s - a.s, dt = config_.metric_speed * (t - a.t);
    return ds * ds + dt * dt;
  }

  // Indices of up to `neighbours` nodes nearest to (t, s) that satisfy `eligible`, among the nodes
  // with t_lo <= t < t_hi (a node's t never changes; the result does not depend on the scan order).
  template <typename Eligible>
  std::vector<int> nearest(double t, double s, size_t count, double t_lo, double t_hi,
                           Eligible eligible) const {
    // Scratch with room for every node (it grows with the tree), filled without a call per candidate.
    std::vector<std::pair<double, int>>& candidates = candidates_;
    if (candidates.size() < tree_.nodes.size()) candidates.resize(2 * tree_.nodes.size());
    size_t found = 0;
    const auto time_of = [this](int n) { return tree_.nodes[static_cast<size_t>(n)].state.t; };
    auto it = std::lower_bound(by_time_.begin(), by_time_.end(), t_lo,
                               [&](int n, double x) { return time_of(n) < x; });
    for (; it != by_time_.end() && time_of(*it) < t_hi; ++it)
      if (eligible(tree_.nodes[static_cast<size_t>(*it)]))
        candidates[found++] = {metric(tree_.nodes[static_cast<size_t>(*it)].state, t, s), *it};
    count = std::min(count, found);
    // The `count` smallest (distance, index) pairs in order: the pairs are distinct, so selecting them
    // first and sorting only those gives partial_sort's result in linear time.
    const auto end = candidates.begin() + static_cast<std::ptrdiff_t>(found);
    const auto cut = candidates.begin() + static_cast<std::ptrdiff_t>(count);
    if (cut != end) std::nth_element(candidates.begin(), cut, end);
    std::sort(candidates.begin(), cut);
    std::vector<int> out;
    out.reserve(count);
    for (size_t i = 0; i < count; ++i) out.push_back(candidates[i].second);
    return out;
  }

  int add_node(int parent, SpeedEdge edge, double cost) {
    const SpeedPiece& last = edge.pieces.back();
    Node node;
    node.state = {last.t1(), last.s1(), std::max(0.0, last.v1()), last.a};
    node.parent = parent;
    node.cost = cost;
    node.edge = std::move(edge);
    ++tree_.nodes[static_cast<size_t>(parent)].children;
    const double t = node.state.t;
    tree_.nodes.push_back(std::move(node));
    const int index = static_cast<int>(tree_.nodes.size()) - 1;
    by_time_.insert(
        std::upper_bound(by_time_.begin(), by_time_.end(), t,
                         [this](double x, int n) { return x < tree_.nodes[static_cast<size_t>(n)].state.t; }),
        index);
    consider_goal(index);
    return index;
  }

  // Adds a node at (t, s) through the cheapest feasible neighbour, or steers the nearest
  // node toward it. Returns the new node or -1.
  int extend(double t, double s) {
    const auto parents =
        nearest(t, s, static_cast<size_t>(config_.neighbours), t - config_.max_edge_duration - kWindowSlack,
                t, [&](const Node& n) {
                  return n.state.t < t - 1e-6 && t - n.state.t <= config_.max_edge_duration && n.state.s <= s;
                });
    int best_parent = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    std::optional<SpeedEdge> best_edge;
    for (int p : parents) {
      const Node& parent = tree_.nodes[static_cast<size_t>(p)];
      auto edge = connect_speed_states(parent.state, t, s, envelope_);
      if (!edge || !edge_is_free(*edge, space_)) continue;
      const double cost = parent.cost + edge_cost(*edge, parent.state.a);
      if (cost < best_cost) {
        best_cost = cost;
        best_parent = p;
        best_edge = std::move(edge);
      }
    }
    if (best_parent >= 0) return add_node(best_parent, std::move(*best_edge), best_cost);
    return steer(t, s);
  }

  int steer(double t, double s) {
    const auto nearest_node = nearest(t, s, 1, -std::numeric_limits<double>::infinity(), t,
                                      [&](const Node& n) { return n.state.t < t - 1e-6; });
    if (nearest_node.empty()) return -1;
    const int p = nearest_node.front();
    const SpeedState from = tree_.nodes[static_cast<size_t>(p)].state;
    const SpeedLimits& l = config_.limits;
    double tau = std::min(t - from.t, config_.max_edge_duration);
    const double a = std::clamp(2.0 * (s - from.s - from.v * tau) / (tau * tau), l.a_min, l.a_max);
    if (a < 0.0) tau = std::min(tau, from.v / -a);
    if (a > 0.0) tau = std::min(tau, (l.v_max - from.v) / a);
    if (tau < 1e-3) return -1;
    SpeedEdge edge{{{from.t, from.s, from.v, a, tau}}};
    if (!envelope_.admits(edge.pieces.front()) || !edge_is_free(edge, space_)) return -1;
    const double cost = tree_.nodes[static_cast<size_t>(p)].cost + edge_cost(edge, from.a);
    return add_node(p, std::move(edge), cost);
  }

  // Reparents childless later neighbours through `n` when that is cheaper.
  void rewire(int n) {
    const SpeedState from = tree_.nodes[static_cast<size_t>(n)].state;
    const double base = tree_.nodes[static_cast<size_t>(n)].cost;
    const auto near = nearest(from.t, from.s, static_cast<size_t>(config_.neighbours), from.t,
                              from.t + config_.max_edge_duration + kWindowSlack, [&](const Node& x) {
                                return x.children == 0 && x.parent >= 0 && x.state.t > from.t + 1e-6 &&
                                       x.state.t - from.t <= config_.max_edge_duration && x.state.s >= from.s;
                              });
    for (int x : near) {
      Node& node = tree_.nodes[static_cast<size_t>(x)];
      auto edge = connect_speed_states(from, node.state.t, node.state.s, envelope_);
      if (!edge) continue;
      const double cost = base + edge_cost(*edge, from.a);
      if (cost >= node.cost || !edge_is_free(*edge, space_)) continue;
      --tree_.nodes[static_cast<size_t>(node.parent)].children;
      node.parent = n;
      node.cost = cost;
      node.state.v = std::max(0.0, edge->end_v());
      node.state.a = edge->end_a();
      node.edge = std::move(*edge);
      ++tree_.nodes[static_cast<size_t>(n)].children;
      consider_goal(x);
    }
  }

  // Tries the closing manoeuvres from node n: change speed at the full limit to a target
  // and hold it to the horizon, for the targets expected speed, current speed, rest (brake at
  // a_min, then wait) and v_max (to pass before an obstacle), each kept only as far as it
  // stays below the envelope; then the time-optimal motions, which follow the curves.
  void try_closing_manoeuvres(int n) {
    const SpeedLimits& l = config_.limits;
    const SpeedState start = tree_.nodes[static_cast<size_t>(n)].state;
    std::array<double, 4> targets{};
    size_t target_count = 0;
    for (double target : {config_.cost.expected_speed, start.v, 0.0, l.v_max})
      if (std::find(targets.begin(), targets.begin() + static_cast<std::ptrdiff_t>(target_count), target) ==
          targets.begin() + static_cast<std::ptrdiff_t>(target_count))
        targets[target_count++] = target;
    for (size_t k = 0; k < target_count; ++k) {
      const double target = targets[k];
      const SpeedState& from = start;
      const double dv = target - from.v;
      const double a = dv > 0.0 ? l.a_max : (dv < 0.0 ? l.a_min : 0.0);
      const double change = a == 0.0 ? 0.0 : std::min(dv / a, t_end_ - from.t);
      std::array<SpeedPiece, 2> pieces;
      size_t piece_count = 0;
      if (change > 1e-9) pieces[piece_count++] = {from.t, from.s, from.v, a, change};
      const double t_hold = from.t + change;
      if (t_end_ - t_hold > 1e-9) {
        const double s_hold = piece_count == 0 ? from.s : pieces[0].s1();
        pieces[piece_count++] = {t_hold, s_hold, target, 0.0, t_end_ - t_hold};
      }
      int parent = n;
      for (size_t i = 0; i < piece_count; ++i) {
        const SpeedPiece& piece = pieces[i];
        if (!envelope_.admits(piece) ||
            !space_.is_constant_acceleration_free(piece.t0, piece.s0, std::max(0.0, piece.v0), piece.a,
                                                  piece.duration))
          break;
        SpeedEdge edge{{piece}};
        const Node& p = tree_.nodes[static_cast<size_t>(parent)];
        const double cost = p.cost + edge_cost(edge, p.state.a);
        parent = add_node(parent, std::move(edge), cost);
      }
    }
    for (const SpeedEnvelope* envelope : {&cruise_envelope_, &envelope_}) try_fastest_motion(n, *envelope);
  }

  // The time-optimal motion from node n under `envelope` to the horizon (waiting at the
  // path's end if it arrives before), as one edge.
  void try_fastest_motion(int n, const SpeedEnvelope& envelope) {
    const SpeedState from = tree_.nodes[static_cast<size_t>(n)].state;
    SpeedEdge edge{envelope.fastest_motion(from, t_end_)};
    if (edge.pieces.empty()) return;
    const SpeedPiece& last = edge.pieces.back();
    if (last.t1() < t_end_ - 1e-9) {
      if (last.s1() < stop_by_ - 1e-6 || std::abs(last.v1()) > 1e-6) return;  // stopped short
      edge.pieces.push_back({last.t1(), stop_by_, 0.0, 0.0, t_end_ - last.t1()});
    }
    for (const SpeedPiece& piece : edge.pieces)
      if (!envelope_.admits(piece)) return;
    if (!edge_is_free(edge, space_)) return;
    const double cost = tree_.nodes[static_cast<size_t>(n)].cost + edge_cost(edge, from.a);
    add_node(n, std::move(edge), cost);
  }

  const StopCondition& stop_;
  const StObstacleSpace& space_;
  const ReferenceLine& path_;
  StRrtConfig config_;
  std::mt19937_64 rng_;
  double t_end_;
  double stop_by_;
  const SpeedEnvelope& envelope_;         // the limits: every edge keeps below it
  const SpeedEnvelope& cruise_envelope_;  // the same, capped also at the expected speed
  StRrtTree tree_;
  std::vector<int> by_time_;  // node indices sorted by t (for the neighbour scans)
  mutable std::vector<std::pair<double, int>> candidates_;  // scratch of nearest()
  int best_goal_ = -1;                                      // cheapest valid goal so far
  std::vector<SpeedPiece> best_pieces_;                     // its profile
};

}  // namespace

namespace {

void validate_st_rrt_config(const StObstacleSpace& space, const SpeedState& start,
                            const StRrtConfig& config) {
  validate(config.limits, config.cost);
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("StRrtConfig: " + what);
  };
  require(config.iterations >= 0, "iterations must be >= 0");
  require(config.stall_iterations >= 0, "stall_iterations must be >= 0");
  require(config.stall_tolerance >= 0.0 && config.stall_tolerance < 1.0, "stall_tolerance must be in [0, 1)");
  require(config.goal_bias >= 0.0 && config.goal_bias <= 1.0, "goal_bias must be in [0, 1]");
  require(config.max_edge_duration > 0.0, "max_edge_duration must be > 0");
  require(config.neighbours >= 1, "neighbours must be >= 1");
  require(config.refine_bias >= 0.0 && config.refine_bias <= 1.0, "refine_bias must be in [0, 1]");
  require(config.refine_spread > 0.0, "refine_spread must be > 0");
  require(config.metric_speed > 0.0, "metric_speed must be > 0");
  validate_speed_start(space, start, config.limits, "plan_speed_st_rrt");
}

}  // namespace

StRrtResult plan_speed_st_rrt(const StObstacleSpace& space, const SpeedState& start,
                              const StRrtConfig& config, const StopCondition& stop) {
  validate_st_rrt_config(space, start, config);
  const SpeedEnvelope envelope(space.path(), config.limits);
  const SpeedEnvelope cruise(space.path(), config.limits, 0.0, std::max(config.cost.expected_speed, 1e-3));
  return Search(space, start, config, envelope, cruise, stop).run();
}

StRrtResult plan_speed_st_rrt(const StObstacleSpace& space, const SpeedState& start,
                              const StRrtConfig& config, const SpeedEnvelope& envelope,
                              const SpeedEnvelope& cruise, const StopCondition& stop) {
  validate_st_rrt_config(space, start, config);
  return Search(space, start, config, envelope, cruise, stop).run();
}

}  // namespace amrrt
