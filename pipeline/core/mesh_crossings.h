// Self-intersecting face pairs of a half-edge mesh (find_self_intersections, core/triangle_bvh.h,
// over its live faces), with the faces in them: for the stages that check their own work
// (clean's degenerate repair, remesh's untangling, decimate, resample_blends' crossing guard).
#pragma once

#include "pipeline/core/mesh.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace meshprep {

struct MeshCrossings {
  std::size_t pairs = 0;
  std::vector<std::pair<FaceHandle, FaceHandle>> pair_faces;  // the first max_pairs pairs
  std::vector<FaceHandle> faces;  // the faces of those pairs, sorted, each once
};

// `only` (one flag per face index, when given): just the pairs with at least one flagged face.
// `cancel`: as find_self_intersections' (a partial result once set). `max_pairs`: how many pairs
// are listed (all are counted; 0 = count only).
MeshCrossings find_mesh_crossings(const Mesh& m, const std::vector<std::uint8_t>* only = nullptr,
                                  const std::atomic<bool>* cancel = nullptr, std::size_t max_pairs = std::numeric_limits<std::size_t>::max());

// The faces of x's pairs that a stage made (each pair counted twice in the list, once per face):
// all but the pairs whose two faces both touch a vertex for which at_input_crossing(v) holds
// (one of the faces of the input's own crossings had it).
template <class AtInputCrossing>
std::vector<FaceHandle> new_crossing_faces(const Mesh& m, const MeshCrossings& x, AtInputCrossing&& at_input_crossing) {
  auto touches = [&](FaceHandle f) {
    for (auto v : m.fv_range(f))
      if (at_input_crossing(v)) return true;
    return false;
  };
  std::vector<FaceHandle> made;
  for (const auto& [f, g] : x.pair_faces)
    if (!(touches(f) && touches(g))) made.push_back(f), made.push_back(g);
  return made;
}

}  // namespace meshprep
