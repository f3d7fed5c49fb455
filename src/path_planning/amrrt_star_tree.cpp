// The steps of one AM-RRT* iteration (sample, steer, choose parent, insert, rewire, update the
// solution) and the tree operations they use.
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt_grid_pairs.hpp"
#include "amrrt_motion_grid.hpp"
#include "amrrt_parent_order.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

namespace ob = ompl::base;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative slack so that round-off never prunes a node of the best path.
constexpr double kPruneSlack = 1e-9;

// A state's planar position: on OMPL's plain R^2 space (MotionPool::plain_plane) its two values read
// directly (to_pose's checks of the space were ~38 instructions per call, twice per iteration).
Vec2 position_of(const ob::StateSpace& space, bool plain_plane, const ob::State* state) {
  if (!plain_plane) return to_pose(space, state).position();
  const double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec2(values[0], values[1]);
}
}  // namespace

bool AMRRTstar::sample(Motion& sample, ob::GoalSampleableRegion& goal) {
  ob::State* state = sample.state;
  if (goal_motions_.size() < goal.maxSampleCount() && rng_.uniform01() < goal_bias_ && goal.canSample())
    goal.sampleGoal(state);
  else if (!sampler_->sampleUniform(state, ob::Cost(best_cost_.load())))
    return false;
  sample.position = position_of(*si_->getStateSpace(), pool_->plain_plane(), state);
  return true;
}

AMRRTstar::Motion* AMRRTstar::extend(Motion& sample, ob::State* steered) {
  double clearance = 0.0;
  // With the grid on the plain plane or OMPL's SE(2) (whose distances it computes with the same bits
  // as those below) a sample within range_ of the tree is its own target, and then the nearest node
  // is not needed: a neighbourhood holding a node within range_ says so (the radius rule's holds the
  // nearest node whenever it is not empty, the k-nearest rule's always), and for an invalid sample
  // any node within range_ does. So the targets are the same, and the nearest query is left for the
  // samples that are steered. A steered sample costs that order a check, and when invalid a search
  // of the whole range (on office, whose tree is sparse for long, 2 % more instructions than the
  // nearest node first; on car_two_lane, where the check is the car's rectangle, 13 %), so while more
  // than a few of the last 64 samples were steered the nearest node comes first.
  const bool neighbourhood_first =
      grid_ != nullptr && (pool_->plain_plane() || grid_->se2()) && steered_recently_ <= kFewSteered;
  if (neighbourhood_first) {
    if (target_valid(sample.state, clearance)) {
      compute_neighbours(&sample);
      const Neighbour* const first = neighbours_.data();
      if (std::any_of(first, first + neighbour_count_,
                      [this](const Neighbour& nb) { return nb.distance <= range_; })) {
        note_steering(false);
        return motion_at(sample.state, sample.position, clearance);
      }
    } else if (grid_->any_within(&sample, range_)) {
      note_steering(false);
      return nullptr;
    }
  }
  Motion* nearest = grid_ != nullptr ? grid_->nearest(&sample) : nn_->nearest(&sample);
  const ob::StateSpace& space = *si_->getStateSpace();
  const bool plain_plane = pool_->plain_plane();
  // On the plain plane RealVectorStateSpace::distance from the positions, summed as it sums them
  // (the same bits, without the virtual call).
  const double dx = nearest->position.x() - sample.position.x(),
               dy = nearest->position.y() - sample.position.y();
  const double d = plain_plane ? std::sqrt(dx * dx + dy * dy) : si_->distance(nearest->state, sample.state);
  note_steering(d > range_);
  // Within range_ after the tests above: a valid sample whose neighbourhood (the radius rule's) is
  // empty, so no parent.
  if (neighbourhood_first && !(d > range_)) return nullptr;
  const ob::State* target = sample.state;
  if (d > range_) {
    space.interpolate(nearest->state, sample.state, range_ / d, steered);
    target = steered;
  }
  if (!target_valid(target, clearance)) return nullptr;
  // An unsteered target is the sample, whose position is known (copyState copies the values).
  Motion* motion = motion_at(
      target, target == sample.state ? sample.position : position_of(space, plain_plane, target), clearance);
  compute_neighbours(motion);
  return motion;
}

void AMRRTstar::note_steering(bool steered) {
  steered_recently_ += static_cast<int>(steered) - static_cast<int>(steering_history_ >> 63);
  steering_history_ = steering_history_ << 1 | static_cast<std::uint64_t>(steered);
}

bool AMRRTstar::target_valid(const ob::State* state, double& clearance) const {
  return use_certificates_ ? si_->getStateValidityChecker()->isValid(state, clearance) : si_->isValid(state);
}

AMRRTstar::Motion* AMRRTstar::motion_at(const ob::State* state, const Vec2& position, double clearance) {
  Motion* motion = new_motion();
  si_->copyState(motion->state, state);
  motion->clearance = clearance;
  motion->position = position;
  return motion;
}

const AMRRTstar::Neighbour* AMRRTstar::choose_parent(Motion* motion) {
  if (neighbour_count_ == 0) return nullptr;
  const Neighbour* const first = neighbours_.data();
  // Lazy: the cheapest candidate whose motion is valid. There are tens to hundreds and the
  // cheapest is often valid, so it is found while they are gathered and tried first; only when it
  // is blocked are the others ordered, as (cost, index) pairs (moving the neighbours themselves was
  // a sixth of the run time on `hard`, where most are blocked), a batch of the cheapest at a time:
  // most parents are found in the first (seed 1 on `obstacle`: 1214 of 1634 within 10 tries), a
  // heap over all of them was 12 % of a run there. The first batch is kept sorted in one pass over
  // the records (detail::least_pairs); the later ones are selected (nth_element) among the pairs
  // above it, then sorted.
  constexpr std::size_t kFirstBatch = 8;
  constexpr std::ptrdiff_t kBatch = 16;
  const Neighbour* const cheapest = first + cheapest_;
  if (motion_valid(cheapest->motion, motion)) return cheapest;
  const std::size_t count = neighbour_count_;
  if (parent_order_.size() < count + kFirstBatch) parent_order_.resize(2 * count + kFirstBatch);
  detail::CostIndex* const order = parent_order_.data();
  const std::size_t tried = detail::least_pairs(first, count, cheapest_, kFirstBatch, order);
  for (std::size_t t = 0; t < tried; ++t)
    if (const Neighbour& nb = first[order[t].second]; motion_valid(nb.motion, motion)) return &nb;
  if (tried < kFirstBatch) return nullptr;  // all of them tried
  detail::CostIndex* begin = order;
  detail::CostIndex* const end = order + detail::pairs_above(first, count, order[tried - 1], order);
  while (begin != end) {
    detail::CostIndex* const batch_end = end - begin > kBatch ? begin + kBatch : end;
    if (batch_end != end) std::nth_element(begin, batch_end, end);
    std::sort(begin, batch_end);
    for (; begin != batch_end; ++begin)
      if (const Neighbour& nb = first[begin->second]; motion_valid(nb.motion, motion)) return &nb;
  }
  return nullptr;
}

bool AMRRTstar::insert(Motion* motion, const Neighbour& parent, const ob::Goal* goal) {
  return link(motion, parent.motion, parent.cost, goal);
}

bool AMRRTstar::link(Motion* motion, Motion* parent, double cost, const ob::Goal* goal) {
  motion->parent = parent;
  motion->cost = cost;
  if (edge_committed_) edge_committed_(parent->state, motion->state);
  const ob::OptimizationObjective& objective = *pdef_->getOptimizationObjective();
  double goal_distance = kInf;
  const bool in_goal = goal->isSatisfied(motion->state, &goal_distance);
  // OMPL's goalRegionCostToGo from the distance isSatisfied gave, not a second distanceGoal (solve()).
  motion->cost_to_go =
      cost_to_go_from_goal_distance_
          ? std::max(goal_distance - static_cast<const ob::GoalRegion*>(goal)->getThreshold(), 0.0)
          : objective.costToGo(motion->state, goal).value();
  motion->cost_to_come_bound = kInf;
  for (const Motion* start : start_motions_)
    motion->cost_to_come_bound = std::min(motion->cost_to_come_bound,
                                          objective.motionCostHeuristic(start->state, motion->state).value());
  parent->add_child(motion);
  nn_->add(motion);
  if (in_goal) goal_motions_.push_back(motion);
  if (goal_distance < approximate_distance_)
    approximate_motion_ = motion, approximate_distance_ = goal_distance;
  return in_goal;
}

bool AMRRTstar::rewire(Motion* motion) {
  // Neighbours that get cheaper through the new node. With a symmetric distance the
  // choose-parent distances serve for new -> neighbour too; otherwise (Dubins) they are
  // recomputed in the rewiring direction. No neighbour checked in choose-parent can get
  // cheaper (it was no costlier than the parent), so no check is repeated.
  //
  // A rewire is skipped when no solution through the new edge can beat the best cost: the new
  // node's or the neighbour's cost-to-come through it, plus its admissible cost-to-go, is not
  // below the best. Every later solution through the neighbour or its subtree at that cost
  // would be no better, so the nodes that can still matter get the same costs as without the
  // skip; only checks are saved (with k-nearest neighbours, seed 1: 24-45 % of the rewiring
  // checks on the open scenes, 12 % on `hard`).
  const double best_before = best_cost_.load();
  if (!(motion->cost + motion->cost_to_go < best_before)) return false;
  const bool symmetric = si_->getStateSpace()->hasSymmetricDistance();
  // With a symmetric distance, the neighbours whose gathered cost the new edge beats, first, in
  // a branch-free pass (most fail that test; the loop below checks it again, in the same order).
  const std::size_t candidates = symmetric ? rewire_candidates(motion->cost) : neighbour_count_;
  bool rewired = false;
  for (std::size_t c = 0; c < candidates; ++c) {
    const std::size_t i = symmetric ? rewire_candidates_[c] : c;
    const Neighbour& nb = neighbours_[i];
    if (nb.motion == motion->parent) continue;
    const double distance = symmetric ? nb.distance : si_->distance(motion->state, nb.motion->state);
    const double through_new = motion->cost + distance;
    // The gathered cost first: a neighbour's cost only drops during this loop.
    if (!(through_new < nb.parent_cost) || !(through_new < nb.motion->cost) ||
        through_new + nb.motion->cost_to_go >= best_before)
      continue;
    if (!motion_valid(motion, nb.motion)) continue;
    Motion* child = nb.motion;
    child->parent->remove_child(child);
    motion->add_child(child);
    if (edge_committed_) edge_committed_(motion->state, child->state);
    const double delta = through_new - child->cost;
    set_cost(child, through_new);
    propagate_cost(child, delta);
    rewired = true;
  }
  return rewired;
}

std::size_t AMRRTstar::rewire_candidates(double cost) {
  if (rewire_candidates_.size() < neighbour_count_) rewire_candidates_.resize(2 * neighbour_count_);
  return detail::cheaper_through(neighbours_.data(), neighbour_count_, cost, rewire_candidates_.data());
}

void AMRRTstar::solution_improved() {
  const double best = best_cost_.load();
  if (const auto& callback = pdef_->getIntermediateSolutionCallback()) {
    std::vector<const ob::State*> states;
    for (const Motion* m = best_goal_motion_; m != nullptr; m = m->parent) states.push_back(m->state);
    std::reverse(states.begin(), states.end());
    callback(this, states, ob::Cost(best));
  }
  if (informed_radius_) update_radius_constant();
  if (pruned_at_cost_ == 0.0) pruned_at_cost_ = best;
  if (prune_threshold_ < 1.0 && best < (1.0 - prune_threshold_) * pruned_at_cost_) {
    prune(best);
    pruned_at_cost_ = best;
  }
}

void AMRRTstar::set_cost(Motion* motion, double cost) {
  if (grid_ != nullptr)
    grid_->set_cost(motion, cost);
  else
    motion->cost = cost;
}

void AMRRTstar::compute_neighbours(Motion* motion) {
  const double n = static_cast<double>(nn_->size() + 1);
  const double d = static_cast<double>(si_->getStateDimension());
  // Only the k-nearest rule needs k (its rounding and range check are per-iteration work).
  const auto k = [&] {
    return detail::checked_size(std::ceil(k_rrt_ * std::log(n)), "AM-RRT*: k nearest neighbours");
  };
  // In the plane the root is a square root: std::pow took ~210 instructions a call; sqrt is correctly
  // rounded, pow differs from it in the last bit for 0.08 % of the tree sizes n <= 2e8.
  const double ratio = std::log(n) / n;
  const double radius = std::min(range_, r_rrt_ * (d == 2.0 ? std::sqrt(ratio) : std::pow(ratio, 1.0 / d)));
  if (grid_ == nullptr) {  // another structure: the distances from the space
    if (use_k_nearest_)
      nn_->nearestK(motion, k(), found_);
    else
      nn_->nearestR(motion, radius, found_);
    neighbours_.resize(found_.size());
    neighbour_count_ = found_.size();
    for (std::size_t i = 0; i < found_.size(); ++i) {
      Motion* m = found_[i];
      const double distance = si_->distance(m->state, motion->state);
      neighbours_[i] = {distance, m->cost + distance, m, m->cost};
    }
    set_cheapest_neighbour();
    return;
  }
  if (!use_k_nearest_) {  // the grid finds the cheapest while it writes the records
    neighbour_count_ = grid_->within_radius(motion, radius, neighbours_, cheapest_);
    return;
  }
  const MotionGrid::Candidates candidates = grid_->nearest_k(motion, k());
  neighbour_count_ = static_cast<std::size_t>(candidates.end() - candidates.begin());
  if (neighbours_.size() < neighbour_count_) neighbours_.resize(2 * neighbour_count_);
  // Field by field, for the same store-forwarding reason as in MotionGrid::nearest_k.
  Neighbour* nb = neighbours_.data();
  for (const MotionGrid::Candidate& c : candidates) {
    nb->motion = c.entry->motion;
    nb->distance = c.key;
    nb->parent_cost = c.entry->cost;
    nb->cost = c.entry->cost + c.key;
    ++nb;
  }
  set_cheapest_neighbour();
}

void AMRRTstar::set_cheapest_neighbour() {
  const Neighbour* const first = neighbours_.data();
  cheapest_ = static_cast<std::size_t>(
      std::min_element(first, first + neighbour_count_,
                       [](const Neighbour& a, const Neighbour& b) { return a.cost < b.cost; }) -
      first);
}

void AMRRTstar::push_children(Motion* motion) {
  for (Motion* c = motion->first_child; c != nullptr; c = c->next_sibling) stack_.push_back(c);
}

void AMRRTstar::propagate_cost(Motion* motion, double delta) {
  // Pre-order through the child and sibling links, up through the parents at a last child: no
  // stack (each node's new cost depends only on its own, so the order does not matter).
  const auto walk = [motion, delta](auto set) {
    for (Motion* m = motion->first_child; m != nullptr;) {
      set(m, m->cost + delta);
      if (m->first_child != nullptr) {
        m = m->first_child;
        continue;
      }
      while (m->next_sibling == nullptr) {
        m = m->parent;
        if (m == motion) return;
      }
      m = m->next_sibling;
    }
  };
  if (grid_ != nullptr)
    walk([grid = grid_](Motion* m, double cost) { grid->set_cost(m, cost); });
  else
    walk([](Motion* m, double cost) { m->cost = cost; });
}

bool AMRRTstar::update_best_solution() {
  Motion* best = best_goal_motion_;
  for (Motion* m : goal_motions_)
    if (best == nullptr || m->cost < best->cost) best = m;
  if (best == nullptr || best->cost >= best_cost_.load()) return false;
  best_goal_motion_ = best;
  best_cost_ = best->cost;
  return true;
}

void AMRRTstar::prune(double best_cost) {
  // A node stays while the informed set can still hold it (admissible cost-to-come plus cost-to-go
  // within the best cost, like OMPL's Informed RRT*), or while a descendant stays. Pruning on the
  // tree's current cost-to-come instead removed nodes that rewiring would later have made cheap:
  // ~15 % fewer nodes and longer paths per iteration.
  const double limit = best_cost * (1.0 + kPruneSlack);
  std::vector<Motion*> order;  // pre-order from the starts: parents before children
  order.reserve(nn_->size());
  stack_.assign(start_motions_.begin(), start_motions_.end());
  while (!stack_.empty()) {
    Motion* m = stack_.back();
    stack_.pop_back();
    order.push_back(m);
    push_children(m);
  }
  for (Motion* m : order) m->keep = m->parent == nullptr || m->cost_to_come_bound + m->cost_to_go <= limit;
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if ((*it)->keep && (*it)->parent != nullptr) (*it)->parent->keep = true;
  if (std::all_of(order.begin(), order.end(), [](const Motion* m) { return m->keep; })) return;
  std::vector<Motion*> kept;
  kept.reserve(order.size());
  for (Motion* m : order) {
    if (m->keep) {
      for (Motion *c = m->first_child, *next = nullptr; c != nullptr; c = next) {
        next = c->next_sibling;
        if (!c->keep) m->remove_child(c);
      }
      kept.push_back(m);
      continue;
    }
    if (m == approximate_motion_) approximate_motion_ = nullptr;
    goal_motions_.erase(std::remove(goal_motions_.begin(), goal_motions_.end(), m), goal_motions_.end());
    delete_motion(m);
  }
  if (grid_ != nullptr) {
    grid_->rebuild(kept);
  } else {
    nn_->clear();
    nn_->add(kept);
  }
  if (approximate_motion_ == nullptr) approximate_motion_ = best_goal_motion_, approximate_distance_ = 0.0;
}

bool AMRRTstar::motion_valid(const Motion* from, const Motion* to) const {
  // Safety certificate (Bialkowski, Karaman, Otte & Frazzoli, "Efficient collision checking in
  // sampling-based motion planning via safety certificates", IJRR 2016): every state within a
  // node's clearance is valid, so a segment shorter than the two clearances together lies in
  // the union of the two free balls and needs no check.
  if (use_certificates_ && (from->position - to->position).norm() < from->clearance + to->clearance)
    return true;
  // Tree states are valid, so the validator's end-state check is implied (the state
  // conversions of checkMotion were a third of the cost of a check).
  if (planar_validator_ != nullptr)
    return planar_validator_->check_planar_motion(from->position, to->position);
  return si_->checkMotion(from->state, to->state);
}

}  // namespace amrrt
