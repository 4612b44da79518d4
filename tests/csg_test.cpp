// CSG solids: exact tri-dexels (crossings against closed-form values to 1e-12 relative, exact
// normals, sorted / alternating lines, vertex inside tests equal to point membership), milling
// envelopes against an independent bisection of point membership, and the measurement of a
// mesh against the exact surface (exact tessellation, rotated tessellation with known numbers).
#include "pipeline/csg.h"

#include "pipeline/core/error.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/extract/csg_dexel.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

namespace meshprep {
namespace {

using csg::Node;

Node sphere(Vec3 c, double r) { return Node{csg::Sphere{c, r}}; }
Node box(Vec3 lo, Vec3 hi) { return Node{csg::Box{lo, hi}}; }
Node cylinder(Vec3 a, Vec3 b, double r) { return Node{csg::Cylinder{a, b, r}}; }
CsgTree tree(Node n) { return CsgTree{std::move(n)}; }

Grid grid_for(const CsgTree& t, int res) {
  const auto [lo, hi] = csg_bounds(t);
  GridParams gp;
  gp.resolution = res;
  Grid g = make_grid(lo, hi, gp);
  g.origin += Vec3(0.123456789, 0.0987654321, 0.0555555) * g.h;  // no grid line through a face or axis
  return g;
}

// Sorted, alternating (even count), unit normals facing against / along the line's travel.
// Returns the number of crossings.
std::size_t check_invariants(const TriDexel& dx) {
  std::size_t total = 0;
  for (int a = 0; a < 3; ++a)
    for (std::size_t l = 0; l < dx.line_count(a); ++l) {
      const auto line = dx.line(a, l);
      EXPECT_EQ(line.size() % 2, 0u) << "axis " << a << " line " << l;
      for (std::size_t i = 0; i < line.size(); ++i) {
        if (i) {
          EXPECT_LT(line[i - 1].s, line[i].s);
        }
        EXPECT_NEAR(line[i].normal.norm(), 1.0, 1e-12);
        if (i % 2 == 0) EXPECT_LE(line[i].normal[a], 1e-12);
        else EXPECT_GE(line[i].normal[a], -1e-12);
      }
      total += line.size();
    }
  return total;
}

// Every vertex's inside state (read off each of the three lines through it) equals csg_contains.
void check_vertices(const TriDexel& dx, const CsgTree& t, int stride = 1) {
  const CsgSolid solid(t);
  const Grid& g = dx.grid();
  std::size_t mismatches = 0, inside = 0;
  for (int k = 0; k < g.n[2]; k += stride)
    for (int j = 0; j < g.n[1]; j += stride)
      for (int i = 0; i < g.n[0]; i += stride) {
        const bool c = solid.contains(g.vertex(i, j, k));
        inside += c;
        for (int a = 0; a < 3; ++a) mismatches += dx.vertex_inside(a, i, j, k) != c;
      }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(inside, 0u);
}

// For every crossing: `expected(axis, point, s_world)` returns the closed-form crossing
// coordinate nearest to it and the exact normal there.
struct Expect {
  double coord;
  Vec3 normal;
};
void check_crossings(const TriDexel& dx, double scale, const std::function<Expect(int, const Vec3&)>& expected) {
  const Grid& g = dx.grid();
  double worst = 0, worst_n = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    for (int ic = 0; ic < g.n[c]; ++ic)
      for (int ib = 0; ib < g.n[b]; ++ib)
        for (const Crossing& x : dx.line(a, ib, ic)) {
          const Vec3 p = dx.point(a, ib, ic, x.s);
          const Expect e = expected(a, p);
          worst = std::max(worst, std::abs(p[a] - e.coord) / scale);
          worst_n = std::max(worst_n, (x.normal - e.normal).norm());
        }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_n, 1e-12);
  std::printf("  crossings: max position error %.2e (relative), max normal error %.2e\n", worst, worst_n);
}

// Closest of the closed-form roots to v.
double nearest(double v, std::initializer_list<double> roots) {
  double best = roots.begin()[0];
  for (double r : roots)
    if (std::abs(r - v) < std::abs(best - v)) best = r;
  return best;
}

TEST(CsgDexels, BoxExact) {
  const Vec3 lo(-1.25, 0.5, 2), hi(3.5, 1.75, 4.125);
  const CsgTree t = tree(box(lo, hi));
  const TriDexel dx = csg_dexels(t, grid_for(t, 24));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t);
  check_crossings(dx, 1, [&](int a, const Vec3& p) {
    Vec3 n(0, 0, 0);
    const bool at_lo = std::abs(p[a] - lo[a]) < std::abs(p[a] - hi[a]);
    n[a] = at_lo ? -1 : 1;
    return Expect{at_lo ? lo[a] : hi[a], n};
  });
}

// Box faces exactly on grid planes: every vertex reads the same inside state from the three
// lines through it (lines inside a face plane follow the dexel convention for points on a
// crossing: inside on leaving faces, outside on entering ones).
TEST(CsgDexels, GridAlignedBoxFacesConsistent) {
  Grid g;
  g.origin = Vec3(0, 0, 0), g.h = 0.25, g.n = {17, 17, 17};
  const TriDexel dx = csg_dexels(tree(box(Vec3(1, 1, 1), Vec3(3, 3, 3))), g);
  check_invariants(dx);
  std::size_t inside = 0, mismatches = 0;
  for (int k = 0; k < 17; ++k)
    for (int j = 0; j < 17; ++j)
      for (int i = 0; i < 17; ++i) {
        const bool x = dx.vertex_inside(0, i, j, k);
        mismatches += dx.vertex_inside(1, i, j, k) != x || dx.vertex_inside(2, i, j, k) != x;
        const bool expect = i > 4 && i <= 12 && j > 4 && j <= 12 && k > 4 && k <= 12;
        mismatches += x != expect;
        inside += x;
      }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(inside, 8u * 8 * 8);
}

TEST(CsgDexels, SphereExact) {
  const Vec3 c(0.3, -0.2, 0.7);
  const double r = 1.7;
  const CsgTree t = tree(sphere(c, r));
  const TriDexel dx = csg_dexels(t, grid_for(t, 40));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t);
  check_crossings(dx, r, [&](int a, const Vec3& p) {
    const int b = (a + 1) % 3, cc = (a + 2) % 3;
    const double h = std::sqrt(r * r - (p[b] - c[b]) * (p[b] - c[b]) - (p[cc] - c[cc]) * (p[cc] - c[cc]));
    Vec3 q = p;
    q[a] = nearest(p[a], {c[a] - h, c[a] + h});
    return Expect{q[a], (q - c) / r};
  });
}

// A cylinder along z: crossings along x / y from the circle, along z at the caps.
TEST(CsgDexels, CylinderExact) {
  const Vec3 a(0.2, 0.1, -1), b(0.2, 0.1, 2.5);
  const double r = 0.8;
  const CsgTree t = tree(cylinder(a, b, r));
  const TriDexel dx = csg_dexels(t, grid_for(t, 40));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t);
  check_crossings(dx, r, [&](int ax, const Vec3& p) {
    if (ax == 2) return Expect{nearest(p[2], {a[2], b[2]}), Vec3(0, 0, std::abs(p[2] - a[2]) < std::abs(p[2] - b[2]) ? -1 : 1)};
    const int o = 1 - ax;
    const double h = std::sqrt(r * r - (p[o] - a[o]) * (p[o] - a[o]));
    Vec3 q = p;
    q[ax] = nearest(p[ax], {a[ax] - h, a[ax] + h});
    return Expect{q[ax], Vec3(q[0] - a[0], q[1] - a[1], 0) / r};
  });
}

// A slanted cylinder and a slanted capsule: every crossing on the surface (distance residual)
// with the exact normal.
TEST(CsgDexels, SlantedCylinderAndCapsuleOnSurface) {
  const Vec3 a(0.1, 0.2, 0.3), b(1.3, 0.9, 2.1);
  const double r = 0.45;
  const Vec3 w = (b - a).normalized();
  const double len = (b - a).norm();
  for (bool capsule : {false, true}) {
    const CsgTree t = tree(capsule ? Node{csg::Capsule{a, b, r}} : cylinder(a, b, r));
    const TriDexel dx = csg_dexels(t, grid_for(t, 36));
    EXPECT_GT(check_invariants(dx), 0u);
    check_vertices(dx, t);
    const Grid& g = dx.grid();
    double worst = 0, worst_n = 0;
    for (int ax = 0; ax < 3; ++ax) {
      const int bb = TriDexel::axis_b(ax), cc = TriDexel::axis_c(ax);
      for (int ic = 0; ic < g.n[cc]; ++ic)
        for (int ib = 0; ib < g.n[bb]; ++ib)
          for (const Crossing& x : dx.line(ax, ib, ic)) {
            const Vec3 p = dx.point(ax, ib, ic, x.s);
            const double z = OpenMesh::dot(p - a, w);
            const Vec3 radial = p - a - z * w;
            Vec3 n;
            double res;
            if (capsule) {
              const Vec3 q = a + std::clamp(z, 0.0, len) * w;
              res = (p - q).norm() - r, n = (p - q) / r;
            } else if (std::abs(radial.norm() - r) < 1e-9) {
              res = radial.norm() - r, n = radial / r;
            } else {
              const bool bottom = std::abs(z) < std::abs(z - len);
              res = bottom ? z : z - len, n = bottom ? -w : w;
            }
            worst = std::max(worst, std::abs(res)), worst_n = std::max(worst_n, (x.normal - n).norm());
          }
    }
    EXPECT_LT(worst, 1e-12 * len) << (capsule ? "capsule" : "cylinder");
    EXPECT_LT(worst_n, 1e-11) << (capsule ? "capsule" : "cylinder");
  }
}

// Torus around z: along x at (y0, z0), x = ±sqrt((R ± sqrt(r² - z0²))² - y0²); along z,
// z = ±sqrt(r² - (rho - R)²).
TEST(CsgDexels, TorusQuarticExact) {
  const double R = 2, r = 0.6;
  const Vec3 c(0.1, -0.3, 0.2);
  const CsgTree t = tree(Node{csg::Torus{c, Vec3(0, 0, 1), R, r}});
  const TriDexel dx = csg_dexels(t, grid_for(t, 64));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t, 2);
  check_crossings(dx, R, [&](int a, const Vec3& pw) {
    const Vec3 p = pw - c;
    Vec3 q = p;
    if (a == 2) {
      const double rho = std::hypot(p[0], p[1]);
      const double h = std::sqrt(r * r - (rho - R) * (rho - R));
      q[2] = nearest(p[2], {-h, h});
    } else {
      const int o = 1 - a;
      const double s = std::sqrt(r * r - p[2] * p[2]);
      auto root = [&](double ring) { return std::sqrt(std::max(0.0, ring * ring - p[o] * p[o])); };
      const double r1 = root(R + s), r2 = root(R - s);
      q[a] = nearest(p[a], {-r1, -r2, r2, r1});
    }
    const double rho = std::hypot(q[0], q[1]);
    const Vec3 g = q - Vec3(q[0] * R / rho, q[1] * R / rho, 0);
    return Expect{q[a] + c[a], g / r};
  });
}

// A box with a round hole along z: along x through the hole 4 crossings, the hole's normals
// pointing to its axis.
TEST(CsgDexels, BoxMinusCylinderExact) {
  const Vec3 lo(0, 0, 0), hi(4, 3, 1);
  const Vec3 ca(1.7, 1.4, -1), cb(1.7, 1.4, 2);
  const double r = 0.9;
  const CsgTree t = tree(Node{csg::Difference{{box(lo, hi), cylinder(ca, cb, r)}}});
  const TriDexel dx = csg_dexels(t, grid_for(t, 48));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t);
  std::size_t four = 0;
  for (std::size_t l = 0; l < dx.line_count(0); ++l) four += dx.line(0, l).size() == 4;
  EXPECT_GT(four, 0u);
  check_crossings(dx, 4, [&](int a, const Vec3& p) {
    Vec3 nb(0, 0, 0);
    const bool at_lo = std::abs(p[a] - lo[a]) < std::abs(p[a] - hi[a]);
    nb[a] = at_lo ? -1 : 1;
    const Expect face{at_lo ? lo[a] : hi[a], nb};
    if (a == 2) return face;
    const int o = 1 - a;
    const double d2 = r * r - (p[o] - ca[o]) * (p[o] - ca[o]);
    if (d2 <= 0) return face;
    const double h = std::sqrt(d2);
    Vec3 q = p;
    q[a] = nearest(p[a], {ca[a] - h, ca[a] + h});
    if (std::abs(q[a] - p[a]) > std::abs(face.coord - p[a])) return face;
    return Expect{q[a], -Vec3(q[0] - ca[0], q[1] - ca[1], 0) / r};
  });
}

// Rotation by 30° about z after scaling (2, 1, 0.5): an ellipsoid; every crossing satisfies the
// implicit equation and its normal is the normalised gradient R S^-2 R^T (p - t).
TEST(CsgDexels, TransformRotateScaleExact) {
  const Vec3 tr(0.5, -0.25, 1), sc(2, 1, 0.5);
  csg::Transform x;
  x.translate = tr, x.rotate_deg = Vec3(0, 0, 30), x.scale = sc;
  x.child.push_back(sphere(Vec3(0, 0, 0), 1.0));
  const CsgTree t = tree(Node{x});
  const TriDexel dx = csg_dexels(t, grid_for(t, 48));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, t);
  const double cz = std::cos(M_PI / 6), sz = std::sin(M_PI / 6);
  const Grid& g = dx.grid();
  double worst = 0, worst_n = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    for (int ic = 0; ic < g.n[c]; ++ic)
      for (int ib = 0; ib < g.n[b]; ++ib)
        for (const Crossing& cr : dx.line(a, ib, ic)) {
          const Vec3 p = dx.point(a, ib, ic, cr.s) - tr;
          const Vec3 l(cz * p[0] + sz * p[1], -sz * p[0] + cz * p[1], p[2]);  // R^T p
          const Vec3 u(l[0] / sc[0], l[1] / sc[1], l[2] / sc[2]);
          worst = std::max(worst, std::abs(u.norm() - 1));
          const Vec3 gl(u[0] / sc[0], u[1] / sc[1], u[2] / sc[2]);  // S^-2 R^T p
          const Vec3 n = Vec3(cz * gl[0] - sz * gl[1], sz * gl[0] + cz * gl[1], gl[2]).normalized();
          worst_n = std::max(worst_n, (cr.normal - n).norm());
        }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_n, 1e-12);
}

// 90° rotations are exact: a box rotated about z maps to the box with x and y swapped.
TEST(CsgDexels, TransformQuarterTurnBoxExact) {
  csg::Transform x;
  x.rotate_deg = Vec3(0, 0, 90), x.scale = Vec3(1.5, 1.5, 1.5);
  x.child.push_back(box(Vec3(0, 0, 0), Vec3(2, 1, 1)));
  const CsgTree t = tree(Node{x});
  const auto [lo, hi] = csg_bounds(t);
  EXPECT_NEAR((lo - Vec3(-1.5, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((hi - Vec3(0, 3, 1.5)).norm(), 0, 1e-15);
  const TriDexel dx = csg_dexels(t, grid_for(t, 24));
  check_invariants(dx);
  check_crossings(dx, 3, [&](int a, const Vec3& p) {
    Vec3 n(0, 0, 0);
    const bool at_lo = std::abs(p[a] - lo[a]) < std::abs(p[a] - hi[a]);
    n[a] = at_lo ? -1 : 1;
    return Expect{at_lo ? lo[a] : hi[a], n};
  });
}

// A milled block: a box minus a ball-tool path and a flat-tool path (two paths). Horizontal
// segments have closed-form envelopes (ball: capsule of the ball centre ∪ stadium prism of the
// shank; flat: stadium prism); every crossing is checked against them. Slanted segments (a
// ramp, a plunge) are checked against an independent bisection of point membership.
struct Milled {
  double r_ball = 0.6, r_flat = 0.4, len = 5, depth_ball = 0.5, depth_flat = 0.3;
  Vec3 lo{0, 0, 0}, hi{8, 6, 2};
  std::vector<Vec3> ball_path, flat_path;
  CsgTree t;
  explicit Milled(bool slanted) {
    const double zb = hi[2] - depth_ball, zf = hi[2] - depth_flat;
    ball_path = {{1, 1, zb}, {6.5, 1, zb}, {6.5, 4.5, zb}};
    flat_path = {{2, 3, zf}, {5, 3, zf}, {5, 5, zf}};
    if (slanted) ball_path.push_back({2, 4.5, zb - 0.7}), flat_path.push_back({5, 5, zf - 1.1});
    csg::Milling ball{{csg::MillingTool::Type::Ball, r_ball, len}, ball_path};
    csg::Milling flat{{csg::MillingTool::Type::Flat, r_flat, len}, flat_path};
    t = tree(Node{csg::Difference{{box(lo, hi), Node{ball}, Node{flat}}}});
  }
};

// Distance in xy from p to the segment a-b (xy), and the foot point.
double seg_xy(const Vec3& p, const Vec3& a, const Vec3& b, Vec3& foot) {
  const Vec3 ab(b[0] - a[0], b[1] - a[1], 0), ap(p[0] - a[0], p[1] - a[1], 0);
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(ap, ab) / l2, 0.0, 1.0) : 0.0;
  foot = Vec3(a[0] + t * ab[0], a[1] + t * ab[1], a[2]);
  return (Vec3(p[0], p[1], 0) - Vec3(foot[0], foot[1], 0)).norm();
}

TEST(CsgDexels, MillingHorizontalPathsExact) {
  const Milled m(false);
  const TriDexel dx = csg_dexels(m.t, grid_for(m.t, 80));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, m.t, 2);
  const Grid& g = dx.grid();
  double worst = 0, worst_n = 0;
  std::size_t on_tools = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    for (int ic = 0; ic < g.n[c]; ++ic)
      for (int ib = 0; ib < g.n[b]; ++ib)
        for (const Crossing& cr : dx.line(a, ib, ic)) {
          const Vec3 p = dx.point(a, ib, ic, cr.s);
          // Residual and normal of every candidate surface; the crossing must match one.
          double best = INFINITY, best_n = INFINITY;
          auto cand = [&](double res, const Vec3& n) {
            if (std::abs(res) < best - 1e-13) best = std::abs(res), best_n = (cr.normal - n).norm();
            else if (std::abs(res) < best + 1e-13) best_n = std::min(best_n, (cr.normal - n).norm());
          };
          for (int k = 0; k < 3; ++k) {
            Vec3 e(0, 0, 0);
            e[k] = 1;
            cand(p[k] - m.lo[k], -e), cand(p[k] - m.hi[k], e);
          }
          for (std::size_t s = 0; s + 1 < m.ball_path.size(); ++s) {
            Vec3 f;
            const Vec3 A = m.ball_path[s] + Vec3(0, 0, m.r_ball), B = m.ball_path[s + 1] + Vec3(0, 0, m.r_ball);
            const double dxy = seg_xy(p, A, B, f);
            const Vec3 q(f[0], f[1], A[2]);
            if (p[2] <= A[2]) cand((p - q).norm() - m.r_ball, -(p - q) / m.r_ball);  // ball part
            else cand(dxy - m.r_ball, -Vec3(p[0] - f[0], p[1] - f[1], 0) / m.r_ball);  // shank wall
          }
          for (std::size_t s = 0; s + 1 < m.flat_path.size(); ++s) {
            Vec3 f;
            const double dxy = seg_xy(p, m.flat_path[s], m.flat_path[s + 1], f);
            const double z0 = m.flat_path[s][2];
            if (dxy <= m.r_flat + 1e-12) cand(p[2] - z0, Vec3(0, 0, 1));  // pocket floor (flipped: -(-z))
            if (p[2] >= z0 - 1e-12) cand(dxy - m.r_flat, -Vec3(p[0] - f[0], p[1] - f[1], 0) / m.r_flat);
          }
          on_tools += std::abs(p[2] - m.hi[2]) > 1e-9 && p[2] < m.hi[2] && p[0] > 0.01 && p[0] < 7.99 && p[1] > 0.01 && p[1] < 5.99;
          worst = std::max(worst, best), worst_n = std::max(worst_n, best_n);
        }
  }
  EXPECT_GT(on_tools, 100u);
  EXPECT_LT(worst, 1e-12 * 8);
  EXPECT_LT(worst_n, 1e-11);
  std::printf("  %zu tool-surface crossings: max residual %.2e, max normal error %.2e\n", on_tools, worst, worst_n);
}

TEST(CsgDexels, MillingSlantedPathsMatchBisection) {
  const Milled m(true);
  const TriDexel dx = csg_dexels(m.t, grid_for(m.t, 64));
  EXPECT_GT(check_invariants(dx), 0u);
  check_vertices(dx, m.t, 3);
  const CsgSolid solid(m.t);
  // Bisection of csg_contains (the τ-interval membership, independent of the line kernel)
  // around every crossing of a subset of lines; normals: the probe one step along it is outside.
  const Grid& g = dx.grid();
  double worst = 0;
  std::size_t checked = 0, normal_bad = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    for (int ic = 0; ic < g.n[c]; ic += 3)
      for (int ib = 0; ib < g.n[b]; ib += 3) {
        const auto line = dx.line(a, ib, ic);
        for (std::size_t i = 0; i < line.size(); ++i) {
          const bool entering = i % 2 == 0;
          double s0 = line[i].s - 1e-6, s1 = line[i].s + 1e-6;  // outside / inside order by entering
          auto in = [&](double s) { return solid.contains(dx.point(a, ib, ic, s)); };
          if (in(s0) == entering || in(s1) != entering) continue;  // a crossing closer than 1e-6 to another
          for (int it = 0; it < 80; ++it) {
            const double mid = 0.5 * (s0 + s1);
            if (mid <= s0 || mid >= s1) break;
            (in(mid) == entering ? s1 : s0) = mid;
          }
          worst = std::max(worst, std::abs(0.5 * (s0 + s1) - line[i].s) * g.h / 8);
          const Vec3 p = dx.point(a, ib, ic, line[i].s);
          normal_bad += solid.contains(p + 1e-7 * line[i].normal) || !solid.contains(p - 1e-7 * line[i].normal);
          ++checked;
        }
      }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_LT(worst, 1e-12);
  std::printf("  %zu crossings vs bisection: max error %.2e (relative)\n", checked, worst);
  EXPECT_EQ(normal_bad, 0u);
}

// Random 3-segment tool paths (general directions and nearly horizontal ramps, ball and flat,
// with and without a rotation) against bisection of point membership, grazing crossings
// (|n·axis| < 1e-3, ill-conditioned by nature) left out.
TEST(CsgDexels, MillingRandomPathsMatchBisection) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  double worst = 0;
  std::size_t checked = 0, bad_normals = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Vec3> path;
    Vec3 p(U(rng) * 4, U(rng) * 4, U(rng) * 2);
    path.push_back(p);
    for (int k = 0; k < 3; ++k) {
      Vec3 v(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
      if (trial % 4 >= 2) v[2] *= 1e-8;  // nearly horizontal
      p += 2 * v;
      path.push_back(p);
    }
    csg::Milling m{{trial % 2 ? csg::MillingTool::Type::Ball : csg::MillingTool::Type::Flat, 0.3 + 0.3 * U(rng), 2}, path};
    csg::Transform tr;
    tr.rotate_deg = trial % 3 == 0 ? Vec3(10, 20, 30) : Vec3(0, 0, 0);
    tr.child.push_back(Node{m});
    const CsgTree t = tree(Node{tr});
    const CsgSolid solid(t);
    const auto [lo, hi] = solid.bounds();
    GridParams gp;
    gp.resolution = 20;
    const Grid g = make_grid(lo, hi, gp);
    const TriDexel dx = solid.dexels(g);
    check_invariants(dx);
    for (int a = 0; a < 3; ++a) {
      const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
      for (int ic = 0; ic < g.n[c]; ++ic)
        for (int ib = 0; ib < g.n[b]; ++ib) {
          const auto line = dx.line(a, ib, ic);
          for (std::size_t i = 0; i < line.size(); ++i) {
            if (std::abs(line[i].normal[a]) < 1e-3) continue;
            const bool entering = i % 2 == 0;
            double s0 = line[i].s - 1e-6, s1 = line[i].s + 1e-6;
            auto in = [&](double s) { return solid.contains(dx.point(a, ib, ic, s)); };
            if (in(s0) == entering || in(s1) != entering) continue;
            for (int it = 0; it < 80; ++it) {
              const double mid = 0.5 * (s0 + s1);
              if (mid <= s0 || mid >= s1) break;
              (in(mid) == entering ? s1 : s0) = mid;
            }
            worst = std::max(worst, std::abs(0.5 * (s0 + s1) - line[i].s) * g.h / (hi - lo).norm());
            const Vec3 q = dx.point(a, ib, ic, line[i].s);
            bad_normals += solid.contains(q + 1e-7 * line[i].normal) || !solid.contains(q - 1e-7 * line[i].normal);
            ++checked;
          }
        }
    }
  }
  EXPECT_GT(checked, 2000u);
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(bad_normals, 0u);
  std::printf("  %zu crossings vs bisection: max error %.2e (relative)\n", checked, worst);
}

TEST(CsgDexels, MeshPrimitiveMatchesAnalyticBox) {
  csg::MeshSolid ms;
  ms.soup = std::make_shared<TriangleSoup>(test::box(Vec3(0, 0, 0), Vec3(2, 1, 1.5), 3));
  const CsgTree t = tree(Node{csg::Difference{{Node{ms}, sphere(Vec3(2, 1, 1.5), 0.7)}}});
  const CsgTree ta = tree(Node{csg::Difference{{box(Vec3(0, 0, 0), Vec3(2, 1, 1.5)), sphere(Vec3(2, 1, 1.5), 0.7)}}});
  const Grid g = grid_for(ta, 40);
  const TriDexel dm = csg_dexels(t, g), da = csg_dexels(ta, g);
  check_invariants(dm);
  check_vertices(dm, t);
  ASSERT_EQ(dm.crossing_count(), da.crossing_count());
  double worst = 0, worst_n = 0;
  for (int a = 0; a < 3; ++a)
    for (std::size_t l = 0; l < dm.line_count(a); ++l) {
      const auto x = dm.line(a, l), y = da.line(a, l);
      ASSERT_EQ(x.size(), y.size());
      for (std::size_t i = 0; i < x.size(); ++i)
        worst = std::max(worst, std::abs(x[i].s - y[i].s) * g.h), worst_n = std::max(worst_n, (x[i].normal - y[i].normal).norm());
    }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_n, 1e-12);
}

TEST(CsgDexels, BoundsOfOperations) {
  const CsgTree t = tree(Node{csg::Intersection{{box(Vec3(0, 0, 0), Vec3(2, 2, 2)), sphere(Vec3(2, 2, 2), 1)}}});
  auto [lo, hi] = csg_bounds(t);
  EXPECT_EQ(lo, Vec3(1, 1, 1));
  EXPECT_EQ(hi, Vec3(2, 2, 2));
  const CsgTree d = tree(Node{csg::Difference{{box(Vec3(0, 0, 0), Vec3(2, 2, 2)), sphere(Vec3(5, 5, 5), 4)}}});
  std::tie(lo, hi) = csg_bounds(d);
  EXPECT_EQ(hi, Vec3(2, 2, 2));
  csg::MeshSolid unloaded;
  unloaded.path = "part.stl";
  EXPECT_THROW(csg_bounds(tree(Node{unloaded})), Error);
}

// ---------------------------------------------------------------- measurement

TEST(CsgMeasure, ExactBoxTessellation) {
  const Mesh m = test::to_mesh(test::box(Vec3(0, 0, 0), Vec3(1, 2, 3), 4));
  const CsgDeviation d = measure_against_csg(m, tree(box(Vec3(0, 0, 0), Vec3(1, 2, 3))));
  EXPECT_EQ(d.faces, 6u * 4 * 4 * 2);
  EXPECT_EQ(d.samples, d.faces * 4);
  EXPECT_NEAR(d.area, 2 * (2 + 3 + 6), 1e-12);
  EXPECT_EQ(d.share_over_1deg, 0);
  EXPECT_EQ(d.share_over_5deg, 0);
  EXPECT_LT(d.normal_max_deg, 1e-6);
  EXPECT_LT(d.max_distance, 1e-15);
  EXPECT_TRUE(d.exact);
}

// The unit box tessellation turned by 3° about the z axis through its centre: the four side
// faces are off by exactly 3°, top and bottom by 0°; the farthest points are the corners at
// 0.5 (cos 3° + sin 3°) - 0.5 from the box.
TEST(CsgMeasure, RotatedBoxKnownNumbers) {
  TriangleSoup s = test::box(Vec3(0, 0, 0), Vec3(1, 1, 1), 1);
  const double th = 3 * M_PI / 180, c = std::cos(th), sn = std::sin(th);
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const double x = s.positions[3 * i] - 0.5, y = s.positions[3 * i + 1] - 0.5;
    s.positions[3 * i] = 0.5 + c * x - sn * y, s.positions[3 * i + 1] = 0.5 + sn * x + c * y;
  }
  const CsgDeviation d = measure_against_csg(test::to_mesh(s), tree(box(Vec3(0, 0, 0), Vec3(1, 1, 1))));
  EXPECT_NEAR(d.share_over_1deg, 4.0 / 6, 1e-12);
  EXPECT_EQ(d.share_over_5deg, 0);
  EXPECT_NEAR(d.normal_p50_deg, 3, 1e-9);
  EXPECT_NEAR(d.normal_p95_deg, 3, 1e-9);
  EXPECT_NEAR(d.normal_max_deg, 3, 1e-9);
  EXPECT_NEAR(d.max_distance, 0.5 * (c + sn) - 0.5, 1e-12);
  EXPECT_NEAR(d.max_distance_rel, d.max_distance / std::sqrt(3.0), 1e-15);
  EXPECT_GT(d.rms_distance, 0);
  EXPECT_LT(d.rms_distance, d.max_distance);
}

// An icosphere inscribed in the CSG sphere: sample distances are r - |x| exactly; normal
// deviation is the angle between the face normal and the radial direction at the sample.
TEST(CsgMeasure, IcosphereAgainstSphere) {
  const Vec3 c(0.5, 0.25, -1);
  const double r = 2;
  const Mesh m = test::to_mesh(test::sphere(c, r, 3));
  CsgMeasureParams p;
  p.samples_per_face = 1;
  const CsgDeviation d = measure_against_csg(m, tree(sphere(c, r)), p);
  double maxd = 0, maxa = 0, sq = 0, area = 0;
  for (const auto f : m.faces()) {
    Vec3 v[3];
    int k = 0;
    for (const auto vh : m.fv_range(f)) v[k++] = m.point(vh);
    const Vec3 x = (v[0] + v[1] + v[2]) / 3;
    const Vec3 n = OpenMesh::cross(v[1] - v[0], v[2] - v[0]);
    const double ar = 0.5 * n.norm(), dist = r - (x - c).norm();
    maxd = std::max(maxd, dist), sq += ar * dist * dist, area += ar;
    maxa = std::max(maxa, std::atan2(OpenMesh::cross(n, x - c).norm(), OpenMesh::dot(n, x - c)) * 180 / M_PI);
  }
  EXPECT_NEAR(d.max_distance, maxd, 1e-13);
  EXPECT_NEAR(d.rms_distance, std::sqrt(sq / area), 1e-13);
  EXPECT_NEAR(d.normal_max_deg, maxa, 1e-9);
}

// Composite boundaries: a box minus a far cylinder measures like the box alone; the box united
// with a sphere bulging out of its top face: top-face samples inside the sphere are nearest to
// the crease circle where the sphere meets the top plane (closer than the sphere surface above
// them: 0.3 - rho < sqrt(0.09 - rho^2)), at distance 0.3 - rho, with the top face's normal
// (the adjacent normal closest to the face's) — so no normal deviation.
TEST(CsgMeasure, CompositeBoundaryAndCreases) {
  const Mesh m = test::to_mesh(test::box(Vec3(0, 0, 0), Vec3(1, 1, 1), 4));
  const CsgDeviation far = measure_against_csg(
      m, tree(Node{csg::Difference{{box(Vec3(0, 0, 0), Vec3(1, 1, 1)), cylinder(Vec3(5, 5, -1), Vec3(5, 5, 2), 1)}}}));
  EXPECT_LT(far.max_distance, 1e-15);
  EXPECT_EQ(far.share_over_1deg, 0);
  const double R = 0.3;
  const CsgDeviation bulge = measure_against_csg(
      m, tree(Node{csg::Union{{box(Vec3(0, 0, 0), Vec3(1, 1, 1)), sphere(Vec3(0.5, 0.5, 1), R)}}}));
  const double pat[4][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}};
  double sq = 0, area = 0;
  std::size_t in_disk = 0;
  for (const auto f : m.faces()) {
    Vec3 v[3];
    int k = 0;
    for (const auto vh : m.fv_range(f)) v[k++] = m.point(vh);
    const double ar = 0.5 * OpenMesh::cross(v[1] - v[0], v[2] - v[0]).norm();
    area += ar;
    for (const auto& w : pat) {
      const Vec3 x = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
      const double rho = std::hypot(x[0] - 0.5, x[1] - 0.5);
      if (std::abs(x[2] - 1) < 1e-15 && rho < R) sq += ar / 4 * (R - rho) * (R - rho), ++in_disk;
    }
  }
  EXPECT_GT(in_disk, 4u);
  EXPECT_EQ(bulge.crease_samples, in_disk);
  EXPECT_NEAR(bulge.max_distance, R, 1e-12);  // the top face's centre vertex
  EXPECT_NEAR(bulge.rms_distance, std::sqrt(sq / area), 1e-12);
  EXPECT_EQ(bulge.share_over_1deg, 0);
}

// A torus tessellation against the CSG torus: every sample's distance is its tube distance
// | |x - q| - r | (q the nearest point of the centre circle), computed independently here.
TEST(CsgMeasure, TorusTessellationAgainstTorus) {
  const double R = 3, r = 1;
  const Mesh m = test::to_mesh(test::torus(R, r, 48, 24));
  CsgMeasureParams p;
  p.samples_per_face = 1;
  const CsgDeviation d = measure_against_csg(m, tree(Node{csg::Torus{Vec3(0, 0, 0), Vec3(0, 0, 1), R, r}}), p);
  double maxd = 0;
  for (const auto f : m.faces()) {
    Vec3 v[3];
    int k = 0;
    for (const auto vh : m.fv_range(f)) v[k++] = m.point(vh);
    const Vec3 x = (v[0] + v[1] + v[2]) / 3;
    const double rho = std::hypot(x[0], x[1]);
    const Vec3 q(x[0] * R / rho, x[1] * R / rho, 0);
    maxd = std::max(maxd, std::abs((x - q).norm() - r));
  }
  EXPECT_GT(maxd, 1e-3);
  EXPECT_NEAR(d.max_distance, maxd, 1e-12);
  EXPECT_LT(d.share_over_10deg, 1e-12);
}

// A flat tool cuts a straight slot through a block (y in [0.5, 1.5], z >= 0.6): the solid is the
// union of three boxes; their faces on its boundary tessellate it exactly (no distance, no
// normal deviation), so the sweep's closest points (walls and floor of the slot, normals
// flipped by the difference) are exact.
TEST(CsgMeasure, FlatToolSlotExact) {
  csg::Milling mill{{csg::MillingTool::Type::Flat, 0.5, 3}, {Vec3(-1, 1, 0.6), Vec3(5, 1, 0.6)}};
  const CsgTree t = tree(Node{csg::Difference{{box(Vec3(0, 0, 0), Vec3(4, 2, 1)), Node{mill}}}});
  auto on_boundary = [](const Vec3& c) {
    const double e = 1e-12;
    const bool outer = c[0] < e || c[0] > 4 - e || c[1] < e || c[1] > 2 - e || c[2] < e ||
                       (std::abs(c[2] - 1) < e && (c[1] < 0.5 || c[1] > 1.5));
    const bool slot = (std::abs(c[2] - 0.6) < e && c[1] > 0.5 && c[1] < 1.5) ||
                      ((std::abs(c[1] - 0.5) < e || std::abs(c[1] - 1.5) < e) && c[2] > 0.6);
    return outer || slot;
  };
  TriangleSoup all = test::concat(test::concat(test::box(Vec3(0, 0, 0), Vec3(4, 2, 0.6), 4),
                                               test::box(Vec3(0, 0, 0.6), Vec3(4, 0.5, 1), 4)),
                                  test::box(Vec3(0, 1.5, 0.6), Vec3(4, 2, 1), 4));
  const TriangleSoup s = test::keep_faces(all, on_boundary);
  const Mesh m = test::to_mesh(s);
  const CsgDeviation d = measure_against_csg(m, t);
  EXPECT_NEAR(d.area, 30.4, 1e-9);  // bottom 8, ends 2 x 1.6, sides 2 x 4, top 2 x 2, floor 4, walls 2 x 1.6
  EXPECT_LT(d.max_distance, 1e-12);
  EXPECT_EQ(d.share_over_1deg, 0);
  EXPECT_LT(d.normal_max_deg, 1e-6);
}

// A mesh primitive (here an inverted box soup: parity ignores orientation) measures like the
// analytic box, also under a rotation.
TEST(CsgMeasure, MeshPrimitiveLikeAnalytic) {
  TriangleSoup inv = test::box(Vec3(0, 0, 0), Vec3(2, 1, 1), 2);
  for (std::size_t t = 0; t < inv.triangle_count(); ++t) std::swap(inv.triangles[3 * t + 1], inv.triangles[3 * t + 2]);
  csg::MeshSolid ms;
  ms.soup = std::make_shared<TriangleSoup>(inv);
  csg::Transform rot;
  rot.rotate_deg = Vec3(0, 0, 20), rot.translate = Vec3(0.5, 0, 0);
  rot.child.push_back(Node{ms});
  csg::Transform rot_box = rot;
  rot_box.child[0] = box(Vec3(0, 0, 0), Vec3(2, 1, 1));
  // The mesh: the same box, rotated by 23° (3° more), at 4 x 4 per face.
  TriangleSoup s = test::box(Vec3(0, 0, 0), Vec3(2, 1, 1), 4);
  const double th = 23 * M_PI / 180, c = std::cos(th), sn = std::sin(th);
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const double x = s.positions[3 * i], y = s.positions[3 * i + 1];
    s.positions[3 * i] = 0.5 + c * x - sn * y, s.positions[3 * i + 1] = sn * x + c * y;
  }
  const Mesh m = test::to_mesh(s);
  const CsgDeviation dm = measure_against_csg(m, tree(Node{rot}));
  const CsgDeviation da = measure_against_csg(m, tree(Node{rot_box}));
  EXPECT_NEAR(dm.share_over_1deg, da.share_over_1deg, 1e-12);
  // The 4 side faces (0.6 of the area); z-face samples past the box's edge are closest to the
  // edge, whose adjacent z-face normal matches theirs.
  EXPECT_NEAR(dm.share_over_1deg, 0.6, 1e-12);
  EXPECT_NEAR(dm.normal_p50_deg, da.normal_p50_deg, 1e-9);
  EXPECT_NEAR(dm.normal_max_deg, da.normal_max_deg, 1e-9);
  EXPECT_NEAR(dm.max_distance, da.max_distance, 1e-12);
  EXPECT_NEAR(dm.rms_distance, da.rms_distance, 1e-12);
}

TEST(CsgMeasure, NonUniformScaleIsFlaggedInexact) {
  csg::Transform x;
  x.scale = Vec3(2, 1, 1);
  x.child.push_back(sphere(Vec3(0, 0, 0), 1));
  const CsgDeviation d = measure_against_csg(test::to_mesh(test::sphere(Vec3(0, 0, 0), 1, 2)), tree(Node{x}));
  EXPECT_FALSE(d.exact);
  x.scale = Vec3(2, 2, 2);
  const Mesh m = test::to_mesh(test::sphere(Vec3(0, 0, 0), 2, 2));
  const CsgDeviation u = measure_against_csg(m, tree(Node{x}));
  EXPECT_TRUE(u.exact);
  const CsgDeviation plain = measure_against_csg(m, tree(sphere(Vec3(0, 0, 0), 2)));
  EXPECT_NEAR(u.max_distance, plain.max_distance, 1e-14);
  EXPECT_NEAR(u.rms_distance, plain.rms_distance, 1e-14);
}

TEST(CsgMeasure, RejectsBadParams) {
  const Mesh m = test::to_mesh(test::box());
  CsgMeasureParams p;
  p.samples_per_face = 3;
  EXPECT_THROW(measure_against_csg(m, tree(box(Vec3(0, 0, 0), Vec3(1, 1, 1))), p), Error);
}

}  // namespace
}  // namespace meshprep
