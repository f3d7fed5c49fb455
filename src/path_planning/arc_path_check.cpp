#include "amrrt/path_planning/arc_path_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "support/checked_int.hpp"

namespace amrrt {

namespace {

// Arcs are never chorded over more than this turn, so the chord's heading interpolation (the
// shortest way) is the arc's own and the footprint bound below holds.
constexpr double kMaxChordTurn = M_PI / 4.0;
// Poses merged into one chord of a polyline, at most (bounds the quadratic merge cost).
constexpr std::size_t kMaxPolylineRun = 32;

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

}  // namespace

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
                                double clearance) {
  double travelled = 0.0;
  for (const ArcSegment& piece : path) {
    const double abs_curvature = std::abs(piece.curvature);
    if (abs_curvature < kStraightArcCurvature) {
      if (!world.is_motion_valid(piece.start, piece.end(), clearance)) return travelled;
    } else {
      const double radius = 1.0 / abs_curvature;
      const double turn = abs_curvature * piece.length;
      const double chord_turn_limit = std::min(kMaxChordTurn, std::sqrt(8.0 * max_chord_margin / radius));
      const int chords =
          std::max(1, detail::checked_int(std::ceil(turn / chord_turn_limit), "arc_path_check: chords"));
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

bool check_arc_path(const CollisionWorld& world, const ArcPath& path, double max_chord_margin) {
  return first_invalid_arc_length(world, path, max_chord_margin) < 0.0;
}

bool check_pose_polyline(const CollisionWorld& world, const std::vector<Pose2>& poses,
                         double max_chord_margin) {
  return first_invalid_pose(world, poses, max_chord_margin) < 0;
}

}  // namespace amrrt
