// Filleted shapes with exact blends (blend_shapes.h).
#include "tests/support/blend_shapes.h"

#include "pipeline/core/mesh_build.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace meshprep::test {
namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

// Rotation by `angle` about unit `axis` (Rodrigues), then a shift.
Vec3 rigid(const Vec3& p, const Vec3& axis, double angle, const Vec3& shift) {
  const double c = std::cos(angle), s = std::sin(angle);
  return p * c + OpenMesh::cross(axis, p) * s + axis * OpenMesh::dot(axis, p) * (1 - c) + shift;
}

void transform(TriangleSoup& s, const Vec3& axis, double angle, const Vec3& shift) {
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const Vec3 p = rigid(Vec3(s.positions[3 * i], s.positions[3 * i + 1], s.positions[3 * i + 2]), axis, angle, shift);
    for (int k = 0; k < 3; ++k) s.positions[3 * i + static_cast<std::size_t>(k)] = p[k];
  }
}

// A box [-a, a]^3 grown by r (Minkowski sum with a ball): exact quarter-cylinder fillets of radius
// r on the 12 edges (a regular 4k-gon profile, 2k segments per quarter as OpenSCAD's $fn = 8k)
// and exact sphere octants on the corners. Each face of the cube [-(a+r), a+r]^3 is a grid P,
// mapped to C + r (P - C)/|P - C| with C = P clamped to the inner box; fillet samples at
// a + r tan(α_j) make the profile angles uniform. `m` segments across the flat part.
TriangleSoup rounded_box(double a, double r, int k, int m) {
  std::vector<double> g;
  for (int j = k; j >= 1; --j) g.push_back(-a - r * std::tan(kPi / 4 * j / k));
  for (int j = 0; j <= m; ++j) g.push_back(-a + 2 * a * j / m);
  for (int j = 1; j <= k; ++j) g.push_back(a + r * std::tan(kPi / 4 * j / k));
  g.front() = -(a + r), g.back() = a + r;
  const int n = static_cast<int>(g.size());
  TriangleSoup s;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      const auto base = static_cast<std::uint32_t>(s.vertex_count());
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Vec3 p;
          p[axis] = sign * (a + r), p[ua] = g[static_cast<std::size_t>(i)], p[va] = g[static_cast<std::size_t>(j)];
          Vec3 c;
          for (int d = 0; d < 3; ++d) c[d] = std::clamp(p[d], -a, a);
          const Vec3 q = c + r * (p - c).normalized();
          for (int d = 0; d < 3; ++d) s.positions.push_back(q[d]);
        }
      auto id = [&](int i, int j) { return base + static_cast<std::uint32_t>(i * n + j); };
      for (int i = 0; i + 1 < n; ++i)
        for (int j = 0; j + 1 < n; ++j) {
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          const std::uint32_t q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
          if (sign > 0) {
            s.triangles.insert(s.triangles.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
          } else {
            s.triangles.insert(s.triangles.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
          }
        }
    }
  weld_exact(s);
  return s;
}

// A closed tube: ring q of `rings` has np vertices grid[q * np + j], periodic in j; the first and
// last rings are fanned to `start` and `end`. Oriented outward by the sign of its volume.
TriangleSoup closed_tube(const std::vector<Vec3>& grid, int np, const Vec3& start, const Vec3& end) {
  const int rings = static_cast<int>(grid.size()) / np;
  TriangleSoup s;
  for (const Vec3& p : grid) s.positions.insert(s.positions.end(), {p[0], p[1], p[2]});
  for (const Vec3& p : {start, end}) s.positions.insert(s.positions.end(), {p[0], p[1], p[2]});
  auto id = [&](int q, int j) { return static_cast<std::uint32_t>(q * np + (j % np)); };
  const auto cs = static_cast<std::uint32_t>(grid.size()), ce = cs + 1;
  for (int j = 0; j < np; ++j) {
    for (int q = 0; q + 1 < rings; ++q)
      s.triangles.insert(s.triangles.end(), {id(q, j), id(q, j + 1), id(q + 1, j + 1), id(q, j), id(q + 1, j + 1), id(q + 1, j)});
    s.triangles.insert(s.triangles.end(), {cs, id(0, j + 1), id(0, j), ce, id(rings - 1, j), id(rings - 1, j + 1)});
  }
  double vol = 0;
  for (std::size_t t = 0; t < s.triangle_count(); ++t) {
    auto v = [&](int k) { const auto i = s.triangles[3 * t + static_cast<std::size_t>(k)]; return Vec3(s.positions[3 * i], s.positions[3 * i + 1], s.positions[3 * i + 2]); };
    vol += OpenMesh::dot(v(0), OpenMesh::cross(v(1), v(2)));
  }
  if (vol < 0)
    for (std::size_t t = 0; t < s.triangle_count(); ++t) std::swap(s.triangles[3 * t + 1], s.triangles[3 * t + 2]);
  return s;
}

// A cylinder of radius R and height h standing on a plate (radius R + 4r, thickness r), with an
// exact concave fillet of radius r at its foot: a surface of revolution around z whose profile
// is a regular polygon on the fillet (k segments per quarter), `n` segments around.
TriangleSoup filleted_foot(double big_r, double r, int n, int k) {
  const double plate = big_r + 4 * r, thick = r, h = big_r + 4 * r, seg = r * kPi / 2 / k;
  std::vector<std::pair<double, double>> prof;  // (ρ, z) from the bottom pole to the top pole
  auto run = [&](double r0, double z0, double r1, double z1) {  // (r0, z0) is already in
    const int m = std::max(2, static_cast<int>(std::ceil(std::hypot(r1 - r0, z1 - z0) / (4 * seg))));
    for (int j = 1; j <= m; ++j) prof.emplace_back(r0 + (r1 - r0) * j / m, z0 + (z1 - z0) * j / m);
  };
  run(0, -thick, plate, -thick);
  run(plate, -thick, plate, 0);
  run(plate, 0, big_r + r, 0);
  for (int j = 1; j <= k; ++j) {
    const double th = kPi / 2 * j / k;
    prof.emplace_back(big_r + r - r * std::sin(th), r - r * std::cos(th));
  }
  run(big_r, r, big_r, h);
  run(big_r, h, 0, h);
  prof.pop_back();  // the top pole
  std::vector<Vec3> grid;
  for (const auto& [rho, z] : prof)
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * j / n;
      grid.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
    }
  return closed_tube(grid, n, Vec3(0, 0, -thick), Vec3(0, 0, h));
}

// The radius of the fillet at x: r0 up to x = L/8, linear to r1 at x = 7L/8, r1 beyond.
double fillet_radius(double x, double len, double r0, double r1) {
  const double u = std::clamp((x - len / 8) / (0.75 * len), 0.0, 1.0);
  return r0 + (r1 - r0) * u;
}

// A bar [0, L] x [-w, 0] x [-w, 0] whose edge along x at y = z = 0 is rounded with a fillet of
// radius fillet_radius(x): in every plane x = const the profile is an exact quarter circle of k
// segments tangent to both faces; nx slices along x.
TriangleSoup variable_fillet_bar(double len, double w, double r0, double r1, int nx, int k) {
  std::vector<Vec3> grid;
  const int mb = 8, ms = 8;
  int np = 0;
  for (int i = 0; i <= nx; ++i) {
    const double x = len * i / nx, r = fillet_radius(x, len, r0, r1);
    const std::size_t before = grid.size();
    for (int j = 0; j < mb; ++j) grid.emplace_back(x, -w + w * j / mb, -w);
    for (int j = 0; j < ms; ++j) grid.emplace_back(x, 0, -w + (w - r) * j / ms);
    for (int j = 0; j < k; ++j) {
      const double th = kPi / 2 * (1 - static_cast<double>(j) / k);
      grid.emplace_back(x, r * (std::sin(th) - 1), r * (std::cos(th) - 1));
    }
    for (int j = 0; j < ms; ++j) grid.emplace_back(x, -r - (w - r) * j / ms, 0);
    for (int j = 0; j < mb; ++j) grid.emplace_back(x, -w, -w * j / mb);
    np = static_cast<int>(grid.size() - before);
  }
  return closed_tube(grid, np, Vec3(0, -w / 2, -w / 2), Vec3(len, -w / 2, -w / 2));
}

TriangleSoup rounded_prism(const std::vector<std::array<double, 2>>& polygon, double r, int k, double h, double seg) {
  const std::size_t nc = polygon.size();
  std::vector<std::array<double, 2>> outline;
  double cx = 0, cy = 0;
  for (const auto& c : polygon) cx += c[0] / static_cast<double>(nc), cy += c[1] / static_cast<double>(nc);
  auto edge_normal = [&](std::size_t i) {  // outward unit normal of the edge from corner i to i + 1
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % nc];
    const double dx = b[0] - a[0], dy = b[1] - a[1], l = std::hypot(dx, dy);
    return std::array<double, 2>{dy / l, -dx / l};
  };
  for (std::size_t i = 0; i < nc; ++i) {
    const auto n0 = edge_normal((i + nc - 1) % nc), n1 = edge_normal(i);
    const double phi0 = std::atan2(n0[1], n0[0]);
    double turn = std::atan2(n1[1], n1[0]) - phi0;
    while (turn < 0) turn += 2 * kPi;
    const int m = std::max(1, static_cast<int>(std::ceil(turn / (kPi / 2) * k)));
    for (int j = 0; j <= m; ++j) {
      const double phi = phi0 + turn * j / m;
      outline.push_back({polygon[i][0] + r * std::cos(phi), polygon[i][1] + r * std::sin(phi)});
    }
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % nc];
    const int runs = std::max(2, static_cast<int>(std::ceil(std::hypot(b[0] - a[0], b[1] - a[1]) / seg)));
    for (int j = 1; j < runs; ++j) {
      const double t = static_cast<double>(j) / runs;
      outline.push_back({a[0] + t * (b[0] - a[0]) + r * n1[0], a[1] + t * (b[1] - a[1]) + r * n1[1]});
    }
  }
  double extent = 0;
  for (const auto& q : outline) extent = std::max(extent, std::hypot(q[0] - cx, q[1] - cy));
  const int caps = std::max(2, static_cast<int>(std::ceil(extent / seg))), sides = std::max(2, static_cast<int>(std::ceil(h / seg)));
  std::vector<Vec3> grid;
  auto ring = [&](double scale, double z) {
    for (const auto& q : outline) grid.emplace_back(cx + scale * (q[0] - cx), cy + scale * (q[1] - cy), z);
  };
  for (int q = 1; q <= caps; ++q) ring(static_cast<double>(q) / caps, 0);
  for (int q = 1; q <= sides; ++q) ring(1, h * q / sides);
  for (int q = caps - 1; q >= 1; --q) ring(static_cast<double>(q) / caps, h);
  return closed_tube(grid, static_cast<int>(outline.size()), Vec3(cx, cy, 0), Vec3(cx, cy, h));
}

ExactSurface rounded_box_surface(double a) {
  return {[a](const Vec3& p) {
            Vec3 c = p;
            for (int k = 0; k < 3; ++k) c[k] = std::clamp(p[k], -a, a);
            return Vec3((p - c).normalized());
          },
          [a](const Vec3& q) {
            int out = 0;
            for (int k = 0; k < 3; ++k) out += std::abs(q[k]) > a;
            return out;
          }};
}

ExactSurface torus_surface(double major) {
  return {[major](const Vec3& p) {
            const double rho = std::hypot(p[0], p[1]);
            const Vec3 c = rho > 0 ? Vec3(major * p[0] / rho, major * p[1] / rho, 0) : Vec3(major, 0, 0);
            return Vec3((p - c).normalized());
          },
          [](const Vec3&) { return 2; }};
}

CurvedDeviation curved_deviation(const Mesh& m, const ExactSurface& s, int min_out, int max_out, int locked) {
  OpenMesh::FPropHandleT<int> blend;
  const bool has_blend = m.get_property_handle(blend, kFaceBlend);
  std::vector<std::pair<double, double>> dev;  // (deg, weight)
  CurvedDeviation d;
  for (auto f : m.faces()) {
    ++d.faces;
    if (locked >= 0 && has_blend && (m.property(blend, f) > 0) != (locked > 0)) continue;
    auto it = m.cfv_iter(f);
    const Vec3 x = m.point(*it), y = m.point(*++it), z = m.point(*++it);
    Vec3 n = OpenMesh::cross(y - x, z - x);
    const double area = 0.5 * n.norm();
    n.normalize();
    const Vec3 c = (x + y + z) / 3;
    for (const Vec3& q : {c, (c + x) / 2, (c + y) / 2, (c + z) / 2}) {
      const int out = s.out(q);
      if (out < min_out || out > max_out) continue;
      const double e = std::acos(std::clamp(OpenMesh::dot(n, s.normal(q)), -1.0, 1.0)) * 180 / kPi;
      dev.emplace_back(e, area / 4);
      d.max = std::max(d.max, e);
    }
  }
  std::sort(dev.begin(), dev.end());
  double total = 0, acc = 0;
  for (const auto& [e, w] : dev) total += w;
  for (const auto& [e, w] : dev) {
    acc += w;
    if (acc >= 0.95 * total) {
      d.p95 = e;
      break;
    }
  }
  return d;
}

}  // namespace meshprep::test
