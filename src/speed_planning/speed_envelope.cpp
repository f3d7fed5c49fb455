#include "amrrt/speed_planning/speed_envelope.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace amrrt {
namespace {

constexpr double kTolerance = 1e-9;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SpeedEnvelope: " + what);
}

// The piece with acceleration a from speed sqrt(v2_begin) at s_begin to sqrt(v2_end) at s_end,
// starting at time t; its duration from the mean speed (exact for constant acceleration).
SpeedPiece piece_between(double t, double s_begin, double s_end, double v2_begin, double v2_end, double a) {
  const double v0 = std::sqrt(std::max(0.0, v2_begin)), v1 = std::sqrt(std::max(0.0, v2_end));
  return {t, s_begin, v0, a, 2.0 * (s_end - s_begin) / (v0 + v1)};
}

}  // namespace

SpeedEnvelope::SpeedEnvelope(const ReferenceLine& path, const SpeedLimits& limits, double end_speed,
                             double speed_cap)
    : limits_(limits) {
  require(limits.v_max > 0.0 && std::isfinite(limits.v_max), "limits.v_max must be > 0");
  require(limits.a_min < 0.0 && std::isfinite(limits.a_min), "limits.a_min must be < 0");
  require(limits.a_max > 0.0 && std::isfinite(limits.a_max), "limits.a_max must be > 0");
  require(limits.omega_max > 0.0, "limits.omega_max must be > 0");
  require(end_speed >= 0.0 && std::isfinite(end_speed), "end_speed must be finite and >= 0");
  require(speed_cap > 0.0, "speed_cap must be > 0");
  const double top = std::min(limits.v_max, speed_cap);
  // The cap of each curvature step (runs of equal caps joined; long steps keep their ends apart).
  struct Flat {
    double s_begin, s_end, cap2;
  };
  std::vector<Flat> flats;
  for (const ReferenceLine::CurvatureStep& c : path.curvature_steps(0.0, path.length())) {
    if (c.s_end <= c.s_begin) continue;
    const double kappa = std::abs(c.curvature);
    const double cap = kappa > 0.0 ? std::min(top, limits.omega_max / kappa) : top;
    if (!flats.empty() && flats.back().cap2 == cap * cap)
      flats.back().s_end = c.s_end;
    else
      flats.push_back({c.s_begin, c.s_end, cap * cap});
  }
  // The cap of v^2 is continuous and piecewise linear below the staircase: at each joint the
  // lower of the two caps, linear in between. A step longer than kRamp keeps its own cap between
  // ramps of kRamp / 2 at its ends.
  constexpr double kRamp = 0.1;  // metres
  std::vector<Flat> pieces;
  for (const Flat& f : flats) {
    if (f.s_end - f.s_begin <= kRamp) {
      pieces.push_back(f);
    } else {
      pieces.push_back({f.s_begin, f.s_begin + 0.5 * kRamp, f.cap2});
      pieces.push_back({f.s_begin + 0.5 * kRamp, f.s_end - 0.5 * kRamp, f.cap2});
      pieces.push_back({f.s_end - 0.5 * kRamp, f.s_end, f.cap2});
    }
  }
  for (size_t i = 0; i < pieces.size(); ++i) {
    const double before = i > 0 ? std::min(pieces[i - 1].cap2, pieces[i].cap2) : pieces[i].cap2;
    const double after =
        i + 1 < pieces.size() ? std::min(pieces[i + 1].cap2, pieces[i].cap2) : pieces[i].cap2;
    steps_.push_back({pieces[i].s_begin, pieces[i].s_end, before, after, 0.0});
  }
  const double brake = -2.0 * limits.a_min;
  double next2 = end_speed * end_speed;  // v_env^2 at the end of the step being filled
  for (auto k = steps_.rbegin(); k != steps_.rend(); ++k) {
    k->end2 = std::min(next2, k->cap2_end);
    next2 = std::min(k->cap2_begin, k->end2 + brake * (k->s_end - k->s_begin));
  }
}

size_t SpeedEnvelope::step_index(double s) const {
  const auto it = std::upper_bound(steps_.begin(), steps_.end(), s,
                                   [](double x, const Step& step) { return x < step.s_begin; });
  return it == steps_.begin() ? 0 : static_cast<size_t>(std::distance(steps_.begin(), it)) - 1;
}

double SpeedEnvelope::Step::cap2(double s) const {
  return cap2_begin + (cap2_end - cap2_begin) * (s - s_begin) / (s_end - s_begin);
}

double SpeedEnvelope::Step::envelope2(double s, double brake) const {
  return std::min(cap2(s), end2 + brake * (s_end - s));
}

double SpeedEnvelope::speed_at(double s) const {
  s = std::clamp(s, 0.0, length());
  return std::sqrt(std::max(0.0, steps_[step_index(s)].envelope2(s, -2.0 * limits_.a_min)));
}

bool SpeedEnvelope::admits(const SpeedPiece& p) const {
  if (!(p.duration >= 0.0)) return false;
  if (p.a < limits_.a_min - kTolerance || p.a > limits_.a_max + kTolerance) return false;
  if (p.v0 < -kTolerance || p.v1() < -kTolerance) return false;
  const double s0 = p.s0, s1 = p.s1();
  if (s0 < -kTolerance || s1 > length() + kTolerance) return false;
  // v^2 is linear in s along the piece, v_env^2 the minimum of two lines on each step:
  // checking both ends of every step's overlap with the piece is exact.
  const double v2_begin = p.v0 * p.v0, brake = -2.0 * limits_.a_min;
  auto below = [&](const Step& k, double s) {
    const double v2 = std::max(0.0, v2_begin + 2.0 * p.a * (s - s0));
    return v2 <=
           k.envelope2(s, brake) + kTolerance;  // in v^2: a square root would amplify rounding near rest
  };
  for (size_t i = step_index(std::max(0.0, s0)); i < steps_.size(); ++i) {
    const Step& k = steps_[i];
    if (!below(k, std::clamp(s0, k.s_begin, k.s_end)) || !below(k, std::clamp(s1, k.s_begin, k.s_end)))
      return false;
    if (k.s_end >= s1) break;
  }
  return true;
}

std::vector<SpeedPiece> SpeedEnvelope::fastest_motion(const SpeedState& from, double t_end) const {
  std::vector<SpeedPiece> pieces;
  const double s_start = std::clamp(from.s, 0.0, length());
  if (!(from.t < t_end) || !(from.v >= 0.0) || from.v > speed_at(s_start) + kTolerance) return pieces;
  const double accelerate = 2.0 * limits_.a_max, brake = -2.0 * limits_.a_min;
  double t = from.t;
  double v2 = std::min(from.v * from.v, speed_at(s_start) * speed_at(s_start));
  for (size_t i = step_index(s_start); i < steps_.size() && t < t_end; ++i) {
    const Step& k = steps_[i];
    const double x0 = std::max(s_start, k.s_begin);
    // v^2 is the lowest of three lines in s: the cap, the braking line to the step's end and
    // the acceleration line from here. Between their crossings one of them is lowest, and
    // half its slope is the acceleration.
    const double v2_from = v2;
    const double slope[3] = {(k.cap2_end - k.cap2_begin) / (k.s_end - k.s_begin), -brake, accelerate};
    const double at_x0[3] = {k.cap2(x0), k.end2 + brake * (k.s_end - x0), v2_from};
    auto line = [&](int m, double x) { return at_x0[m] + slope[m] * (x - x0); };
    std::array<double, 5> marks{x0, k.s_end};
    size_t count = 2;
    for (int m = 0; m < 3; ++m)
      for (int n = m + 1; n < 3; ++n) {
        if (slope[m] == slope[n]) continue;
        const double x = x0 + (at_x0[n] - at_x0[m]) / (slope[m] - slope[n]);
        if (x > x0 && x < k.s_end) marks[count++] = x;
      }
    for (size_t a = 1; a < count; ++a)  // insertion sort of at most five marks
      for (size_t b = a; b > 0 && marks[b] < marks[b - 1]; --b) std::swap(marks[b], marks[b - 1]);
    for (size_t j = 0; j + 1 < count; ++j) {
      if (marks[j + 1] - marks[j] <= 1e-12) continue;
      const double middle = 0.5 * (marks[j] + marks[j + 1]);
      int lowest = 0;
      for (int m = 1; m < 3; ++m)
        if (line(m, middle) < line(lowest, middle)) lowest = m;
      const double v2_end =
          std::max(0.0, std::min({line(0, marks[j + 1]), line(1, marks[j + 1]), line(2, marks[j + 1])}));
      const double a = std::clamp(0.5 * slope[lowest], limits_.a_min, limits_.a_max);
      const SpeedPiece p = piece_between(t, marks[j], marks[j + 1], v2, v2_end, a);
      if (!std::isfinite(p.duration)) return pieces;  // at rest under a zero cap: no progress
      if (!pieces.empty() && pieces.back().a == p.a && lowest != 0)
        pieces.back().duration += p.duration;  // one piece per run of full acceleration or braking
      else
        pieces.push_back(p);
      t += p.duration;
      v2 = v2_end;
    }
  }
  // Cut at t_end: the piece running at t_end ends there.
  while (!pieces.empty() && pieces.back().t0 >= t_end) pieces.pop_back();
  if (!pieces.empty() && pieces.back().t1() > t_end) pieces.back().duration = t_end - pieces.back().t0;
  return pieces;
}

std::vector<SpeedPiece> horizon_fastest_motion(const SpeedEnvelope& cruise, const SpeedEnvelope& envelope,
                                               const SpeedState& from, double t_end) {
  std::vector<SpeedPiece> pieces = cruise.fastest_motion(from, t_end);
  if (pieces.empty()) pieces = envelope.fastest_motion(from, t_end);
  if (pieces.empty()) return pieces;
  const SpeedPiece last = pieces.back();
  if (last.t1() < t_end - 1e-9) {
    if (last.s1() < envelope.length() - 1e-6 || std::abs(last.v1()) > 1e-6) return {};  // stopped short
    pieces.push_back({last.t1(), envelope.length(), 0.0, 0.0, t_end - last.t1()});
  }
  for (const SpeedPiece& p : pieces)
    if (!envelope.admits(p)) return {};
  return pieces;
}

SpeedProfile time_optimal_profile(const ReferenceLine& path, const SpeedLimits& limits, double v_start,
                                  double v_end, double speed_cap) {
  const SpeedEnvelope envelope(path, limits, v_end, speed_cap);
  if (!(v_start >= 0.0) || v_start > envelope.speed_at(0.0) + kTolerance)
    throw std::invalid_argument("time_optimal_profile: v_start must be in [0, v_env(0)]");
  SpeedProfile profile;
  profile.status = SpeedStatus::Ok;
  profile.pieces = envelope.fastest_motion({0.0, 0.0, v_start, 0.0});
  if (profile.pieces.empty()) throw std::invalid_argument("time_optimal_profile: no motion possible");
  profile.samples = sample_pieces(profile.pieces, path);
  profile.cost = std::numeric_limits<double>::quiet_NaN();
  profile.first_conflict_time = std::numeric_limits<double>::quiet_NaN();
  return profile;
}

}  // namespace amrrt
