#pragma once
// AM-RRT*'s Voronoi attraction of one world, built once and handed to every plan in it: a MotionPlanner
// makes a new AMRRTstar per plan, whose graph was otherwise rebuilt every time (every full replan of a
// Replanner). The graph depends only on the world and the clearance margin, so plans are unchanged.
// A world updated where obstacles changed (CollisionWorld::with_obstacles) is a new world: its graph is
// built again on its first use (Boost.Polygon's diagram is not incremental, and a graph patched around
// the changes would differ from the one a fresh world gives).
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>

#include "amrrt/path_planning/amrrt_star.hpp"

namespace amrrt::detail {

class AttractionCache {
 public:
  /// voronoi_attraction(world, setup), built on its first call for (world, margin) and kept while both stay
  /// the same (the world is held); a build the caller's stop interrupted is not kept, nor one the setup
  /// budget degraded (the next plan tries again within its own budget). The source refers to this cache,
  /// which must outlive it.
  AttractionSource source_for(std::shared_ptr<const CollisionWorld> world, StopCondition setup) {
    return [this, world = std::move(world), setup = std::move(setup)](
               double margin, const std::function<bool()>& stop) -> std::optional<VoronoiGraph> {
      std::lock_guard<std::mutex> lock(mutex_);
      if (world_ != world || margin_ != margin || !graph_) {
        std::optional<VoronoiGraph> built = voronoi_attraction(world, setup)(margin, stop);
        if (!built || (setup.deadline && built->input != VoronoiInput::Boundaries)) return built;
        world_ = world;
        margin_ = margin;
        graph_ = std::move(built);
      }
      return graph_;
    };
  }

 private:
  std::mutex mutex_;
  std::shared_ptr<const CollisionWorld> world_;
  double margin_ = 0.0;
  std::optional<VoronoiGraph> graph_;
};

}  // namespace amrrt::detail
