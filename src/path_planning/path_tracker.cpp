#include "amrrt/path_planning/path_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "amrrt/path_planning/vehicle_planning.hpp"

namespace amrrt {

ArcPathTracker::ArcPathTracker(const DynamicBicycleParams& car, ArcPath reference, double lateral_gain,
                               double heading_gain)
    : car_(car),
      reference_(std::move(reference)),
      lateral_gain_(lateral_gain),
      heading_gain_(heading_gain),
      turn_piece_(reference_.size()) {
  if (reference_.empty()) throw std::invalid_argument("ArcPathTracker: the reference is empty");
  if (!(std::isfinite(lateral_gain) && lateral_gain >= 0.0))
    throw std::invalid_argument("ArcPathTracker: lateral_gain must be finite and >= 0");
  if (!(std::isfinite(heading_gain) && heading_gain >= 0.0))
    throw std::invalid_argument("ArcPathTracker: heading_gain must be finite and >= 0");
  piece_starts_.push_back(0.0);
  for (std::size_t i = 0; i + 1 < reference_.size(); ++i)
    piece_starts_.push_back(piece_starts_.back() + reference_[i].length);
  for (const ArcSegment& piece : reference_) {
    start_cos_.push_back(std::cos(piece.start.heading));
    start_sin_.push_back(std::sin(piece.start.heading));
  }
  length_ = arc_path_length(reference_);
  at_.reference = reference_.front().start;
}

// The piece holding arc length s (the later one at a junction; the first for s < 0): the last piece
// whose start is <= s, searched from the last answer (successive calls move a step along).
std::size_t ArcPathTracker::piece_at(double s) const {
  std::size_t i = last_piece_;
  while (i + 1 < piece_starts_.size() && piece_starts_[i + 1] <= s) ++i;
  while (i > 0 && piece_starts_[i] > s) --i;
  last_piece_ = i;
  return i;
}

// ArcSegment::pose_at with the start heading's cosine and sine taken from the cache (same values);
// `tangent` is the unit tangent there, from the same cosine and sine (the pose's heading is wrapped).
Pose2 ArcPathTracker::pose_at(double s, Vec2& tangent) const {
  double heading = 0.0;
  const Vec2 p = position_at(s, tangent, &heading);
  return {p.x(), p.y(), heading};
}

// The position of pose_at (the same values), and its heading only when asked for: the projection's
// iterations need the point and the tangent, and wrapping the heading costs as much as the rest.
Vec2 ArcPathTracker::position_at(double s, Vec2& tangent, double* heading) const {
  const std::size_t i = piece_at(s);
  const ArcSegment& piece = reference_[i];
  const double along = std::clamp(s - piece_starts_[i], 0.0, piece.length);
  const double h = piece.start.heading, k = piece.curvature;
  if (std::abs(k) < kStraightArcCurvature) {
    tangent = Vec2(start_cos_[i], start_sin_[i]);
    if (heading) *heading = h;
    return {piece.start.x + along * start_cos_[i], piece.start.y + along * start_sin_[i]};
  }
  const double h1 = h + k * along;
  const double c1 = std::cos(h1), s1 = std::sin(h1);
  tangent = Vec2(c1, s1);
  if (heading) *heading = wrap_angle(h1);
  return {piece.start.x + (s1 - start_sin_[i]) / k, piece.start.y - (c1 - start_cos_[i]) / k};
}

const ArcPathTracker::Projection& ArcPathTracker::project(const Vec2& point) {
  double s = at_.s;
  Vec2 tangent;
  for (int it = 0; it < 3; ++it) {
    // The first iteration starts where the last call ended: its point and tangent are those of the
    // last projection (the same values position_at gives there).
    const bool known = it == 0 && projected_;
    if (known) tangent = at_tangent_;
    const Vec2 ref = known ? at_.reference.position() : position_at(s, tangent, nullptr);
    s = std::clamp(s + tangent.dot(point - ref), 0.0, length_);
  }
  at_.s = s;
  at_.reference = pose_at(s, tangent);
  at_tangent_ = tangent;
  projected_ = true;
  const Vec2 error = point - at_.reference.position();
  at_.distance = error.norm();
  at_.lateral_error = Vec2(-tangent.y(), tangent.x()).dot(error);
  return at_;
}

std::optional<double> ArcPathTracker::steering_demand(double yaw, double vx) {
  const std::size_t piece = piece_at(at_.s);
  if (piece != turn_piece_ || std::abs(vx - turn_speed_) > 0.01 * turn_speed_) {
    const double curvature = reference_[piece].curvature;
    if (std::abs(curvature) > dynamic_steady_state_curvature(car_, vx, car_.max_steering))
      return std::nullopt;
    feed_forward_ = dynamic_steady_state_steering(car_, vx, curvature);
    const Vec2 steady = dynamic_steady_state(car_, vx, feed_forward_);
    steady_slip_ = std::atan2(steady.x() - car_.cg_to_rear * steady.y(), vx);
    turn_piece_ = piece;
    turn_speed_ = vx;
  }
  const double heading_error = wrap_angle(yaw + steady_slip_ - at_.reference.heading);
  return feed_forward_ - lateral_gain_ * at_.lateral_error - heading_gain_ * heading_error;
}

}  // namespace amrrt
