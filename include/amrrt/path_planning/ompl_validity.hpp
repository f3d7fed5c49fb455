#pragma once
/// @file
/// The bridge from a CollisionWorld to OMPL: a state space for a scene, a state validity
/// checker and an exact motion validator, so that any OMPL geometric planner plans against
/// the same exact checks as AM-RRT*.
///
/// A disk robot plans in R^2 (`RealVectorStateSpace(2)`, heading ignored); a rectangle robot
/// in SE(2) (`SE2StateSpace`). The space bounds are the scene bounds; the validity checker
/// additionally requires the whole footprint inside them.
///
/// This header includes OMPL: include it only where OMPL is used.

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include <memory>
#include <utility>
#include <vector>

#include "amrrt/scene/collision_world.hpp"

namespace ompl::base {
class PlannerData;
}

namespace amrrt {

/// The OMPL state space that fits the scene's robot: R^2 for a disk, SE(2) for a rectangle.
ompl::base::StateSpacePtr make_state_space(const Scene& scene);

/// A set-up SpaceInformation over make_state_space(scene) with a WorldValidityChecker and a
/// WorldMotionValidator on `world`. The world must outlive it (it is held by shared_ptr).
/// @throws std::invalid_argument if world is null or its robot is not of the scene's kind (disk or not).
ompl::base::SpaceInformationPtr make_space_information(const Scene& scene,
                                                       std::shared_ptr<const CollisionWorld> world);

/// Reads a pose from a state of an R^2 (heading 0) or SE(2) space.
/// @throws std::invalid_argument for any other space (likewise from_pose).
Pose2 to_pose(const ompl::base::StateSpace& space, const ompl::base::State* state);
/// Writes a pose into a state of an R^2 (heading dropped) or SE(2) space.
void from_pose(const ompl::base::StateSpace& space, const Pose2& pose, ompl::base::State* state);

/// The query from `start` to within `goal_tolerance` of `goal` on `si` (poses in metres and radians,
/// world frame): one start state and an OMPL GoalState with threshold `goal_tolerance` (OMPL's goal
/// test is strict, distance < threshold, in the space's metric: for SE(2) the heading counts too).
/// @throws std::invalid_argument if si's space is neither R^2 nor SE(2) (as from_pose).
ompl::base::ProblemDefinitionPtr make_problem_definition(const ompl::base::SpaceInformationPtr& si,
                                                         const Pose2& start, const Pose2& goal,
                                                         double goal_tolerance);

/// A planner's graph (getPlannerData) as segments from each vertex's position to each of its
/// edges' targets, in vertex order, for pictures and statistics.
/// @throws std::invalid_argument if the data's space is neither R^2 nor SE(2) (as to_pose).
std::vector<std::pair<Vec2, Vec2>> tree_segments(const ompl::base::PlannerData& data);

/// State validity: CollisionWorld::is_valid; clearance: CollisionWorld::clearance (EXACT).
class WorldValidityChecker final : public ompl::base::StateValidityChecker {
 public:
  /// @throws std::invalid_argument if world is null or si's space is neither R^2 nor SE(2).
  WorldValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const CollisionWorld> world);
  bool isValid(const ompl::base::State* state) const override;
  /// Validity and clearance (metres) in one query: the clearance decides validity unless it is
  /// within 1e-9 m of zero, where is_valid does (same answer as isValid, one query instead of two).
  bool isValid(const ompl::base::State* state, double& dist) const override;
  double clearance(const ompl::base::State* state) const override;
  const CollisionWorld& world() const { return *world_; }

 private:
  std::shared_ptr<const CollisionWorld> world_;
};

/// Exact motion validation through CollisionWorld::is_motion_valid (no state sampling).
/// Like OMPL's validators it also requires the end state to be valid under the space's
/// validity checker; when that is a WorldValidityChecker on the same world, the swept region
/// (which contains the end placement) already decides it and only the space bounds are checked.
/// The two-argument checkMotion counts checks and invalid motions like OMPL's validators;
/// the three-argument form reports the last valid state and fraction by bisection on the
/// exact check, to within 1e-3 of the motion.
class WorldMotionValidator final : public ompl::base::MotionValidator {
 public:
  /// @throws std::invalid_argument if world is null or si's space is neither R^2 nor SE(2).
  WorldMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const CollisionWorld> world);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// checkMotion for an R^2 space (a disk robot) between two positions, metres, without state
  /// conversions, counted like checkMotion. Precondition: the end state satisfies the space
  /// bounds (for example a state the planner already validated); the answer is then the same.
  bool check_planar_motion(const Vec2& a, const Vec2& b) const;
  const CollisionWorld& world() const { return *world_; }
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  bool end_state_valid(const ompl::base::State* s2) const;
  bool counted(bool valid) const;  // adds to OMPL's valid or invalid motion count, returns valid
  std::shared_ptr<const CollisionWorld> world_;
};

}  // namespace amrrt
