#include "amrrt/path_planning/amrrt_star.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/SelfConfig.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "amrrt/path_planning/ompl_validity.hpp"

namespace amrrt {

namespace ob = ompl::base;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative slack so that round-off never prunes a node of the best path.
constexpr double kPruneSlack = 1e-9;
}  // namespace

struct AMRRTstar::Motion {
  ob::State* state = nullptr;
  Vec2 position = Vec2::Zero();  // of the state, metres (for the grid)
  Motion* parent = nullptr;
  double cost = 0.0;                // cost-to-come through the tree, metres
  double cost_to_go = 0.0;          // admissible heuristic to the goal region, metres
  double cost_to_come_bound = 0.0;  // admissible heuristic from the nearest start, metres
  bool keep = false;                // scratch flag of prune()
  double clearance = 0.0;           // distance to the nearest invalid state, metres (0: unknown)
  std::vector<Motion*> children;
};

struct AMRRTstar::Neighbour {
  Motion* motion;
  double distance;  // to the new node
  double cost;      // motion->cost + distance
  enum class Check : std::uint8_t { Unknown, Valid, Invalid } check;
};

/// Nearest-neighbour queries over a uniform grid of square cells covering the bounds, about
/// two motions per cell (regridded as the tree grows). Exact for any distance that is at least
/// the planar distance between positions (R^2: equal, computed inline; SE(2): OMPL's weighted
/// sum is larger), because rings of cells are searched outwards until no closer motion can remain.
class AMRRTstar::MotionGrid : public ompl::NearestNeighbors<Motion*> {
 public:
  MotionGrid(const Bounds2& bounds, bool planar_distance) : bounds_(bounds), planar_(planar_distance) {
    regrid();
  }

  bool reportsSortedResults() const override { return true; }
  void clear() override {
    for (auto& cell : cells_) cell.clear();
    size_ = 0;
  }
  void add(Motion* const& motion) override {
    cells_[cell_of(motion->position)].push_back({motion->position, motion});
    if (++size_ > 2 * regridded_at_) regrid();
  }
  void add(const std::vector<Motion*>& motions) override {
    for (Motion* m : motions) add(m);
  }
  /// Replaces the contents (after pruning) and resizes the cells to the new spread.
  void rebuild(const std::vector<Motion*>& motions) {
    clear();
    for (Motion* m : motions) cells_[cell_of(m->position)].push_back({m->position, m});
    size_ = motions.size();
    regrid();
  }
  bool remove(Motion* const& motion) override {
    auto& cell = cells_[cell_of(motion->position)];
    const auto it =
        std::find_if(cell.begin(), cell.end(), [motion](const Entry& e) { return e.motion == motion; });
    if (it == cell.end()) return false;
    *it = cell.back();
    cell.pop_back();
    --size_;
    return true;
  }
  Motion* nearest(Motion* const& query) const override {
    nearest_k_unordered(query, 1, nearest_buffer_);
    return nearest_buffer_.empty() ? nullptr : nearest_buffer_.front().second;
  }
  void nearestK(Motion* const& query, std::size_t k, std::vector<Motion*>& result) const override {
    nearest_k_unordered(query, k, nearest_buffer_);
    std::sort(nearest_buffer_.begin(), nearest_buffer_.end(),
              [](const Candidate& a, const Candidate& b) { return a.first < b.first; });
    result.clear();
    for (const Candidate& c : nearest_buffer_) result.push_back(c.second);
  }
  using Candidate = std::pair<double, Motion*>;
  /// The k nearest with their distances (from the motion to the query), in no particular order.
  void nearest_k_unordered(Motion* const& query, std::size_t k, std::vector<Candidate>& result) const {
    candidates_.clear();
    result.clear();
    if (k == 0 || size_ == 0) return;
    const Vec2& q = query->position;
    const int cx = column(q.x()), cy = row(q.y());
    const auto gather = [&](int x, int y) {
      if (x < 0 || x >= nx_ || y < 0 || y >= ny_) return;
      for (const Entry& e : cells_[index(x, y)]) candidates_.emplace_back(key(query, e), e.motion);
    };
    const auto gather_ring = [&](int ring) {
      if (ring == 0) return gather(cx, cy);
      for (int x = cx - ring; x <= cx + ring; ++x) gather(x, cy - ring), gather(x, cy + ring);
      for (int y = cy - ring + 1; y <= cy + ring - 1; ++y) gather(cx - ring, y), gather(cx + ring, y);
    };
    // Distance from q to the nearest cell outside the gathered square of `ring` rings (sides on
    // the grid's edge have none beyond them).
    const auto outside_distance = [&](int ring) {
      constexpr double kNone = std::numeric_limits<double>::infinity();
      const double x0 = bounds_.min.x() + (cx - ring) * cell_, x1 = bounds_.min.x() + (cx + ring + 1) * cell_;
      const double y0 = bounds_.min.y() + (cy - ring) * cell_, y1 = bounds_.min.y() + (cy + ring + 1) * cell_;
      return std::min({cx - ring > 0 ? q.x() - x0 : kNone, cx + ring < nx_ - 1 ? x1 - q.x() : kNone,
                       cy - ring > 0 ? q.y() - y0 : kNone, cy + ring < ny_ - 1 ? y1 - q.y() : kNone});
    };
    const int last_ring = std::max({cx, cy, nx_ - 1 - cx, ny_ - 1 - cy});
    // Grow the square until it holds k motions closer than anything outside it: those include
    // the k nearest. Counting is a branch-free pass; one selection at the end (a selection per
    // ring was a fifth of the run time on `simple`, perf).
    int ring = 0;
    gather_ring(ring);
    std::size_t holding = 0;  // the k nearest are among the first `holding` candidates (0: all)
    while (ring < last_ring) {
      if (candidates_.size() >= k) {
        const double bound = key_of_length(outside_distance(ring));
        std::size_t within = 0;
        for (const Candidate& c : candidates_) within += c.first <= bound;
        if (within >= k) {
          std::partition(candidates_.begin(), candidates_.end(),
                         [bound](const Candidate& c) { return c.first <= bound; });
          holding = within;
          break;
        }
      }
      gather_ring(++ring);
    }
    if (holding == 0) holding = candidates_.size();
    const std::size_t count = std::min(k, holding);
    if (count < holding)
      std::nth_element(candidates_.begin(), candidates_.begin() + (count - 1), candidates_.begin() + holding,
                       [](const Candidate& a, const Candidate& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < count; ++i)
      result.emplace_back(planar_ ? std::sqrt(candidates_[i].first) : candidates_[i].first,
                          candidates_[i].second);
  }
  void nearestR(Motion* const& query, double radius, std::vector<Motion*>& result) const override {
    candidates_.clear();
    result.clear();
    const Vec2& q = query->position;
    const int x0 = column(q.x() - radius), x1 = column(q.x() + radius);
    const int y0 = row(q.y() - radius), y1 = row(q.y() + radius);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (const Entry& e : cells_[index(x, y)]) {
          const double d = key(query, e);
          if (d <= key_of_length(radius)) candidates_.emplace_back(d, e.motion);
        }
    std::sort(candidates_.begin(), candidates_.end(),
              [](const Candidate& a, const Candidate& b) { return a.first < b.first; });
    for (const Candidate& c : candidates_) result.push_back(c.second);
  }
  std::size_t size() const override { return size_; }
  void list(std::vector<Motion*>& motions) const override {
    motions.clear();
    motions.reserve(size_);
    for (const auto& cell : cells_)
      for (const Entry& e : cell) motions.push_back(e.motion);
  }

  /// The space's distance between two motions (inline in R^2).
  double distance(Motion* a, Motion* b) const {
    return planar_ ? (a->position - b->position).norm() : distFun_(a, b);
  }

 private:
  // Positions are stored next to the pointers so that scanning a cell touches no Motion.
  struct Entry {
    Vec2 position;
    Motion* motion;
  };

  // Ordering key of a distance: its square in R^2 (no square root), the distance in SE(2).
  double key(Motion* query, const Entry& e) const {
    // From the tree node to the query: the direction of the edge a parent would get (matters
    // for asymmetric distances such as Dubins path length).
    return planar_ ? (query->position - e.position).squaredNorm() : distFun_(e.motion, query);
  }
  double key_of_length(double length) const { return planar_ ? length * length : length; }
  int column(double x) const {
    return std::clamp(static_cast<int>((x - bounds_.min.x()) / cell_), 0, nx_ - 1);
  }
  int row(double y) const { return std::clamp(static_cast<int>((y - bounds_.min.y()) / cell_), 0, ny_ - 1); }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * nx_ + x; }
  std::size_t cell_of(const Vec2& p) const { return index(column(p.x()), row(p.y())); }

  // Cells sized for kMotionsPerCell over the bounding box of the motions, not of the map: once
  // a solution exists the tree lives in the informed ellipse, often a small part of the map.
  void regrid() {
    constexpr double kMotionsPerCell = 4.0;
    constexpr double kMaxCells = 1 << 18;  // 6 MiB of empty cells at most
    std::vector<Motion*> all;
    list(all);
    Vec2 lo = bounds_.max, hi = bounds_.min;
    for (const Motion* m : all) lo = lo.cwiseMin(m->position), hi = hi.cwiseMax(m->position);
    const double map_area = bounds_.width() * bounds_.height();
    const double area = all.size() < 2 ? map_area : std::max((hi - lo).prod(), 1e-6 * map_area);
    const double cells = std::max(1.0, static_cast<double>(all.size()) / kMotionsPerCell);
    cell_ = std::max(std::sqrt(area / cells), std::sqrt(map_area / kMaxCells));
    nx_ = std::max(1, static_cast<int>(std::ceil(bounds_.width() / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(bounds_.height() / cell_)));
    cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
    for (Motion* m : all) cells_[cell_of(m->position)].push_back({m->position, m});
    regridded_at_ = std::max<std::size_t>(all.size(), 16);
  }

  Bounds2 bounds_;
  bool planar_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<Entry>> cells_;
  std::size_t size_ = 0;
  std::size_t regridded_at_ = 16;  // size at the last regrid
  mutable std::vector<Candidate> candidates_;
  mutable std::vector<Candidate> nearest_buffer_;
};

AMRRTstar::AMRRTstar(const ob::SpaceInformationPtr& si, std::shared_ptr<const CollisionWorld> world)
    : ob::Planner(si, "AMRRTstar"),
      world_(std::move(world)),
      attraction_(std::make_shared<VoronoiGraph>()),
      best_cost_(kInf) {
  if (!world_) throw std::invalid_argument("AMRRTstar: world must not be null");
  specs_.approximateSolutions = true;
  specs_.optimizingPaths = true;
  specs_.canReportIntermediateSolutions = true;

  declareParam<double>("range", this, &AMRRTstar::set_range, &AMRRTstar::range, "0.:1.:10000.");
  declareParam<double>("goal_bias", this, &AMRRTstar::set_goal_bias, &AMRRTstar::goal_bias, "0.:.05:1.");
  declareParam<double>("rewire_factor", this, &AMRRTstar::set_rewire_factor, &AMRRTstar::rewire_factor,
                       "1.0:0.01:2.0");
  declareParam<bool>("use_k_nearest", this, &AMRRTstar::set_use_k_nearest, &AMRRTstar::use_k_nearest, "0,1");
  declareParam<double>("prune_threshold", this, &AMRRTstar::set_prune_threshold, &AMRRTstar::prune_threshold,
                       "0.:.01:1.");
  // Potential parameters: each setter copies, edits one field and revalidates.
  auto potential_param = [this](const char* name, auto field, const char* range) {
    using T = std::decay_t<decltype(potential_.*field)>;
    params_.declareParam<T>(
        name,
        [this, field](T value) {
          PotentialParams p = potential_;
          p.*field = value;
          set_potential_params(p);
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
        if (mode != 0 && mode != 1)
          throw std::invalid_argument("AMRRTstar voronoi_mode must be 0 (Literal) or 1 (Local)");
        PotentialParams p = potential_;
        p.mode = mode == 0 ? PotentialParams::VoronoiMode::Literal : PotentialParams::VoronoiMode::Local;
        set_potential_params(p);
      },
      [this]() { return potential_.mode == PotentialParams::VoronoiMode::Literal ? 0 : 1; });
  params_["voronoi_mode"].setRangeSuggestion("0,1");

  addPlannerProgressProperty("best cost REAL", [this] {
    char text[32];  // full precision, so the reported cost equals best_cost()
    std::snprintf(text, sizeof text, "%.17g", best_cost_.load());
    return std::string(text);
  });
  addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(iterations_.load()); });
}

AMRRTstar::~AMRRTstar() { free_tree(); }

void AMRRTstar::set_range(double range) {
  if (!(range > 0.0) || !std::isfinite(range))
    throw std::invalid_argument("AMRRTstar range must be finite and > 0");
  range_ = range;
}
void AMRRTstar::set_goal_bias(double goal_bias) {
  if (!(goal_bias >= 0.0 && goal_bias <= 1.0))
    throw std::invalid_argument("AMRRTstar goal_bias must be in [0, 1]");
  goal_bias_ = goal_bias;
}
void AMRRTstar::set_rewire_factor(double factor) {
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("AMRRTstar rewire_factor must be > 0");
  rewire_factor_ = factor;
}
void AMRRTstar::set_prune_threshold(double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0))
    throw std::invalid_argument("AMRRTstar prune_threshold must be in [0, 1]");
  prune_threshold_ = fraction;
}
void AMRRTstar::set_potential_params(const PotentialParams& params) {
  params.validate();
  potential_ = params;
  sampler_.reset();  // rebuilt with the new parameters on the next solve()
}

std::size_t AMRRTstar::tree_size() const { return nn_ ? nn_->size() : 0; }

void AMRRTstar::setup() {
  ob::Planner::setup();
  if (range_ <= 0.0) range_ = 0.2 * si_->getMaximumExtent();
  if (potential_.clearance_margin != attraction_margin_) {
    attraction_ = std::make_shared<VoronoiGraph>(
        voronoi_graph(*world_, world_->robot().bounding_radius() + potential_.clearance_margin));
    attraction_margin_ = potential_.clearance_margin;
    sampler_.reset();
  }
  if (pdef_) {
    if (!pdef_->hasOptimizationObjective()) {
      pdef_->setOptimizationObjective(
          std::make_shared<PotentialInformedObjective>(si_, world_, attraction_, potential_));
    } else if (!std::dynamic_pointer_cast<ob::PathLengthOptimizationObjective>(
                   pdef_->getOptimizationObjective())) {
      setup_ = false;
      throw std::invalid_argument("AMRRTstar: the optimization objective must be path length, got '" +
                                  pdef_->getOptimizationObjective()->getDescription() + "'");
    }
  }
  if (!nn_) {
    const bool planar = si_->getStateSpace()->getType() == ob::STATE_SPACE_REAL_VECTOR;
    nn_ = std::make_shared<MotionGrid>(world_->bounds(), planar);
    nn_->setDistanceFunction(
        [this](const Motion* a, const Motion* b) { return si_->distance(a->state, b->state); });
  }
  // Certificates need straight planar motions and a clearance that is the exact distance to
  // the nearest invalid state (OMPL's contract for an EXACT clearance).
  use_certificates_ = si_->getStateSpace()->getType() == ob::STATE_SPACE_REAL_VECTOR &&
                      si_->getStateDimension() == 2 && si_->getStateValidityChecker() &&
                      si_->getStateValidityChecker()->getSpecs().clearanceComputationType ==
                          ob::StateValidityCheckerSpecs::EXACT;
  const double d = static_cast<double>(si_->getStateDimension());
  k_rrt_ = rewire_factor_ * std::pow(2.0, d + 1.0) * boost::math::constants::e<double>() * (1.0 + 1.0 / d);
  const double unit_ball = std::pow(M_PI, d / 2.0) / std::tgamma(d / 2.0 + 1.0);
  r_rrt_ = rewire_factor_ * 2.0 * std::pow((1.0 + 1.0 / d) * si_->getSpaceMeasure() / unit_ball, 1.0 / d);
  // Built here, not on the first solve(), so that every random generator of a run exists when
  // setup() returns (MotionPlanner seeds them through OMPL's seed sequence under a lock).
  if (!sampler_ && pdef_ && pdef_->getStartStateCount() > 0 && pdef_->getGoal())
    sampler_ = std::make_shared<PotentialInformedSampler>(pdef_, 100, world_, attraction_, potential_);
}

void AMRRTstar::free_tree() {
  if (nn_) {
    std::vector<Motion*> motions;
    nn_->list(motions);
    for (Motion* m : motions) {
      si_->freeState(m->state);
      delete m;
    }
    nn_->clear();
  }
  start_motions_.clear();
  goal_motions_.clear();
  best_goal_motion_ = nullptr;
  approximate_motion_ = nullptr;
  approximate_distance_ = kInf;
}

void AMRRTstar::clear() {
  ob::Planner::clear();  // resets setup_ and the input states
  free_tree();
  sampler_.reset();
  iterations_ = 0;
  best_cost_ = kInf;
  pruned_at_cost_ = 0.0;
}

AMRRTstar::Motion* AMRRTstar::new_motion() {
  auto* m = new Motion;
  m->state = si_->allocState();
  return m;
}

void AMRRTstar::compute_neighbours(Motion* motion) {
  const double n = static_cast<double>(nn_->size() + 1);
  if (use_k_nearest_) {
    const auto k = static_cast<std::size_t>(std::ceil(k_rrt_ * std::log(n)));
    nn_->nearest_k_unordered(motion, k, neighbour_candidates_);
  } else {
    const double d = static_cast<double>(si_->getStateDimension());
    const double radius = std::min(range_, r_rrt_ * std::pow(std::log(n) / n, 1.0 / d));
    nn_->nearestR(motion, radius, neighbour_motions_);
    neighbour_candidates_.clear();
    for (Motion* m : neighbour_motions_) neighbour_candidates_.emplace_back(nn_->distance(m, motion), m);
  }
  neighbours_.clear();
  for (const auto& [distance, m] : neighbour_candidates_)
    neighbours_.push_back({m, distance, m->cost + distance, Neighbour::Check::Unknown});
}

void AMRRTstar::propagate_cost(Motion* motion, double delta) {
  stack_.assign(motion->children.begin(), motion->children.end());
  while (!stack_.empty()) {
    Motion* m = stack_.back();
    stack_.pop_back();
    m->cost += delta;
    stack_.insert(stack_.end(), m->children.begin(), m->children.end());
  }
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
    stack_.insert(stack_.end(), m->children.begin(), m->children.end());
  }
  for (Motion* m : order) m->keep = m->parent == nullptr || m->cost_to_come_bound + m->cost_to_go <= limit;
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if ((*it)->keep && (*it)->parent != nullptr) (*it)->parent->keep = true;
  if (std::all_of(order.begin(), order.end(), [](const Motion* m) { return m->keep; })) return;
  std::vector<Motion*> kept;
  kept.reserve(order.size());
  for (Motion* m : order) {
    if (m->keep) {
      auto& ch = m->children;
      ch.erase(std::remove_if(ch.begin(), ch.end(), [](const Motion* c) { return !c->keep; }), ch.end());
      kept.push_back(m);
      continue;
    }
    if (m == approximate_motion_) approximate_motion_ = nullptr;
    goal_motions_.erase(std::remove(goal_motions_.begin(), goal_motions_.end(), m), goal_motions_.end());
    si_->freeState(m->state);
    delete m;
  }
  nn_->rebuild(kept);
  if (approximate_motion_ == nullptr) approximate_motion_ = best_goal_motion_, approximate_distance_ = 0.0;
}

bool AMRRTstar::motion_valid(const Motion* from, const Motion* to) const {
  // Safety certificate (Bialkowski, Karaman, Otte & Frazzoli, "Efficient collision checking in
  // sampling-based motion planning via safety certificates", IJRR 2016): every state within a
  // node's clearance is valid, so a segment shorter than the two clearances together lies in
  // the union of the two free balls and needs no check.
  if (use_certificates_ && (from->position - to->position).norm() < from->clearance + to->clearance)
    return true;
  return si_->checkMotion(from->state, to->state);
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
  const ob::OptimizationObjectivePtr objective = pdef_->getOptimizationObjective();
  const ob::StateSpace& space = *si_->getStateSpace();
  const bool symmetric = space.hasSymmetricDistance();

  while (const ob::State* start = pis_.nextStart()) {
    Motion* m = new_motion();
    si_->copyState(m->state, start);
    m->position = to_pose(space, m->state).position();
    m->cost_to_go = objective->costToGo(m->state, goal).value();
    if (use_certificates_) m->clearance = std::max(0.0, si_->getStateValidityChecker()->clearance(m->state));
    nn_->add(m);
    start_motions_.push_back(m);
    double distance = kInf;
    if (goal->isSatisfied(m->state, &distance)) goal_motions_.push_back(m);
    if (approximate_motion_ == nullptr || distance < approximate_distance_)
      approximate_motion_ = m, approximate_distance_ = distance;
  }
  if (nn_->size() == 0) {
    OMPL_ERROR("%s: no valid start state (every start is in collision or out of bounds)", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  if (!sampler_)
    sampler_ = std::make_shared<PotentialInformedSampler>(pdef_, 100, world_, attraction_, potential_);
  if (update_best_solution() && pruned_at_cost_ == 0.0) pruned_at_cost_ = best_cost_.load();

  Motion sample_motion;
  sample_motion.state = si_->allocState();
  ob::State* steered = si_->allocState();

  while (!ptc()) {
    ++iterations_;
    ob::State* sample = sample_motion.state;
    if (goal_motions_.size() < goal_region->maxSampleCount() && rng_.uniform01() < goal_bias_ &&
        goal_region->canSample()) {
      goal_region->sampleGoal(sample);
    } else if (!sampler_->sampleUniform(sample, ob::Cost(best_cost_.load()))) {
      continue;
    }
    sample_motion.position = to_pose(space, sample).position();
    Motion* nearest = nn_->nearest(&sample_motion);
    const double d = si_->distance(nearest->state, sample);
    ob::State* target = sample;
    if (d > range_) {
      space.interpolate(nearest->state, sample, range_ / d, steered);
      target = steered;
    }
    double clearance = 0.0;
    if (!(use_certificates_ ? si_->getStateValidityChecker()->isValid(target, clearance)
                            : si_->isValid(target)))
      continue;

    Motion* motion = new_motion();
    si_->copyState(motion->state, target);
    motion->clearance = clearance;
    motion->position = to_pose(space, motion->state).position();
    compute_neighbours(motion);
    // Lazy choose-parent: the cheapest candidate whose motion is valid. k is in the hundreds and
    // the cheapest is usually valid, so it is found by a scan and tried first; only when it is
    // blocked are the others heap-ordered.
    const auto costlier = [](const Neighbour& a, const Neighbour& b) { return a.cost > b.cost; };
    Neighbour* parent = nullptr;
    if (!neighbours_.empty())
      std::iter_swap(std::max_element(neighbours_.begin(), neighbours_.end(), costlier),
                     neighbours_.end() - 1);
    for (auto heap_end = neighbours_.end(); heap_end != neighbours_.begin(); --heap_end) {
      if (heap_end == neighbours_.end() - 1) std::make_heap(neighbours_.begin(), heap_end, costlier);
      if (heap_end != neighbours_.end()) std::pop_heap(neighbours_.begin(), heap_end, costlier);
      Neighbour& nb = *(heap_end - 1);
      if (motion_valid(nb.motion, motion)) {
        nb.check = Neighbour::Check::Valid;
        parent = &nb;
        break;
      }
      nb.check = Neighbour::Check::Invalid;
    }
    if (parent == nullptr) {
      si_->freeState(motion->state);
      delete motion;
      continue;
    }
    motion->parent = parent->motion;
    motion->cost = parent->cost;
    if (edge_committed_) edge_committed_(parent->motion->state, motion->state);
    motion->cost_to_go = objective->costToGo(motion->state, goal).value();
    motion->cost_to_come_bound = kInf;
    for (const Motion* start : start_motions_)
      motion->cost_to_come_bound = std::min(
          motion->cost_to_come_bound, objective->motionCostHeuristic(start->state, motion->state).value());
    parent->motion->children.push_back(motion);
    nn_->add(motion);

    double goal_distance = kInf;
    bool solution_may_improve = false;
    if (goal->isSatisfied(motion->state, &goal_distance)) {
      goal_motions_.push_back(motion);
      solution_may_improve = true;
    }
    if (goal_distance < approximate_distance_)
      approximate_motion_ = motion, approximate_distance_ = goal_distance;

    // Rewire: neighbours that get cheaper through the new node. With a symmetric distance the
    // choose-parent distances and checks (neighbour -> new) serve for new -> neighbour too;
    // otherwise (Dubins) both are recomputed in the rewiring direction.
    for (Neighbour& nb : neighbours_) {
      if (nb.motion == motion->parent) continue;
      const double distance = symmetric ? nb.distance : si_->distance(motion->state, nb.motion->state);
      const double through_new = motion->cost + distance;
      if (!(through_new < nb.motion->cost)) continue;
      if (symmetric && nb.check == Neighbour::Check::Invalid) continue;
      if ((!symmetric || nb.check == Neighbour::Check::Unknown) && !motion_valid(motion, nb.motion)) continue;
      Motion* child = nb.motion;
      auto& siblings = child->parent->children;
      siblings.erase(std::find(siblings.begin(), siblings.end(), child));
      child->parent = motion;
      motion->children.push_back(child);
      if (edge_committed_) edge_committed_(motion->state, child->state);
      const double delta = through_new - child->cost;
      child->cost = through_new;
      propagate_cost(child, delta);
      solution_may_improve = true;
    }

    if (solution_may_improve && update_best_solution()) {
      const double best = best_cost_.load();
      if (const auto& callback = pdef_->getIntermediateSolutionCallback()) {
        std::vector<const ob::State*> states;
        for (const Motion* m = best_goal_motion_; m != nullptr; m = m->parent) states.push_back(m->state);
        std::reverse(states.begin(), states.end());
        callback(this, states, ob::Cost(best));
      }
      if (pruned_at_cost_ == 0.0) pruned_at_cost_ = best;
      if (prune_threshold_ < 1.0 && best < (1.0 - prune_threshold_) * pruned_at_cost_) {
        prune(best);
        pruned_at_cost_ = best;
      }
    }
  }
  si_->freeState(sample_motion.state);
  si_->freeState(steered);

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

void AMRRTstar::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!nn_) return;
  std::vector<Motion*> motions;
  nn_->list(motions);
  for (const Motion* m : motions) {
    if (m->parent == nullptr)
      data.addStartVertex(ob::PlannerDataVertex(m->state));
    else
      data.addEdge(ob::PlannerDataVertex(m->parent->state), ob::PlannerDataVertex(m->state));
  }
  for (const Motion* m : goal_motions_) data.addGoalVertex(ob::PlannerDataVertex(m->state));
}

}  // namespace amrrt
