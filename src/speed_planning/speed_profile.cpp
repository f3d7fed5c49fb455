#include "amrrt/speed_planning/speed_profile.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "amrrt/speed_planning/speed_envelope.hpp"
#include "support/checked_int.hpp"

namespace amrrt {
std::string to_string(SpeedStatus status) { return status == SpeedStatus::Ok ? "Ok" : "NoSafeProfile"; }

const SpeedPiece& SpeedProfile::piece_at(double t) const {
  if (pieces.empty()) throw std::logic_error("SpeedProfile::piece_at: empty profile");
  const auto it = std::upper_bound(pieces.begin(), pieces.end(), t,
                                   [](double x, const SpeedPiece& p) { return x < p.t0; });
  return it == pieces.begin() ? pieces.front() : *std::prev(it);
}

void validate(const SpeedLimits& limits, const SpeedCostWeights& weights) {
  auto require = [](bool ok, const std::string& field, const std::string& what) {
    if (!ok) throw std::invalid_argument("speed planning: field '" + field + "': " + what);
  };
  require(limits.v_max > 0.0 && std::isfinite(limits.v_max), "limits.v_max", "must be > 0");
  require(limits.a_min < 0.0 && std::isfinite(limits.a_min), "limits.a_min", "must be < 0");
  require(limits.a_max > 0.0 && std::isfinite(limits.a_max), "limits.a_max", "must be > 0");
  require(limits.omega_max > 0.0, "limits.omega_max", "must be > 0");
  require(weights.expected_speed >= 0.0 && weights.expected_speed <= limits.v_max, "cost.expected_speed",
          "must be in [0, v_max]");
  require(
      weights.speed >= 0.0 && weights.acceleration >= 0.0 && weights.jerk >= 0.0 && weights.proximity >= 0.0,
      "cost weights", "must be >= 0");
  require(weights.comfort_gap > 0.0, "cost.comfort_gap", "must be > 0");
}

void validate_speed_start(const StObstacleSpace& space, const SpeedState& start, const SpeedLimits& limits,
                          const std::string& planner) {
  if (std::abs(start.t - space.config().t_begin) > 1e-9)
    throw std::invalid_argument(planner + ": start.t must equal the obstacle space's t_begin");
  if (start.s < space.config().s_begin - 1e-9 || start.s > space.s_end())
    throw std::invalid_argument(planner + ": start.s is outside the obstacle space's s range");
  if (!(start.v >= 0.0) || start.v > limits.v_max + 1e-9)
    throw std::invalid_argument(planner + ": start.v must be in [0, v_max]");
}

std::optional<SpeedEdge> connect_speed_states(const SpeedState& from, double t_to, double s_to,
                                              const SpeedEnvelope& envelope) {
  const double tau = t_to - from.t;
  const double ds = s_to - from.s;
  if (!(tau > 0.0) || ds < 0.0) return std::nullopt;
  std::array<SpeedPiece, 2> pieces;
  size_t count = 0;
  const double a = 2.0 * (ds - from.v * tau) / (tau * tau);
  if (from.v + a * tau >= 0.0) {
    pieces[count++] = {from.t, from.s, from.v, a, tau};
  } else {
    // Landing there at constant acceleration would need reversing: brake to rest at s_to, wait.
    const double brake_time = 2.0 * ds / from.v;
    pieces[count++] = {from.t, from.s, from.v, -from.v / brake_time, brake_time};
    pieces[count++] = {from.t + brake_time, s_to, 0.0, 0.0, tau - brake_time};
  }
  // Checked before the edge is made: most candidate edges fail here, and then nothing is allocated.
  for (size_t i = 0; i < count; ++i)
    if (!envelope.admits(pieces[i])) return std::nullopt;
  return SpeedEdge{{pieces.begin(), pieces.begin() + static_cast<std::ptrdiff_t>(count)}};
}

bool edge_is_free(const SpeedEdge& edge, const StObstacleSpace& space) {
  for (const SpeedPiece& p : edge.pieces)
    if (!space.is_constant_acceleration_free(p.t0, p.s0, std::max(0.0, p.v0), p.a, p.duration)) return false;
  return true;
}

bool can_stop_safely(const SpeedState& end, const SpeedLimits& limits, const StObstacleSpace& space) {
  const double v = std::max(0.0, end.v);
  const double stop_s = std::min(space.s_end(), end.s + v * v / (-2.0 * limits.a_min));
  return space.is_segment_free(end.s, space.t_end(), std::max(end.s, stop_s), space.t_end());
}

double unobstructed_piece_cost(const SpeedPiece& p, double previous_a, const SpeedCostWeights& w,
                               double path_length) {
  const double tau = p.duration;
  const bool resting_at_end = p.v0 == 0.0 && p.a == 0.0 && p.s0 >= path_length - 1e-6;
  const double e0 = p.v0 - w.expected_speed;
  const double cost =
      resting_at_end ? 0.0
                     : w.speed * (e0 * e0 * tau + e0 * p.a * tau * tau + p.a * p.a * tau * tau * tau / 3.0);
  return cost + w.acceleration * p.a * p.a * tau + w.jerk * (p.a - previous_a) * (p.a - previous_a);
}

double piece_cost(const SpeedPiece& p, double previous_a, const SpeedCostWeights& w,
                  const StObstacleSpace& space) {
  const double tau = p.duration;
  double cost = unobstructed_piece_cost(p, previous_a, w, space.path().length());
  if (w.proximity > 0.0 && tau > 0.0) {
    const int n = std::max(1, detail::checked_int(std::ceil(tau / 0.25), "speed_profile: n"));
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double t = p.t0 + (i + 0.5) * tau / n;
      const double closeness = std::max(0.0, 1.0 - space.s_gap(p.s_at(t), t) / w.comfort_gap);
      sum += closeness * closeness;
    }
    cost += w.proximity * sum * tau / n;
  }
  return cost;
}

std::vector<SpeedSample> sample_pieces(const std::vector<SpeedPiece>& pieces, const ReferenceLine& path,
                                       double step) {
  std::vector<SpeedSample> samples;
  if (pieces.empty()) return samples;
  const double t_begin = pieces.front().t0, t_end = pieces.back().t1();
  size_t k = 0;
  for (int i = 0;; ++i) {
    double t = t_begin + i * step;
    const bool last = t >= t_end - 1e-9;
    if (last) t = t_end;
    while (k + 1 < pieces.size() && t >= pieces[k + 1].t0) ++k;
    const SpeedPiece& p = pieces[k];
    const double s = p.s_at(t);
    samples.push_back({t, s, std::max(0.0, p.v_at(t)), p.a, path.pose_at(s)});
    if (last) break;
  }
  return samples;
}

double first_conflict_time(const std::vector<SpeedPiece>& pieces, const StObstacleSpace& space) {
  const double dt = space.config().time_step;
  for (const SpeedPiece& p : pieces) {
    if (p.duration <= 0.0) continue;
    // Walk the piece in sub-windows no longer than a slice so the first failing one dates the conflict.
    for (double ta = p.t0; ta < p.t1();) {
      const double tb = std::min(p.t1(), ta + 0.5 * dt);
      if (!space.is_constant_acceleration_free(ta, p.s_at(ta), std::max(0.0, p.v_at(ta)), p.a, tb - ta))
        return ta;
      ta = tb;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

SpeedProfile braking_profile(const SpeedState& start, double t_end, const SpeedLimits& limits,
                             const StObstacleSpace& space) {
  const SpeedEnvelope envelope(space.path(), limits);
  SpeedProfile best;
  for (double fraction : {1.0, 0.75, 0.5, 0.25}) {
    std::vector<SpeedPiece> pieces;
    const double a = fraction * limits.a_min;
    const double brake = std::min(t_end - start.t, start.v / -a);
    if (brake > 0.0) pieces.push_back({start.t, start.s, start.v, a, brake});
    const double t_rest = start.t + std::max(0.0, brake);
    if (t_end > t_rest || pieces.empty())
      pieces.push_back(
          {t_rest, pieces.empty() ? start.s : pieces.back().s1(), 0.0, 0.0, std::max(0.0, t_end - t_rest)});
    const bool within =
        std::all_of(pieces.begin(), pieces.end(), [&](const SpeedPiece& p) { return envelope.admits(p); });
    if (fraction < 1.0 && !within) continue;
    const double conflict = first_conflict_time(pieces, space);
    const auto later = [](double x, double y) { return std::isnan(y) ? false : (std::isnan(x) || x > y); };
    if (best.pieces.empty() || later(conflict, best.first_conflict_time)) {
      best.pieces = pieces;
      best.first_conflict_time = conflict;
    }
  }
  best.status = SpeedStatus::NoSafeProfile;
  best.samples = sample_pieces(best.pieces, space.path());
  best.cost = std::numeric_limits<double>::quiet_NaN();
  return best;
}

}  // namespace amrrt
