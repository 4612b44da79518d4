// Principal curvatures against analytic answers: sphere κ1 = κ2 = 1/r, cylinder κmax = 1/r with
// dmax around the axis and κmin = 0 along it, sign by orientation, and neighbourhoods that stop
// at features (a subdivided box is flat everywhere, right up to its edges).
#include "pipeline/curvature.h"
#include "pipeline/features.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace meshprep {
namespace {

struct Curv {
  double kmin, kmax;
  Vec3 dmin, dmax;
};

Curv at(const Mesh& mesh, VertexHandle v) {
  const FeatureHandles h = find_feature_properties(mesh);
  return {mesh.property(h.kmin, v), mesh.property(h.kmax, v), mesh.property(h.dmin, v), mesh.property(h.dmax, v)};
}

FeaturesResult run(Mesh& mesh, int rings) {
  FeaturesParams p;
  p.curvature_rings = rings;
  Context ctx;
  return detect_features(mesh, p, ctx);
}

// Tolerance: 2% of 1/r on these tessellations (icosphere level 4: edge ≈ 0.08 r; cylinder:
// 64 segments), from the x⁴ term the paraboloid leaves out.
constexpr double kRelTol = 0.02;

TEST(Curvature, SphereIsUmbilicWithOneOverR) {
  const double r = 2;
  for (int rings : {1, 2, 3}) {
    Mesh mesh = test::to_mesh(test::sphere({1, 2, 3}, r, 4));
    const FeaturesResult res = run(mesh, rings);
    ASSERT_TRUE(res.curvature_computed);
    EXPECT_EQ(res.feature_edges, 0u);
    double worst = 0;
    for (auto v : mesh.vertices()) {
      const Curv c = at(mesh, v);
      worst = std::max({worst, std::abs(c.kmax - 1 / r), std::abs(c.kmin - 1 / r)});
      EXPECT_NEAR(std::abs(c.dmax.norm() - 1), 0, 1e-9);
      EXPECT_NEAR(OpenMesh::dot(c.dmax, c.dmin), 0, 1e-9);
    }
    EXPECT_LT(worst, kRelTol / r) << "rings " << rings;
    EXPECT_EQ(res.curvature.vertices, mesh.n_vertices());
    EXPECT_EQ(res.curvature.undefined_vertices, 0u);
    EXPECT_NEAR(res.curvature.abs_kmax_p50, 1 / r, kRelTol / r);
    EXPECT_NEAR(res.curvature.ratio_p50, 1, 0.05);
    const auto& hist = res.curvature.kmax.counts;
    EXPECT_EQ(std::accumulate(hist.begin(), hist.end(), std::uint64_t{0}), mesh.n_vertices());
  }
}

TEST(Curvature, InsideOutSphereIsConcave) {
  TriangleSoup s = test::sphere({0, 0, 0}, 1, 3);
  for (std::size_t t = 0; t < s.triangles.size(); t += 3) std::swap(s.triangles[t + 1], s.triangles[t + 2]);
  Mesh mesh = test::to_mesh(s);
  run(mesh, 2);
  for (auto v : mesh.vertices()) {
    EXPECT_NEAR(at(mesh, v).kmax, -1, 0.03);
    EXPECT_NEAR(at(mesh, v).kmin, -1, 0.03);
  }
}

TEST(Curvature, CylinderHasOneOverRAroundAndZeroAlong) {
  const double r = 1.5;
  for (int rings : {1, 2}) {
    Mesh mesh = test::to_mesh(test::cylinder(r, 0, 3, 64, 16));
    const FeaturesResult res = run(mesh, rings);
    EXPECT_EQ(res.lines, 2u);
    std::size_t side = 0, rim = 0, cap = 0;
    for (auto v : mesh.vertices()) {
      const Vec3 p = mesh.point(v);
      const Curv c = at(mesh, v);
      const double rho = std::hypot(p[0], p[1]);
      if (rho > 0.5 * r) {
        // Side and rim vertices (a rim vertex keeps the curvature of its smooth side sector).
        EXPECT_NEAR(c.kmax, 1 / r, kRelTol / r) << p;
        EXPECT_NEAR(c.kmin, 0, kRelTol / r) << p;
        const bool on_rim = p[2] == 0 || p[2] == 3;
        // A rim vertex fitted over one ring sees only 4 samples on one side: 3 unknowns, no
        // tilt correction, so its directions are checked from two rings on (values always).
        if (!on_rim || rings > 1) {
          const Vec3 radial(p[0] / rho, p[1] / rho, 0);
          EXPECT_LT(std::abs(c.dmax[2]), 0.02) << p << " rings " << rings;  // around the axis
          EXPECT_LT(std::abs(OpenMesh::dot(c.dmax, radial)), 0.02) << p;    // tangent to the circle
          EXPECT_GT(std::abs(c.dmin[2]), 0.999) << p;                       // along the axis
        }
        on_rim ? ++rim : ++side;
      } else {
        EXPECT_NEAR(c.kmax, 0, 1e-9) << p;  // cap centre: flat
        ++cap;
      }
    }
    EXPECT_EQ(rim, 128u);
    EXPECT_EQ(side, 64u * 15);
    EXPECT_EQ(cap, 2u);
  }
}

// Box faces are flat: with neighbourhoods stopping at the box edges every vertex has κ = 0;
// ignoring the features (all edges smooth) bends the vertices next to the edges.
TEST(Curvature, NeighbourhoodsDoNotCrossFeatures) {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 6));
  const FeaturesResult res = run(mesh, 2);
  ASSERT_EQ(res.feature_edges, 72u);
  for (auto v : mesh.vertices()) {
    const Curv c = at(mesh, v);
    EXPECT_NEAR(c.kmax, 0, 1e-9) << mesh.point(v);
    EXPECT_NEAR(c.kmin, 0, 1e-9) << mesh.point(v);
  }
  std::vector<Vec3> normals;
  std::vector<double> areas;
  compute_face_geometry(mesh, normals, areas);
  const std::vector<std::uint8_t> none(mesh.n_edges(), 0);
  const CurvatureField blind = compute_curvature(mesh, normals, areas, none, 2);
  std::size_t bent = 0;
  for (auto v : mesh.vertices()) bent += std::abs(blind.kmax[static_cast<std::size_t>(v.idx())]) > 0.1;
  EXPECT_GT(bent, 100u);
}

TEST(Curvature, OpenGridBoundaryIsHandled) {
  Mesh mesh = test::to_mesh(test::grid(1, 1, 8, 8));
  const FeaturesResult res = run(mesh, 2);
  EXPECT_EQ(res.curvature.vertices, mesh.n_vertices());
  EXPECT_EQ(res.curvature.kmax_min, 0);
  EXPECT_EQ(res.curvature.kmax_max, 0);
}

TEST(Curvature, IsolatedVertexIsUndefined) {
  TriangleSoup s = test::sphere({0, 0, 0}, 1, 1);
  Mesh mesh = test::to_mesh(s);
  mesh.add_vertex(Vec3(5, 5, 5));
  const FeaturesResult res = run(mesh, 2);
  EXPECT_EQ(res.curvature.undefined_vertices, 1u);
  EXPECT_EQ(res.curvature.vertices, mesh.n_vertices() - 1);
}

}  // namespace
}  // namespace meshprep
