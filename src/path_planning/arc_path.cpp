#include "amrrt/path_planning/arc_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "support/checked_int.hpp"

namespace amrrt {

namespace {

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

}  // namespace

Pose2 ArcSegment::pose_at(double s) const {
  const double h = start.heading;
  if (std::abs(curvature) < kStraightArcCurvature)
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
    const int steps = std::max(1, detail::checked_int(std::ceil(piece.length / spacing), "arc_path: steps"));
    if (poses.empty()) poses.push_back(piece.start);
    for (int i = 1; i <= steps; ++i) poses.push_back(piece.pose_at(piece.length * i / steps));
  }
  return poses;
}

ArcPath arc_path_through(const std::vector<Vec2>& q, const std::vector<double>& curvature,
                         double piece_length) {
  if (!(piece_length > 0.0)) throw std::invalid_argument("arc_path_through: piece_length must be > 0");
  if (!curvature.empty() && curvature.size() != q.size())
    throw std::invalid_argument("arc_path_through: curvature must be empty or one per point");
  ArcPath reference;
  std::size_t i = 0;
  while (i + 1 < q.size()) {
    std::size_t j = i + 1;
    while (j + 1 < q.size() && (q[j] - q[i]).norm() < piece_length) ++j;
    const Vec2 tangent = q[std::min(i + 1, q.size() - 1)] - q[i > 0 ? i - 1 : 0];
    const double kappa = curvature.empty() ? 0.0 : curvature[i];
    reference.push_back(ArcSegment{Pose2{q[i].x(), q[i].y(), std::atan2(tangent.y(), tangent.x())}, kappa,
                                   (q[j] - q[i]).norm()});
    i = j;
  }
  return reference;
}

double dubins_path_length(const Pose2& from, const Pose2& to, double radius) {
  const std::optional<DubinsWord> word = shortest_dubins_word(from, to, radius);
  return word ? word->length() * radius : std::numeric_limits<double>::infinity();
}

}  // namespace amrrt
