// Extended Marching Cubes on exact analytic tri-dexels: closed manifold outward output, exact
// box corners / edges / face normals with features, chamfers without, topology of spheres,
// through holes, ambiguous configurations and random sign fields.
#include "pipeline/extract/emc.h"

#include "pipeline/core/error.h"
#include "tests/support/dexel_shapes.h"
#include "tests/support/surface_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace meshprep {
namespace {

using test::check_surface;

// A grid around [lo, hi] whose planes do not meet the box faces.
Grid grid_around(const Vec3& lo, const Vec3& hi, int resolution) {
  GridParams gp;
  gp.resolution = resolution;
  const Vec3 pad(0.0123, 0.0271, 0.0417);
  return make_grid(lo - pad, hi + pad, gp);
}

double deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized() | b.normalized(), -1.0, 1.0)) * 180 / std::numbers::pi;
}

// Share of the area whose face normal is more than 5 degrees off the normal of the nearest box face.
double box_off_area_share(const Mesh& m, const Vec3& lo, const Vec3& hi) {
  double off = 0, total = 0;
  for (auto fh : m.faces()) {
    auto it = m.cfv_iter(fh);
    const Vec3 a = m.point(*it), b = m.point(*++it), c = m.point(*++it);
    const Vec3 n = (b - a) % (c - a);
    const double area = 0.5 * n.norm();
    const Vec3 g = (a + b + c) / 3;
    double best = 1e300;
    Vec3 tn(0, 0, 0);
    for (int ax = 0; ax < 3; ++ax)
      for (int side = 0; side < 2; ++side) {
        const double dist = std::abs(g[ax] - (side ? hi[ax] : lo[ax]));
        if (dist < best) best = dist, tn = Vec3(0, 0, 0), tn[ax] = side ? 1 : -1;
      }
    total += area;
    if (area > 0 && deg(n, tn) > 5) off += area;
  }
  return off / total;
}

IsosurfaceResult extract(const TriDexel& d, Mesh& m, double feature_angle = 30) {
  Context ctx;
  IsosurfaceParams p;
  p.feature_angle_deg = feature_angle;
  return extract_isosurface(d, p, m, ctx);
}

TEST(Isosurface, BoxCornersEdgesAndFacesAreExact) {
  const Vec3 lo(0.13, 0.21, 0.37), hi(1.71, 1.43, 1.19);
  const Grid g = grid_around(lo, hi, 24);
  const TriDexel d = test::make_dexels(g, test::solid_box(lo, hi));
  Mesh m;
  const IsosurfaceResult r = extract(d, m);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_TRUE(r.closed && r.manifold);
  EXPECT_EQ(c.euler, 2);
  EXPECT_EQ(c.components, 1u);
  const double exact = (hi - lo)[0] * (hi - lo)[1] * (hi - lo)[2];
  EXPECT_NEAR(c.volume, exact, 1e-9 * exact);
  EXPECT_EQ(r.corner_points, 8u);
  const double tol = 1e-6 * (hi - lo).norm();

  OpenMesh::VPropHandleT<std::uint8_t> cls;
  ASSERT_TRUE(m.get_property_handle(cls, kVertexClass));
  int corners = 0, lines = 0;
  for (auto vh : m.vertices()) {
    const Vec3 p = m.point(vh);
    int on = 0;  // number of box planes the vertex lies on
    for (int a = 0; a < 3; ++a) on += std::abs(p[a] - lo[a]) < tol || std::abs(p[a] - hi[a]) < tol;
    ASSERT_GE(on, 1) << "vertex off the box surface";
    const auto k = static_cast<VertexClass>(m.property(cls, vh));
    if (k == VertexClass::Corner) {
      ++corners;
      EXPECT_EQ(on, 3);
    }
    if (k == VertexClass::Line) {
      ++lines;
      EXPECT_EQ(on, 2);
    }
  }
  EXPECT_EQ(corners, 8);
  EXPECT_GT(lines, 0);
  // Every true corner is a vertex.
  for (int q = 0; q < 8; ++q) {
    const Vec3 corner(q & 1 ? hi[0] : lo[0], q & 2 ? hi[1] : lo[1], q & 4 ? hi[2] : lo[2]);
    double best = 1e300;
    for (auto vh : m.vertices()) best = std::min(best, (m.point(vh) - corner).norm());
    EXPECT_LT(best, tol) << "corner " << q;
  }
  // Flat faces: every face normal is exactly the box face normal.
  const double share = box_off_area_share(m, lo, hi);
  EXPECT_LT(share, 0.002);
  double worst = 0;
  for (auto fh : m.faces()) {
    auto it = m.cfv_iter(fh);
    const Vec3 a = m.point(*it), b = m.point(*++it), cc = m.point(*++it);
    const Vec3 n = ((b - a) % (cc - a)).normalized();
    worst = std::max(worst, 1 - std::max({std::abs(n[0]), std::abs(n[1]), std::abs(n[2])}));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(r.flips, 0u);
  EXPECT_GT(r.feature_edges, 0u);
  std::printf("[box EMC] faces %zu, corner points %zu, edge points %zu, flips %zu, off-normal area share %.5f%%\n",
              r.faces, r.corner_points, r.edge_points, r.flips, 100 * share);
}

TEST(Isosurface, WithoutFeaturesTheBoxHasChamfers) {
  const Vec3 lo(0.13, 0.21, 0.37), hi(1.71, 1.43, 1.19);
  const Grid g = grid_around(lo, hi, 24);
  const TriDexel d = test::make_dexels(g, test::solid_box(lo, hi));
  Mesh mc, emc;
  const IsosurfaceResult r = extract(d, mc, 180);
  extract(d, emc, 30);
  EXPECT_EQ(r.feature_loops, 0u);
  const auto c = check_surface(mc);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.euler, 2);
  const double share_mc = box_off_area_share(mc, lo, hi), share_emc = box_off_area_share(emc, lo, hi);
  EXPECT_GT(share_mc, 0.02);
  EXPECT_LT(share_emc, 0.002);
  const double exact = (hi - lo)[0] * (hi - lo)[1] * (hi - lo)[2];
  EXPECT_LT(c.volume, exact * 0.999);  // the chamfers cut volume off
  std::printf("[box] area share with normal > 5 deg off: MC %.3f%%, EMC %.5f%%\n", 100 * share_mc, 100 * share_emc);
}

TEST(Isosurface, SphereIsClosedGenusZeroOnTheSurface) {
  const Vec3 c0(0.3, -0.2, 0.1);
  const double r = 1.0;
  const Grid g = grid_around(c0 - Vec3(r, r, r), c0 + Vec3(r, r, r), 32);
  const TriDexel d = test::make_dexels(g, test::solid_sphere(c0, r));
  Mesh m;
  const IsosurfaceResult res = extract(d, m);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.euler, 2);
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_EQ(res.feature_loops, 0u);  // a smooth sphere has no feature cells at this resolution
  const double exact = 4.0 / 3 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(c.volume, exact, 0.01 * exact);
  double worst = 0;
  for (auto vh : m.vertices()) worst = std::max(worst, std::abs((m.point(vh) - c0).norm() - r));
  EXPECT_LT(worst, 0.1 * g.h);  // edge points are exact; centre points of long loops are near
}

TEST(Isosurface, BoxWithThroughHoleHasGenusOne) {
  const Vec3 lo(0.11, 0.09, 0.07), hi(2.03, 1.97, 0.93);
  const double cx = 1.01, cy = 1.04, rad = 0.53;
  const Grid g = grid_around(lo, hi, 48);
  const auto solid = test::solid_difference(test::solid_box(lo, hi), test::solid_cylinder_z(cx, cy, rad, -1, 2));
  const TriDexel d = test::make_dexels(g, solid);
  Mesh m;
  const IsosurfaceResult r = extract(d, m);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.euler, 0);  // genus 1
  const double exact = ((hi - lo)[0] * (hi - lo)[1] - std::numbers::pi * rad * rad) * (hi - lo)[2];
  EXPECT_NEAR(c.volume, exact, 0.003 * exact);
  EXPECT_EQ(r.corner_points, 8u);
  EXPECT_GT(r.edge_points, 0u);
}

TEST(Isosurface, DiagonallyTouchingSpheresStayManifold) {
  // Two spheres whose gap along the diagonal is a fraction of a cell: ambiguous faces and cells.
  for (double gap : {-0.02, 0.0, 0.01, 0.03}) {
    const double r = 0.5;
    const Vec3 c0(0, 0, 0);
    const double dd = (2 * r + gap) / std::sqrt(3.0);
    const Vec3 c1(dd, dd, dd);
    const Grid g = grid_around(c0 - Vec3(r, r, r), c1 + Vec3(r, r, r), 20);
    const TriDexel d = test::make_dexels(g, test::solid_union(test::solid_sphere(c0, r), test::solid_sphere(c1, r)));
    Mesh m;
    const IsosurfaceResult res = extract(d, m);
    const auto c = check_surface(m);
    EXPECT_TRUE(c.closed_manifold()) << "gap " << gap;
    EXPECT_TRUE(res.closed && res.manifold) << "gap " << gap;
    EXPECT_GT(c.volume, 0);
    EXPECT_EQ(c.euler % 2, 0);
  }
}

// A random occupancy of grid vertices with crossings at random positions on the sign-change
// edges (normals along the axis): every face and cell ambiguity occurs.
TriDexel random_field(int n, double density, unsigned seed) {
  GridParams gp;
  gp.resolution = n;
  gp.padding_cells = 1;
  const Grid g = make_grid(Vec3(0, 0, 0), Vec3(1, 1, 1), gp);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::uint8_t> in(std::size_t(g.n[0]) * g.n[1] * g.n[2], 0);
  for (int k = 1; k + 1 < g.n[2]; ++k)
    for (int j = 1; j + 1 < g.n[1]; ++j)
      for (int i = 1; i + 1 < g.n[0]; ++i) in[i + std::size_t(g.n[0]) * (j + std::size_t(g.n[1]) * k)] = u(rng) < density;
  std::vector<double> tpos(in.size() * 3);
  for (double& t : tpos) t = 0.05 + 0.9 * u(rng);
  TriDexel d(g);
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    d.build_axis(a, [&](int ib, int ic, std::vector<Crossing>& out) {
      std::array<int, 3> v{};
      v[b] = ib, v[c] = ic;
      for (int x = 0; x + 1 < g.n[a]; ++x) {
        v[a] = x;
        const std::size_t id0 = v[0] + std::size_t(g.n[0]) * (v[1] + std::size_t(g.n[1]) * v[2]);
        v[a] = x + 1;
        const std::size_t id1 = v[0] + std::size_t(g.n[0]) * (v[1] + std::size_t(g.n[1]) * v[2]);
        if (in[id0] == in[id1]) continue;
        Vec3 nn(0, 0, 0);
        nn[a] = in[id1] ? -1 : 1;
        out.push_back({x + tpos[3 * id0 + a], nn, -1});
      }
    });
  }
  return d;
}

TEST(Isosurface, RandomSignFieldsAreClosedManifold) {
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (double density : {0.3, 0.5}) {
      const TriDexel d = random_field(14, density, seed);
      Mesh m;
      const IsosurfaceResult r = extract(d, m);
      const auto c = check_surface(m);
      EXPECT_TRUE(c.closed_manifold()) << "seed " << seed;
      EXPECT_TRUE(r.closed && r.manifold) << "seed " << seed;
      EXPECT_EQ(r.synthesized_crossings, 0u);
      EXPECT_EQ(c.degenerate_faces, 0u);
      EXPECT_GT(c.volume, 0);
    }
}

TEST(Isosurface, DisagreeingAxesStillGiveAClosedSurface) {
  // Drop every crossing of one z line through a sphere: the vote fixes the signs and the
  // missing crossings are synthesized.
  const Vec3 c0(0, 0, 0);
  const Grid g = grid_around(c0 - Vec3(1, 1, 1), c0 + Vec3(1, 1, 1), 16);
  const auto sphere = test::solid_sphere(c0, 1);
  const int mid_i = g.n[0] / 2, mid_j = g.n[1] / 2;
  const auto broken = [&](int a, const Vec3& p) {
    if (a == 2 && std::abs(p[0] - g.vertex(mid_i, 0, 0)[0]) < 1e-9 && std::abs(p[1] - g.vertex(0, mid_j, 0)[1]) < 1e-9)
      return test::Intervals{};
    return sphere(a, p);
  };
  const TriDexel d = test::make_dexels(g, broken);
  Mesh m;
  const IsosurfaceResult r = extract(d, m);
  EXPECT_TRUE(check_surface(m).closed_manifold());
  EXPECT_EQ(r.synthesized_crossings, 2u);
}

TEST(Isosurface, FaceCapAndParams) {
  const Grid g = grid_around(Vec3(0, 0, 0), Vec3(1, 1, 1), 16);
  const TriDexel d = test::make_dexels(g, test::solid_sphere(Vec3(0.5, 0.5, 0.5), 0.5));
  Context ctx;
  Mesh m;
  IsosurfaceParams p;
  p.max_faces = 100;
  try {
    extract_isosurface(d, p, m, ctx);
    FAIL() << "expected a resource limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::ResourceLimit);
  }
  // The early bound (at least crossings / 3 faces, checked before the cells) never refuses a
  // surface that fits: max_faces = its own face count passes, over resolutions and offsets.
  for (const int n : {8, 16, 33, 64})
    for (const double shift : {0.0, 0.013, 0.5 / n}) {
      const Grid gn = grid_around(Vec3(0, 0, 0), Vec3(1, 1, 1), n);
      const TriDexel dn = test::make_dexels(gn, test::solid_sphere(Vec3(0.5 + shift, 0.5, 0.5 - shift), 0.41));
      Mesh full;
      const IsosurfaceResult all = extract_isosurface(dn, IsosurfaceParams{}, full, ctx);
      IsosurfaceParams exact;
      exact.max_faces = full.n_faces();
      Mesh again;
      EXPECT_NO_THROW(extract_isosurface(dn, exact, again, ctx)) << n << " " << shift;
      EXPECT_GE(3 * full.n_faces(), dn.crossing_count()) << n << " " << shift << " (" << all.band_cells << " band cells)";
    }
  p = IsosurfaceParams{};
  p.feature_angle_deg = 0;
  EXPECT_THROW(extract_isosurface(d, p, m, ctx), Error);
  p = IsosurfaceParams{};
  p.singular_value_threshold = 1;
  EXPECT_THROW(extract_isosurface(d, p, m, ctx), Error);
}

}  // namespace
}  // namespace meshprep
