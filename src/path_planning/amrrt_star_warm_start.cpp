// AM-RRT*'s warm start: a previous solution path linked into the tree before the first iteration.
#include <ompl/geometric/PathGeometric.h>

#include <stdexcept>
#include <string>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt_star_motion.hpp"

namespace amrrt {

namespace ob = ompl::base;

void AMRRTstar::setWarmStartPath(const ompl::geometric::PathGeometric& path) {
  const ob::StateSpace& from = *path.getSpaceInformation()->getStateSpace();
  const ob::StateSpace& to = *si_->getStateSpace();
  if (from.getType() != to.getType() || from.getDimension() != to.getDimension())
    throw std::invalid_argument("AMRRTstar::setWarmStartPath: the path's state space '" + from.getName() +
                                "' is not of the planner's type '" + to.getName() + "'");
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    if (path.getState(i) == nullptr)
      throw std::invalid_argument("AMRRTstar::setWarmStartPath: state " + std::to_string(i) +
                                  " of the path is null");
  free_warm_start();
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    warm_start_.push_back(si_->cloneState(path.getState(i)));
}

void AMRRTstar::free_warm_start() {
  for (ob::State* state : warm_start_) si_->freeState(state);
  warm_start_.clear();
}

void AMRRTstar::link_warm_start(const ob::Goal* goal) {
  if (warm_start_.empty()) return;
  warm_linked_ = 0;
  Motion* last = start_motions_.front();
  const ob::StateValidityChecker& checker = *si_->getStateValidityChecker();
  for (ob::State* state : warm_start_) {
    double clearance = 0.0;
    if (!si_->satisfiesBounds(state) ||
        !(use_certificates_ ? checker.isValid(state, clearance) : checker.isValid(state)))
      continue;
    const double distance = si_->distance(last->state, state);
    if (!(distance > 0.0) || !si_->checkMotion(last->state, state)) continue;  // the same state, or blocked
    Motion* motion = new_motion();
    si_->copyState(motion->state, state);
    motion->clearance = clearance;
    motion->position = to_pose(*si_->getStateSpace(), motion->state).position();
    link(motion, last, last->cost + distance, goal);
    last = motion;
    ++warm_linked_;
  }
  free_warm_start();
  if (update_best_solution()) solution_improved();
}

}  // namespace amrrt
