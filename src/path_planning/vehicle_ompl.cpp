#include "amrrt/path_planning/vehicle_ompl.hpp"

#include <ompl/base/spaces/RealVectorBounds.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/path_planning/arc_path_check.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {
namespace ob = ompl::base;

namespace {

Pose2 pose_of(const ob::State* state) {
  const auto* s = state->as<ob::SE2StateSpace::StateType>();
  return {s->getX(), s->getY(), s->getYaw()};
}

using TreeState = VehicleStateSpace::StateType;

// Relative slack of the per-edge tracking bound (see VehicleMotionValidator in the header).
constexpr double kEdgeBoundSlack = 1e-4;
// Per component (m, rad, m/s, rad/s): a re-simulated carried state this close to the stored one
// counts as unchanged, and the re-simulation of its subtree stops there (header comment).
constexpr double kCarriedStateTolerance = 1e-9;

// The carried numbers of a tree state, in one value.
struct CarriedState {
  double lateral_speed = 0.0, yaw_rate = 0.0;                            // m/s, rad/s
  double axle_offset_x = 0.0, axle_offset_y = 0.0, course_offset = 0.0;  // m, m, rad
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
bool resimulate_subtree(const CollisionWorld& world, const VehicleStateSpace& space,
                        const VehiclePlanningOptions& edge_options, const ob::State* root,
                        const CarriedState& root_state,
                        std::vector<std::pair<TreeState*, CarriedState>>* updates) {
  const auto carried = [](const ob::State* s) { return carried_of(*s->as<TreeState>()); };
  if (space.tree_children(root).empty() || nearly_equal(root_state, carried(root))) return true;
  std::vector<std::pair<const ob::State*, CarriedState>> pending{{root, root_state}};
  TrackedDrive drive;
  while (!pending.empty()) {
    const auto [node, state] = pending.back();
    pending.pop_back();
    const Pose2 at = pose_of(node);
    const DynamicState start = dynamic_state_of(edge_options, at, state);
    for (ob::State* child : space.tree_children(node)) {
      const Pose2 child_pose = pose_of(child);
      const ArcPath reference = dubins_arc_path(at, child_pose, space.turning_radius());
      if (updates == nullptr) {
        if (first_unacceptable_sample(world, edge_options, reference, start, drive) >= 0) return false;
      } else {
        drive = track_arc_path(edge_options, reference, start);
      }
      const CarriedState next = carried_at(edge_options, child_pose, drive.track.back());
      if (updates != nullptr) updates->emplace_back(child->as<TreeState>(), next);
      if (!nearly_equal(next, carried(child)) && !space.tree_children(child).empty())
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
  const double length = dubins_path_length(pose_of(state1), pose_of(state2), rho_);
  return std::isfinite(length) ? length : 0.0;  // a degenerate pair counts as coincident
}

void VehicleStateSpace::interpolate(const ob::State* from, const ob::State* to, double t,
                                    ob::State* state) const {
  const ArcPath path = dubins_arc_path(pose_of(from), pose_of(to), rho_);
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
  unlink(state);
  auto* s = static_cast<StateType*>(state);
  for (unsigned int i = 0; i < componentCount_; ++i) components_[i]->freeState(s->components[i]);
  delete[] s->components;
  delete s;
}

const ob::State* VehicleStateSpace::tree_parent(const ob::State* state) const {
  const std::lock_guard<std::mutex> lock(links_mutex_);
  const auto it = links_.find(state);
  return it == links_.end() ? nullptr : it->second.parent;
}

const std::vector<ob::State*>& VehicleStateSpace::tree_children(const ob::State* state) const {
  static const std::vector<ob::State*> kNone;
  const std::lock_guard<std::mutex> lock(links_mutex_);
  const auto it = links_.find(state);
  // Entries are nodes of an unordered_map: the reference survives other states' insertions.
  return it == links_.end() ? kNone : it->second.children;
}

void VehicleStateSpace::detach_from(const ob::State* parent, const ob::State* child) const {
  const auto it = links_.find(parent);
  auto& siblings = it->second.children;
  siblings.erase(std::find(siblings.begin(), siblings.end(), child));
  if (siblings.empty() && it->second.parent == nullptr) links_.erase(it);
}

void VehicleStateSpace::link(const ob::State* parent, ob::State* child) const {
  const std::lock_guard<std::mutex> lock(links_mutex_);
  for (const ob::State* ancestor = parent; ancestor != nullptr;) {
    if (ancestor == child)
      throw std::invalid_argument("VehicleMotionValidator::commit_edge: the parent is the child or below it");
    const auto it = links_.find(ancestor);
    ancestor = it == links_.end() ? nullptr : it->second.parent;
  }
  TreeLinks& child_links = links_[child];
  if (child_links.parent != nullptr) detach_from(child_links.parent, child);
  child_links.parent = parent;
  links_[parent].children.push_back(child);
}

void VehicleStateSpace::unlink(const ob::State* state) const {
  const std::lock_guard<std::mutex> lock(links_mutex_);
  const auto it = links_.find(state);
  if (it == links_.end()) return;
  const TreeLinks links = std::move(it->second);
  links_.erase(it);
  if (links.parent != nullptr) detach_from(links.parent, state);
  for (const ob::State* child : links.children) {
    const auto c = links_.find(child);
    c->second.parent = nullptr;
    if (c->second.children.empty()) links_.erase(c);
  }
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
  space_ = space;
  radius_ = space->turning_radius();
}

TrackedDrive VehicleMotionValidator::drive(const ob::State* s1, const ob::State* s2) const {
  const ArcPath reference = dubins_arc_path(pose_of(s1), pose_of(s2), radius_);
  return track_arc_path(options_, reference, to_dynamic_state(options_, s1));
}

bool VehicleMotionValidator::check(const ob::State* s1, const ob::State* s2, double* valid_fraction) const {
  const ArcPath reference = dubins_arc_path(pose_of(s1), pose_of(s2), radius_);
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
  if (resimulate_subtree(*world_, *space_, edge_options, s2,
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
  space_->link(parent, child);
  // The same drives as check() made, so that what was checked is what is stored.
  const VehiclePlanningOptions edge_options = edge_drive_options(options_);
  const TrackedDrive tracked =
      track_arc_path(edge_options, dubins_arc_path(pose_of(parent), pose_of(child), radius_),
                     to_dynamic_state(options_, parent));
  const CarriedState end = carried_at(options_, pose_of(child), tracked.track.back());
  std::vector<std::pair<TreeState*, CarriedState>> updates;
  resimulate_subtree(*world_, *space_, edge_options, child, end, &updates);
  store_carried(end, child->as<TreeState>());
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
  planner->setKNearest(true);
  planner->setEdgeCommittedCallback(
      [validator](const ob::State* parent, ob::State* child) { validator->commit_edge(parent, child); });
  return planner;
}

}  // namespace amrrt
