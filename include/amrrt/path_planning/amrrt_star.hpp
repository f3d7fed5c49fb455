#pragma once
/// @file
/// AM-RRT*, the path planner of "AM-RRT*: An Automatic Robot Motion Planning Algorithm Based
/// on RRT" (section 3.1), as an OMPL geometric planner.
///
/// It is RRT* (Karaman & Frazzoli, "Sampling-based algorithms for optimal motion planning",
/// IJRR 2011) with the informed ellipse of Informed RRT* (Gammell, Srinivasa & Barfoot, IROS
/// 2014) and the attractive potential of the Voronoi points of the obstacles: samples come from
/// PotentialInformedSampler (potential_sampler.hpp). The tree loop is its own because OMPL's
/// RRTstar cannot take another sampler.
///
/// One iteration: sample (goal-biased until a goal state is in the tree); steer from the
/// nearest node by at most `range`; choose the parent among the neighbours, trying candidates by
/// increasing cost-to-come and checking motions only until the first valid one; rewire the
/// neighbours that get cheaper through the new node, unless no solution through the new edge
/// could beat the best cost (admissible cost-to-go); update the best solution (the cheapest
/// node in the goal region).
///
/// Neighbours (both rules keep asymptotic optimality for rewire_factor >= 1): by default those
/// within the RRT* radius r = min(range, gamma (log n / n)^(1/d)), gamma = rewire_factor * 2 *
/// ((1 + 1/d) mu(X) / zeta_d)^(1/d) (Karaman & Frazzoli, IJRR 2011, Thm. 34, with the space's
/// measure mu(X) >= mu(X_free)); or the k nearest, k = ceil(rewire_factor * 2^(d+1) e (1 + 1/d)
/// log n), the constant of OMPL's RRT* and Informed RRT*. The radius is the default: in the plane
/// it holds fewer neighbours than k for about the same path length (docs/benchmarks.md, "The
/// neighbourhood rule").
/// With informed_radius, once a solution of cost c exists, gamma is the smaller of the above and
/// the same constant with informed_rewire_factor for rewire_factor and the measure of the informed set
/// for c for mu(X), recomputed whenever c drops (OMPL's Informed RRT* "pruned measure"; Gammell et
/// al.): samples then come only from that set, so the asymptotic-optimality argument holds for the
/// informed subproblem.
///
/// When the best cost has dropped by more than `prune_threshold` (a fraction) since the last pruning, nodes
/// that cannot lie on a better solution (admissible cost-to-come from the start plus admissible cost-to-go
/// above the best cost, i.e. outside the informed set) are removed unless a descendant stays, as in OMPL's
/// Informed RRT*.
///
/// Optionally (safety_certificates), in R^2 with an EXACT state clearance (WorldValidityChecker),
/// each node keeps its clearance and a motion shorter than the clearances of its two ends is valid
/// without a check (safety certificates, Bialkowski et al., IJRR 2016); results are unchanged,
/// checks fewer, but each node costs a clearance query instead of a validity test.
///
/// Works on any SpaceInformation whose space is R^2 or SE(2) (also Dubins / Reeds-Shepp), with
/// any validity checker and motion validator: the tree, the descent of the potential and the
/// motion checks all go through the SpaceInformation. Nearest neighbours come from an
/// ompl::NearestNeighbors<Motion*>: by default a uniform grid over the space's position bounds
/// (exact for any distance at least the planar distance of the positions, and for OMPL's SE2StateSpace,
/// whose weighted distance it computes itself, at least its position weight times it), or any of OMPL's
/// (setNearestNeighbors<ompl::NearestNeighborsGNAT>(), ...), which see only the space's distance. The
/// attraction points come from an AttractionSource (the Voronoi graph of a CollisionWorld, a fixed list, or
/// none: goal potential only); it runs inside the first solve(), on the caller's termination condition (its
/// polls count against an iteration-count condition: a few per solve() that builds it), and its duration is
/// the progress property "setup time REAL"; what the graph was built from (VoronoiInput: 0 boundaries,
/// 1 obstacle centres, 2 none) is "attraction input INTEGER".
///
/// Needs a path-length objective (one is installed if the problem has none) and a
/// GoalSampleableRegion goal. solve() stops early once the objective's cost threshold is met.
/// With an asymmetric distance such as Dubins (vehicle_planning.hpp) neighbours are the nearest
/// by distance from the tree node, and rewiring recomputes distance and motion check in its own
/// direction. Deterministic for a given ompl::RNG::setSeed and an iteration-count termination
/// condition. Units: metres (costs are path lengths).
/// This header includes OMPL: include it only where OMPL is used.

#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "amrrt/path_planning/potential_sampler.hpp"
#include "amrrt/path_planning/voronoi_points.hpp"
#include "amrrt/scene/collision_world.hpp"

namespace ompl::base {
class GoalSampleableRegion;
}
namespace ompl::geometric {
class PathGeometric;
}

namespace amrrt {

class WorldMotionValidator;

/// Supplies AM-RRT*'s attraction graph: called as `source(clearance_margin, stop)` with
/// PotentialParams::clearance_margin (metres); it should poll `stop()` now and then and return
/// std::nullopt once it is true (solve() then returns, and the next solve() calls it again).
using AttractionSource =
    std::function<std::optional<VoronoiGraph>(double clearance_margin, const std::function<bool()>& stop)>;

/// The attraction graph of `world` for the robot's bounding radius plus the clearance margin, built by
/// attraction_graph() within the setup budget `setup` (its deadline: the boundary graph, else the obstacle
/// centres', else none; no deadline: by size). @throws std::invalid_argument if `world` is null.
AttractionSource voronoi_attraction(std::shared_ptr<const CollisionWorld> world, StopCondition setup = {});
/// Always `graph` (for example points from an occupancy grid or delaunay_circumcentres()).
AttractionSource fixed_attraction(VoronoiGraph graph);

class AMRRTstar : public ompl::base::Planner {
 public:
  /// @param si a space information over an R^2 or SE(2) space with bounds and a validity checker.
  /// @param source the attraction points; empty: none (the descent follows the goal potential only).
  explicit AMRRTstar(const ompl::base::SpaceInformationPtr& si, AttractionSource source = {});
  /// Attraction from voronoi_attraction(world). @throws std::invalid_argument if `world` is null.
  AMRRTstar(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const CollisionWorld> world);
  ~AMRRTstar() override;

  /// Builds the attraction graph on the first call (polling `ptc`), then grows the tree until `ptc`
  /// holds (checked every iteration) or the objective's cost threshold is met. Returns INVALID_START when
  /// no start state is valid, UNRECOGNIZED_GOAL_TYPE for a goal that cannot be sampled,
  /// EXACT_SOLUTION with the best path in the goal region, APPROXIMATE_SOLUTION with the path
  /// to the node closest to the goal, else TIMEOUT. Calling it again continues the same tree.
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  using ompl::base::Planner::solve;  // solve(seconds) and solve(condition, period) as for any planner
  /// Drops the tree and the solution; the next solve() starts afresh.
  void clear() override;
  /// Installs a path-length objective if the problem has none; sizes the neighbour grid to the
  /// space's position bounds. The attraction graph is built in solve(), on the caller's clock.
  /// @throws std::invalid_argument if the objective is not path length, the space is neither
  ///         R^2 nor SE(2), or an SE2StateSpace's position weight is not > 0.
  void setup() override;
  /// All tree nodes and edges; starts and the nodes in the goal region are marked.
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Maximum edge length when extending towards a sample, metres (> 0). Default: 0.2 x the
  /// space's maximum extent, set in setup() unless set before.
  /// @throws std::invalid_argument if range is not finite and > 0.
  void setRange(double range);
  double getRange() const { return range_; }
  /// Probability of sampling the goal while no goal state is in the tree, [0, 1]. Default 0.05.
  /// @throws std::invalid_argument outside [0, 1].
  void setGoalBias(double goal_bias);
  double getGoalBias() const { return goal_bias_; }
  /// Multiplies the radius constant gamma (or the k-nearest constant 2^(d+1) e (1 + 1/d)) of
  /// RRT*; >= 1 keeps asymptotic optimality. Default 1.1 (OMPL's).
  /// @throws std::invalid_argument if factor is not finite and > 0.
  void setRewireFactor(double factor);
  double getRewireFactor() const { return rewire_factor_; }
  /// k-nearest neighbours (true) or the RRT* radius (false, default); see the class comment.
  void setKNearest(bool use) { use_k_nearest_ = use; }
  bool getKNearest() const { return use_k_nearest_; }
  /// The radius rule's measure: the informed set's once a solution exists (true), or always the
  /// space's (false); see the class comment. Default false. No effect with k-nearest neighbours.
  void setInformedRadius(bool use) { informed_radius_ = use; }
  bool getInformedRadius() const { return informed_radius_; }
  /// The rewire factor of the informed set's radius (informed_radius; >= 1 keeps asymptotic
  /// optimality). Default 1.1. @throws std::invalid_argument if factor is not finite and > 0.
  void setInformedRewireFactor(double factor);
  double getInformedRewireFactor() const { return informed_rewire_factor_; }
  /// Safety certificates (see the class comment) when the checker's clearance is EXACT. Default
  /// off: on the five test scenes the clearance queries cost more than the motion checks they save.
  void setSafetyCertificates(bool use) { safety_certificates_ = use; }
  bool getSafetyCertificates() const { return safety_certificates_; }
  /// Fractional improvement of the best cost that triggers pruning, [0, 1]; 1 never prunes. Default 0.05.
  /// @throws std::invalid_argument outside [0, 1].
  void setPruneThreshold(double fraction);
  double getPruneThreshold() const { return prune_threshold_; }
  /// Parameters of the potential-informed sampler. See PotentialParams.
  /// @throws std::invalid_argument naming the field (PotentialParams::validate).
  void setPotentialParams(const PotentialParams& params);
  const PotentialParams& getPotentialParams() const { return potential_; }

  /// Nearest neighbours from an OMPL structure, e.g. setNearestNeighbors<ompl::NearestNeighborsGNAT>()
  /// (it gets the space's distance in setup()); the default is AM-RRT*'s grid. Drops the tree.
  template <template <typename T> class NN>
  void setNearestNeighbors() {
    clear();  // also resets setup_, so that setup() installs the distance function
    nn_ = std::make_shared<NN<Motion*>>();
  }

  /// Warm start: the next solve() first grows the tree along `path` (for example the previous
  /// cycle's solution): from the tree's first start it links each state of the path in turn to the last
  /// linked one, dropping a state that is invalid (the SpaceInformation's validity checker) or not reachable
  /// by a valid motion (its motion validator) from the last linked one. When the last linked state is in
  /// the goal region, solve() has a solution before its first iteration. The states are copied; clear()
  /// and the next solve() drop them. A path in another space (dimension) is rejected.
  /// @throws std::invalid_argument if a state of `path` is null or the path's SpaceInformation has
  ///         another state space.
  void setWarmStartPath(const ompl::geometric::PathGeometric& path);
  /// States the last warm start linked into the tree (0 before any).
  std::size_t warmStartStates() const { return warm_linked_; }

  /// Called as `callback(parent, child)` whenever `child` gets `parent` as its tree parent
  /// (insertion and rewiring), so that state carried along edges (for example the dynamic
  /// vehicle's lateral speed and yaw rate, vehicle_planning.hpp) can be updated. The child's
  /// descendants are not revisited. Empty (the default): no call.
  void setEdgeCommittedCallback(std::function<void(const ompl::base::State*, ompl::base::State*)> callback) {
    edge_committed_ = std::move(callback);
  }

  /// Iterations run so far (all solve() calls since clear()).
  std::uint64_t iterations() const { return iterations_.load(); }
  /// Cost of the best solution so far, metres; infinity when there is none.
  double best_cost() const { return best_cost_.load(); }
  /// Nodes in the tree.
  std::size_t tree_size() const;
  /// The tree's edges as (parent, child) states, O(nodes): what getPlannerData gives, without its
  /// vertex index (a map insert per vertex and edge, ~3 us each: 0.1 s for a 30,000-node tree).
  /// The states are the tree's own, valid until the next solve() or clear().
  std::vector<std::pair<const ompl::base::State*, const ompl::base::State*>> tree_edges() const;
  /// The same edges as (parent, child) planar positions, metres, in the space's frame: read from the
  /// tree's nodes without a state conversion.
  std::vector<std::pair<Vec2, Vec2>> tree_segments() const;
  /// The attraction graph in use (empty before the first solve() has built it).
  const VoronoiGraph& attraction() const { return *attraction_; }
  /// Seconds the attraction source took (in the last solve() that ran it); 0 before.
  double setup_time() const { return setup_time_.load(); }
  /// What the attraction graph in use was built from (a setup budget may have degraded it).
  VoronoiInput attraction_input() const { return static_cast<VoronoiInput>(attraction_input_.load()); }

 private:
  struct Motion;
  struct Neighbour;
  class MotionGrid;
  class MotionPool;

  void free_tree();
  void free_warm_start();
  Motion* new_motion();
  void delete_motion(Motion* motion);
  /// Adds the valid start states to the tree; false when there is none.
  bool add_start_motions(const ompl::base::Goal* goal);
  /// Links the warm-start states into the tree (setWarmStartPath).
  void link_warm_start(const ompl::base::Goal* goal);
  // The steps of one iteration, in order.
  /// Draws a sample into `sample` (goal-biased until a goal state is in the tree); false: none this time.
  bool sample(Motion& sample, ompl::base::GoalSampleableRegion& goal);
  /// Steers from the nearest node towards the sample by at most range_; a new (unlinked) motion
  /// at a valid target with its neighbours gathered (compute_neighbours), else nullptr.
  Motion* extend(Motion& sample, ompl::base::State* steered);
  /// Records whether extend() steered the last sample (steering_history_, steered_recently_).
  void note_steering(bool steered);
  /// The check of a target state (with its clearance when certificates are in use).
  bool target_valid(const ompl::base::State* state, double& clearance) const;
  /// A new motion at `state`, position `position`, of clearance `clearance`.
  Motion* motion_at(const ompl::base::State* state, const Vec2& position, double clearance);
  /// The cheapest neighbour of `motion` (in neighbours_, from extend()) with a valid motion to it, or
  /// nullptr.
  const Neighbour* choose_parent(Motion* motion);
  /// Links `motion` under `parent` and into the neighbour structure; true if it lies in the goal region.
  bool insert(Motion* motion, const Neighbour& parent, const ompl::base::Goal* goal);
  /// Links `motion` under `parent` at cost-to-come `cost` (heuristics, children, neighbour
  /// structure, goal and approximate solution); true if it lies in the goal region.
  bool link(Motion* motion, Motion* parent, double cost, const ompl::base::Goal* goal);
  /// Gives neighbours that get cheaper through `motion` that parent; true if any did.
  bool rewire(Motion* motion);
  /// The indices of the neighbours with cost + distance < their gathered cost, in rewire_candidates_.
  std::size_t rewire_candidates(double cost);
  /// After a better solution: reports it and prunes when the cost dropped enough.
  void solution_improved();
  /// Sets r_rrt_ from the space's measure and, with informed_radius_ and a solution, the informed set's.
  void update_radius_constant();
  void set_cost(Motion* motion, double cost);
  /// Gathers the neighbours of `motion` into neighbours_ and the index of the cheapest into cheapest_.
  void compute_neighbours(Motion* motion);
  /// cheapest_ from a scan of neighbours_ (the grid's radius query finds it itself).
  void set_cheapest_neighbour();
  void propagate_cost(Motion* motion, double delta);
  void push_children(Motion* motion);  // onto stack_, in their order
  bool update_best_solution();
  void prune(double best_cost);
  bool motion_valid(const Motion* from, const Motion* to) const;
  ompl::base::PathPtr path_to(const Motion* motion) const;

  /// Runs the source once per clearance margin; false if ptc stopped it.
  bool build_attraction(const ompl::base::PlannerTerminationCondition& ptc);
  /// Adds the best (or approximate) path to the problem and returns the status.
  ompl::base::PlannerStatus finish();

  AttractionSource source_;
  std::shared_ptr<const VoronoiGraph> attraction_;
  double attraction_margin_ = -1.0;  // clearance margin attraction_ was computed for
  PotentialParams potential_;
  double range_ = 0.0;
  double goal_bias_ = 0.05;
  double rewire_factor_ = 1.1;
  bool use_k_nearest_ = false;
  bool informed_radius_ = false;
  double informed_rewire_factor_ = 1.1;
  bool safety_certificates_ = false;
  bool use_certificates_ = false;  // set in setup(): see motion_valid()
  // Set in setup() when the space's motion validator is a planar WorldMotionValidator.
  const WorldMotionValidator* planar_validator_ = nullptr;
  double prune_threshold_ = 0.05;
  // Set in solve(): the objective's cost-to-go follows from the goal distance of isSatisfied (link()).
  bool cost_to_go_from_goal_distance_ = false;

  // By default a uniform grid over the bounds: with NearestNeighborsGNATNoThreadSafety the
  // neighbour queries took about half of the run time of 10k iterations (perf); the grid cut a run
  // by ~2.5x. grid_ is nn_ when nn_ is the grid (its direct queries skip the interface's copies).
  std::shared_ptr<ompl::NearestNeighbors<Motion*>> nn_;
  std::unique_ptr<MotionPool> pool_;  // every motion of the tree (created in setup())
  MotionGrid* grid_ = nullptr;
  std::vector<Motion*> found_;                  // results of nn_'s queries when it is not the grid
  std::vector<ompl::base::State*> warm_start_;  // copies, for the next solve()
  std::size_t warm_linked_ = 0;
  std::shared_ptr<PotentialInformedSampler> sampler_;
  ompl::RNG rng_;
  std::vector<Motion*> start_motions_;
  std::vector<Motion*> goal_motions_;
  Motion* best_goal_motion_ = nullptr;
  Motion* approximate_motion_ = nullptr;
  double approximate_distance_ = 0.0;
  double pruned_at_cost_ = 0.0;
  double k_rrt_ = 0.0;
  double r_rrt_ = 0.0;  // gamma of the radius rule (update_radius_constant())
  // Reused per iteration so the loop does not allocate.
  std::vector<Neighbour> neighbours_;  // the first neighbour_count_ are of the last query (a buffer)
  std::size_t neighbour_count_ = 0;
  // extend()'s last 64 samples, bit 0 the last: 1 where it was steered; and how many were.
  std::uint64_t steering_history_ = 0;
  int steered_recently_ = 0;
  static constexpr int kFewSteered = 4;  // at most this many of the 64: the neighbourhood first
  std::size_t cheapest_ = 0;  // index of the first neighbour of least cost (choose_parent's first try)
  std::vector<std::pair<double, std::size_t>> parent_order_;  // (cost through, index in neighbours_)
  std::vector<Motion*> stack_;
  std::vector<std::size_t> rewire_candidates_;  // of rewire_candidates() (a buffer)

  std::function<void(const ompl::base::State*, ompl::base::State*)> edge_committed_;

  std::atomic<std::uint64_t> iterations_{0};
  std::atomic<double> best_cost_;
  std::atomic<double> setup_time_{0.0};
  std::atomic<int> attraction_input_{0};
};

}  // namespace amrrt
