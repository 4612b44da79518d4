// The wrap stage on dirty meshes with known true surfaces: one closed manifold outward surface,
// within a cell of the true surface, sharp features kept; mesh_dexels' consistency rules.
#include "pipeline/wrap.h"

#include "io/mesh_io.h"
#include "pipeline/core/error.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/extract/mesh_dexel.h"
#include "tests/support/shapes.h"
#include "tests/support/surface_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

namespace meshprep {
namespace {

using test::check_surface;

// Distance from p to the surface of the box [lo, hi].
double box_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  Vec3 out(0, 0, 0);
  bool inside = true;
  double in_d = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (p[a] < lo[a]) out[a] = lo[a] - p[a], inside = false;
    else if (p[a] > hi[a]) out[a] = p[a] - hi[a], inside = false;
    in_d = std::min({in_d, p[a] - lo[a], hi[a] - p[a]});
  }
  return inside ? in_d : out.norm();
}

void add_triangle(TriangleSoup& s, const Vec3& a, const Vec3& b, const Vec3& c) {
  const auto base = static_cast<std::uint32_t>(s.vertex_count());
  for (const Vec3& p : {a, b, c}) s.positions.insert(s.positions.end(), {p[0], p[1], p[2]});
  s.triangles.insert(s.triangles.end(), {base, base + 1, base + 2});
}

// (Mesh m = to_mesh(...) constructs; OpenMesh's copy assignment would drop custom properties.)
WrapResult run_wrap(Mesh& m, int resolution) {
  Context ctx;
  WrapParams p;
  p.resolution = resolution;
  return wrap(m, p, ctx);
}

TEST(Wrap, CleanBoxIsReproducedWithExactFeatures) {
  const Vec3 lo(0.1, 0.2, 0.3), hi(1.3, 0.9, 1.05);
  Mesh m = test::to_mesh(test::box(lo, hi, 3));
  const WrapResult r = run_wrap(m, 40);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.euler, 2);
  EXPECT_EQ(r.dexels.lines_rebuilt, 0u);
  EXPECT_EQ(r.dexels.disagreeing_vertices, 0u);
  EXPECT_EQ(r.surface.corner_points, 8u);
  const double exact = (hi - lo)[0] * (hi - lo)[1] * (hi - lo)[2];
  EXPECT_NEAR(c.volume, exact, 1e-9 * exact);
  double worst = 0;
  for (auto vh : m.vertices()) worst = std::max(worst, box_distance(m.point(vh), lo, hi));
  EXPECT_LT(worst, 1e-9);
}

TEST(Wrap, BoxWithMissingFaceAndAStrayTriangle) {
  const Vec3 lo(0, 0, 0), hi(1, 0.8, 0.6);
  TriangleSoup s = test::keep_faces(test::box(lo, hi, 4), [&](const Vec3& c) { return c[2] < hi[2] - 1e-9; });  // no top face
  // A thin fin piercing the +x side face, oblique to all three axes.
  add_triangle(s, Vec3(0.9, 0.3, 0.25), Vec3(1.04, 0.33, 0.31), Vec3(0.95, 0.36, 0.37));
  Mesh m = test::to_mesh(s);
  const WrapResult r = run_wrap(m, 48);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_TRUE(r.surface.closed && r.surface.manifold);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 2);
  EXPECT_GT(r.dexels.lines_rebuilt, 0u);
  EXPECT_GT(r.dexels.synthesized, 0u);  // the missing face's crossings
  double worst = 0;
  for (auto vh : m.vertices()) worst = std::max(worst, box_distance(m.point(vh), lo, hi));
  EXPECT_LT(worst, r.voxel_size);
  const double exact = (hi - lo)[0] * (hi - lo)[1] * (hi - lo)[2];
  EXPECT_NEAR(c.volume, exact, 0.02 * exact);
  std::printf("[box missing face + fin] worst distance %.3g cells, volume error %.3g%%, %zu lines rebuilt, %zu synthesized\n",
              worst / r.voxel_size, 100 * (c.volume - exact) / exact, r.dexels.lines_rebuilt, r.dexels.synthesized);
}

TEST(Wrap, OverlappingBoxesUnite) {
  // Two raw overlapping boxes (their faces cross): the wrap is the union.
  const Vec3 a0(0, 0, 0), a1(1, 1, 1), b0(0.43, 0.37, 0.29), b1(1.47, 1.33, 1.39);
  TriangleSoup sb = test::box(b0, b1, 2);
  sb.face_region.assign(sb.triangle_count(), 0);  // concat shifts b past a: region 1
  TriangleSoup sa = test::box(a0, a1, 2);
  sa.face_region.assign(sa.triangle_count(), 0);
  TriangleSoup s = test::concat(sa, sb);
  s.region_names = {"a", "b"};
  Mesh m = test::to_mesh(s);
  const WrapResult r = run_wrap(m, 48);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 2);
  const auto vol = [](const Vec3& l, const Vec3& h) { return (h - l)[0] * (h - l)[1] * (h - l)[2]; };
  const Vec3 i0(std::max(a0[0], b0[0]), std::max(a0[1], b0[1]), std::max(a0[2], b0[2]));
  const Vec3 i1(std::min(a1[0], b1[0]), std::min(a1[1], b1[1]), std::min(a1[2], b1[2]));
  const double exact = vol(a0, a1) + vol(b0, b1) - vol(i0, i1);
  EXPECT_NEAR(c.volume, exact, 1e-3 * exact);
  // Distance to the union's surface: outside both boxes' interiors, on one of them.
  double worst = 0;
  for (auto vh : m.vertices()) {
    const Vec3 p = m.point(vh);
    const double da = box_distance(p, a0, a1), db = box_distance(p, b0, b1);
    worst = std::max(worst, std::min(da, db));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GE(r.surface.corner_points, 8u);
  // Regions kept: faces only box b has (x > 1.1) come from its triangles (region 1), faces only
  // box a has (x < 0.3) from region 0.
  std::size_t wrong = 0, counted = 0;
  for (auto fh : m.faces()) {
    const Vec3 g = m.calc_face_centroid(fh);
    if (g[0] > 1.1) ++counted, wrong += face_region(m, fh) != 1;
    if (g[0] < 0.3) ++counted, wrong += face_region(m, fh) != 0;
  }
  EXPECT_GT(counted, 100u);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(region_names(m).size(), 2u);
}

TEST(Wrap, SphereWithHolesIsClosed) {
  const double rad = 1;
  TriangleSoup s = test::keep_faces(test::sphere(Vec3(0, 0, 0), rad, 4), [&](const Vec3& c) {
    return c[2] < 0.99 * rad && !(c[0] > 0.98 * rad && std::abs(c[1]) < 0.1);  // a cap and a side hole
  });
  Mesh m = test::to_mesh(s);
  const WrapResult r = run_wrap(m, 64);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 2);
  double worst = 0;
  for (auto vh : m.vertices()) worst = std::max(worst, std::abs(m.point(vh).norm() - rad));
  EXPECT_LT(worst, r.voxel_size);
  EXPECT_EQ(c.degenerate_faces, 0u);
  const double exact = 4.0 / 3 * std::numbers::pi;
  EXPECT_NEAR(c.volume, exact, 0.02 * exact);
}

TEST(Wrap, InvertedMeshComesOutOutward) {
  TriangleSoup s = test::sphere(Vec3(0, 0, 0), 1, 3);
  for (std::size_t t = 0; t < s.triangle_count(); ++t) std::swap(s.triangles[3 * t + 1], s.triangles[3 * t + 2]);
  Mesh m = test::to_mesh(s);
  run_wrap(m, 32);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_GT(c.volume, 0.95 * 4.0 / 3 * std::numbers::pi * 0.99);
}

TEST(Wrap, SharedEdgesAndVerticesOnGridLinesCountOnce) {
  // A box whose vertices and edges lie exactly on grid lines: every line hits each face once.
  GridParams gp;
  gp.voxel_size = 0.25;
  const Grid g = make_grid(Vec3(0, 0, 0), Vec3(1, 1, 1), gp);
  // Box corners on grid vertices shifted by half a cell along x only: lines through edges/vertices.
  const Vec3 lo = g.vertex(3, 3, 3), hi = g.vertex(6, 6, 6);
  const TriangleSoup s = test::box(lo + Vec3(0.125, 0, 0), hi + Vec3(0.125, 0, 0), 3);
  MeshDexelStats st;
  const TriDexel d = mesh_dexels(s, g, &st);
  EXPECT_EQ(st.lines_rebuilt, 0u);
  EXPECT_EQ(st.disagreeing_vertices, 0u);
  EXPECT_EQ(st.dropped, 0u);
}

TEST(Wrap, RejectsBadInput) {
  Context ctx;
  Mesh empty;
  EXPECT_THROW(wrap(empty, WrapParams{}, ctx), Error);
  Mesh m = test::to_mesh(test::box());
  WrapParams p;
  p.resolution = 3;
  EXPECT_THROW(wrap(m, p, ctx), Error);
  p = WrapParams{};
  p.feature_angle_deg = 200;
  EXPECT_THROW(wrap(m, p, ctx), Error);
}

TEST(Wrap, BrokenPrintModel) {
  const std::filesystem::path path = std::filesystem::path(MESHPREP_SHARED_MESHES) / "thingi10k_1038439.stl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared meshes";
  Mesh m = build_mesh(io::read_mesh(path));
  Context ctx;
  WrapParams p;
  p.resolution = 128;
  const WrapResult r = wrap(m, p, ctx);
  const auto c = check_surface(m);
  EXPECT_TRUE(c.closed_manifold());
  EXPECT_TRUE(r.surface.closed && r.surface.manifold);
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_GT(c.volume, 0);
  std::printf("[thingi10k_1038439 @128] %zu -> %zu faces, %zu components, %zu lines rebuilt, %zu synthesized, %.3f s\n",
              r.faces_in, r.faces_out, c.components, r.dexels.lines_rebuilt, r.dexels.synthesized, r.time_s);
}

}  // namespace
}  // namespace meshprep
