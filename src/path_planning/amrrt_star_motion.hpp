#pragma once
// AM-RRT*'s tree node and neighbour record (private to the planner's source files).

#include <cstdint>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"

namespace amrrt {

struct AMRRTstar::Motion {
  ompl::base::State* state = nullptr;
  Vec2 position = Vec2::Zero();  // of the state, metres (for the grid)
  Motion* parent = nullptr;
  double cost = 0.0;                           // cost-to-come through the tree, metres (set through set_cost)
  double cost_to_go = 0.0;                     // admissible heuristic to the goal region, metres
  double cost_to_come_bound = 0.0;             // admissible heuristic from the nearest start, metres
  bool keep = false;                           // scratch flag of prune()
  double clearance = 0.0;                      // distance to the nearest invalid state, metres (0: unknown)
  std::uint32_t grid_cell = 0, grid_slot = 0;  // where the grid keeps this motion's entry
  std::vector<Motion*> children;
};

struct AMRRTstar::Neighbour {
  Motion* motion;
  double distance;     // to the new node
  double parent_cost;  // motion->cost when the neighbours were gathered (it can only drop later)
  double cost;         // parent_cost + distance
};

}  // namespace amrrt
