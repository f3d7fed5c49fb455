#include "amrrt/path_planning/potential_sampler.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {

namespace ob = ompl::base;

void PotentialParams::validate() const {
  auto require = [](bool ok, const char* field, double value, const char* rule) {
    if (!ok)
      throw std::invalid_argument(std::string("PotentialParams.") + field + " = " + std::to_string(value) +
                                  ": must be " + rule);
  };
  require(std::isfinite(k_goal) && k_goal >= 0.0, "k_goal", k_goal, "finite and >= 0");
  require(std::isfinite(k_vor) && k_vor >= 0.0, "k_vor", k_vor, "finite and >= 0");
  require(std::isfinite(step_length) && step_length > 0.0, "step_length", step_length, "finite and > 0");
  require(max_steps >= 0, "max_steps", max_steps, ">= 0");
  require(attraction_probability >= 0.0 && attraction_probability < 1.0, "attraction_probability",
          attraction_probability, "in [0, 1) so that uniform samples keep asymptotic optimality");
  require(std::isfinite(clearance_margin) && clearance_margin >= 0.0, "clearance_margin", clearance_margin,
          "finite and >= 0");
}

PotentialInformedSampler::PotentialInformedSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls,
                                                   std::shared_ptr<const CollisionWorld> world,
                                                   std::shared_ptr<const VoronoiGraph> attraction,
                                                   const PotentialParams& params)
    : ob::InformedSampler(problem, max_calls),
      world_(std::move(world)),
      attraction_(std::move(attraction)),
      params_(params),
      uniform_(space_->allocDefaultStateSampler()) {
  if (!world_) throw std::invalid_argument("PotentialInformedSampler: world must not be null");
  if (!attraction_)
    throw std::invalid_argument("PotentialInformedSampler: attraction graph must not be null");
  params_.validate();
  const std::vector<Vec2>& points = attraction_->vertices;
  if (!points.empty()) {
    for (const Vec2& p : points) vor_centroid_ += p;
    vor_centroid_ /= static_cast<double>(points.size());
    for (const Vec2& p : points) vor_spread_ += (p - vor_centroid_).squaredNorm();
  }
  // When the problem is complete, build the wrapped sampler (and its random generators) now
  // rather than on the first sample, so that all generators exist once this constructor returns.
  ensure_wrapped();
}

PotentialInformedSampler::~PotentialInformedSampler() = default;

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
  return true;
}

bool PotentialInformedSampler::sampleUniform(ob::State* state, const ob::Cost& max_cost) {
  return sampleUniform(state, ob::Cost(0.0), max_cost);
}

bool PotentialInformedSampler::sampleUniform(ob::State* state, const ob::Cost& min_cost,
                                             const ob::Cost& max_cost) {
  const bool have_problem = ensure_wrapped();
  if (!std::isfinite(max_cost.value()) || !have_problem) {
    uniform_->sampleUniform(state);
  } else if (!wrapped_->sampleUniform(state, min_cost, max_cost)) {
    return false;
  }
  if (have_problem && rng_.uniform01() < params_.attraction_probability)
    descend(state, min_cost.value(), max_cost.value());
  return true;
}

bool PotentialInformedSampler::hasInformedMeasure() const {
  return wrapped_ ? wrapped_->hasInformedMeasure() : true;
}

double PotentialInformedSampler::getInformedMeasure(const ob::Cost& current_cost) const {
  return wrapped_ ? wrapped_->getInformedMeasure(current_cost) : space_->getMeasure();
}

ob::Cost PotentialInformedSampler::heuristicSolnCost(const ob::State* state) const {
  return wrapped_ ? wrapped_->heuristicSolnCost(state) : ob::InformedSampler::heuristicSolnCost(state);
}

double PotentialInformedSampler::ellipse_cost(const Vec2& x) const {
  return (x - start_).norm() + (x - goal_).norm();
}

void PotentialInformedSampler::refresh_local_candidates(double max_cost) const {
  if (max_cost == candidates_cost_) return;
  candidates_cost_ = max_cost;
  candidate_points_.clear();
  candidate_edges_.clear();
  const auto inside = [&](const Vec2& p) { return !std::isfinite(max_cost) || ellipse_cost(p) < max_cost; };
  const std::vector<Vec2>& v = attraction_->vertices;
  for (const Vec2& p : v)
    if (inside(p)) candidate_points_.push_back(p);
  for (const auto& [a, b] : attraction_->segments)
    if (inside(a) || inside(b)) candidate_edges_.emplace_back(a, b);
}

bool PotentialInformedSampler::nearest_attractor(const Vec2& x, double max_cost, Vec2* attractor) const {
  refresh_local_candidates(max_cost);
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : candidate_points_) {
    const double d2 = (x - p).squaredNorm();
    if (d2 < best) best = d2, *attractor = p;
  }
  for (const auto& [a, b] : candidate_edges_) {
    const Vec2 ab = b - a;
    const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Vec2 q = a + t * ab;
    const double d2 = (x - q).squaredNorm();
    if (d2 < best) best = d2, *attractor = q;
  }
  return std::isfinite(best);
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
  return evaluate(x, max_cost, nullptr);
}

Vec2 PotentialInformedSampler::potential_gradient(const Vec2& x, double max_cost) const {
  Vec2 g;
  evaluate(x, max_cost, &g);
  return g;
}

int PotentialInformedSampler::descend(ob::State* state, double min_cost, double max_cost) {
  if (!ensure_wrapped()) return 0;
  Pose2 pose = to_pose(*space_, state);
  Vec2 x = pose.position();
  Vec2 g;
  double u = evaluate(x, max_cost, &g);
  const bool informed = std::isfinite(max_cost);
  int kept = 0;
  while (kept < params_.max_steps) {
    const double norm = g.norm();
    if (!(norm > 1e-12)) break;
    const Vec2 y = x - (params_.step_length / norm) * g;
    if (!world_->bounds().contains(y)) break;
    if (informed) {
      const double e = ellipse_cost(y);
      if (!(e < max_cost) || e < min_cost) break;
    }
    Vec2 g_next;
    const double u_next = evaluate(y, max_cost, &g_next);
    if (!(u_next < u)) break;  // a fixed-length step overshot the minimum
    Pose2 moved = pose;
    moved.x = y.x();
    moved.y = y.y();
    if (!world_->is_valid(moved, params_.clearance_margin)) break;
    x = y;
    u = u_next;
    g = g_next;
    pose = moved;
    ++kept;
  }
  if (kept > 0) from_pose(*space_, pose, state);
  return kept;
}

PotentialInformedObjective::PotentialInformedObjective(const ob::SpaceInformationPtr& si,
                                                       std::shared_ptr<const CollisionWorld> world,
                                                       const PotentialParams& params)
    : PotentialInformedObjective(
          si, world,
          world ? std::make_shared<const VoronoiGraph>(
                      voronoi_graph(*world, world->robot().bounding_radius() + params.clearance_margin))
                : nullptr,
          params) {}

PotentialInformedObjective::PotentialInformedObjective(const ob::SpaceInformationPtr& si,
                                                       std::shared_ptr<const CollisionWorld> world,
                                                       std::shared_ptr<const VoronoiGraph> attraction,
                                                       const PotentialParams& params)
    : ob::PathLengthOptimizationObjective(si),
      world_(std::move(world)),
      attraction_(std::move(attraction)),
      params_(params) {
  if (!world_) throw std::invalid_argument("PotentialInformedObjective: world must not be null");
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
  return std::make_shared<PotentialInformedSampler>(problem, max_calls, world_, attraction_, params_);
}

}  // namespace amrrt
