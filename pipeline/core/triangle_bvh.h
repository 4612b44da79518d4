// A flat bounding-volume hierarchy over triangles (faces sorted along a Morton curve, balanced
// binary tree over that order, double boxes) and the self-intersection test built on it.
// Embree serves distance queries; this BVH exists for box-overlap queries between faces of the
// same mesh, which need the mesh's own connectivity to skip neighbours.
#pragma once

#include "pipeline/core/mesh.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <utility>
#include <vector>

namespace meshprep {

struct Aabb {
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  void grow(const Vec3& p) {
    lo.minimize(p);
    hi.maximize(p);
  }
  bool overlaps(const Aabb& o) const {
    return lo[0] <= o.hi[0] && o.lo[0] <= hi[0] && lo[1] <= o.hi[1] && o.lo[1] <= hi[1] && lo[2] <= o.hi[2] &&
           o.lo[2] <= hi[2];
  }
};

class TriangleBvh {
 public:
  // positions: x y z per vertex; triangles: 3 indices per face (must be in range).
  TriangleBvh(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles);

  std::size_t face_count() const { return face_boxes_.size(); }
  const Aabb& face_box(std::uint32_t f) const { return face_boxes_[f]; }

  // fn(face) for every face whose box overlaps `box`. No allocation; safe to call concurrently.
  template <class Fn>
  void for_each_overlap(const Aabb& box, Fn&& fn) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!n.box.overlaps(box)) continue;
      if (n.count > 0) {
        for (std::uint32_t i = 0; i < n.count; ++i) {
          const std::uint32_t f = order_[n.first + i];
          if (face_boxes_[f].overlaps(box)) fn(f);
        }
      } else {
        stack[top++] = n.first;      // left child
        stack[top++] = n.first + 1;  // right child (children are stored adjacently)
      }
    }
  }

 private:
  struct Node {
    Aabb box;
    std::uint32_t first = 0;  // leaf: offset into order_; inner: index of the left child
    std::uint32_t count = 0;  // leaf: number of faces; inner: 0
  };
  void build_node(std::uint32_t node, std::uint32_t begin, std::uint32_t end);
  std::vector<Aabb> face_boxes_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

// True when triangles p and q cross or touch along a segment longer than `eps` (a length), or
// overlap with positive area when coplanar. Point contact does not count. Vertices shared by index
// are described by the caller through find_self_intersections; this is the general test.
bool triangles_cross(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, double eps);

struct SelfIntersections {
  std::size_t pairs = 0;                                          // face pairs whose interiors cross
  std::vector<std::pair<std::uint32_t, std::uint32_t>> examples;  // the first few pairs (i < j)
};

// All pairs of faces that intersect other than along their shared edge / vertex. Faces sharing
// an edge count only when they fold onto each other (coplanar, opposite vertices on the same
// side); faces sharing one vertex count when the edge opposite it in one crosses the other, or
// they overlap coplanar-ly. Runs in parallel over faces. `only`: just the pairs with at least
// one marked face (one flag per face).
// `cancel` (when given): the search stops early once it is set (its result is then partial; the
// caller throws Cancelled).
SelfIntersections find_self_intersections(const std::vector<double>& positions,
                                          const std::vector<std::uint32_t>& triangles,
                                          std::size_t max_examples = 16, const std::vector<std::uint8_t>* only = nullptr,
                                          const std::atomic<bool>* cancel = nullptr);

}  // namespace meshprep
