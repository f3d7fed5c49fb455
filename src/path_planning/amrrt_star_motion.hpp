#pragma once
// AM-RRT*'s tree node and neighbour record (private to the planner's source files).

#include <ompl/base/spaces/RealVectorStateSpace.h>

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
  double grid_yaw = 0.0;  // the state's yaw, radians, when the grid computes SE(2) distances
  // The children as a doubly linked list in the order they were linked: no allocation per node,
  // and a rewire unlinks a child in O(1).
  Motion* first_child = nullptr;
  Motion* last_child = nullptr;
  Motion* next_sibling = nullptr;
  Motion* previous_sibling = nullptr;
  // The state itself when the space is plain R^2 (MotionPool): `state` points here.
  ompl::base::RealVectorStateSpace::StateType plane_state;
  double plane_values[2] = {0.0, 0.0};

  void add_child(Motion* child) {
    child->parent = this;
    child->next_sibling = nullptr;
    child->previous_sibling = last_child;
    (last_child != nullptr ? last_child->next_sibling : first_child) = child;
    last_child = child;
  }
  void remove_child(Motion* child) {
    (child->previous_sibling != nullptr ? child->previous_sibling->next_sibling : first_child) =
        child->next_sibling;
    (child->next_sibling != nullptr ? child->next_sibling->previous_sibling : last_child) =
        child->previous_sibling;
    child->next_sibling = child->previous_sibling = nullptr;
  }
};

/// The tree's motions, allocated in chunks that never move and reused through a free list, so that
/// a tree of n nodes is freed with n / kChunk deallocations (the per-node frees of 52,000 nodes took
/// ~25 ms after the deadline on the 256^2 scaling row). On plain R^2 spaces each motion holds its
/// state; on any other space the state comes from the SpaceInformation and goes back to it when the
/// motion is released (a space may keep bookkeeping per state that its freeState clears, as
/// VehicleStateSpace's tree links).
class AMRRTstar::MotionPool {
 public:
  explicit MotionPool(ompl::base::SpaceInformationPtr si);
  ~MotionPool();
  MotionPool(const MotionPool&) = delete;
  MotionPool& operator=(const MotionPool&) = delete;
  /// A motion with default fields and an allocated state (its values unspecified).
  Motion* acquire();
  /// Makes `motion` available to acquire() again.
  void release(Motion* motion);
  /// Releases every motion (and returns the memory).
  void release_all();
  /// True when the space is exactly OMPL's R^2 (RealVectorStateSpace of dimension 2): each motion holds
  /// its state, whose two values are its position.
  bool plain_plane() const { return inline_states_; }

 private:
  struct Chunk {
    Motion* motions;  // raw storage for `capacity` motions, the first `used` constructed
    std::size_t capacity, used;
  };
  // Chunks grow from 256 motions to 8192, so that a small tree does not construct thousands.
  static constexpr std::size_t kFirstChunk = 256, kLargestChunk = 8192;
  void reset(Motion* motion) const;
  ompl::base::SpaceInformationPtr si_;
  bool inline_states_;
  std::vector<Chunk> chunks_;
  std::vector<Motion*> free_;
};

// The grid's radius query writes (distance, cost) and (motion, parent_cost) as one store each
// (detail::RadiusScan).
struct AMRRTstar::Neighbour {
  double distance;     // to the new node
  double cost;         // parent_cost + distance
  Motion* motion;      // (motion, parent_cost): in the order of MotionGrid::Entry's (motion, cost)
  double parent_cost;  // motion->cost when the neighbours were gathered (it can only drop later)
};

}  // namespace amrrt
