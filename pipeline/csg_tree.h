// The CSG solid of a job (`input.csg`): a plain data tree of primitives and operations, read by
// config/csg_parse.h, extracted by the `isosurface` stage (isosurface.h) and evaluated by
// pipeline/csg.h (bounds, point membership, measurement against the exact surface).
// Header-only on purpose: config/ links only the core.
//
// Conventions (all lengths in input units, all angles in degrees):
//   transform: p_parent = translate + R · (S ⊙ p_child), with S the per-axis scale (> 0) and
//     R = Rz(rz) · Ry(ry) · Rx(rx) for rotate_deg = [rx, ry, rz]: the child is rotated first
//     about the x axis, then about the (fixed, parent-frame) y axis, then about z — extrinsic
//     xyz Euler angles, right-handed (a positive angle turns counter-clockwise looking down the
//     axis towards the origin).
//   milling: the tool axis is +z in the milling node's frame; every path point is the tool tip
//     (the lowest point of the tool). A ball tool of radius r is a hemisphere of radius r
//     (centre r above the tip) under a cylindrical shank of radius r ending flat `length` above
//     the tip; a flat tool is the flat-ended cylinder of radius r from the tip to `length` above
//     it. The node is the union, over the path's segments, of the tool swept along the segment.
//   difference: the first child minus the union of the others.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"

#include <memory>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace meshprep {

namespace csg {

struct Sphere {
  Vec3 center{0, 0, 0};
  double radius = 1;  // > 0
};

struct Box {
  Vec3 min{0, 0, 0}, max{1, 1, 1};  // min <= max per axis, positive volume
};

// Capped (flat-ended) cylinder around the segment a-b.
struct Cylinder {
  Vec3 a{0, 0, 0}, b{0, 0, 1};
  double radius = 1;  // > 0; a != b
};

// All points within `radius` of the segment a-b (a == b gives a sphere).
struct Capsule {
  Vec3 a{0, 0, 0}, b{0, 0, 1};
  double radius = 1;  // > 0
};

// Ring torus: the tube of radius minor_radius around the circle of radius major_radius in the
// plane through `center` normal to `axis`.
struct Torus {
  Vec3 center{0, 0, 0};
  Vec3 axis{0, 0, 1};        // nonzero; normalised by the evaluator
  double major_radius = 2;   // > minor_radius
  double minor_radius = 0.5; // > 0
};

// A closed triangle mesh read from `path` (relative to the job file); the job runner fills
// `soup` before evaluation. Inside = odd number of crossings (parity), so it must be watertight.
struct MeshSolid {
  std::string path;
  std::shared_ptr<const TriangleSoup> soup;
};

struct MillingTool {
  enum class Type { Ball, Flat };
  Type type = Type::Ball;
  double radius = 1;   // > 0
  double length = 10;  // > 0; for a ball tool >= 2 * radius (the whole ball is below the shank's top)
};

struct Milling {
  MillingTool tool;
  std::vector<Vec3> path;  // tool tip positions, >= 2 points
};

struct Node;

struct Union {
  std::vector<Node> children;  // >= 1
};
struct Intersection {
  std::vector<Node> children;  // >= 1
};
struct Difference {
  std::vector<Node> children;  // first minus the rest, >= 1
};
struct Transform {
  Vec3 translate{0, 0, 0};
  Vec3 rotate_deg{0, 0, 0};  // extrinsic x, then y, then z (see the top of this file)
  Vec3 scale{1, 1, 1};       // per axis, > 0 (a scalar in the job sets all three)
  std::vector<Node> child;   // exactly one
};

struct Node {
  std::variant<Sphere, Box, Cylinder, Capsule, Torus, MeshSolid, Milling, Union, Intersection, Difference, Transform> v;
};

// Calls fn(node) for every node of the subtree in pre-order; N is Node or const Node (the job
// runner fills every MeshSolid::soup this way).
template <class N, class Fn>
void for_each_node(N& node, Fn&& fn) {
  fn(node);
  std::visit(
      [&](auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Union> || std::is_same_v<T, Intersection> || std::is_same_v<T, Difference>) {
          for (auto& k : x.children) for_each_node(k, fn);
        } else if constexpr (std::is_same_v<T, Transform>) {
          for (auto& k : x.child) for_each_node(k, fn);
        }
      },
      node.v);
}

// Calls fn(mesh) for every mesh primitive of the subtree, in pre-order (MeshSolid or const
// MeshSolid, as N is): what the job parser resolves, the runner loads and the job hash covers.
template <class N, class Fn>
void for_each_mesh(N& node, Fn&& fn) {
  for_each_node(node, [&](auto& n) {
    if (auto* m = std::get_if<MeshSolid>(&n.v)) fn(*m);
  });
}

}  // namespace csg

struct CsgTree {
  csg::Node root;
};

}  // namespace meshprep
