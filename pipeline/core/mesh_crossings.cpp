#include "pipeline/core/mesh_crossings.h"

#include "pipeline/core/triangle_bvh.h"

#include <algorithm>
#include <limits>

namespace meshprep {

MeshCrossings find_mesh_crossings(const Mesh& m, const std::vector<std::uint8_t>* only, const std::atomic<bool>* cancel) {
  std::vector<double> positions;
  positions.reserve(3 * m.n_vertices());
  std::vector<std::uint32_t> index(m.n_vertices(), 0);
  std::uint32_t next = 0;
  for (auto v : m.vertices()) {  // live vertices only
    const Vec3& p = m.point(v);
    positions.insert(positions.end(), {p[0], p[1], p[2]});
    index[static_cast<std::size_t>(v.idx())] = next++;
  }
  std::vector<std::uint32_t> triangles;
  std::vector<FaceHandle> face_of;
  std::vector<std::uint8_t> flags;
  triangles.reserve(3 * m.n_faces());
  face_of.reserve(m.n_faces());
  for (auto f : m.faces()) {
    for (auto v : m.fv_range(f)) triangles.push_back(index[static_cast<std::size_t>(v.idx())]);
    face_of.push_back(f);
    if (only) flags.push_back((*only)[static_cast<std::size_t>(f.idx())]);
  }
  const SelfIntersections si =
      find_self_intersections(positions, triangles, std::numeric_limits<std::size_t>::max(), only ? &flags : nullptr, cancel);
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
