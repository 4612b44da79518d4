#include "pipeline/core/mesh_crossings.h"

#include "pipeline/core/mesh_build.h"
#include "pipeline/core/triangle_bvh.h"

#include <algorithm>

namespace meshprep {

MeshCrossings find_mesh_crossings(const Mesh& m, const std::vector<std::uint8_t>* only, const std::atomic<bool>* cancel,
                                  std::size_t max_pairs) {
  const TriangleSoup soup = to_soup(m);  // live elements, faces in m.faces() order
  std::vector<FaceHandle> face_of;
  std::vector<std::uint8_t> flags;
  face_of.reserve(m.n_faces());
  for (auto f : m.faces()) {
    face_of.push_back(f);
    if (only) flags.push_back((*only)[static_cast<std::size_t>(f.idx())]);
  }
  const SelfIntersections si = find_self_intersections(soup.positions, soup.triangles, max_pairs, only ? &flags : nullptr, cancel);
  MeshCrossings out;
  out.pairs = si.pairs;
  for (const auto& [a, b] : si.examples) {
    out.pair_faces.emplace_back(face_of[a], face_of[b]);
    out.faces.push_back(face_of[a]);
    out.faces.push_back(face_of[b]);
  }
  std::sort(out.faces.begin(), out.faces.end());
  out.faces.erase(std::unique(out.faces.begin(), out.faces.end()), out.faces.end());
  return out;
}

}  // namespace meshprep
