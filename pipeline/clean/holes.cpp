// Hole filling by ear clipping (Meisters 1975 two-ears theorem; the min-angle greedy choice as
// in Liepa 2003, "Filling holes in meshes", without his refinement/fairing): each boundary loop
// of at most max_hole_edges edges is triangulated by repeatedly cutting the ear whose smallest
// angle is largest, preferring ears that are convex and empty when projected on the loop's
// plane (Newell normal). Ears whose diagonal already exists in the mesh are never cut, so the
// fill cannot make an edge non-manifold. New faces take the region of the face they grow from.
#include "pipeline/clean/passes.h"

#include "pipeline/core/polygon.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace meshprep::clean_detail {

namespace {

// Boundary loops as lists of their halfedges (each runs from loop vertex i to i+1).
std::vector<std::vector<HalfedgeHandle>> boundary_loops(const Mesh& mesh) {
  std::vector<std::vector<HalfedgeHandle>> loops;
  std::vector<std::uint8_t> seen(mesh.n_halfedges(), 0);
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen[h.idx()]) continue;
    std::vector<HalfedgeHandle> loop;
    for (HalfedgeHandle g = h; !seen[g.idx()]; g = mesh.next_halfedge_handle(g)) {
      seen[g.idx()] = 1;
      loop.push_back(g);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

bool has_repeated_vertex(const Mesh& mesh, const std::vector<HalfedgeHandle>& loop) {
  std::vector<int> ids;
  for (auto h : loop) ids.push_back(mesh.from_vertex_handle(h).idx());
  std::sort(ids.begin(), ids.end());
  return std::adjacent_find(ids.begin(), ids.end()) != ids.end();
}

}  // namespace

std::size_t count_boundary_loops(const Mesh& mesh) { return boundary_loops(mesh).size(); }

HoleCounts fill_holes(Mesh& mesh, std::size_t max_hole_edges) {
  HoleCounts counts;
  const auto region = region_property(mesh);
  for (const auto& loop : boundary_loops(mesh)) {
    if (loop.size() < 3 || loop.size() > max_hole_edges || has_repeated_vertex(mesh, loop)) {
      ++counts.left_open;
      continue;
    }
    // Ears whose diagonal the mesh already has are never cut (no non-manifold edge); a new face
    // takes the region of the face across its first polygon edge.
    std::vector<VertexHandle> v;
    std::vector<Vec3> p;
    for (auto h : loop) {
      v.push_back(mesh.from_vertex_handle(h));
      p.push_back(mesh.point(v.back()));
    }
    std::vector<std::array<std::size_t, 3>> tris;
    const bool planned = ear_clip(p, tris, false, [&](std::size_t a, std::size_t c) {
      return v[a] != v[c] && !mesh.find_halfedge(v[a], v[c]).is_valid();
    });
    if (!planned) {
      ++counts.left_open;
      continue;
    }
    std::vector<FaceHandle> added;
    for (const auto& t : tris) {
      const FaceHandle f = mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
      if (!f.is_valid()) break;
      mesh.property(region, f) = face_region(mesh, mesh.opposite_face_handle(loop[t[0]]));
      added.push_back(f);
    }
    if (added.size() != tris.size()) {  // undo a partial fill
      for (auto f : added) mesh.delete_face(f, false);
      ++counts.left_open;
      continue;
    }
    ++counts.filled;
    counts.faces_added += added.size();
  }
  return counts;
}

}  // namespace meshprep::clean_detail
