#include "vehicle_runs.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/control/ODESolver.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <chrono>

#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/path_planning/vehicle_ompl.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt::apps {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;

// Goal of the control-based planners: within 0.1 m of the goal position and about 0.2 rad of
// its heading (distance |dp| + 0.5 |dpsi| below 0.2); a control tree cannot hit a pose exactly.
class PoseGoal : public ob::GoalSampleableRegion {
 public:
  PoseGoal(const ob::SpaceInformationPtr& si, const Pose2& goal) : ob::GoalSampleableRegion(si), goal_(goal) {
    setThreshold(0.2);
  }
  double distanceGoal(const ob::State* state) const override {
    const Pose2 p = pose_of(state);
    return (p.position() - goal_.position()).norm() + 0.5 * std::abs(wrap_angle(p.heading - goal_.heading));
  }
  void sampleGoal(ob::State* state) const override {
    si_->getStateSpace()->copyFromReals(state, std::vector<double>(si_->getStateDimension(), 0.0));
    set_pose(state, goal_);
  }
  unsigned int maxSampleCount() const override { return 1; }

  static ob::SE2StateSpace::StateType* se2(ob::State* s, bool compound) {
    return compound ? s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0)
                    : s->as<ob::SE2StateSpace::StateType>();
  }
  Pose2 pose_of(const ob::State* state) const {
    const auto* s = se2(const_cast<ob::State*>(state), compound());
    return {s->getX(), s->getY(), s->getYaw()};
  }
  void set_pose(ob::State* state, const Pose2& p) const {
    auto* s = se2(state, compound());
    s->setXY(p.x, p.y);
    s->setYaw(p.heading);
  }

 private:
  bool compound() const { return si_->getStateSpace()->getType() != ob::STATE_SPACE_SE2; }
  Pose2 goal_;
};

}  // namespace

namespace og = ompl::geometric;

VehicleRun run_vehicle_amrrt(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                             const VehiclePlanningOptions& v, unsigned iterations) {
  const ob::SpaceInformationPtr si = make_vehicle_space_information(scene, world, v);
  const ob::ProblemDefinitionPtr pdef =
      make_problem_definition(si, scene.start, scene.goal, scene.goal_tolerance);
  auto planner = make_vehicle_amrrt_star(si, world);
  planner->setProblemDefinition(pdef);
  planner->setup();
  VehicleRun out;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ob::IterationTerminationCondition(iterations));
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.nodes = static_cast<double>(planner->tree_size());
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return out;
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  out.solved = path != nullptr;
  if (path)
    for (const ob::State* s : path->getStates()) out.states.push_back(to_pose(*si->getStateSpace(), s));
  return out;
}

VehicleRun run_vehicle_control(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                               const VehiclePlanningOptions& v, const std::string& planner_name,
                               double seconds) {
  const bool dynamic = v.model == VehicleModelKind::Dynamic;
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, scene.bounds.min.x());
  bounds.setLow(1, scene.bounds.min.y());
  bounds.setHigh(0, scene.bounds.max.x());
  bounds.setHigh(1, scene.bounds.max.y());
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  se2->setBounds(bounds);
  ob::StateSpacePtr space = se2;
  if (dynamic) {
    // (v_y, omega) enter the state but barely the distance (weight 0.01).
    auto rates = std::make_shared<ob::RealVectorStateSpace>(2);
    rates->setBounds(-10.0, 10.0);
    auto compound = std::make_shared<ob::CompoundStateSpace>();
    compound->addSubspace(se2, 1.0);
    compound->addSubspace(rates, 0.01);
    space = compound;
  }
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 1);
  ob::RealVectorBounds steering(1);
  steering.setLow(-v.max_steering());
  steering.setHigh(v.max_steering());
  controls->setBounds(steering);
  auto si = std::make_shared<oc::SpaceInformation>(space, controls);
  const auto pose_of = [dynamic](const ob::State* state) {
    const auto* s = PoseGoal::se2(const_cast<ob::State*>(state), dynamic);
    return Pose2{s->getX(), s->getY(), s->getYaw()};
  };
  si->setStateValidityChecker([world, pose_of, &si](const ob::State* s) {
    return si->satisfiesBounds(s) && world->is_valid(pose_of(s));
  });
  const double speed = v.speed;
  oc::ODESolver::ODE ode;
  if (dynamic) {
    const DynamicBicycleParams p = v.dynamic;
    ode = [p, speed](const oc::ODESolver::StateType& q, const oc::Control* c,
                     oc::ODESolver::StateType& qdot) {
      const double steering = c->as<oc::RealVectorControlSpace::ControlType>()->values[0];
      const DynamicState d =
          dynamic_derivative(p, DynamicState{q[0], q[1], q[2], q[3], q[4]}, speed, steering);
      qdot = {d.x, d.y, d.yaw, d.vy, d.yaw_rate};
    };
  } else {
    const KinematicBicycleParams p = v.kinematic;
    ode = [p, speed](const oc::ODESolver::StateType& q, const oc::Control* c,
                     oc::ODESolver::StateType& qdot) {
      const double steering = c->as<oc::RealVectorControlSpace::ControlType>()->values[0];
      const Pose2 d = kinematic_derivative(p, Pose2{q[0], q[1], q[2]}, speed, steering);
      qdot = {d.x, d.y, d.heading};
    };
  }
  auto solver = std::make_shared<oc::ODEBasicSolver<>>(si, ode);
  si->setStatePropagator(oc::ODESolver::getStatePropagator(
      solver, [dynamic](const ob::State*, const oc::Control*, double, ob::State* result) {
        auto* s = PoseGoal::se2(result, dynamic);
        s->setYaw(wrap_angle(s->getYaw()));
      }));
  si->setPropagationStepSize(0.02);  // 2 cm at 1 m/s
  si->setMinMaxControlDuration(1, 25);
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space);
  space->copyFromReals(start.get(), std::vector<double>(space->getDimension(), 0.0));
  auto goal = std::make_shared<PoseGoal>(si, scene.goal);
  goal->set_pose(start.get(), scene.start);
  pdef->addStartState(start);
  pdef->setGoal(goal);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  ob::PlannerPtr planner;
  if (planner_name == "SST")
    planner = std::make_shared<oc::SST>(si);
  else
    planner = std::make_shared<oc::RRT>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  VehicleRun out;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(seconds));
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  out.nodes = data.numVertices();
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto* path = pdef->getSolutionPath()->as<oc::PathControl>();
  path->interpolate();  // one state per propagation step
  out.solved = true;
  for (const ob::State* s : path->getStates()) out.states.push_back(pose_of(s));
  return out;
}

}  // namespace amrrt::apps
