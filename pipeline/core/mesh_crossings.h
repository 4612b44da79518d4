// Self-intersecting face pairs of a half-edge mesh (find_self_intersections, core/triangle_bvh.h,
// over its live faces), with the faces in them: for the stages that check their own work
// (clean's degenerate repair, remesh's untangling).
#pragma once

#include "pipeline/core/mesh.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace meshprep {

struct MeshCrossings {
  std::size_t pairs = 0;
  std::vector<std::pair<FaceHandle, FaceHandle>> pair_faces;  // every pair
  std::vector<FaceHandle> faces;  // the faces of all crossing pairs, sorted, each once
};

// `only` (one flag per face index, when given): just the pairs with at least one flagged face.
// `cancel`: as find_self_intersections' (a partial result once set).
MeshCrossings find_mesh_crossings(const Mesh& m, const std::vector<std::uint8_t>* only = nullptr,
                                  const std::atomic<bool>* cancel = nullptr);

}  // namespace meshprep
