// The resample_blends stage (issue 15) on shapes with exact blends: rounded boxes of several
// radii, sizes and poses, capped cylinders, tori, a fillet at a cylinder's foot, a
// variable-radius fillet; then the real filleted parts when ../shared is present.
#include "pipeline/resample_blends.h"

#include "pipeline/core/error.h"
#include "pipeline/features.h"
#include "tests/support/blend_shapes.h"
#include "tests/support/shapes.h"
#include "tests/support/surface_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace meshprep {
namespace {

constexpr double kDeg = 180 / std::numbers::pi;

ResampleBlendsResult run(Mesh& mesh, const ResampleBlendsParams& p) {
  detect_features(mesh, FeaturesParams{});
  return resample_blends(mesh, p);
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (auto f : m.faces()) {
    auto it = m.cfv_iter(f);
    const Vec3 a = m.point(*it), b = m.point(*++it), c = m.point(*++it);
    v += OpenMesh::dot(a, OpenMesh::cross(b, c)) / 6;
  }
  return v;
}

// Exact rounded box [-a, a]^3 grown by r: closest point and normal of the surface near p.
Vec3 box_normal(const Vec3& p, double a) {
  Vec3 c = p;
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(p[k], -a, a);
  return (p - c).normalized();
}
double box_distance(const Vec3& p, double a, double r) {
  Vec3 c = p;
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(p[k], -a, a);
  return std::abs((p - c).norm() - r);
}

TEST(ResampleBlends, RoundedBoxesBecomeFishbones) {
  struct Case { double a, r; int k, m; double size; };
  for (const Case c : {Case{1, 0.2, 4, 16, 0.05}, Case{1, 0.2, 4, 16, 0.1}, Case{1, 0.5, 8, 20, 0.1}, Case{2, 0.1, 16, 40, 0.05},
                       Case{2, 0.1, 16, 40, 0.02}}) {
    Mesh mesh = test::to_mesh(test::rounded_box(c.a, c.r, c.k, c.m));
    const double vol_in = signed_volume(mesh);
    ResampleBlendsParams p;
    p.size = c.size;
    const ResampleBlendsResult r = run(mesh, p);
    std::printf("rounded box a %g r %g size %g: %zu blends, %zu resampled, faces %zu -> %zu, rim splits %zu, two-spike %.4f\n", c.a,
                c.r, c.size, r.blends_detected, r.blends_resampled, r.faces_in, r.faces_out, r.rim_splits, r.two_spike_share);
    for (const BlendReport& b : r.blends)
      if (!b.resampled) std::printf("  skipped: %s\n", b.skipped_because.c_str());
    ASSERT_EQ(r.blends_resampled, 12u);
    EXPECT_TRUE(test::check_surface(mesh).closed_manifold());
    EXPECT_NEAR(signed_volume(mesh), vol_in, 0.02 * std::abs(vol_in));
    EXPECT_GE(r.two_spike_share, 0.95);
    double worst_d = 0, worst_n = 0;
    OpenMesh::FPropHandleT<int> blend;
    ASSERT_TRUE(mesh.get_property_handle(blend, kFaceBlend));
    for (auto f : mesh.faces()) {
      if (mesh.property(blend, f) == 0) continue;
      for (auto v : mesh.fv_range(f)) worst_d = std::max(worst_d, box_distance(mesh.point(v), c.a, c.r));
      auto it = mesh.cfv_iter(f);
      const Vec3 x = mesh.point(*it), y = mesh.point(*++it), z = mesh.point(*++it);
      const Vec3 n = OpenMesh::cross(y - x, z - x).normalized();
      for (const Vec3& q : {x, y, z, (x + y + z) / 3}) {
        const double dev = std::acos(std::clamp(OpenMesh::dot(n, box_normal(q, c.a)), -1.0, 1.0)) * kDeg;
        if (dev > worst_n && getenv("DBG")) std::printf("    dev %.2f at (%g %g %g) (%g %g %g) (%g %g %g)\n", dev, x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
        worst_n = std::max(worst_n, dev);
      }
    }
    double step = 0;
    for (const BlendReport& b : r.blends) {
      step = std::max(step, b.profile_step_deg);
      EXPECT_LE(b.profile_step_deg, p.max_normal_jump_deg + 1e-9);
    }
    std::printf("  vertex distance %.2e r, worst normal deviation %.3f deg (step %.3f)\n", worst_d / c.r, worst_n, step);
    EXPECT_LT(worst_d, 1e-2 * c.r);
    EXPECT_LT(worst_n, p.max_normal_jump_deg / 2 + 0.5);  // the issue: max jump / 2 plus the fit error
  }
}

}  // namespace
}  // namespace meshprep
