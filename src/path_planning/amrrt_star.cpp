#include "amrrt/path_planning/amrrt_star.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/SelfConfig.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt_motion_grid.hpp"
#include "amrrt_star_motion.hpp"

namespace amrrt {

namespace ob = ompl::base;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The position bounds of an R^2 or SE(2) space (metres).
Bounds2 position_bounds(const ob::StateSpace& space) {
  const ob::RealVectorBounds* bounds = nullptr;
  if (const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(&space); rv && rv->getDimension() == 2)
    bounds = &rv->getBounds();
  else if (const auto* se2 = dynamic_cast<const ob::SE2StateSpace*>(&space))
    bounds = &se2->getBounds();
  if (bounds == nullptr)
    throw std::invalid_argument("AMRRTstar: the state space must be R^2 or SE(2), got '" + space.getName() +
                                "'");
  const Bounds2 b{Vec2(bounds->low[0], bounds->low[1]), Vec2(bounds->high[0], bounds->high[1])};
  if (!(b.max.x() > b.min.x()) || !(b.max.y() > b.min.y()) || !std::isfinite(b.width()) ||
      !std::isfinite(b.height()))
    throw std::invalid_argument("AMRRTstar: the state space needs finite position bounds with low < high");
  return b;
}

// OptimizationObjective keeps its cost-to-go function protected: a pointer to the member formed in a
// derived class reads it from any objective.
struct CostToGoFunction : ob::OptimizationObjective {
  static const ob::CostToGoHeuristic& of(const ob::OptimizationObjective& objective) {
    return objective.*(&CostToGoFunction::costToGoFn_);
  }
};

/// True when the cost-to-go of a state is max(d - threshold, 0) for the distance d that
/// goal.isSatisfied(state, &d) reports: the objective's heuristic is OMPL's goalRegionCostToGo (the
/// default of PathLengthOptimizationObjective) and the goal is an OMPL class whose isSatisfied is
/// GoalRegion's (d = distanceGoal(state)).
bool cost_to_go_from_goal_distance(const ob::OptimizationObjective& objective, const ob::Goal& goal) {
  using Heuristic = ob::Cost (*)(const ob::State*, const ob::Goal*);
  const Heuristic* heuristic = CostToGoFunction::of(objective).target<Heuristic>();
  return heuristic != nullptr && *heuristic == &ob::goalRegionCostToGo &&
         (typeid(goal) == typeid(ob::GoalState) || typeid(goal) == typeid(ob::GoalStates));
}
}  // namespace

AttractionSource voronoi_attraction(std::shared_ptr<const CollisionWorld> world, StopCondition setup) {
  if (!world) throw std::invalid_argument("voronoi_attraction: world must not be null");
  return [world = std::move(world), setup = std::move(setup)](
             double margin, const std::function<bool()>& stop) -> std::optional<VoronoiGraph> {
    return attraction_graph(*world, world->robot().bounding_radius() + margin, stop, setup);
  };
}

AttractionSource fixed_attraction(VoronoiGraph graph) {
  return [graph = std::move(graph)](double, const std::function<bool()>&) -> std::optional<VoronoiGraph> {
    return graph;
  };
}

AMRRTstar::AMRRTstar(const ob::SpaceInformationPtr& si, std::shared_ptr<const CollisionWorld> world)
    : AMRRTstar(si, world ? voronoi_attraction(std::move(world))
                          : throw std::invalid_argument("AMRRTstar: world must not be null")) {}

AMRRTstar::AMRRTstar(const ob::SpaceInformationPtr& si, AttractionSource source)
    : ob::Planner(si, "AMRRTstar"),
      source_(std::move(source)),
      attraction_(std::make_shared<VoronoiGraph>()),
      best_cost_(kInf) {
  specs_.approximateSolutions = true;
  specs_.optimizingPaths = true;
  specs_.canReportIntermediateSolutions = true;

  declareParam<double>("range", this, &AMRRTstar::setRange, &AMRRTstar::getRange, "0.:1.:10000.");
  declareParam<double>("goal_bias", this, &AMRRTstar::setGoalBias, &AMRRTstar::getGoalBias, "0.:.05:1.");
  declareParam<double>("rewire_factor", this, &AMRRTstar::setRewireFactor, &AMRRTstar::getRewireFactor,
                       "1.0:0.01:2.0");
  declareParam<bool>("use_k_nearest", this, &AMRRTstar::setKNearest, &AMRRTstar::getKNearest, "0,1");
  declareParam<bool>("informed_radius", this, &AMRRTstar::setInformedRadius, &AMRRTstar::getInformedRadius,
                     "0,1");
  declareParam<double>("informed_rewire_factor", this, &AMRRTstar::setInformedRewireFactor,
                       &AMRRTstar::getInformedRewireFactor, "1.0:0.01:4.0");
  declareParam<bool>("safety_certificates", this, &AMRRTstar::setSafetyCertificates,
                     &AMRRTstar::getSafetyCertificates, "0,1");
  declareParam<double>("prune_threshold", this, &AMRRTstar::setPruneThreshold, &AMRRTstar::getPruneThreshold,
                       "0.:.01:1.");
  // Potential parameters: each setter copies, edits one field and revalidates.
  auto potential_param = [this](const char* name, auto field, const char* range) {
    using T = std::decay_t<decltype(potential_.*field)>;
    params_.declareParam<T>(
        name,
        [this, field](T value) {
          PotentialParams p = potential_;
          p.*field = value;
          setPotentialParams(p);
        },
        [this, field]() { return potential_.*field; });
    params_[name].setRangeSuggestion(range);
  };
  potential_param("attraction_probability", &PotentialParams::attraction_probability, "0.:.05:.95");
  potential_param("k_goal", &PotentialParams::k_goal, "0.:.1:100.");
  potential_param("k_vor", &PotentialParams::k_vor, "0.:.1:100.");
  potential_param("step_length", &PotentialParams::step_length, ".001:.01:1.");
  potential_param("max_steps", &PotentialParams::max_steps, "0:1:50");
  potential_param("clearance_margin", &PotentialParams::clearance_margin, "0.:.01:1.");
  params_.declareParam<int>(
      "voronoi_mode",
      [this](int mode) {
        if (mode < 0 || mode > 3)
          throw std::invalid_argument(
              "AMRRTstar voronoi_mode must be 0 (Literal), 1 (Local), 2 (Edges) or 3 (EdgesThenLocal)");
        PotentialParams p = potential_;
        p.mode = static_cast<PotentialParams::VoronoiMode>(mode);
        setPotentialParams(p);
      },
      [this]() { return static_cast<int>(potential_.mode); });
  params_["voronoi_mode"].setRangeSuggestion("0,1,2,3");
  potential_param("clearance_exponent", &PotentialParams::clearance_exponent, "0.:.5:4.");
  potential_param("planar_ellipse_sampling", &PotentialParams::planar_ellipse_sampling, "0,1");

  addPlannerProgressProperty("best cost REAL", [this] {
    char text[32];  // full precision, so the reported cost equals best_cost()
    std::snprintf(text, sizeof text, "%.17g", best_cost_.load());
    return std::string(text);
  });
  addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(iterations_.load()); });
  addPlannerProgressProperty("attraction input INTEGER",
                             [this] { return std::to_string(attraction_input_.load()); });
  addPlannerProgressProperty("setup time REAL", [this] {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", setup_time_.load());
    return std::string(text);
  });
}

AMRRTstar::~AMRRTstar() {
  free_tree();
  free_warm_start();
}

namespace {
// The setters' range checks (NaN fails both): the value, or std::invalid_argument
// "AMRRTstar NAME must be RULE".
double checked_setting(bool ok, double value, const char* name, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string("AMRRTstar ") + name + " must be " + rule);
  return value;
}
double positive_setting(double value, const char* name) {
  return checked_setting(value > 0.0 && std::isfinite(value), value, name, "finite and > 0");
}
double fraction_setting(double value, const char* name) {
  return checked_setting(value >= 0.0 && value <= 1.0, value, name, "in [0, 1]");
}
}  // namespace

void AMRRTstar::setRange(double range) { range_ = positive_setting(range, "range"); }
void AMRRTstar::setGoalBias(double goal_bias) { goal_bias_ = fraction_setting(goal_bias, "goal_bias"); }
void AMRRTstar::setRewireFactor(double factor) { rewire_factor_ = positive_setting(factor, "rewire_factor"); }
void AMRRTstar::setInformedRewireFactor(double factor) {
  informed_rewire_factor_ = positive_setting(factor, "informed_rewire_factor");
}
void AMRRTstar::setPruneThreshold(double fraction) {
  prune_threshold_ = fraction_setting(fraction, "prune_threshold");
}
void AMRRTstar::setPotentialParams(const PotentialParams& params) {
  params.validate();
  potential_ = params;
  sampler_.reset();  // rebuilt with the new parameters on the next solve()
}

std::size_t AMRRTstar::tree_size() const { return nn_ ? nn_->size() : 0; }

void AMRRTstar::setup() {
  ob::Planner::setup();
  if (range_ <= 0.0) range_ = 0.2 * si_->getMaximumExtent();
  if (pdef_) {
    if (!pdef_->hasOptimizationObjective()) {
      pdef_->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si_));
    } else if (!std::dynamic_pointer_cast<ob::PathLengthOptimizationObjective>(
                   pdef_->getOptimizationObjective())) {
      setup_ = false;
      throw std::invalid_argument("AMRRTstar: the optimization objective must be path length, got '" +
                                  pdef_->getOptimizationObjective()->getDescription() + "'");
    }
  }
  const Bounds2 bounds = position_bounds(*si_->getStateSpace());  // throws for other spaces
  if (!nn_) {
    const bool planar = si_->getStateSpace()->getType() == ob::STATE_SPACE_REAL_VECTOR;
    nn_ = std::make_shared<MotionGrid>(bounds, planar);
  }
  nn_->setDistanceFunction(
      [this](const Motion* a, const Motion* b) { return si_->distance(a->state, b->state); });
  grid_ = dynamic_cast<MotionGrid*>(nn_.get());
  // Exactly OMPL's SE(2) (not a subclass, which may have its own distance): the grid computes it inline.
  const ob::StateSpace& space = *si_->getStateSpace();
  if (grid_ != nullptr && typeid(space) == typeid(ob::SE2StateSpace)) {
    const auto& se2 = static_cast<const ob::SE2StateSpace&>(space);
    if (!(se2.getSubspaceWeight(0) > 0.0)) {
      setup_ = false;
      throw std::invalid_argument(
          "AMRRTstar: the SE2 space's position weight (setSubspaceWeight(0, w)) must be > 0, got " +
          std::to_string(se2.getSubspaceWeight(0)));
    }
    grid_->use_se2_distance(&se2);
  }
  if (!pool_) pool_ = std::make_unique<MotionPool>(si_);
  // Certificates need straight planar motions and a clearance that is the exact distance to
  // the nearest invalid state (OMPL's contract for an EXACT clearance).
  use_certificates_ = safety_certificates_ &&
                      si_->getStateSpace()->getType() == ob::STATE_SPACE_REAL_VECTOR &&
                      si_->getStateDimension() == 2 && si_->getStateValidityChecker() &&
                      si_->getStateValidityChecker()->getSpecs().clearanceComputationType ==
                          ob::StateValidityCheckerSpecs::EXACT;
  const ob::MotionValidator* validator = si_->getMotionValidator().get();
  planar_validator_ = si_->getStateSpace()->getType() == ob::STATE_SPACE_REAL_VECTOR &&
                              validator != nullptr && typeid(*validator) == typeid(WorldMotionValidator)
                          ? static_cast<const WorldMotionValidator*>(validator)
                          : nullptr;
  const double d = static_cast<double>(si_->getStateDimension());
  k_rrt_ = rewire_factor_ * std::pow(2.0, d + 1.0) * boost::math::constants::e<double>() * (1.0 + 1.0 / d);
  // Built here, not on the first solve(), so that every random generator of a run exists when
  // setup() returns (MotionPlanner seeds them through OMPL's seed sequence under a lock).
  if (!sampler_ && pdef_ && pdef_->getStartStateCount() > 0 && pdef_->getGoal())
    sampler_ = std::make_shared<PotentialInformedSampler>(pdef_, 100, attraction_, potential_);
  update_radius_constant();
}

void AMRRTstar::update_radius_constant() {
  const double d = static_cast<double>(si_->getStateDimension());
  const double unit_ball = std::pow(M_PI, d / 2.0) / std::tgamma(d / 2.0 + 1.0);
  const auto gamma = [&](double factor, double measure) {
    return factor * 2.0 * std::pow((1.0 + 1.0 / d) * measure / unit_ball, 1.0 / d);
  };
  r_rrt_ = gamma(rewire_factor_, si_->getSpaceMeasure());
  const double best = best_cost_.load();
  if (informed_radius_ && sampler_ && std::isfinite(best))
    r_rrt_ = std::min(r_rrt_, gamma(informed_rewire_factor_, sampler_->getInformedMeasure(ob::Cost(best))));
}

bool AMRRTstar::build_attraction(const ob::PlannerTerminationCondition& ptc) {
  if (potential_.clearance_margin == attraction_margin_) return true;
  const auto start = std::chrono::steady_clock::now();
  std::optional<VoronoiGraph> graph = source_ ? source_(potential_.clearance_margin, [&ptc] { return ptc(); })
                                              : std::optional<VoronoiGraph>(VoronoiGraph{});
  setup_time_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!graph) return false;
  attraction_input_ = static_cast<int>(graph->input);
  attraction_ = std::make_shared<const VoronoiGraph>(std::move(*graph));
  attraction_margin_ = potential_.clearance_margin;
  if (sampler_) sampler_->set_attraction(attraction_);
  return true;
}

void AMRRTstar::free_tree() {
  if (nn_) nn_->clear();
  if (pool_) pool_->release_all();
  start_motions_.clear();
  goal_motions_.clear();
  best_goal_motion_ = nullptr;
  approximate_motion_ = nullptr;
  approximate_distance_ = kInf;
}

void AMRRTstar::clear() {
  ob::Planner::clear();  // resets setup_ and the input states
  free_tree();
  free_warm_start();
  sampler_.reset();
  iterations_ = 0;
  best_cost_ = kInf;
  pruned_at_cost_ = 0.0;
}

AMRRTstar::Motion* AMRRTstar::new_motion() { return pool_->acquire(); }

void AMRRTstar::delete_motion(Motion* motion) { pool_->release(motion); }

bool AMRRTstar::add_start_motions(const ob::Goal* goal) {
  const ob::OptimizationObjective& objective = *pdef_->getOptimizationObjective();
  while (const ob::State* start = pis_.nextStart()) {
    Motion* m = new_motion();
    si_->copyState(m->state, start);
    m->position = to_pose(*si_->getStateSpace(), m->state).position();
    m->cost_to_go = objective.costToGo(m->state, goal).value();
    if (use_certificates_) m->clearance = std::max(0.0, si_->getStateValidityChecker()->clearance(m->state));
    nn_->add(m);
    start_motions_.push_back(m);
    double distance = kInf;
    if (goal->isSatisfied(m->state, &distance)) goal_motions_.push_back(m);
    if (approximate_motion_ == nullptr || distance < approximate_distance_)
      approximate_motion_ = m, approximate_distance_ = distance;
  }
  return nn_->size() != 0;
}

ob::PathPtr AMRRTstar::path_to(const Motion* motion) const {
  std::vector<const Motion*> chain;
  for (const Motion* m = motion; m != nullptr; m = m->parent) chain.push_back(m);
  auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) path->append((*it)->state);
  return path;
}

ob::PlannerStatus AMRRTstar::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  ob::Goal* goal = pdef_->getGoal().get();
  auto* goal_region = dynamic_cast<ob::GoalSampleableRegion*>(goal);
  if (goal_region == nullptr) {
    OMPL_ERROR("%s: the goal must be a GoalSampleableRegion (for example a GoalState)", getName().c_str());
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  cost_to_go_from_goal_distance_ = cost_to_go_from_goal_distance(*pdef_->getOptimizationObjective(), *goal);
  if (!add_start_motions(goal)) {
    OMPL_ERROR("%s: no valid start state (every start is in collision or out of bounds)", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  // Before the attraction setup, so that a still valid previous path is a solution even when the
  // condition stops the setup.
  link_warm_start(goal);
  if (!sampler_) sampler_ = std::make_shared<PotentialInformedSampler>(pdef_, 100, attraction_, potential_);
  if (!build_attraction(ptc)) return finish();
  if (update_best_solution() && pruned_at_cost_ == 0.0) pruned_at_cost_ = best_cost_.load();
  update_radius_constant();  // a warm start's solution, or the sampler built after setup()

  const ob::OptimizationObjectivePtr objective = pdef_->getOptimizationObjective();
  Motion sample_motion;
  sample_motion.state = si_->allocState();
  ob::State* steered = si_->allocState();
  // The threshold first, so that ptc is evaluated once per iteration.
  while (!objective->isSatisfied(ob::Cost(best_cost_.load())) && !ptc()) {
    ++iterations_;
    if (!sample(sample_motion, *goal_region)) continue;
    Motion* motion = extend(sample_motion, steered);
    if (motion == nullptr) continue;
    const Neighbour* parent = choose_parent(motion);
    if (parent == nullptr) {
      delete_motion(motion);
      continue;
    }
    const bool in_goal = insert(motion, *parent, goal);
    const bool rewired = rewire(motion);
    if ((in_goal || rewired) && update_best_solution()) solution_improved();
  }
  si_->freeState(sample_motion.state);
  si_->freeState(steered);
  return finish();
}

ob::PlannerStatus AMRRTstar::finish() {
  if (best_goal_motion_ != nullptr) {
    pdef_->addSolutionPath(path_to(best_goal_motion_), false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }
  if (approximate_motion_ != nullptr && approximate_motion_->parent != nullptr) {
    pdef_->addSolutionPath(path_to(approximate_motion_), true, approximate_distance_, getName());
    return ob::PlannerStatus::APPROXIMATE_SOLUTION;
  }
  return ob::PlannerStatus::TIMEOUT;
}

std::vector<std::pair<const ob::State*, const ob::State*>> AMRRTstar::tree_edges() const {
  std::vector<std::pair<const ob::State*, const ob::State*>> edges;
  if (!nn_) return edges;
  std::vector<Motion*> motions;
  nn_->list(motions);
  edges.reserve(motions.size());
  for (const Motion* m : motions)
    if (m->parent != nullptr) edges.emplace_back(m->parent->state, m->state);
  return edges;
}

std::vector<std::pair<Vec2, Vec2>> AMRRTstar::tree_segments() const {
  std::vector<std::pair<Vec2, Vec2>> segments;
  if (!nn_) return segments;
  std::vector<Motion*> motions;
  nn_->list(motions);
  segments.reserve(motions.size());
  for (const Motion* m : motions)
    if (m->parent != nullptr) segments.emplace_back(m->parent->position, m->position);
  return segments;
}

void AMRRTstar::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!nn_) return;
  // Parents before children from the starts (every node descends from one), each edge added by
  // the vertices' indices: adding it by vertices looked both up in PlannerData's state map again
  // (a 6,000-node tree: 17 M instructions, then a third of that).
  std::vector<std::pair<const Motion*, unsigned int>> stack;  // (node, its parent's vertex index)
  const auto push_children = [&stack](const Motion* m, unsigned int index) {
    for (const Motion* c = m->first_child; c != nullptr; c = c->next_sibling) stack.emplace_back(c, index);
  };
  for (const Motion* start : start_motions_)
    push_children(start, data.addStartVertex(ob::PlannerDataVertex(start->state)));
  while (!stack.empty()) {
    const auto [m, parent_index] = stack.back();
    stack.pop_back();
    const unsigned int index = data.addVertex(ob::PlannerDataVertex(m->state));
    data.addEdge(parent_index, index);
    push_children(m, index);
  }
  for (const Motion* m : goal_motions_) data.addGoalVertex(ob::PlannerDataVertex(m->state));
}

}  // namespace amrrt
