#include "amrrt/path_planning/potential_sampler.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "amrrt/path_planning/ompl_validity.hpp"
#include "attractor_index.hpp"
#include "uniform01_stream.hpp"

namespace amrrt {

namespace ob = ompl::base;

PotentialInformedSampler::PotentialInformedSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls,
                                                   std::shared_ptr<const VoronoiGraph> attraction,
                                                   const PotentialParams& params)
    : ob::InformedSampler(problem, max_calls),
      params_(params),
      uniform_(space_->allocDefaultStateSampler()),
      rng_(std::make_unique<detail::Uniform01Stream>(ompl::RNG().getLocalSeed())) {
  params_.validate();
  set_attraction(std::move(attraction));
  const auto* checker = dynamic_cast<const WorldValidityChecker*>(
      problem->getSpaceInformation()->getStateValidityChecker().get());
  if (checker != nullptr) world_ = &checker->world();
  // The space by reference: typeid of a call's result would evaluate the call (clang warns).
  if (const ob::StateSpace& space = *space_; typeid(space) == typeid(ob::SE2StateSpace))
    se2_ = space_->as<ob::SE2StateSpace>();
  scratch_ = space_->allocState();
  // When the problem is complete, build the wrapped sampler (and its random generators) now
  // rather than on the first sample, so that all generators exist once this constructor returns.
  ensure_wrapped();
}

PotentialInformedSampler::~PotentialInformedSampler() { space_->freeState(scratch_); }

void PotentialInformedSampler::set_attraction(std::shared_ptr<const VoronoiGraph> attraction) {
  if (!attraction) throw std::invalid_argument("PotentialInformedSampler: attraction graph must not be null");
  attraction_ = std::move(attraction);
  vor_centroid_ = Vec2::Zero();
  vor_spread_ = 0.0;
  const std::vector<Vec2>& points = attraction_->vertices;
  if (!points.empty()) {
    for (const Vec2& p : points) vor_centroid_ += p;
    vor_centroid_ /= static_cast<double>(points.size());
    for (const Vec2& p : points) vor_spread_ += (p - vor_centroid_).squaredNorm();
  }
  candidates_cost_ = -1.0;  // Local mode's candidates are of the old graph
  candidates_.reset();
  edge_cost_ = -1.0;
  segment_weight_.clear();
}

bool PotentialInformedSampler::valid_with_margin(const ob::State* state) const {
  if (!space_->satisfiesBounds(state)) return false;
  // The world's own margin test: the same query as the checker's, with the footprint inflated.
  if (world_ != nullptr) return world_->is_valid(to_pose(*space_, state), params_.clearance_margin);
  const ob::StateValidityChecker& checker = *probDefn_->getSpaceInformation()->getStateValidityChecker();
  if (checker.getSpecs().clearanceComputationType == ob::StateValidityCheckerSpecs::NONE)
    return checker.isValid(state);
  double clearance = 0.0;
  return checker.isValid(state, clearance) && clearance >= params_.clearance_margin;
}

void PotentialInformedSampler::set_position(ob::State* state, const Vec2& x) const {
  if (space_->getType() == ob::STATE_SPACE_SE2) {
    state->as<ob::SE2StateSpace::StateType>()->setXY(x.x(), x.y());
  } else {
    double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    values[0] = x.x();
    values[1] = x.y();
  }
}

bool PotentialInformedSampler::ensure_wrapped() {
  if (wrapped_) return true;
  if (probDefn_->getStartStateCount() == 0 || !probDefn_->getGoal()) return false;
  const auto* goal = dynamic_cast<const ob::GoalSampleableRegion*>(probDefn_->getGoal().get());
  if (goal == nullptr || !goal->canSample())
    throw std::invalid_argument(
        "PotentialInformedSampler: the goal must be a GoalSampleableRegion with states");
  start_ = to_pose(*space_, probDefn_->getStartState(0)).position();
  ob::State* goal_state = space_->allocState();
  goal->sampleGoal(goal_state);
  goal_ = to_pose(*space_, goal_state).position();
  space_->freeState(goal_state);
  wrapped_ = std::make_shared<ob::PathLengthDirectInfSampler>(probDefn_, numIters_);
  // One start and one goal state: the informed set is the one ellipse with foci start_ and goal_.
  const ob::RealVectorBounds* bounds = nullptr;
  if (space_->getType() == ob::STATE_SPACE_REAL_VECTOR && space_->getDimension() == 2)
    bounds = &space_->as<ob::RealVectorStateSpace>()->getBounds();
  else if (space_->getType() == ob::STATE_SPACE_SE2)
    bounds = &space_->as<ob::SE2StateSpace>()->getBounds();
  planar_ellipse_ = params_.planar_ellipse_sampling && bounds != nullptr &&
                    probDefn_->getStartStateCount() == 1 && goal->maxSampleCount() == 1;
  if (bounds != nullptr)
    bounds_ = {Vec2(bounds->low[0], bounds->low[1]), Vec2(bounds->high[0], bounds->high[1])};
  candidates_cost_ = -1.0;  // Local mode's keys (ellipse costs) and grid are for the old foci and bounds
  candidates_.reset();
  return true;
}

bool PotentialInformedSampler::sampleUniform(ob::State* state, const ob::Cost& max_cost) {
  return sampleUniform(state, ob::Cost(0.0), max_cost);
}

double PotentialInformedSampler::planar_length(double cost) const {
  // SE(2)'s distance is w_p |dx| + w_yaw |dyaw| (w_p = 0: no bound on the length). Without a
  // weight, or with 1, the cost itself: the same bits.
  if (se2_ == nullptr || !(cost > 0.0)) return cost;
  return cost / se2_->getSubspaceWeight(0);
}

bool PotentialInformedSampler::sampleUniform(ob::State* state, const ob::Cost& min_cost,
                                             const ob::Cost& max_cost) {
  const bool have_problem = ensure_wrapped();
  const double min_length = planar_length(min_cost.value()), max_length = planar_length(max_cost.value());
  if (!std::isfinite(max_length) || !have_problem) {
    uniform_->sampleUniform(state);
  } else if (!(planar_ellipse_
                   ? sample_ellipse(state, min_length, max_length)
                   : wrapped_->sampleUniform(state, ob::Cost(min_length), ob::Cost(max_length)))) {
    return false;
  }
  if (have_problem && rng_->uniform01() < params_.attraction_probability) {
    const bool edges =
        params_.mode == PotentialParams::VoronoiMode::Edges ||
        (params_.mode == PotentialParams::VoronoiMode::EdgesThenLocal && !std::isfinite(max_length));
    if (edges)
      sample_on_edges(state, min_length, max_length);
    else
      descend_within(state, min_length, max_length);
  }
  return true;
}

bool PotentialInformedSampler::sample_ellipse(ob::State* state, double min_cost, double max_cost) {
  if (max_cost != ellipse_cost_) {
    ellipse_cost_ = max_cost;
    const Vec2 focal = goal_ - start_;
    const double d = focal.norm();
    const Vec2 axis = d > 0.0 ? Vec2(focal / d) : Vec2(1.0, 0.0);
    const double a = 0.5 * max_cost, b = 0.5 * std::sqrt(std::max(0.0, max_cost * max_cost - d * d));
    major_ = a * axis;
    minor_ = b * Vec2(-axis.y(), axis.x());
    // As PathLengthDirectInfSampler: rejection from whichever of the two is smaller.
    ellipse_in_bounds_ = M_PI * a * b < bounds_.width() * bounds_.height();
  }
  const Vec2 centre = 0.5 * (start_ + goal_);
  for (unsigned int attempt = 0; attempt < numIters_; ++attempt) {
    Vec2 x;
    if (ellipse_in_bounds_) {
      double u, v;
      do {  // uniform in the unit disc
        u = 2.0 * rng_->uniform01() - 1.0;
        v = 2.0 * rng_->uniform01() - 1.0;
      } while (u * u + v * v >= 1.0);
      x = centre + u * major_ + v * minor_;
      if (x.x() < bounds_.min.x() || x.x() > bounds_.max.x() || x.y() < bounds_.min.y() ||
          x.y() > bounds_.max.y())
        continue;
    } else {
      x = Vec2(rng_->uniform(bounds_.min.x(), bounds_.max.x()),
               rng_->uniform(bounds_.min.y(), bounds_.max.y()));
    }
    const double cost = ellipse_cost(x);
    if (!(cost < max_cost) || cost < min_cost) continue;
    if (space_->getType() == ob::STATE_SPACE_SE2) uniform_->sampleUniform(state);  // the heading, uniformly
    set_position(state, x);
    return true;
  }
  return false;
}

double PotentialInformedSampler::edge_clearance(const Vec2& x) const {
  if (world_ != nullptr) return world_->point_clearance(x);
  const ob::StateValidityChecker& checker = *probDefn_->getSpaceInformation()->getStateValidityChecker();
  if (checker.getSpecs().clearanceComputationType == ob::StateValidityCheckerSpecs::NONE) return 1.0;
  Pose2 pose{x.x(), x.y(), 0.0};
  from_pose(*space_, pose, scratch_);
  return checker.clearance(scratch_);
}

bool PotentialInformedSampler::sample_on_edges(ob::State* state, double min_cost, double max_cost) {
  const auto& segments = attraction_->segments;
  if (segments.empty()) return false;
  if (segment_weight_.size() != segments.size()) {
    segment_weight_.resize(segments.size());
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const auto& [a, b] = segments[i];
      // A floor of 1 mm keeps a segment touching an obstacle from taking all the weight.
      const double clearance = std::max(edge_clearance(0.5 * (a + b)), 1e-3);
      segment_weight_[i] = (b - a).norm() * std::pow(clearance, -params_.clearance_exponent);
    }
  }
  if (max_cost != edge_cost_) {
    edge_cost_ = max_cost;
    edge_segments_.clear();
    edge_cdf_.clear();
    double total = 0.0;
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const auto& [a, b] = segments[i];
      if (std::isfinite(max_cost) && !(ellipse_cost(a) < max_cost) && !(ellipse_cost(b) < max_cost)) continue;
      total += segment_weight_[i];
      edge_segments_.push_back(segments[i]);
      edge_cdf_.push_back(total);
    }
  }
  if (edge_cdf_.empty() || !(edge_cdf_.back() > 0.0)) return false;
  const double pick = rng_->uniform01() * edge_cdf_.back();
  const std::size_t i = std::min<std::size_t>(
      std::upper_bound(edge_cdf_.begin(), edge_cdf_.end(), pick) - edge_cdf_.begin(), edge_cdf_.size() - 1);
  const auto& [a, b] = edge_segments_[i];
  const Vec2 y = a + rng_->uniform01() * (b - a);
  if (std::isfinite(max_cost)) {
    const double e = ellipse_cost(y);
    if (!(e < max_cost) || e < min_cost) return false;
  }
  Pose2 pose = to_pose(*space_, state);
  pose.x = y.x();
  pose.y = y.y();
  from_pose(*space_, pose, scratch_);
  if (!valid_with_margin(scratch_)) return false;
  space_->copyState(state, scratch_);
  return true;
}

bool PotentialInformedSampler::hasInformedMeasure() const {
  return wrapped_ ? wrapped_->hasInformedMeasure() : true;
}

double PotentialInformedSampler::getInformedMeasure(const ob::Cost& current_cost) const {
  return wrapped_ ? wrapped_->getInformedMeasure(ob::Cost(planar_length(current_cost.value())))
                  : space_->getMeasure();
}

ob::Cost PotentialInformedSampler::heuristicSolnCost(const ob::State* state) const {
  if (!wrapped_) return ob::InformedSampler::heuristicSolnCost(state);
  const double length = wrapped_->heuristicSolnCost(state).value();
  return ob::Cost(se2_ != nullptr ? se2_->getSubspaceWeight(0) * length : length);
}

double PotentialInformedSampler::ellipse_cost(const Vec2& x) const {
  return (x - start_).norm() + (x - goal_).norm();
}

void PotentialInformedSampler::refresh_local_candidates(double max_cost) const {
  if (max_cost == candidates_cost_ && candidates_) return;
  if (!candidates_) {  // the whole graph, once per graph
    candidates_ = std::make_unique<AttractorIndex>();
    candidates_->assign(attraction_->vertices, attraction_->segments, bounds_,
                        [this](const Vec2& p) { return ellipse_cost(p); });
  }
  candidates_cost_ = max_cost;
  // A vertex inside the informed set, a segment with an end inside it.
  candidates_->select_below(max_cost);
}

bool PotentialInformedSampler::nearest_attractor(const Vec2& x, double max_cost, Vec2* attractor) const {
  refresh_local_candidates(max_cost);
  return candidates_->nearest(x, attractor);
}

double PotentialInformedSampler::evaluate(const Vec2& x, double max_cost, Vec2* gradient) const {
  const Vec2 to_goal = x - goal_;
  double u = 0.5 * params_.k_goal * to_goal.squaredNorm();
  Vec2 g = params_.k_goal * to_goal;
  if (params_.mode == PotentialParams::VoronoiMode::Literal) {
    // 0.5 k sum |x - v|^2 = 0.5 k (N |x - centroid|^2 + sum |v - centroid|^2)
    const double n = static_cast<double>(attraction_->vertices.size());
    const Vec2 to_centroid = x - vor_centroid_;
    u += 0.5 * params_.k_vor * (n * to_centroid.squaredNorm() + vor_spread_);
    g += params_.k_vor * n * to_centroid;
  } else if (Vec2 p; nearest_attractor(x, max_cost, &p)) {
    u += 0.5 * params_.k_vor * (x - p).squaredNorm();
    g += params_.k_vor * (x - p);
  }
  if (gradient != nullptr) *gradient = g;
  return u;
}

double PotentialInformedSampler::potential(const Vec2& x, double max_cost) const {
  return evaluate(x, planar_length(max_cost), nullptr);
}

Vec2 PotentialInformedSampler::potential_gradient(const Vec2& x, double max_cost) const {
  Vec2 g;
  evaluate(x, planar_length(max_cost), &g);
  return g;
}

int PotentialInformedSampler::descend(ob::State* state, double min_cost, double max_cost) {
  return descend_within(state, planar_length(min_cost), planar_length(max_cost));
}

int PotentialInformedSampler::descend_within(ob::State* state, double min_length, double max_length) {
  if (!ensure_wrapped()) return 0;
  const Pose2 pose = to_pose(*space_, state);
  Vec2 x = pose.position();
  Vec2 g;
  double u = evaluate(x, max_length, &g);
  const bool informed = std::isfinite(max_length);
  // The steps' state: the heading as from_pose stores it (wrapped; R^2 has none), the position set per
  // step.
  const bool se2 = space_->getType() == ob::STATE_SPACE_SE2;
  const double heading = se2 ? wrap_angle(pose.heading) : 0.0;
  if (se2) scratch_->as<ob::SE2StateSpace::StateType>()->setYaw(heading);
  int kept = 0;
  while (kept < params_.max_steps) {
    const double norm = g.norm();
    if (!(norm > 1e-12)) break;
    const Vec2 y = x - (params_.step_length / norm) * g;
    if (informed) {
      const double e = ellipse_cost(y);
      if (!(e < max_length) || e < min_length) break;
    }
    Vec2 g_next;
    const double u_next = evaluate(y, max_length, &g_next);
    if (!(u_next < u)) break;  // a fixed-length step overshot the minimum
    set_position(scratch_, y);
    if (world_ == nullptr ? !valid_with_margin(scratch_)
                          : !space_->satisfiesBounds(scratch_) ||
                                !world_->is_valid(Pose2{y.x(), y.y(), heading}, params_.clearance_margin))
      break;
    x = y;
    u = u_next;
    g = g_next;
    ++kept;
  }
  if (kept > 0) {  // as from_pose(x, pose.heading)
    set_position(state, x);
    if (se2) state->as<ob::SE2StateSpace::StateType>()->setYaw(heading);
  }
  return kept;
}

PotentialInformedObjective::PotentialInformedObjective(const ob::SpaceInformationPtr& si,
                                                       std::shared_ptr<const CollisionWorld> world,
                                                       const PotentialParams& params)
    : PotentialInformedObjective(
          si,
          world ? std::make_shared<const VoronoiGraph>(
                      voronoi_graph(*world, world->robot().bounding_radius() + params.clearance_margin))
                : throw std::invalid_argument("PotentialInformedObjective: world must not be null"),
          params) {}

PotentialInformedObjective::PotentialInformedObjective(const ob::SpaceInformationPtr& si,
                                                       std::shared_ptr<const VoronoiGraph> attraction,
                                                       const PotentialParams& params)
    : ob::PathLengthOptimizationObjective(si), attraction_(std::move(attraction)), params_(params) {
  if (!attraction_)
    throw std::invalid_argument("PotentialInformedObjective: attraction graph must not be null");
  params_.validate();
  description_ = "Path length with AM-RRT* potential-informed sampling";
}

void PotentialInformedObjective::set_params(const PotentialParams& params) {
  params.validate();
  params_ = params;
}

ob::InformedSamplerPtr PotentialInformedObjective::allocInformedStateSampler(
    const ob::ProblemDefinitionPtr& problem, unsigned int max_calls) const {
  return std::make_shared<PotentialInformedSampler>(problem, max_calls, attraction_, params_);
}

}  // namespace amrrt
