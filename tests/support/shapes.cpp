#include "tests/support/shapes.h"

#include "pipeline/core/mesh_build.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace meshprep::test {

namespace {
std::uint32_t add_vertex(TriangleSoup& s, const Vec3& p) {
  s.positions.insert(s.positions.end(), {p[0], p[1], p[2]});
  return static_cast<std::uint32_t>(s.positions.size() / 3 - 1);
}
void add_tri(TriangleSoup& s, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  s.triangles.insert(s.triangles.end(), {a, b, c});
}
}  // namespace

TriangleSoup box(Vec3 lo, Vec3 hi, int n) {
  TriangleSoup s;
  // Six faces; each as an (n+1)^2 vertex grid. Corners and edges are shared by welding.
  struct Face { int axis; int side; };
  const Face faces[6] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}};
  for (const Face& f : faces) {
    const int u = (f.axis + 1) % 3, v = (f.axis + 2) % 3;
    std::vector<std::uint32_t> ids((n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        Vec3 p;
        p[f.axis] = f.side ? hi[f.axis] : lo[f.axis];
        p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
        p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
        ids[j * (n + 1) + i] = add_vertex(s, p);
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        std::uint32_t a = ids[j * (n + 1) + i], b = ids[j * (n + 1) + i + 1];
        std::uint32_t c = ids[(j + 1) * (n + 1) + i + 1], d = ids[(j + 1) * (n + 1) + i];
        // (u, v, axis) is right-handed, so a-b-c is counter-clockwise seen from +axis.
        if (f.side) { add_tri(s, a, b, c); add_tri(s, a, c, d); }
        else { add_tri(s, a, c, b); add_tri(s, a, d, c); }
      }
  }
  weld_exact(s);
  return s;
}

TriangleSoup cylinder(double radius, double z0, double z1, int segments, int rings) {
  TriangleSoup s;
  const double pi = std::numbers::pi;
  std::vector<std::uint32_t> ring_ids;
  for (int r = 0; r <= rings; ++r)
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * pi * k / segments;
      add_vertex(s, {radius * std::cos(a), radius * std::sin(a), z0 + (z1 - z0) * r / rings});
    }
  auto id = [&](int r, int k) { return static_cast<std::uint32_t>(r * segments + (k % segments)); };
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      add_tri(s, id(r, k), id(r, k + 1), id(r + 1, k + 1));
      add_tri(s, id(r, k), id(r + 1, k + 1), id(r + 1, k));
    }
  const std::uint32_t bottom = add_vertex(s, {0, 0, z0}), top = add_vertex(s, {0, 0, z1});
  for (int k = 0; k < segments; ++k) {
    add_tri(s, bottom, id(0, k + 1), id(0, k));
    add_tri(s, top, id(rings, k), id(rings, k + 1));
  }
  return s;
}

TriangleSoup sphere(Vec3 c, double radius, int subdivisions) {
  TriangleSoup s;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
      {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < subdivisions; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (auto& tri : f) {
      std::uint32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]), ca = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], ab, ca});
      g.push_back({tri[1], bc, ab});
      g.push_back({tri[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  for (auto& p : v) add_vertex(s, c + radius * p);
  for (auto& tri : f) add_tri(s, tri[0], tri[1], tri[2]);
  return s;
}

TriangleSoup torus(double major, double minor, int nu, int nv) {
  TriangleSoup s;
  const double pi = std::numbers::pi;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv, r = major + minor * std::cos(v);
      add_vertex(s, {r * std::cos(u), r * std::sin(u), minor * std::sin(v)});
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      add_tri(s, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add_tri(s, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return s;
}

TriangleSoup grid(double w, double h, int nx, int ny) {
  TriangleSoup s;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) add_vertex(s, {w * i / nx, h * j / ny, 0});
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      std::uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      add_tri(s, a, b, c);
      add_tri(s, a, c, d);
    }
  return s;
}

TriangleSoup keep_faces(const TriangleSoup& s, const std::function<bool(const Vec3&)>& keep) {
  TriangleSoup out;
  out.positions = s.positions;
  for (std::size_t t = 0; t < s.triangle_count(); ++t) {
    Vec3 c(0, 0, 0);
    for (int k = 0; k < 3; ++k) {
      const auto v = s.vertex(s.triangles[3 * t + k]);
      c += Vec3(v[0], v[1], v[2]) / 3;
    }
    if (keep(c)) out.triangles.insert(out.triangles.end(), {s.triangles[3 * t], s.triangles[3 * t + 1], s.triangles[3 * t + 2]});
  }
  return out;
}

TriangleSoup concat(const TriangleSoup& a, const TriangleSoup& b) {
  TriangleSoup s = a;
  const auto offset = static_cast<std::uint32_t>(a.vertex_count());
  s.positions.insert(s.positions.end(), b.positions.begin(), b.positions.end());
  for (std::uint32_t i : b.triangles) s.triangles.push_back(i + offset);
  if (!a.face_region.empty() || !b.face_region.empty()) {
    int shift = 0;  // one past a's largest region id
    for (std::size_t t = 0; t < a.triangle_count(); ++t) shift = std::max(shift, a.region(t) + 1);
    s.face_region.resize(a.triangle_count(), 0);
    for (std::size_t t = 0; t < b.triangle_count(); ++t) s.face_region.push_back(b.region(t) + shift);
    if (!a.region_names.empty() || !b.region_names.empty()) {
      s.region_names.resize(static_cast<std::size_t>(shift));
      s.region_names.insert(s.region_names.end(), b.region_names.begin(), b.region_names.end());
    }
  }
  return s;
}

Mesh to_mesh(const TriangleSoup& soup) { return build_mesh(soup); }

double mean_edge_length(const TriangleSoup& s) {
  double sum = 0;
  for (std::size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto a = s.vertex(s.triangles[3 * t + static_cast<std::size_t>(k)]);
      const auto b = s.vertex(s.triangles[3 * t + static_cast<std::size_t>((k + 1) % 3)]);
      sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
  return s.triangle_count() ? sum / double(3 * s.triangle_count()) : 0;
}

}  // namespace meshprep::test
