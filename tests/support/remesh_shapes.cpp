#include "tests/support/remesh_shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

namespace meshprep::test {

namespace {

// Signed distance to the axis-aligned box [lo, hi]^3 (negative inside).
double box_sdf(const std::array<double, 3>& p, double lo, double hi) {
  const double c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  double q[3], outside = 0, inside = -1e300;
  for (int k = 0; k < 3; ++k) {
    q[k] = std::abs(p[k] - c) - h;
    outside += std::max(q[k], 0.0) * std::max(q[k], 0.0);
    inside = std::max(inside, q[k]);
  }
  return std::sqrt(outside) + std::min(inside, 0.0);
}

}  // namespace

TriangleSoup aliased_box(double lo, double hi, int n, double offset) {
  TriangleSoup s;
  const double cell = (hi - lo) / (n - 3 - 2 * offset);
  const double origin = lo - (1.5 + offset) * cell;
  const int m = n + 1;  // nodes per axis
  auto node = [&](int i, int j, int k) { return (static_cast<long long>(k) * m + j) * m + i; };
  auto pos = [&](long long id) {
    const int i = int(id % m), j = int((id / m) % m), k = int(id / (static_cast<long long>(m) * m));
    return std::array<double, 3>{origin + i * cell, origin + j * cell, origin + k * cell};
  };
  std::map<long long, double> value_cache;
  auto value = [&](long long id) {
    auto it = value_cache.find(id);
    if (it != value_cache.end()) return it->second;
    const double v = box_sdf(pos(id), lo, hi);
    return value_cache.emplace(id, v).first->second;
  };
  std::map<std::pair<long long, long long>, std::uint32_t> edge_vertex;
  auto vertex_on = [&](long long a, long long b) {
    const auto key = std::minmax(a, b);
    auto it = edge_vertex.find({key.first, key.second});
    if (it != edge_vertex.end()) return it->second;
    // Where the segment from the inside node to the outside node leaves the box (slab clipping):
    // exactly on the surface, the leaving coordinate set to the face plane itself.
    const bool a_in = value(a) < 0;
    const auto pa = pos(a_in ? a : b), pb = pos(a_in ? b : a);
    double t = 1;
    int axis = 0;
    double plane = hi;
    for (int k = 0; k < 3; ++k) {
      const double bound = pb[k] > hi ? hi : pb[k] < lo ? lo : NAN;
      if (std::isnan(bound)) continue;
      const double tk = (bound - pa[k]) / (pb[k] - pa[k]);
      if (tk < t) t = tk, axis = k, plane = bound;
    }
    std::array<double, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = pa[k] + t * (pb[k] - pa[k]);
    p[axis] = plane;
    const auto id = static_cast<std::uint32_t>(s.positions.size() / 3);
    s.positions.insert(s.positions.end(), {p[0], p[1], p[2]});
    edge_vertex.emplace(std::make_pair(key.first, key.second), id);
    return id;
  };
  auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const std::array<double, 3>& outward) {
    const double* P = s.positions.data();
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) u[k] = P[3 * b + k] - P[3 * a + k], v[k] = P[3 * c + k] - P[3 * a + k];
    const double nrm[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double d = nrm[0] * outward[0] + nrm[1] * outward[1] + nrm[2] * outward[2];
    if (d >= 0) s.triangles.insert(s.triangles.end(), {a, b, c});
    else s.triangles.insert(s.triangles.end(), {a, c, b});
  };
  // Cube corners 0..7 (bit 0 = x, 1 = y, 2 = z); six tetrahedra around the diagonal 0-7.
  static const int tets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        long long corner[8];
        for (int c = 0; c < 8; ++c) corner[c] = node(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        for (const auto& t : tets) {
          long long in[4], out[4];
          int ni = 0, no = 0;
          for (int c = 0; c < 4; ++c) {
            const long long id = corner[t[c]];
            if (value(id) < 0) in[ni++] = id;
            else out[no++] = id;
          }
          if (ni == 0 || no == 0) continue;
          // Outward direction: from the inside nodes' centroid to the outside nodes' centroid.
          std::array<double, 3> ci{0, 0, 0}, co{0, 0, 0}, dir;
          for (int c = 0; c < ni; ++c) { const auto p = pos(in[c]); for (int d = 0; d < 3; ++d) ci[d] += p[d] / ni; }
          for (int c = 0; c < no; ++c) { const auto p = pos(out[c]); for (int d = 0; d < 3; ++d) co[d] += p[d] / no; }
          for (int d = 0; d < 3; ++d) dir[d] = co[d] - ci[d];
          if (ni == 1 || no == 1) {
            const long long apex = ni == 1 ? in[0] : out[0];
            const long long* others = ni == 1 ? out : in;
            emit(vertex_on(apex, others[0]), vertex_on(apex, others[1]), vertex_on(apex, others[2]), dir);
          } else {
            // Two in, two out: a quad through the four crossing edges, split into two triangles.
            const std::uint32_t a = vertex_on(in[0], out[0]), b = vertex_on(in[0], out[1]);
            const std::uint32_t c = vertex_on(in[1], out[1]), d = vertex_on(in[1], out[0]);
            emit(a, b, c, dir);
            emit(a, c, d, dir);
          }
        }
      }
  return s;
}

}  // namespace meshprep::test
