#pragma once
/// @file
/// The potential-informed sampler of AM-RRT* (paper section 3.1, Eq. 1-4) and the
/// optimization objective that hands it to any OMPL planner with informed sampling.
///
/// Every sample is drawn like Informed RRT* (Gammell et al. 2014): uniformly over the bounds
/// while no solution exists, otherwise directly inside the informed ellipse
/// C = {x : |x - x_start| + |x - x_goal| < c_best} (Eq. 1), by this sampler itself or by OMPL's
/// PathLengthDirectInfSampler (PotentialParams::planar_ellipse_sampling). With probability
/// `attraction_probability` the sample is then moved by randomized gradient descent on the
/// attractive potential U(x) = U_goal(x) + U_vor(x) (Eq. 2), with
/// U_goal(x) = 0.5 k_goal |x - x_goal|^2 (Eq. 3) and U_vor one of two readings of Eq. 4 (see
/// VoronoiMode). A descent step moves the sample's position `step_length` metres along -grad U;
/// it is kept only if it lowers U, stays in the bounds, is valid with `clearance_margin` under the
/// SpaceInformation's validity checker and stays in the informed set; the first rejected step ends
/// the descent. The heading of an SE(2) state is never changed.
///
/// The potential acts on the position (x, y) of R^2 and SE(2) states, metres, world frame.
/// This header includes OMPL: include it only where OMPL is used.

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/util/RandomNumbers.h>

#include <memory>
#include <vector>

#include "amrrt/path_planning/potential_params.hpp"
#include "amrrt/path_planning/voronoi_points.hpp"
#include "amrrt/scene/collision_world.hpp"

namespace ompl::base {
class SE2StateSpace;
}

namespace amrrt {

namespace detail {
class Uniform01Stream;
}

/// An OMPL informed sampler that adjusts each sample of PathLengthDirectInfSampler by
/// gradient descent on the AM-RRT* attractive potential (see the file comment).
///
/// Works on R^2 and SE(2) spaces with position bounds. The wrapped
/// PathLengthDirectInfSampler is built on first use, once the problem definition has a start
/// state and a goal; the goal must be a GoalSampleableRegion (x_goal is its first sample).
/// Random numbers come from an ompl::RNG (seed it with ompl::RNG::setSeed for repeatability).
/// Not thread-safe (like every OMPL sampler).
class PotentialInformedSampler : public ompl::base::InformedSampler {
 public:
  /// @param problem start and goal of the query; its space must be R^2 or SE(2) and its space
  ///        information's validity checker decides the descent steps.
  /// @param max_calls attempts the wrapped sampler may make per sample.
  /// @param attraction the Voronoi graph for U_vor (may be empty: then U_vor = 0).
  /// @throws std::invalid_argument for a null attraction or invalid params.
  PotentialInformedSampler(const ompl::base::ProblemDefinitionPtr& problem, unsigned int max_calls,
                           std::shared_ptr<const VoronoiGraph> attraction, const PotentialParams& params);
  ~PotentialInformedSampler() override;
  /// Replaces the attraction graph (not null; @throws std::invalid_argument).
  void set_attraction(std::shared_ptr<const VoronoiGraph> attraction);

  /// A sample whose informed cost heuristic is below `max_cost` (any sample in the bounds when
  /// max_cost is infinite), possibly descended. False if the wrapped sampler failed. Costs are the
  /// objective's path lengths; on an ompl::base::SE2StateSpace a path of cost c moves at most
  /// c / w_p in the plane (w_p its position weight, setSubspaceWeight(0, w_p)), so the planar
  /// informed set is ellipse_cost(x) < max_cost / w_p, the same throughout this class.
  bool sampleUniform(ompl::base::State* state, const ompl::base::Cost& max_cost) override;
  /// As above with heuristic in [min_cost, max_cost); descent steps keep it in that shell.
  bool sampleUniform(ompl::base::State* state, const ompl::base::Cost& min_cost,
                     const ompl::base::Cost& max_cost) override;
  /// Forwarded to PathLengthDirectInfSampler (true for R^2 and SE(2)).
  bool hasInformedMeasure() const override;
  /// PathLengthDirectInfSampler's measure for the planar length current_cost / w_p; the space's
  /// measure before it exists.
  double getInformedMeasure(const ompl::base::Cost& current_cost) const override;
  /// w_p times PathLengthDirectInfSampler's (planar) heuristic; InformedSampler's default before it exists.
  ompl::base::Cost heuristicSolnCost(const ompl::base::State* state) const override;

  /// U(x) for a position x (metres) given the current informed cost bound (infinity: none).
  double potential(const Vec2& x, double max_cost) const;
  /// grad U(x), 1/m. In Local mode this is the gradient for the nearest point held fixed.
  Vec2 potential_gradient(const Vec2& x, double max_cost) const;
  /// |x - x_start| + |x - x_goal| (metres), the ellipse function of Eq. 1.
  double ellipse_cost(const Vec2& x) const;
  /// Applies the descent to `state` for the informed shell [min_cost, max_cost); returns the
  /// number of steps kept. Exposed for tests; sampleUniform calls it with attraction_probability.
  int descend(ompl::base::State* state, double min_cost, double max_cost);

  const PotentialParams& params() const { return params_; }

 private:
  bool ensure_wrapped();
  /// A path cost as the planar length it bounds: cost / w_p on an SE2StateSpace, else cost.
  double planar_length(double cost) const;
  /// descend() for the planar shell [min_length, max_length) of ellipse_cost.
  int descend_within(ompl::base::State* state, double min_length, double max_length);
  /// A uniform sample of the informed shell min_cost <= ellipse_cost < max_cost within the bounds
  /// (planar_ellipse_sampling), at most numIters_ attempts; false if none landed. Here and in the
  /// private functions below the costs are planar lengths (planar_length()).
  bool sample_ellipse(ompl::base::State* state, double min_cost, double max_cost);
  /// Sets the position of an R^2 or SE(2) state (its heading unchanged).
  void set_position(ompl::base::State* state, const Vec2& x) const;
  /// The descent's validity test of `state` (see PotentialParams::clearance_margin).
  bool valid_with_margin(const ompl::base::State* state) const;
  /// U(x), and grad U(x) into `gradient` when not null.
  double evaluate(const Vec2& x, double max_cost, Vec2* gradient) const;
  /// Voronoi attractor for Local mode: nearest point of the graph among the parts in the ellipse.
  bool nearest_attractor(const Vec2& x, double max_cost, Vec2* attractor) const;
  void refresh_local_candidates(double max_cost) const;
  /// Edges mode: replaces `state`'s position by a point on a weighted segment (see VoronoiMode::Edges);
  /// false (state unchanged) when none is drawn or it is rejected.
  bool sample_on_edges(ompl::base::State* state, double min_cost, double max_cost);
  /// Clearance of a position for the Edges weights: the world's point clearance, else the checker's.
  double edge_clearance(const Vec2& x) const;

  std::shared_ptr<const VoronoiGraph> attraction_;
  PotentialParams params_;
  const CollisionWorld* world_ = nullptr;  // of the problem's WorldValidityChecker, if it has one
  // The space when it is exactly OMPL's SE(2) (its weights read when used), else null.
  const ompl::base::SE2StateSpace* se2_ = nullptr;
  ompl::base::State* scratch_ = nullptr;  // a descent step's state
  std::shared_ptr<ompl::base::InformedSampler> wrapped_;
  ompl::base::StateSamplerPtr uniform_;
  // The draws of an ompl::RNG (its seed taken from one, in this member's place), cheaper.
  std::unique_ptr<detail::Uniform01Stream> rng_;
  Vec2 start_ = Vec2::Zero();
  Vec2 goal_ = Vec2::Zero();
  bool planar_ellipse_ = false;  // sample_ellipse() in use (see PotentialParams::planar_ellipse_sampling)
  Bounds2 bounds_;               // position bounds of the space
  double ellipse_cost_ = -1.0;   // max_cost the ellipse axes are for
  Vec2 major_ = Vec2::Zero(), minor_ = Vec2::Zero();  // semi-axes (vectors) for ellipse_cost_
  bool ellipse_in_bounds_ = true;  // sample the ellipse (true) or the bounds (false), the smaller
  Vec2 vor_centroid_ = Vec2::Zero();
  double vor_spread_ = 0.0;  // sum |v - centroid|^2, m^2, so the Literal potential is exact
  // Local mode: a grid over the graph's vertices and edges, those that touch the ellipse for
  // `candidates_cost_` marked eligible (a linear scan of all of them per sample is too slow).
  class AttractorIndex;
  mutable double candidates_cost_ = -1.0;
  mutable std::unique_ptr<AttractorIndex> candidates_;
  // Edges mode: the segments touching the informed set for edge_cost_ and their cumulative weights.
  double edge_cost_ = -1.0;
  std::vector<std::pair<Vec2, Vec2>> edge_segments_;
  std::vector<double> edge_cdf_;
  std::vector<double> segment_weight_;  // per attraction_->segments entry, computed once per graph
};

/// Path length, with PotentialInformedSampler as its informed sampler, so that OMPL's
/// RRTstar (setInformedSampling(true)), BITstar, ABITstar and AITstar sample like AM-RRT*.
class PotentialInformedObjective : public ompl::base::PathLengthOptimizationObjective {
 public:
  /// Uses voronoi_graph(*world, robot bounding radius + params.clearance_margin).
  /// @throws std::invalid_argument for a null world or invalid params.
  PotentialInformedObjective(const ompl::base::SpaceInformationPtr& si,
                             std::shared_ptr<const CollisionWorld> world, const PotentialParams& params = {});
  /// Uses the given attraction graph (for example delaunay_circumcentres()).
  /// @throws std::invalid_argument for a null attraction or invalid params.
  PotentialInformedObjective(const ompl::base::SpaceInformationPtr& si,
                             std::shared_ptr<const VoronoiGraph> attraction, const PotentialParams& params);

  ompl::base::InformedSamplerPtr allocInformedStateSampler(const ompl::base::ProblemDefinitionPtr& problem,
                                                           unsigned int max_calls) const override;

  const PotentialParams& params() const { return params_; }
  void set_params(const PotentialParams& params);
  const std::shared_ptr<const VoronoiGraph>& attraction() const { return attraction_; }

 private:
  std::shared_ptr<const VoronoiGraph> attraction_;
  PotentialParams params_;
};

}  // namespace amrrt
