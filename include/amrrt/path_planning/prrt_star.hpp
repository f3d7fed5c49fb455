#pragma once
/// @file
/// P-RRT*: RRT* with potential-function-based sampling (Qureshi & Ayaz, "Potential functions based
/// sampling heuristic for optimal path planning", Autonomous Robots 40, 2016), the baseline the AM-RRT*
/// paper cites. Every uniform sample x_rand is moved by the paper's randomized gradient descent
/// (Algorithm "RGD"): up to `rgd_iterations` times, if the nearest obstacle is farther than
/// `rgd_obstacle_distance` the sample steps `rgd_step` metres along the attractive force towards the
/// goal (the negative gradient of a quadratic goal potential, i.e. the unit vector to the goal), else
/// the descent stops. The rest is OMPL's RRT* unchanged (k-nearest rewiring, goal bias, no informed
/// sampling, as the paper's RRT* base).
///
/// The descent acts on the position of R^2 and SE(2) states (metres, world frame); the distance to the
/// nearest obstacle is the validity checker's clearance when it computes one, else the descent stops at
/// the first invalid step (keeping the last valid position). The goal position is the first sample of
/// the problem's GoalSampleableRegion.
/// Side effect: setup() installs the descent's sampler as the state space's sampler allocator (OMPL's
/// RRT* draws from si->allocStateSampler(); its sampling cannot be changed otherwise).
/// This header includes OMPL: include it only where OMPL is used.

#include <ompl/geometric/planners/rrt/RRTstar.h>

namespace amrrt {

class PRRTstar : public ompl::geometric::RRTstar {
 public:
  explicit PRRTstar(const ompl::base::SpaceInformationPtr& si);

  /// Installs the descent sampler on the space (see the file comment), then RRTstar::setup().
  /// @throws std::invalid_argument if the space is neither R^2 nor SE(2).
  void setup() override;

  /// Metres per descent step (lambda), > 0. Default 0.05.
  /// @throws std::invalid_argument if step is not finite and > 0.
  void setRGDStep(double step);
  double getRGDStep() const;
  /// Descent steps per sample (k), >= 0. Default 20. @throws std::invalid_argument if negative.
  void setRGDIterations(int iterations);
  int getRGDIterations() const;
  /// Clearance (metres) at or below which the descent stops (d*_obs), >= 0. Default 0.1.
  /// @throws std::invalid_argument if distance is not finite and >= 0.
  void setRGDObstacleDistance(double distance);
  double getRGDObstacleDistance() const;

 private:
  double rgd_step_ = 0.05;
  int rgd_iterations_ = 20;
  double rgd_obstacle_distance_ = 0.1;
};

}  // namespace amrrt
