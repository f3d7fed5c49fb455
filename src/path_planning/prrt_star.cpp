#include "amrrt/path_planning/prrt_star.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>

#include <cmath>
#include <stdexcept>

#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {

namespace ob = ompl::base;

namespace {

// Uniform samples moved by the randomized gradient descent of P-RRT* (see the header).
class RGDSampler final : public ob::StateSampler {
 public:
  RGDSampler(const ob::StateSpace* space, ob::StateSamplerPtr uniform, const ob::SpaceInformation* si,
             Vec2 goal, double step, int iterations, double obstacle_distance)
      : ob::StateSampler(space),
        uniform_(std::move(uniform)),
        si_(si),
        goal_(goal),
        step_(step),
        iterations_(iterations),
        obstacle_distance_(obstacle_distance),
        scratch_(space->allocState()) {}
  ~RGDSampler() override { space_->freeState(scratch_); }

  void sampleUniform(ob::State* state) override {
    uniform_->sampleUniform(state);
    const ob::StateValidityChecker& checker = *si_->getStateValidityChecker();
    const bool has_clearance =
        checker.getSpecs().clearanceComputationType != ob::StateValidityCheckerSpecs::NONE;
    Pose2 pose = to_pose(*space_, state);
    for (int n = 0; n < iterations_; ++n) {
      if (has_clearance) {
        double clearance = 0.0;
        if (!checker.isValid(state, clearance) || clearance <= obstacle_distance_) return;
      }
      const Vec2 to_goal = goal_ - pose.position();
      const double distance = to_goal.norm();
      if (distance <= step_) return;  // the attractive force vanishes at the goal
      Pose2 moved = pose;
      moved.x += step_ * to_goal.x() / distance;
      moved.y += step_ * to_goal.y() / distance;
      from_pose(*space_, moved, scratch_);
      if (!space_->satisfiesBounds(scratch_) || (!has_clearance && !checker.isValid(scratch_))) return;
      space_->copyState(state, scratch_);
      pose = moved;
    }
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    uniform_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    uniform_->sampleGaussian(state, mean, stddev);
  }

 private:
  ob::StateSamplerPtr uniform_;
  const ob::SpaceInformation* si_;
  Vec2 goal_;
  double step_;
  int iterations_;
  double obstacle_distance_;
  ob::State* scratch_;
};

}  // namespace

PRRTstar::PRRTstar(const ob::SpaceInformationPtr& si) : ompl::geometric::RRTstar(si) {
  setName("PRRTstar");
  declareParam<double>("rgd_step", this, &PRRTstar::setRGDStep, &PRRTstar::getRGDStep, "0.001:0.01:1.");
  declareParam<int>("rgd_iterations", this, &PRRTstar::setRGDIterations, &PRRTstar::getRGDIterations,
                    "0:1:200");
  declareParam<double>("rgd_obstacle_distance", this, &PRRTstar::setRGDObstacleDistance,
                       &PRRTstar::getRGDObstacleDistance, "0.:0.01:2.");
}

void PRRTstar::setRGDStep(double step) {
  if (!(step > 0.0) || !std::isfinite(step))
    throw std::invalid_argument("PRRTstar rgd_step must be finite and > 0");
  rgd_step_ = step;
}
void PRRTstar::setRGDIterations(int iterations) {
  if (iterations < 0) throw std::invalid_argument("PRRTstar rgd_iterations must be >= 0");
  rgd_iterations_ = iterations;
}
void PRRTstar::setRGDObstacleDistance(double distance) {
  if (!(distance >= 0.0) || !std::isfinite(distance))
    throw std::invalid_argument("PRRTstar rgd_obstacle_distance must be finite and >= 0");
  rgd_obstacle_distance_ = distance;
}
double PRRTstar::getRGDStep() const { return rgd_step_; }
int PRRTstar::getRGDIterations() const { return rgd_iterations_; }
double PRRTstar::getRGDObstacleDistance() const { return rgd_obstacle_distance_; }

void PRRTstar::setup() {
  const auto& space = si_->getStateSpace();
  const int type = space->getType();
  if (type != ob::STATE_SPACE_REAL_VECTOR && type != ob::STATE_SPACE_SE2)  // Dubins and Reeds-Shepp are SE2
    throw std::invalid_argument("PRRTstar: the state space must be R^2 or SE(2)");
  const auto* goal = pdef_ ? dynamic_cast<const ob::GoalSampleableRegion*>(pdef_->getGoal().get()) : nullptr;
  if (goal != nullptr && goal->canSample()) {
    ob::State* goal_state = space->allocState();
    goal->sampleGoal(goal_state);
    const Vec2 goal_position = to_pose(*space, goal_state).position();
    space->freeState(goal_state);
    const ob::SpaceInformation* si = si_.get();
    const double step = rgd_step_, obstacle_distance = rgd_obstacle_distance_;
    const int iterations = rgd_iterations_;
    space->clearStateSamplerAllocator();
    space->setStateSamplerAllocator([si, goal_position, step, iterations,
                                     obstacle_distance](const ob::StateSpace* s) -> ob::StateSamplerPtr {
      return std::make_shared<RGDSampler>(s, s->allocDefaultStateSampler(), si, goal_position, step,
                                          iterations, obstacle_distance);
    });
  }
  ompl::geometric::RRTstar::setup();
}

}  // namespace amrrt
