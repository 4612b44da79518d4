#include "tests/support/surface_checks.h"

#include <vector>

namespace meshprep::test {

SurfaceCheck check_surface(const Mesh& mesh) {
  SurfaceCheck c;
  c.faces = mesh.n_faces();
  c.vertices = mesh.n_vertices();
  c.edges = mesh.n_edges();
  for (auto eh : mesh.edges()) c.boundary_edges += mesh.is_boundary(eh);
  for (auto vh : mesh.vertices()) c.nonmanifold_vertices += !mesh.is_manifold(vh);
  c.euler = long(c.vertices) - long(c.edges) + long(c.faces);
  const double diag = bbox_diagonal(mesh);
  for (auto fh : mesh.faces()) {
    auto it = mesh.cfv_iter(fh);
    const Vec3 a = mesh.point(*it), b = mesh.point(*++it), d = mesh.point(*++it);
    c.volume += (a | (b % d)) / 6;
    const double area = 0.5 * ((b - a) % (d - a)).norm();
    c.area += area;
    c.degenerate_faces += area < 1e-12 * diag * diag;
  }
  std::vector<int> comp(mesh.n_faces(), -1);
  std::vector<int> stack;
  for (auto fh : mesh.faces()) {
    if (comp[fh.idx()] >= 0) continue;
    const int id = static_cast<int>(c.components++);
    comp[fh.idx()] = id;
    stack.push_back(fh.idx());
    while (!stack.empty()) {
      const FaceHandle f(stack.back());
      stack.pop_back();
      for (auto g : mesh.ff_range(f))
        if (comp[g.idx()] < 0) comp[g.idx()] = id, stack.push_back(g.idx());
    }
  }
  return c;
}

}  // namespace meshprep::test
