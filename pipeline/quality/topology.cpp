// Topology / CFD readiness: element counts, face-connected components (union-find), boundary
// loops, non-manifold configurations, Euler characteristic and genus of closed components,
// enclosed volume (divergence theorem: sum of signed tetrahedra to a centre), and face pairs
// that intersect (BVH, pipeline/core/triangle_bvh.h).
//
// A halfedge mesh cannot hold an edge with three faces, so mesh building splits such edges and
// vertices into copies at the same position. Edges are therefore counted by the positions of
// their ends, as OpenFOAM's surfaceCheck does: boundary edges have one face, and the parts are
// the faces connected through any edge (the halfedge mesh's components, cut at non-manifold
// edges, are surfaceCheck's zones); an edge is non-manifold when its endpoint *positions* are shared by
// more than two faces; a vertex is non-manifold when its one-ring has more than one boundary
// gap (several fans), and every position held by several vertices counts once as a
// non-manifold vertex (split fans, or an unwelded seam — both illegal for CFD).
#include "pipeline/core/triangle_bvh.h"
#include "pipeline/quality/detail.h"

#include <algorithm>
#include <numeric>

namespace meshprep::quality_detail {

namespace {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

FaceHandle any_face(const Mesh& mesh, VertexHandle v) {
  for (auto h : mesh.voh_range(v))
    if (!mesh.is_boundary(h)) return mesh.face_handle(h);
  return FaceHandle();
}

std::size_t count_boundary_loops(const Mesh& mesh) {
  std::vector<std::uint8_t> seen(mesh.n_halfedges(), 0);
  std::size_t loops = 0;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen[h.idx()]) continue;
    ++loops;
    HalfedgeHandle c = h;
    for (std::size_t steps = 0; steps < mesh.n_halfedges() && !seen[c.idx()]; ++steps) {
      seen[c.idx()] = 1;
      c = mesh.next_halfedge_handle(c);
    }
  }
  return loops;
}

struct GeometricCounts {
  bool computed = false;             // false: no coincident vertices, the halfedge mesh is the truth
  std::size_t shared_positions = 0;  // positions held by more than one vertex
  std::size_t nonmanifold_edges = 0; // edges (by position) with more than two faces
  std::size_t boundary_edges = 0;    // edges (by position) with one face
  std::size_t parts = 0;             // faces connected through edges (by position), whatever their number of faces
};

// See the file comment.
GeometricCounts geometric_nonmanifold(const FlatMesh& flat) {
  GeometricCounts out;
  const std::size_t nv = flat.vertex_count();
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](std::uint32_t a, std::uint32_t b) {
    const double* pa = &flat.positions[3 * a];
    const double* pb = &flat.positions[3 * b];
    return std::lexicographical_compare(pa, pa + 3, pb, pb + 3);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> canon(nv);
  std::size_t distinct = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    if (i > 0 && less(order[i - 1], order[i])) ++distinct;
    else if (i > 0 && (i == 1 || less(order[i - 2], order[i - 1]))) ++out.shared_positions;
    canon[order[i]] = static_cast<std::uint32_t>(distinct);
  }
  if (nv == 0 || distinct + 1 == nv) return out;  // no coincident vertices: the halfedge mesh is the truth
  out.computed = true;
  struct Key {
    std::uint64_t edge;
    std::uint32_t face;
  };
  std::vector<Key> keys;
  keys.reserve(flat.triangles.size());
  for (std::size_t i = 0; i < flat.triangles.size(); ++i) {
    const std::uint32_t a = canon[flat.triangles[i]], b = canon[flat.triangles[3 * (i / 3) + (i % 3 + 1) % 3]];
    if (a == b) continue;  // a collapsed triangle's zero-length edge
    keys.push_back({(std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), static_cast<std::uint32_t>(i / 3)});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) { return x.edge < y.edge; });
  UnionFind uf(flat.face_count());
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    while (j < keys.size() && keys[j].edge == keys[i].edge) uf.unite(keys[i].face, keys[j].face), ++j;
    out.nonmanifold_edges += j - i > 2;
    out.boundary_edges += j - i == 1;
    i = j;
  }
  for (std::uint32_t f = 0; f < flat.face_count(); ++f) out.parts += uf.find(f) == f;
  return out;
}

void components_and_euler(const Mesh& mesh, const FlatMesh& flat, TopologyReport& r) {
  UnionFind uf(flat.face_count());
  for (auto e : mesh.edges())
    if (!mesh.is_boundary(e))
      uf.unite(flat.face_of_handle[mesh.face_handle(mesh.halfedge_handle(e, 0)).idx()],
               flat.face_of_handle[mesh.face_handle(mesh.halfedge_handle(e, 1)).idx()]);
  std::vector<std::uint32_t> comp(flat.face_count());
  std::vector<std::uint32_t> root_index(flat.face_count(), ~0u);
  for (std::uint32_t f = 0; f < flat.face_count(); ++f) {
    const std::uint32_t root = uf.find(f);
    if (root_index[root] == ~0u) root_index[root] = static_cast<std::uint32_t>(r.components++);
    comp[f] = root_index[root];
  }
  std::vector<long long> chi(r.components, 0);
  std::vector<std::uint8_t> open(r.components, 0);
  for (std::uint32_t f = 0; f < flat.face_count(); ++f) ++chi[comp[f]];
  for (auto e : mesh.edges()) {
    HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    if (mesh.is_boundary(h)) h = mesh.opposite_halfedge_handle(h);
    if (mesh.is_boundary(h)) continue;  // an edge without faces belongs to no component
    const std::uint32_t c = comp[flat.face_of_handle[mesh.face_handle(h).idx()]];
    --chi[c];
    if (mesh.is_boundary(e)) open[c] = 1;
  }
  for (auto v : mesh.vertices()) {
    const FaceHandle f = any_face(mesh, v);
    if (f.is_valid()) ++chi[comp[flat.face_of_handle[f.idx()]]];
  }
  for (std::size_t c = 0; c < r.components; ++c) {
    r.euler_characteristic += chi[c];
    if (open[c]) continue;
    ++r.closed_components;
    r.genus += (2 - chi[c]) / 2;
  }
}

double enclosed_volume(const FlatMesh& flat) {
  Vec3 centre(0, 0, 0);
  for (std::uint32_t v = 0; v < flat.vertex_count(); ++v) centre += flat.vertex(v);
  if (flat.vertex_count() > 0) centre /= static_cast<double>(flat.vertex_count());
  double six_v = 0;
  for (std::size_t f = 0; f < flat.face_count(); ++f)
    six_v += OpenMesh::dot(flat.corner(f, 0) - centre, OpenMesh::cross(flat.corner(f, 1) - centre, flat.corner(f, 2) - centre));
  return six_v / 6.0;
}

}  // namespace

TopologyReport topology(const Mesh& mesh, const FlatMesh& flat, const QualityParams& params, Context& ctx) {
  TopologyReport r;
  r.vertices = flat.vertex_count();
  r.faces = flat.face_count();
  for (auto e : mesh.edges()) {
    ++r.edges;
    r.boundary_edges += mesh.is_boundary(e);
  }
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) {
      ++r.isolated_vertices;
      continue;
    }
    int gaps = 0;
    for (auto h : mesh.voh_range(v)) gaps += mesh.is_boundary(h);
    r.nonmanifold_vertices += gaps > 1;
  }
  r.boundary_loops = count_boundary_loops(mesh);
  const GeometricCounts geo = geometric_nonmanifold(flat);
  r.nonmanifold_edges = geo.nonmanifold_edges;
  r.nonmanifold_vertices += geo.shared_positions;
  components_and_euler(mesh, flat, r);
  // By position, as surfaceCheck counts: the cut copies of a non-manifold edge are not boundary.
  r.connected_parts = r.components;
  if (geo.computed) r.boundary_edges = geo.boundary_edges, r.connected_parts = geo.parts;
  r.closed = r.faces > 0 && r.boundary_edges == 0 && r.nonmanifold_edges == 0;
  r.manifold = r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0;
  if (r.closed) r.volume = enclosed_volume(flat);
  ctx.check_cancel();
  if (params.self_intersections) {
    const SelfIntersections si = find_self_intersections(flat.positions, flat.triangles, params.max_examples, nullptr, ctx.cancel_flag());
    ctx.check_cancel();
    r.self_intersections_checked = true;
    r.self_intersecting_pairs = si.pairs;
    r.self_intersection_examples = si.examples;
  }
  return r;
}

}  // namespace meshprep::quality_detail
