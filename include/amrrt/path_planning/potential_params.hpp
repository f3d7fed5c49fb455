#pragma once
/// @file
/// The settings of AM-RRT*'s attractive potential (paper section 3.1, Eq. 2-4) and of the descent
/// that applies it (potential_sampler.hpp), apart from the sampler so that configurations
/// (MotionPlannerConfig::PathPlanning) can hold them without including OMPL.
/// Units: metres, 1/m^2; positions in the world frame.

namespace amrrt {

/// Parameters of the attractive potential and of the descent that applies it.
/// Because each step has a fixed length, only the direction of grad U matters: the ratio
/// k_goal : k_vor (times the number of Voronoi points in Literal mode) shapes the field, the
/// overall scale does not.
///
/// The defaults are AM-RRT*'s as a planner (EdgesThenLocal at probability 0.3: fewer iterations to
/// the first and to a near-optimal solution on narrow-passage scenes, no worse on open ones; the
/// study is in docs/benchmarks.md, "What the attraction does"). Literal and Local keep the paper's form.
struct PotentialParams {
  /// How Eq. 4's U_vor is read.
  enum class VoronoiMode {
    /// The paper's formula as written: U_vor = 0.5 k_vor sum over all Voronoi points of
    /// |x - x_vor|^2, i.e. a pull of strength k_vor * N towards the points' centroid.
    Literal,
    /// U_vor = 0.5 k_vor |x - p(x)|^2 with p(x) the nearest point of the Voronoi graph (its
    /// vertices and segments) among those with a point inside the informed set; a pull towards the locally
    /// nearest gap between obstacles. All of the graph counts while no solution exists.
    Local,
    /// Not a descent: the sample is replaced by a point drawn on the Voronoi graph's segments that
    /// touch the informed set, a segment chosen with probability proportional to its length times
    /// clearance^-clearance_exponent (clearance of its midpoint: the CollisionWorld's point clearance
    /// under a WorldValidityChecker, else the checker's own clearance of a state there, 1 when it
    /// computes none), uniformly along it; the original sample is kept when the point falls
    /// outside the informed shell or is invalid with clearance_margin. Narrow passages lie on
    /// low-clearance segments, so they get samples that uniform sampling rarely hits there.
    Edges,
    /// Edges while no solution exists (to find the passages), Local once one does (the informed set
    /// then holds the passages the solution uses; Edges samples there would pull samples off the
    /// obstacle-hugging optimum).
    EdgesThenLocal,
  };

  double k_goal = 1.0;                  ///< weight of U_goal, 1/m^2 (potential is unitless), >= 0
  double k_vor = 1.0;                   ///< weight of U_vor (per Voronoi point in Literal mode), 1/m^2, >= 0
  double step_length = 0.05;            ///< metres per descent step, > 0
  int max_steps = 4;                    ///< descent steps per sample, >= 0
  double attraction_probability = 0.3;  ///< chance a sample is descended (or moved onto an edge), in [0, 1)
  /// Metres the footprint must keep from obstacles after a step, >= 0: through CollisionWorld::is_valid
  /// for a WorldValidityChecker, else the checker's clearance when it computes one (ignored when not).
  double clearance_margin = 0.02;
  VoronoiMode mode = VoronoiMode::EdgesThenLocal;
  /// Edges mode: how strongly low-clearance (narrow) segments are preferred, >= 0 (0: by length only).
  double clearance_exponent = 1.0;
  /// Informed samples drawn by the sampler itself, uniformly in the ellipse (intersected with the
  /// bounds) by one rejection step from the unit disc, when the problem has one start and one goal
  /// state; else (or when false) by OMPL's PathLengthDirectInfSampler. The same distribution at a
  /// fraction of the cost of OMPL's general prolate-hyperspheroid code, but another random stream,
  /// hence other trees than OMPL's sampler gives (MotionPlanner's default_potential() turns it off;
  /// docs/benchmarks.md, "Own ellipse sampling by default").
  bool planar_ellipse_sampling = true;

  /// @throws std::invalid_argument "PotentialParams.FIELD = VALUE: must be RULE" for the first
  /// field out of its range above (a non-finite value included).
  void validate() const;
};

}  // namespace amrrt
