#include "amrrt/path_planning/ompl_validity.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <stdexcept>
#include <typeinfo>
#include <utility>

namespace amrrt {
namespace ob = ompl::base;

namespace {

ob::RealVectorBounds scene_bounds(const Bounds2& bounds) {
  ob::RealVectorBounds b(2);
  b.setLow(0, bounds.min.x());
  b.setLow(1, bounds.min.y());
  b.setHigh(0, bounds.max.x());
  b.setHigh(1, bounds.max.y());
  return b;
}

bool is_plane(const ob::StateSpace& space) {
  return space.getType() == ob::STATE_SPACE_REAL_VECTOR && space.getDimension() == 2;
}

void require_supported(const ob::StateSpace& space) {
  if (!is_plane(space) && space.getType() != ob::STATE_SPACE_SE2)
    throw std::invalid_argument("amrrt OMPL bridge: state space '" + space.getName() +
                                "' is neither R^2 (RealVectorStateSpace(2)) nor SE(2)");
}

std::shared_ptr<const CollisionWorld> require_world(std::shared_ptr<const CollisionWorld> world) {
  if (!world) throw std::invalid_argument("amrrt OMPL bridge: the collision world is null");
  return world;
}

// Bisection stops once the bracket is this fraction of the motion.
constexpr double kLastValidResolution = 1e-3;

}  // namespace

ob::StateSpacePtr make_state_space(const Scene& scene) {
  if (scene.robot.is_disk()) {
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    space->setBounds(scene_bounds(scene.bounds));
    return space;
  }
  auto space = std::make_shared<ob::SE2StateSpace>();
  space->setBounds(scene_bounds(scene.bounds));
  return space;
}

ob::SpaceInformationPtr make_space_information(const Scene& scene,
                                               std::shared_ptr<const CollisionWorld> world) {
  require_world(world);
  if (world->robot().is_disk() != scene.robot.is_disk())
    throw std::invalid_argument(
        "amrrt OMPL bridge: the scene's robot footprint kind differs from the world's");
  auto si = std::make_shared<ob::SpaceInformation>(make_state_space(scene));
  si->setStateValidityChecker(std::make_shared<WorldValidityChecker>(si, world));
  si->setMotionValidator(std::make_shared<WorldMotionValidator>(si, world));
  si->setup();
  return si;
}

Pose2 to_pose(const ob::StateSpace& space, const ob::State* state) {
  require_supported(space);
  if (is_plane(space)) {
    const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    return Pose2{s->values[0], s->values[1], 0.0};
  }
  const auto* s = state->as<ob::SE2StateSpace::StateType>();
  return Pose2{s->getX(), s->getY(), s->getYaw()};
}

std::vector<std::pair<Vec2, Vec2>> tree_segments(const ob::PlannerData& data) {
  const ob::StateSpace& space = *data.getSpaceInformation()->getStateSpace();
  std::vector<std::pair<Vec2, Vec2>> segments;
  std::vector<unsigned int> targets;
  for (unsigned int i = 0; i < data.numVertices(); ++i) {
    data.getEdges(i, targets);
    const Vec2 from = to_pose(space, data.getVertex(i).getState()).position();
    for (unsigned int j : targets)
      segments.emplace_back(from, to_pose(space, data.getVertex(j).getState()).position());
  }
  return segments;
}

void from_pose(const ob::StateSpace& space, const Pose2& pose, ob::State* state) {
  require_supported(space);
  if (is_plane(space)) {
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    s->values[0] = pose.x;
    s->values[1] = pose.y;
    return;
  }
  auto* s = state->as<ob::SE2StateSpace::StateType>();
  s->setXY(pose.x, pose.y);
  s->setYaw(wrap_angle(pose.heading));
}

ob::ProblemDefinitionPtr make_problem_definition(const ob::SpaceInformationPtr& si, const Pose2& start,
                                                 const Pose2& goal, double goal_tolerance) {
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start_state(si->getStateSpace()), goal_state(si->getStateSpace());
  from_pose(*si->getStateSpace(), start, start_state.get());
  from_pose(*si->getStateSpace(), goal, goal_state.get());
  pdef->addStartState(start_state);
  auto goal_region = std::make_shared<ob::GoalState>(si);
  goal_region->setState(goal_state);
  goal_region->setThreshold(goal_tolerance);
  pdef->setGoal(goal_region);
  return pdef;
}

WorldValidityChecker::WorldValidityChecker(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const CollisionWorld> world)
    : ob::StateValidityChecker(si), world_(require_world(std::move(world))) {
  require_supported(*si->getStateSpace());
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
}

bool WorldValidityChecker::isValid(const ob::State* state) const {
  return si_->satisfiesBounds(state) && world_->is_valid(to_pose(*si_->getStateSpace(), state));
}

bool WorldValidityChecker::isValid(const ob::State* state, double& dist) const {
  const Pose2 pose = to_pose(*si_->getStateSpace(), state);
  dist = world_->clearance(pose);
  if (!si_->satisfiesBounds(state)) return false;
  constexpr double kDecisive = 1e-9;  // metres; the two queries round differently only nearer zero
  if (dist > kDecisive) return true;
  if (dist < -kDecisive) return false;
  return world_->is_valid(pose);
}

double WorldValidityChecker::clearance(const ob::State* state) const {
  return world_->clearance(to_pose(*si_->getStateSpace(), state));
}

WorldMotionValidator::WorldMotionValidator(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const CollisionWorld> world)
    : ob::MotionValidator(si), world_(require_world(std::move(world))) {
  require_supported(*si->getStateSpace());
}

bool WorldMotionValidator::end_state_valid(const ob::State* s2) const {
  // The motion check covers the end placement in this world (half of all queries were this
  // redundant state check); another checker may add constraints of its own.
  const ob::StateValidityChecker* checker = si_->getStateValidityChecker().get();
  if (checker != nullptr && typeid(*checker) == typeid(WorldValidityChecker) &&
      &static_cast<const WorldValidityChecker*>(checker)->world() == world_.get())
    return si_->satisfiesBounds(s2);
  return si_->isValid(s2);
}

bool WorldMotionValidator::counted(bool valid) const {
  ++(valid ? valid_ : invalid_);
  return valid;
}

bool WorldMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const ob::StateSpace& space = *si_->getStateSpace();
  return counted(end_state_valid(s2) && world_->is_motion_valid(to_pose(space, s1), to_pose(space, s2)));
}

bool WorldMotionValidator::check_planar_motion(const Vec2& a, const Vec2& b) const {
  return counted(world_->is_motion_valid(Pose2{a.x(), a.y(), 0.0}, Pose2{b.x(), b.y(), 0.0}));
}

bool WorldMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                       std::pair<ob::State*, double>& last_valid) const {
  const ob::StateSpacePtr& space = si_->getStateSpace();
  const Pose2 start = to_pose(*space, s1);
  if (counted(end_state_valid(s2) && world_->is_motion_valid(start, to_pose(*space, s2)))) return true;
  // The prefix s1 -> interpolate(s1, s2, t) follows the same path as the motion, so its
  // validity is monotone in t: bisect for the largest valid t.
  ob::State* probe = si_->allocState();
  double lo = 0.0, hi = 1.0;
  while (hi - lo > kLastValidResolution) {
    const double mid = 0.5 * (lo + hi);
    space->interpolate(s1, s2, mid, probe);
    if (world_->is_motion_valid(start, to_pose(*space, probe)))
      lo = mid;
    else
      hi = mid;
  }
  si_->freeState(probe);
  last_valid.second = lo;
  if (last_valid.first != nullptr) space->interpolate(s1, s2, lo, last_valid.first);
  return false;
}

}  // namespace amrrt
