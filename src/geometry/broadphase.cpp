#include "geometry/broadphase.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace amrrt::geometry {

Broadphase::Broadphase(const std::vector<Box2>& boxes) {
  if (boxes.size() >= kInner / 2) throw std::length_error("Broadphase: too many boxes");
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<fcl::CollisionObjectd*> registered;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    // A flat slab over the box: the tree keeps its AABB, which is all the broadphase reads.
    // Grown by a few ulps of the coordinates: centre +- size / 2 rounds, and the tree's box must
    // contain the given one (a query touching it exactly must still find it).
    const Vec2 ulps = 8.0 * std::numeric_limits<double>::epsilon() *
                      (boxes[i].lo.cwiseAbs() + boxes[i].hi.cwiseAbs() + Vec2::Constant(1e-300));
    const Vec2 size = (boxes[i].hi - boxes[i].lo + 2.0 * ulps).cwiseMax(Vec2::Constant(1e-12));
    const Vec2 centre = 0.5 * (boxes[i].lo + boxes[i].hi);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
    objects.push_back(
        std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(size.x(), size.y(), 1.0), tf));
    objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
    registered.push_back(objects.back().get());
  }
  fcl::DynamicAABBTreeCollisionManagerd manager;
  manager.registerObjects(registered);
  manager.setup();

  const auto box_of = [](const fcl::AABBd& bv) {
    Box2 b;
    b.lo = Vec2(bv.min_.x(), bv.min_.y());
    b.hi = Vec2(bv.max_.x(), bv.max_.y());
    return b;
  };
  for (const auto& object : objects) boxes_.push_back(box_of(object->getAABB()));

  // Pre-order, FCL's children[1] first (the order its tree was walked in before): each node is
  // written when reached, and its `second` when that child is.
  using FclNode = fcl::detail::NodeBase<fcl::AABBd>;
  const FclNode* root = manager.getTree().getRoot();
  if (root == nullptr) return;
  struct Pending {
    const FclNode* node;
    std::uint32_t parent;  // the inner node whose second child this is (kInner: none)
    std::size_t depth;     // inner nodes above it
  };
  std::vector<Pending> stack{{root, kInner, 0}};
  while (!stack.empty()) {
    const Pending next = stack.back();
    stack.pop_back();
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    if (next.parent != kInner) nodes_[next.parent].second = index;
    Node node;
    node.box = box_of(next.node->bv);
    if (next.node->isLeaf()) {
      const auto* object = static_cast<const fcl::CollisionObjectd*>(next.node->data);
      node.entry = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(object->getUserData()));
      node.end = index + 1;
    } else {
      depth_ = std::max(depth_, next.depth + 1);
      stack.push_back({next.node->children[0], index, next.depth + 1});
      stack.push_back({next.node->children[1], kInner, next.depth + 1});
    }
    nodes_.push_back(node);
  }
  // Ends, from the last node back: a leaf's is set; an inner node's is its second child's.
  for (std::size_t i = nodes_.size(); i-- > 0;)
    if (nodes_[i].entry == kInner) nodes_[i].end = nodes_[nodes_[i].second].end;
}

}  // namespace amrrt::geometry
