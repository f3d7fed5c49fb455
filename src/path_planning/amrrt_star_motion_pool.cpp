// AM-RRT*'s motion pool: chunked storage of the tree's nodes (see amrrt_star_motion.hpp).
#include <algorithm>
#include <memory>
#include <new>
#include <typeinfo>
#include <utility>

#include "amrrt_star_motion.hpp"

namespace amrrt {

namespace ob = ompl::base;

namespace {

// Exactly OMPL's R^2 space: a subclass may allocate its states differently. (The space by reference:
// typeid of a call's result would evaluate the call, which clang warns about.)
bool is_plain_plane(const ob::StateSpace& space) {
  return typeid(space) == typeid(ob::RealVectorStateSpace) && space.getDimension() == 2;
}

}  // namespace

AMRRTstar::MotionPool::MotionPool(ob::SpaceInformationPtr si)
    : si_(std::move(si)), inline_states_(is_plain_plane(*si_->getStateSpace())) {}

AMRRTstar::MotionPool::~MotionPool() { release_all(); }

void AMRRTstar::MotionPool::reset(Motion* motion) const {
  motion->~Motion();
  new (motion) Motion;
  if (inline_states_) {
    motion->plane_state.values = motion->plane_values;
    motion->state = &motion->plane_state;
  } else {
    motion->state = si_->allocState();
  }
}

void AMRRTstar::MotionPool::release(Motion* motion) {
  if (!inline_states_) {
    si_->freeState(motion->state);
    motion->state = nullptr;
  }
  free_.push_back(motion);
}

AMRRTstar::Motion* AMRRTstar::MotionPool::acquire() {
  if (!free_.empty()) {
    Motion* motion = free_.back();
    free_.pop_back();
    reset(motion);
    return motion;
  }
  if (chunks_.empty() || chunks_.back().used == chunks_.back().capacity) {
    const std::size_t capacity =
        chunks_.empty() ? kFirstChunk : std::min(2 * chunks_.back().capacity, kLargestChunk);
    chunks_.push_back({std::allocator<Motion>().allocate(capacity), capacity, 0});
  }
  Chunk& chunk = chunks_.back();
  Motion* motion = chunk.motions + chunk.used++;
  new (motion) Motion;
  reset(motion);
  return motion;
}

void AMRRTstar::MotionPool::release_all() {
  for (const Chunk& chunk : chunks_) {
    for (Motion* m = chunk.motions; m != chunk.motions + chunk.used; ++m) {
      if (!inline_states_ && m->state != nullptr) si_->freeState(m->state);
      m->~Motion();
    }
    std::allocator<Motion>().deallocate(chunk.motions, chunk.capacity);
  }
  chunks_.clear();
  free_.clear();
}

}  // namespace amrrt
