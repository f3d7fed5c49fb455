#pragma once
/// @file
/// The OMPL glue of steering-constrained planning (vehicle_planning.hpp): the set-up that makes
/// every tree edge of AM-RRT* (or of any OMPL geometric planner) a motion the chosen vehicle model
/// can drive with |delta| <= delta_max.
///
/// The tree lives in (x, y, heading): an OMPL DubinsStateSpace (type SE(2), so AM-RRT*'s grid,
/// its potential-informed sampler and OMPL's PathLengthDirectInfSampler apply unchanged; the
/// Euclidean informed ellipse is still a valid informed set because a Dubins path is never
/// shorter than the straight line). Choose-parent, rewiring and path cost use the length of the
/// shortest forward Dubins path at the planning turning radius. Dubins, not Reeds-Shepp: the
/// dynamic bicycle of Eq. 6 is only defined for v_x > 0 (its tyre slip angles divide by v_x),
/// and the paper's paths are driven forward; a Reeds-Shepp space would plan cusps the dynamic
/// model cannot drive.
///
/// Each tree node also carries the vehicle's driven state there (VehicleStateSpace::StateType):
/// the body-frame lateral speed v_y of the CG, the yaw rate omega, and how far the driven rear
/// axle's position and course are off the node's reference pose. An edge is the dynamic bicycle's
/// response at constant v_x while a tracking controller follows the Dubins edge (feed-forward: the
/// steady-state steering of the model for the reference curvature; feedback on the lateral error
/// and on the heading error of the yaw plus that steady turn's rear slip angle), starting from the
/// parent node's carried driven state; the steering command saturates at +-delta_max. The drive of
/// an edge ends at its first RK4 sample whose projection reaches the edge's end, and that sample
/// becomes the child's carried state. So the carried state of every node is what driving its tree
/// path continuously from the root (at rest laterally, on the start pose) gives, and the drive of a
/// tree path is the concatenation of its edges' drives. An edge is rejected when a piece's steady
/// turn would need more than delta_max, when the reference does not keep `max_tracking_error` from
/// every obstacle and wall, when the drive strays more than `max_tracking_error` (less a 1e-4
/// relative slack, see VehicleMotionValidator) from the reference, or when the simulated track (the
/// polyline of the RK4 samples) touches an obstacle. The planning radius is that of the model's
/// steady-state turn at `planning_steering_fraction` x delta_max, which leaves the rest of the
/// steering range to the feedback.
///
/// Rewiring changes a node's parent, hence its carried state, hence the drives of all its
/// descendants' edges. The validator therefore checks a motion that ends at a tree node with
/// descendants (a rewiring candidate) together with the re-simulation of that node's subtree from
/// its new carried state, and is valid only if every re-simulated edge still meets the bounds;
/// commit_edge then stores the re-simulated states. Descendants whose re-simulated state differs
/// from the stored one by less than 1e-9 (m, rad, m/s, rad/s, per component) end the
/// re-simulation of their branch: the controlled drive damps such differences, so the stored
/// states stay within about that tolerance of an exact re-simulation (tests: at most 4e-14). drive_path
/// re-drives a final path end to end independently of the stored states.
///
/// Units: metres, seconds, radians. World frame of geometry.hpp.
/// This header includes OMPL: include it only where OMPL is used.

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <memory>
#include <mutex>
#include <unordered_map>
#include <utility>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt {

/// The tree state of the vehicle models: SE(2) (the reference pose: rear-axle position and velocity
/// direction) plus the dynamic model's carried driven state (file comment). A DubinsStateSpace
/// whose states carry the extra numbers; distance and interpolation are the Dubins ones, through
/// dubins_arc_path rather than OMPL's DubinsStateSpace::dubins (whose internal asserts, compiled
/// into Debian's libompl, abort on rare valid inputs). The extra numbers do not enter them;
/// interpolate leaves them as they were in the output state; copyState copies them.
///
/// States hold values only. The tree links VehicleMotionValidator::commit_edge makes (parent,
/// children) live in a side table of the space keyed by state, which freeState clears for the
/// freed state (its children become roots). The table is guarded by a mutex, so trees of several
/// planners may share one space across threads; one tree must not be changed (commit_edge,
/// freeState of its states) while another thread reads it.
class VehicleStateSpace : public ompl::base::DubinsStateSpace {
 public:
  class StateType : public ompl::base::SE2StateSpace::StateType {
   public:
    double lateral_speed = 0.0;  ///< v_y, m/s, body frame
    double yaw_rate = 0.0;       ///< omega, rad/s
    /// Driven rear-axle position minus the reference position (x, y), metres, world frame.
    double axle_offset_x = 0.0;
    double axle_offset_y = 0.0;  ///< see axle_offset_x
    /// Driven rear-axle course minus the reference heading, radians, in [-pi, pi).
    double course_offset = 0.0;
  };
  /// @param turning_radius metres, > 0. @throws std::invalid_argument otherwise.
  explicit VehicleStateSpace(double turning_radius);
  double turning_radius() const { return rho_; }
  /// Length of the shortest forward Dubins path, metres.
  double distance(const ompl::base::State* state1, const ompl::base::State* state2) const override;
  /// The pose at fraction t of that path (SE(2) part only).
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override;
  using ompl::base::DubinsStateSpace::interpolate;
  ompl::base::State* allocState() const override;
  /// Frees the state and removes it from the tree links (its parent's children, its children's parent).
  void freeState(ompl::base::State* state) const override;
  void copyState(ompl::base::State* destination, const ompl::base::State* source) const override;

  /// The tree parent commit_edge gave `state`, or null (a root, or not in a tree).
  const ompl::base::State* tree_parent(const ompl::base::State* state) const;
  /// The tree children commit_edge gave `state`, in the order they were attached. The reference
  /// stays valid until the state's links change or the state is freed.
  const std::vector<ompl::base::State*>& tree_children(const ompl::base::State* state) const;

 private:
  friend class VehicleMotionValidator;
  struct TreeLinks {
    const ompl::base::State* parent = nullptr;
    std::vector<ompl::base::State*> children;
  };
  // Makes `parent` the tree parent of `child`, replacing child's previous parent.
  // @throws std::invalid_argument if parent is child or one of its descendants (nothing changes).
  void link(const ompl::base::State* parent, ompl::base::State* child) const;
  void unlink(const ompl::base::State* state) const;
  // Removes child from the children of parent (an entry of links_, under the lock).
  void detach_from(const ompl::base::State* parent, const ompl::base::State* child) const;

  // Tree bookkeeping, not part of any state's value (freeState and commit_edge are const).
  mutable std::mutex links_mutex_;
  mutable std::unordered_map<const ompl::base::State*, TreeLinks> links_;
};

/// The dynamic state of a tree state: dynamic_state_at_rear_axle at the reference pose moved by the
/// carried offsets, with the carried v_y and omega.
DynamicState to_dynamic_state(const VehiclePlanningOptions& options, const ompl::base::State* state);

/// Motion validator for VehicleStateSpace edges (see the file comment). checkMotion also counts
/// valid and invalid motions like OMPL's validators. Thread-compatible: the validator's const calls
/// do not change the validator; commit_edge writes the carried numbers of one tree's states and
/// that tree's links (VehicleStateSpace), which must then not be used from other threads at the same time.
///
/// Dynamic model: a motion s1 -> s2 is driven from s1's carried state. When s2 is a tree node with
/// children (linked by commit_edge), the motion is valid only if, in addition, every edge of s2's
/// subtree re-driven from the carried state s2 would get stays within the tracking bound and
/// collision-free (its reference clearance does not depend on the carried state). The per-edge
/// bound is max_tracking_error (1 - 1e-4): the slack (3 um at 3 cm) covers the difference between
/// drives of single edges and drive_path's drive over the concatenated reference (whose projection
/// on the reference crosses a node without restarting; at most 1.3e-10 m apart in the tests) and
/// the re-simulation tolerance of the file comment.
class VehicleMotionValidator : public ompl::base::MotionValidator {
 public:
  /// @throws std::invalid_argument if si's space is not a VehicleStateSpace or world is null.
  VehicleMotionValidator(const ompl::base::SpaceInformationPtr& si,
                         std::shared_ptr<const CollisionWorld> world, const VehiclePlanningOptions& options);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// Reports the start of the first invalid chord (kinematic) or sample (dynamic) as the last valid
  /// state; s2 itself (fraction 1) when only s2's subtree fails.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;
  /// The edge's dynamic drive from s1's carried state, at the full tracking bound (dynamic model only).
  TrackedDrive drive(const ompl::base::State* s1, const ompl::base::State* s2) const;
  /// Makes `parent` the tree parent of `child` (both VehicleStateSpace states; the link, kept in
  /// the space's side table, replaces child's previous parent) and sets child's carried state to the end of
  /// the drive from parent, then re-simulates child's subtree from it and stores the new states (file
  /// comment). Planners call it whenever `child` gets `parent` as its tree parent, after checkMotion(parent,
  /// child) passed. No-op for the kinematic model.
  /// @throws std::invalid_argument if parent is child or one of its descendants.
  void commit_edge(const ompl::base::State* parent, ompl::base::State* child) const;

  const VehiclePlanningOptions& options() const { return options_; }

 private:
  bool check(const ompl::base::State* s1, const ompl::base::State* s2, double* valid_fraction) const;

  std::shared_ptr<const CollisionWorld> world_;
  VehiclePlanningOptions options_;
  const VehicleStateSpace* space_;  // owned by si_
  double radius_;
};

/// A set-up SpaceInformation for steering-constrained planning in `scene`: a VehicleStateSpace
/// at planning_turning_radius(options) bounded by the scene, a WorldValidityChecker and a
/// VehicleMotionValidator. The world must describe the same scene.
/// @throws std::invalid_argument for invalid options or a null world.
ompl::base::SpaceInformationPtr make_vehicle_space_information(const Scene& scene,
                                                               std::shared_ptr<const CollisionWorld> world,
                                                               const VehiclePlanningOptions& options);

/// AM-RRT* on a space of make_vehicle_space_information, with its edge-committed callback set to
/// VehicleMotionValidator::commit_edge, so that each node carries the driven state of its tree path
/// (rewiring re-simulates the rewired node's subtree, and is refused if a descendant's edge would
/// then fail; file comment), and with k-nearest neighbours (AMRRTstar::setKNearest), with
/// which Table 2 was measured.
/// @throws std::invalid_argument if si's motion validator is not a VehicleMotionValidator.
std::shared_ptr<AMRRTstar> make_vehicle_amrrt_star(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const CollisionWorld> world);

}  // namespace amrrt
