// Blend detection and the rib profile fit of the future resample_blends stage (issue 15):
// capped cylinders (radii, $fn, rotated and offset), tori, rounded boxes with exact fillets and
// spherical corners, the missing-property error, and the real filleted parts when present.
#include "pipeline/resample_blends/detect.h"
#include "pipeline/resample_blends/fit.h"

#include "io/mesh_io.h"
#include "pipeline/clean.h"
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/timer.h"
#include "pipeline/features.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "tests/support/blend_shapes.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>

namespace meshprep {
namespace {

using blends::Blend;
using blends::BlendDetectParams;
using test::filleted_foot;
using test::fillet_radius;
using test::rigid;
using test::rounded_box;
using test::transform;
using test::variable_fillet_bar;
constexpr double kPi = std::numbers::pi;

std::optional<Mesh> shared_mesh(const char* file) {
  const auto path = std::filesystem::path(MESHPREP_SHARED_MESHES) / file;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return build_mesh(io::read_mesh(path));
}

std::vector<Blend> detect(Mesh& mesh, const BlendDetectParams& p) {
  FeaturesParams fp;
  detect_features(mesh, fp);
  return blends::detect_blends(mesh, p);
}

// Distance of q to the line through o with unit direction d.
double line_distance(const Vec3& q, const Vec3& o, const Vec3& d) {
  const Vec3 w = q - o;
  return (w - OpenMesh::dot(w, d) * d).norm();
}

TEST(BlendFit, ExactOnACircleWithExactNormals) {
  std::vector<Vec3> p, n;
  std::vector<int> idx;
  const Vec3 c(1, -2, 0.5), t = Vec3(1, 2, 3).normalized();
  Vec3 u, v;
  blends::plane_basis(t, u, v);
  for (int i = 0; i < 7; ++i) {
    const double a = 0.3 * i;
    n.push_back(std::cos(a) * u + std::sin(a) * v);
    p.push_back(c + 2.5 * n.back() + (i % 3 - 1) * 0.1 * t);  // off-plane offsets are projected away
    idx.push_back(i);
  }
  const blends::CircleFit fit = blends::fit_rib_circle(p, n, idx.data(), idx.size(), c + 0.3 * u, t);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.radius, 2.5, 1e-12);
  EXPECT_NEAR((fit.centre - c).norm(), 0, 1e-12);
  EXPECT_LT(fit.rms, 1e-12);
  for (auto& x : n) x = -x;  // concave: the same circle seen from inside
  EXPECT_NEAR(blends::fit_rib_circle(p, n, idx.data(), idx.size(), c, t).radius, -2.5, 1e-12);
}

TEST(Blends, CappedCylindersAreOneClosedBlend) {
  for (double r : {0.5, 2.0, 7.0})
    for (int fn : {32, 64, 128}) {
      const double len = 6 * r;
      TriangleSoup s = test::cylinder(r, 0, len, fn, 12);
      const Vec3 axis = Vec3(1, 2, -0.5).normalized(), shift(3, -1, 2);
      transform(s, axis, 0.7, shift);
      Mesh mesh = test::to_mesh(s);
      BlendDetectParams p;
      p.max_radius_rel = 0.5;
      const std::vector<Blend> b = detect(mesh, p);
      ASSERT_EQ(b.size(), 1u) << "r " << r << " fn " << fn;
      const Vec3 o = rigid(Vec3(0, 0, 0), axis, 0.7, shift), d = rigid(Vec3(0, 0, 1), axis, 0.7, Vec3(0, 0, 0));
      double spine_err = 0;
      for (const auto& rib : b[0].spine) spine_err = std::max(spine_err, line_distance(rib.centre, o, d));
      std::printf("cylinder r %g fn %d: ribs %zu radius %.6g (err %.2e rel, min %.6g max %.6g) spine off axis %.2e r, rms %.2e, loops %zu rims %zu\n",
                  r, fn, b[0].spine.size(), b[0].radius, std::abs(b[0].radius - r) / r, b[0].radius_min, b[0].radius_max,
                  spine_err / r, b[0].fit_rms_max, b[0].boundary_loops.size(), b[0].rims.size());
      EXPECT_TRUE(b[0].closed_profile);
      EXPECT_FALSE(b[0].closed_spine);
      EXPECT_GE(b[0].spine.size(), 3u);
      EXPECT_NEAR(b[0].radius_min, r, 0.01 * r);
      EXPECT_NEAR(b[0].radius_max, r, 0.01 * r);
      EXPECT_LT(spine_err, 0.01 * r);
      EXPECT_EQ(b[0].boundary_loops.size(), 2u);  // the two cap rims, across the spine: ends
      EXPECT_EQ(b[0].rims.size(), 0u);
      for (const auto& rib : b[0].spine) EXPECT_EQ(rib.opening_angle, 2 * kPi);
    }
}

TEST(Blends, TorusIsOneClosedBlendAroundItsCore) {
  struct Case { double major, minor; int nu, nv; };
  for (const Case c : {Case{4, 1, 128, 48}, Case{5, 0.5, 160, 32}, Case{10, 2, 256, 64}}) {
    Mesh mesh = test::to_mesh(test::torus(c.major, c.minor, c.nu, c.nv));
    BlendDetectParams p;
    p.max_radius_rel = 0.5;
    const std::vector<Blend> b = detect(mesh, p);
    ASSERT_EQ(b.size(), 1u) << "R " << c.major << " r " << c.minor;
    double core = 0, worst = 0;
    for (const auto& rib : b[0].spine) {
      const Vec3 q = rib.centre;
      core = std::max(core, std::hypot(std::hypot(q[0], q[1]) - c.major, q[2]));
      worst = std::max(worst, std::abs(std::abs(rib.radius) - c.minor));
    }
    std::printf("torus R %g r %g (%dx%d): ribs %zu radius %.7g (err %.2e rel, worst rib %.2e rel) core dist %.2e r, loops %zu\n",
                c.major, c.minor, c.nu, c.nv, b[0].spine.size(), b[0].radius, std::abs(b[0].radius - c.minor) / c.minor,
                worst / c.minor, core / c.minor, b[0].boundary_loops.size());
    EXPECT_TRUE(b[0].closed_profile);
    EXPECT_TRUE(b[0].closed_spine);
    EXPECT_TRUE(b[0].boundary_loops.empty());
    EXPECT_LT(worst, 1e-3 * c.minor);
    EXPECT_LT(core, 5e-3 * c.minor);  // slab projection pulls centres inward by ~R δφ²/2
  }
}

TEST(Blends, RoundedBoxHasTwelveQuarterFillets) {
  struct Case { double a, r; int k, m; };
  for (const Case c : {Case{1, 0.2, 4, 16}, Case{1, 0.5, 8, 20}, Case{2, 0.1, 16, 40}}) {
    Mesh mesh = test::to_mesh(rounded_box(c.a, c.r, c.k, c.m));
    const std::vector<Blend> b = detect(mesh, {});
    std::printf("rounded box a %g r %g $fn %d: %zu blends\n", c.a, c.r, 8 * c.k, b.size());
    ASSERT_EQ(b.size(), 12u);
    for (const Blend& x : b) {
      double open_err = 0;
      for (const auto& rib : x.spine) open_err = std::max(open_err, std::abs(rib.opening_angle - kPi / 2));
      std::printf("  ribs %zu radius %.6g (err %.2e rel, min %.6g max %.6g) opening err %.2e rad, loops %zu rims %zu\n",
                  x.spine.size(), x.radius, std::abs(x.radius - c.r) / c.r, x.radius_min, x.radius_max, open_err,
                  x.boundary_loops.size(), x.rims.size());
      EXPECT_FALSE(x.closed_profile);
      EXPECT_FALSE(x.closed_spine);
      EXPECT_NEAR(x.radius_min, c.r, 0.01 * c.r);
      EXPECT_NEAR(x.radius_max, c.r, 0.01 * c.r);
      EXPECT_LT(open_err, 2e-3);  // end ribs next to the sphere corners: ~1e-3 rad
      EXPECT_EQ(x.boundary_loops.size(), 1u);
      EXPECT_EQ(x.rims.size(), 2u);
    }
  }
}

TEST(Blends, FilletAtACylindersFootIsOneClosedSpine) {
  struct Case { double big_r, r; int n, k; };
  for (const Case c : {Case{2, 0.3, 128, 8}, Case{5, 1, 256, 16}}) {
    Mesh mesh = test::to_mesh(filleted_foot(c.big_r, c.r, c.n, c.k));
    BlendDetectParams p;
    p.max_radius = 2.5 * c.r;  // the wall (radius R) and the plate's rim are no blends here
    const std::vector<Blend> b = detect(mesh, p);
    ASSERT_EQ(b.size(), 1u) << "R " << c.big_r << " r " << c.r;
    const Blend& x = b[0];
    double spine_err = 0, height_err = 0, rib_err = 0;
    for (const auto& rib : x.spine) {
      spine_err = std::max(spine_err, std::abs(std::hypot(rib.centre[0], rib.centre[1]) - (c.big_r + c.r)));
      height_err = std::max(height_err, std::abs(rib.centre[2] - c.r));
      rib_err = std::max(rib_err, std::abs(std::abs(rib.radius) - c.r));
    }
    std::printf("foot R %g r %g (%d around, %d per quarter): ribs %zu radius %.6g [%.6g, %.6g] worst rib %.2e r, spine radius err %.2e (R+r), height err %.2e r, rims %zu\n",
                c.big_r, c.r, c.n, c.k, x.spine.size(), x.radius, x.radius_min, x.radius_max, rib_err / c.r,
                spine_err / (c.big_r + c.r), height_err / c.r, x.rims.size());
    EXPECT_TRUE(x.closed_spine);
    EXPECT_FALSE(x.closed_profile);
    EXPECT_GE(x.spine.size(), 8u);
    EXPECT_LT(x.spine.front().radius, 0);  // concave
    EXPECT_LT(rib_err, 0.01 * c.r);
    EXPECT_LT(spine_err, 0.01 * (c.big_r + c.r));
    EXPECT_LT(height_err, 0.01 * c.r);
    EXPECT_EQ(x.rims.size(), 2u);
  }
}

TEST(Blends, VariableRadiusFilletFollowsItsRadius) {
  struct Case { double len, w, r0, r1; int nx, k; };
  for (const Case c : {Case{4, 1, 0.2, 0.3, 80, 8}, Case{10, 2.5, 0.5, 1.0, 120, 16}}) {
    Mesh mesh = test::to_mesh(variable_fillet_bar(c.len, c.w, c.r0, c.r1, c.nx, c.k));
    BlendDetectParams p;
    p.max_radius = 1.5 * c.r1;
    const std::vector<Blend> b = detect(mesh, p);
    ASSERT_EQ(b.size(), 1u) << "r0 " << c.r0 << " r1 " << c.r1;
    const Blend& x = b[0];
    double rib_err = 0;
    for (const auto& rib : x.spine) {
      const double truth = fillet_radius(rib.centre[0], c.len, c.r0, c.r1);
      rib_err = std::max(rib_err, std::abs(std::abs(rib.radius) - truth) / truth);
    }
    std::printf("variable fillet r %g..%g (L %g, %d slices, %d per quarter): ribs %zu radius [%.6g, %.6g] (err %.2e, %.2e rel) worst rib %.2e rel, rims %zu\n",
                c.r0, c.r1, c.len, c.nx, c.k, x.spine.size(), x.radius_min, x.radius_max, std::abs(x.radius_min - c.r0) / c.r0,
                std::abs(x.radius_max - c.r1) / c.r1, rib_err, x.rims.size());
    EXPECT_FALSE(x.closed_spine);
    EXPECT_GE(x.spine.size(), 8u);
    EXPECT_NEAR(x.radius_min, c.r0, 0.01 * c.r0);
    EXPECT_NEAR(x.radius_max, c.r1, 0.01 * c.r1);
    EXPECT_LT(rib_err, 0.01);
    EXPECT_EQ(x.rims.size(), 2u);
  }
}

TEST(Blends, MissingPropertiesAreAClearError) {
  Mesh mesh = test::to_mesh(test::torus());
  try {
    blends::detect_blends(mesh, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidInput);
    EXPECT_EQ(e.where(), "resample_blends");
    EXPECT_NE(e.reason().find("v:kmin"), std::string::npos) << e.reason();
  }
}

TEST(Blends, RealFilletedParts) {
  for (const char* file : {"091_wheel_assembly_part.stl", "abc3.stl"}) {
    std::optional<Mesh> mesh = shared_mesh(file);
    if (!mesh) GTEST_SKIP() << "shared meshes absent";
    detect_features(*mesh, FeaturesParams{});
    const BlendDetectParams p;
    const double max_r = p.max_radius_rel * bbox_diagonal(*mesh);
    const Timer timer;
    const std::vector<Blend> b = blends::detect_blends(*mesh, p);
    const double dt = timer.elapsed_s();
    std::size_t fitted = 0;
    std::printf("%s: %zu faces, %zu blends in %.3f s\n", file, mesh->n_faces(), b.size(), dt);
    for (const Blend& x : b) {
      if (x.spine.empty()) continue;
      ++fitted;
      std::printf("  faces %zu ribs %zu radius %.4g [%.4g, %.4g] rms %.2e closed %d/%d\n", x.faces.size(), x.spine.size(), x.radius,
                  x.radius_min, x.radius_max, x.fit_rms_max, x.closed_profile, x.closed_spine);
      EXPECT_GT(x.radius, 0);
      EXPECT_LT(x.radius, max_r);
    }
    EXPECT_GE(fitted, 1u) << file;
  }
}

// The mission's chain (clean → features → resample_blends → remesh, defaults) on real parts with
// blends: the propeller's thin open blades gave 412 faces under 1° (min 1e-14) after remesh,
// fans of collinear points split from a CAD cap beside the grids, over and over; remesh alone
// gave none. No face under 1° is left, and no more than remesh alone leaves.
TEST(BlendsRealData, ChainLeavesNoFlatFaces) {
  auto flat_faces = [](const Mesh& m) {
    std::size_t n = 0;
    for (auto f : m.faces()) {
      Vec3 q[3];
      int k = 0;
      for (auto v : m.fv_range(f)) q[k++] = m.point(v);
      n += geom::triangle_angles(q[0], q[1], q[2]).min() < geom::deg_to_rad(1.0);
    }
    return n;
  };
  for (const char* file : {"propeller.obj.gz", "091_wheel_assembly_part.stl", "abc3.stl", "flange.stl.gz"}) {
    std::optional<Mesh> mesh = shared_mesh(file);
    if (!mesh) GTEST_SKIP() << "shared meshes absent";
    Context ctx;
    clean(*mesh, CleanParams{}, ctx);
    FeaturesParams fp;
    fp.curvature = true;
    detect_features(*mesh, fp, ctx);
    Mesh plain = *mesh;
    const ResampleBlendsResult b = resample_blends(*mesh, ResampleBlendsParams{}, ctx);
    remesh(*mesh, RemeshParams{}, ctx);
    remesh(plain, RemeshParams{}, ctx);
    const std::size_t chain = flat_faces(*mesh), alone = flat_faces(plain);
    std::printf("%s: %zu blends resampled; faces under 1 deg: chain %zu, remesh alone %zu\n", file, b.blends_resampled, chain, alone);
    EXPECT_LE(chain, alone) << file;
    EXPECT_EQ(chain, 0u) << file;
  }
}

}  // namespace
}  // namespace meshprep
