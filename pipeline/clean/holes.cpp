// Hole filling by ear clipping (Meisters 1975 two-ears theorem; the min-angle greedy choice as
// in Liepa 2003, "Filling holes in meshes", without his refinement/fairing): each boundary loop
// of at most max_hole_edges edges is triangulated by repeatedly cutting the ear whose smallest
// angle is largest, preferring ears that are convex and empty when projected on the loop's
// plane (Newell normal). Ears whose diagonal already exists in the mesh are never cut, so the
// fill cannot make an edge non-manifold. New faces take the region of the face they grow from.
#include "pipeline/clean/passes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace meshprep::clean_detail {

namespace {

constexpr double kInvalidEar = -std::numeric_limits<double>::infinity();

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

double angle_deg(const Vec3& u, const Vec3& v) {
  return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v)) * (180.0 / std::numbers::pi);
}

class EarClipper {
 public:
  EarClipper(const Mesh& mesh, const std::vector<HalfedgeHandle>& loop) : mesh_(mesh) {
    const std::size_t n = loop.size();
    for (auto h : loop) {
      v_.push_back(mesh.from_vertex_handle(h));
      p_.push_back(mesh.point(v_.back()));
      edge_region_.push_back(face_region(mesh, mesh.opposite_face_handle(h)));
    }
    for (std::size_t i = 0; i < n; ++i) normal_ += OpenMesh::cross(p_[i], p_[(i + 1) % n]);  // Newell
    prev_.resize(n);
    next_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      prev_[i] = (i + n - 1) % n;
      next_[i] = (i + 1) % n;
    }
  }

  struct Triangle {
    VertexHandle a, b, c;
    int region;
  };

  // Plan the triangulation; false when no valid ear is left at some point.
  bool run(std::vector<Triangle>& out) {
    std::size_t remaining = v_.size();
    std::vector<double> score(remaining);
    for (std::size_t i = 0; i < remaining; ++i) score[i] = ear_score(i, remaining);
    std::vector<std::uint8_t> alive(remaining, 1);
    while (remaining >= 3) {
      std::size_t best = 0;
      double best_score = kInvalidEar;
      for (std::size_t i = 0; i < v_.size(); ++i)
        if (alive[i] && score[i] > best_score) {
          best_score = score[i];
          best = i;
        }
      if (best_score == kInvalidEar) return false;
      const std::size_t a = prev_[best], c = next_[best];
      out.push_back({v_[a], v_[best], v_[c], edge_region_[a]});  // the new edge a->c keeps this region
      alive[best] = 0;
      next_[a] = c;
      prev_[c] = a;
      --remaining;
      if (remaining >= 3) {
        score[a] = ear_score(a, remaining);
        score[c] = ear_score(c, remaining);
      }
    }
    return true;
  }

 private:
  // Min angle of the ear at i; 1000 less when reflex or containing another loop vertex.
  double ear_score(std::size_t i, std::size_t remaining) const {
    const std::size_t a = prev_[i], c = next_[i];
    if (remaining > 3 && mesh_.find_halfedge(v_[a], v_[c]).is_valid()) return kInvalidEar;
    if (v_[a] == v_[c]) return kInvalidEar;
    const Vec3 &pa = p_[a], &pb = p_[i], &pc = p_[c];
    const double m = std::min({angle_deg(pb - pa, pc - pa), angle_deg(pc - pb, pa - pb), angle_deg(pa - pc, pb - pc)});
    const Vec3 n = OpenMesh::cross(pb - pa, pc - pa);
    bool good = OpenMesh::dot(n, normal_) > 0;
    for (std::size_t j = next_[c]; good && j != a; j = next_[j]) good = !inside(p_[j], pa, pb, pc);
    return good ? m : m - 1000;
  }
  // q inside triangle (a,b,c) seen along the loop normal (edges included).
  bool inside(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) const {
    const double s0 = OpenMesh::dot(OpenMesh::cross(b - a, q - a), normal_);
    const double s1 = OpenMesh::dot(OpenMesh::cross(c - b, q - b), normal_);
    const double s2 = OpenMesh::dot(OpenMesh::cross(a - c, q - c), normal_);
    return s0 >= 0 && s1 >= 0 && s2 >= 0;
  }

  const Mesh& mesh_;
  std::vector<VertexHandle> v_;
  std::vector<Vec3> p_;
  std::vector<int> edge_region_;  // region for the polygon edge i -> next_[i]
  std::vector<std::size_t> prev_, next_;
  Vec3 normal_{0, 0, 0};
};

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
    std::vector<EarClipper::Triangle> tris;
    if (!EarClipper(mesh, loop).run(tris)) {
      ++counts.left_open;
      continue;
    }
    std::vector<FaceHandle> added;
    for (const auto& t : tris) {
      const FaceHandle f = mesh.add_face(t.a, t.b, t.c);
      if (!f.is_valid()) break;
      mesh.property(region, f) = t.region;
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
