#pragma once
// The attraction settings of MotionPlannerConfig::path as AM-RRT*'s PotentialParams (apart from the
// private header of MotionPlanner, since potential_sampler.hpp includes OMPL).
#include "amrrt/path_planning/potential_sampler.hpp"
#include "amrrt/pipeline/motion_planner.hpp"

namespace amrrt {

PotentialParams potential_params(const MotionPlannerConfig::PathPlanning& c);

}  // namespace amrrt
