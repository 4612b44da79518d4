// Soup -> halfedge mesh without losing faces. OpenMesh's add_face refuses "complex" edges and
// vertices, so the soup is first cut into manifold pieces: an edge is kept only when exactly two
// triangles walk it in opposite directions (or one: boundary); then, per vertex, the corners
// are grouped into fans connected through kept edges (union-find over corners) and every fan
// after the first gets its own copy of the vertex. This is the usual "cut and split" step of
// robust mesh repair (e.g. Gueziec et al. 2001, Cutting and stitching); all flat arrays, O(n).
#include "pipeline/core/mesh_build.h"

#include "pipeline/core/error.h"

#include <algorithm>
#include <limits>
#include <string>

namespace meshprep {

namespace {

inline std::uint32_t next_in_face(std::uint32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }

// Union-find with path halving; flat array, no recursion.
struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

void check_sizes(const TriangleSoup& soup) {
  if (soup.triangles.size() % 3 != 0)
    throw Error(ExitCode::InvalidInput, "mesh_build", "triangle index array length is not a multiple of 3");
  if (soup.positions.size() % 3 != 0)
    throw Error(ExitCode::InvalidInput, "mesh_build", "position array length is not a multiple of 3");
  if (soup.triangles.size() >= std::numeric_limits<std::uint32_t>::max() ||
      soup.vertex_count() >= std::numeric_limits<std::uint32_t>::max() / 2)
    throw Error(ExitCode::ResourceLimit, "mesh_build", "more than 1.4 billion triangles or 2 billion vertices");
  if (!soup.face_region.empty() && soup.face_region.size() != soup.triangle_count())
    throw Error(ExitCode::InvalidInput, "mesh_build", "face_region has " + std::to_string(soup.face_region.size()) +
                                                          " entries for " + std::to_string(soup.triangle_count()) + " triangles");
}

// Sort one bucket of (other endpoint, halfedge) pairs by other endpoint; buckets are small
// (about the valence), so insertion sort, with std::sort for the rare huge fan.
void sort_bucket(std::uint32_t* other, std::uint32_t* he, std::size_t n) {
  if (n > 32) {
    std::vector<std::uint64_t> tmp(n);
    for (std::size_t i = 0; i < n; ++i) tmp[i] = (std::uint64_t{other[i]} << 32) | he[i];
    std::sort(tmp.begin(), tmp.end());
    for (std::size_t i = 0; i < n; ++i) {
      other[i] = static_cast<std::uint32_t>(tmp[i] >> 32);
      he[i] = static_cast<std::uint32_t>(tmp[i]);
    }
    return;
  }
  for (std::size_t i = 1; i < n; ++i) {
    const std::uint32_t o = other[i], h = he[i];
    std::size_t j = i;
    for (; j > 0 && (other[j - 1] > o || (other[j - 1] == o && he[j - 1] > h)); --j) {
      other[j] = other[j - 1];
      he[j] = he[j - 1];
    }
    other[j] = o;
    he[j] = h;
  }
}

}  // namespace

EdgeMates pair_edges(const TriangleSoup& soup) {
  check_sizes(soup);
  const std::size_t n = soup.vertex_count(), m = soup.triangle_count();
  const std::uint32_t* tri = soup.triangles.data();
  EdgeMates em;
  em.mate.assign(3 * m, kNoMate);
  em.valid.assign(m, 1);
  for (std::size_t t = 0; t < m; ++t) {
    const std::uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    if (a >= n || b >= n || c >= n)
      throw Error(ExitCode::InvalidInput, "mesh_build",
                  "triangle " + std::to_string(t) + " has a vertex index past the " + std::to_string(n) + " vertices");
    if (a == b || b == c || a == c) {
      em.valid[t] = 0;
      ++em.invalid_faces;
    }
  }
  // Bucket halfedges by their smaller endpoint (counting sort), then sort each bucket.
  std::vector<std::uint32_t> offset(n + 1, 0);
  for (std::size_t h = 0; h < 3 * m; ++h)
    if (em.valid[h / 3]) ++offset[std::min(tri[h], tri[next_in_face(static_cast<std::uint32_t>(h))]) + 1];
  for (std::size_t v = 0; v < n; ++v) offset[v + 1] += offset[v];
  std::vector<std::uint32_t> other(offset[n]), he(offset[n]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::uint32_t h = 0; h < 3 * m; ++h) {
      if (!em.valid[h / 3]) continue;
      const std::uint32_t a = tri[h], b = tri[next_in_face(h)];
      const std::uint32_t slot = fill[std::min(a, b)]++;
      other[slot] = std::max(a, b);
      he[slot] = h;
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    const std::size_t b = offset[v], e = offset[v + 1];
    if (e - b > 1) sort_bucket(&other[b], &he[b], e - b);
    for (std::size_t i = b; i < e;) {
      std::size_t j = i + 1;
      while (j < e && other[j] == other[i]) ++j;
      ++em.edges;
      if (j - i == 1) {
        ++em.boundary_edges;
      } else if (j - i == 2) {
        em.mate[he[i]] = he[i + 1];
        em.mate[he[i + 1]] = he[i];
        if (tri[he[i]] == tri[he[i + 1]]) ++em.same_direction_edges;
      } else {
        ++em.crowded_edges;
      }
      i = j;
    }
  }
  return em;
}

namespace {

// Corner c (= halfedge c, which starts at it) of every valid triangle gets a mesh vertex id:
// the soup vertex for the first fan around it, a fresh copy for every further fan.
std::vector<std::uint32_t> fan_vertices(const TriangleSoup& soup, const EdgeMates& em,
                                        std::vector<std::uint32_t>& copy_of) {
  const std::size_t n = soup.vertex_count(), corners = soup.triangles.size();
  const std::uint32_t* tri = soup.triangles.data();
  UnionFind uf(corners);
  for (std::uint32_t h = 0; h < corners; ++h) {
    const std::uint32_t g = em.mate[h];
    if (g == kNoMate || g < h || tri[g] == tri[h]) continue;  // cut: boundary, crowded or same direction
    uf.unite(h, next_in_face(g));
    uf.unite(next_in_face(h), g);
  }
  constexpr std::uint32_t kUnset = 0xffffffffu;
  std::vector<std::uint32_t> root_vertex(corners, kUnset), corner_vertex(corners, kUnset);
  std::vector<std::uint8_t> used(n, 0);
  for (std::uint32_t c = 0; c < corners; ++c) {
    if (!em.valid[c / 3]) continue;
    const std::uint32_t r = uf.find(c);
    if (root_vertex[r] == kUnset) {
      const std::uint32_t v = tri[c];
      if (!used[v]) {
        used[v] = 1;
        root_vertex[r] = v;
      } else {
        root_vertex[r] = static_cast<std::uint32_t>(n + copy_of.size());
        copy_of.push_back(v);
      }
    }
    corner_vertex[c] = root_vertex[r];
  }
  return corner_vertex;
}

// add_face would refuse this triangle: a halfedge already has a face, or a vertex is already
// surrounded by faces. Checked up front so OpenMesh does not print errors for expected cases.
bool would_be_refused(const Mesh& mesh, const VertexHandle v[3]) {
  for (int k = 0; k < 3; ++k) {
    if (!mesh.is_isolated(v[k]) && !mesh.is_boundary(v[k])) return true;
    const HalfedgeHandle h = mesh.find_halfedge(v[k], v[(k + 1) % 3]);
    if (h.is_valid() && !mesh.is_boundary(h)) return true;
  }
  return false;
}

// Unit normal from the soup's flat arrays (cache-hot while adding the face); zero when degenerate.
Vec3 face_normal(const double* p, const std::uint32_t* t) {
  const Vec3 a(p + 3 * t[0]), b(p + 3 * t[1]), c(p + 3 * t[2]);
  Vec3 n = OpenMesh::cross(b - a, c - a);
  const double len = n.norm();
  return len > 0 ? n / len : Vec3(0, 0, 0);
}

}  // namespace

Mesh build_mesh(const TriangleSoup& soup, BuildStats* stats) {
  const EdgeMates em = pair_edges(soup);
  const std::size_t n = soup.vertex_count(), m = soup.triangle_count();
  std::vector<std::uint32_t> copy_of;
  const std::vector<std::uint32_t> corner_vertex = fan_vertices(soup, em, copy_of);

  Mesh mesh;
  mesh.reserve(n + copy_of.size(), 3 * (m - em.invalid_faces) / 2 + em.boundary_edges, m - em.invalid_faces);
  const double* p = soup.positions.data();
  for (std::size_t v = 0; v < n; ++v) mesh.add_vertex(Vec3(p[3 * v], p[3 * v + 1], p[3 * v + 2]));
  for (std::uint32_t v : copy_of) mesh.add_vertex(Vec3(p[3 * v], p[3 * v + 1], p[3 * v + 2]));

  const auto region = region_property(mesh);
  region_names(mesh) = soup.region_names;
  BuildStats st;
  st.faces_in = m;
  st.invalid_faces_skipped = em.invalid_faces;
  st.nonmanifold_edges = em.crowded_edges + em.same_direction_edges;
  st.vertices_split = copy_of.size();
  for (std::size_t t = 0; t < m; ++t) {
    if (!em.valid[t]) continue;
    VertexHandle v[3];
    for (int k = 0; k < 3; ++k) v[k] = VertexHandle(static_cast<int>(corner_vertex[3 * t + k]));
    // Only a face on a cut (or boundary) edge can meet a halfedge or vertex already closed by
    // another face of the same fan; all others skip the valence-cost check.
    bool on_cut_edge = false;
    for (std::size_t h = 3 * t; h < 3 * t + 3; ++h)
      on_cut_edge |= em.mate[h] == kNoMate || soup.triangles[em.mate[h]] == soup.triangles[h];
    FaceHandle f;
    if (!on_cut_edge || !would_be_refused(mesh, v)) f = mesh.add_face(v[0], v[1], v[2]);
    if (!f.is_valid()) {
      // Still refused (a fan closing onto itself through a cut edge): give it its own vertices.
      for (int k = 0; k < 3; ++k) v[k] = mesh.add_vertex(Vec3(mesh.point(v[k])));
      f = mesh.add_face(v[0], v[1], v[2]);
      if (!f.is_valid())
        throw Error(ExitCode::Processing, "mesh_build", "triangle " + std::to_string(t) + " refused with its own vertices");
      ++st.faces_isolated;
    }
    mesh.property(region, f) = soup.region(t);
    mesh.set_normal(f, face_normal(p, &soup.triangles[3 * t]));
    ++st.faces_added;
  }
  if (stats) *stats = st;
  return mesh;
}

TriangleSoup to_soup(const Mesh& mesh) {
  TriangleSoup soup;
  std::vector<std::uint32_t> index(mesh.n_vertices(), 0xffffffffu);
  soup.positions.reserve(3 * mesh.n_vertices());
  std::uint32_t next = 0;
  for (auto v : mesh.vertices()) {  // skips deleted vertices
    const Vec3& q = mesh.point(v);
    soup.positions.insert(soup.positions.end(), {q[0], q[1], q[2]});
    index[v.idx()] = next++;
  }
  OpenMesh::FPropHandleT<int> region;
  const bool has_region = mesh.get_property_handle(region, kFaceRegion);
  soup.triangles.reserve(3 * mesh.n_faces());
  for (auto f : mesh.faces()) {
    for (auto v : mesh.fv_range(f)) soup.triangles.push_back(index[v.idx()]);
    soup.face_region.push_back(has_region ? mesh.property(region, f) : 0);
  }
  soup.region_names = region_names(mesh);
  return soup;
}

}  // namespace meshprep
