// Principal curvatures against analytic answers: sphere κ1 = κ2 = 1/r, cylinder κmax = 1/r with
// dmax around the axis and κmin = 0 along it, sign by orientation, and neighbourhoods that stop
// at features (a subdivided box is flat everywhere, right up to its edges).
#include "pipeline/curvature.h"
#include "pipeline/features.h"
#include "tests/support/curvature_reference.h"
#include "tests/support/shapes.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numeric>
#include <set>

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

// The 2-ring fit against the same least-squares problem set up the plain way (circulator 2-ring
// in a std::set, dense 5-column design matrix, Eigen QR) at every vertex of a torus (no umbilics,
// both signs of Gaussian curvature, > 4096 vertices so the parallel path runs): the batched,
// moment-based solve changes nothing but rounding. Also the torus's analytic curvatures:
// κ = 1/r around the tube, cos v / (R + r cos v) along it.
TEST(Curvature, MatchesDenseLeastSquaresOnTorus) {
  const double R = 3, r = 1;
  Mesh mesh = test::to_mesh(test::torus(R, r, 128, 48));
  ASSERT_GT(mesh.n_vertices(), 4096u);
  std::vector<Vec3> normals;
  std::vector<double> areas;
  compute_face_geometry(mesh, normals, areas);
  const std::vector<std::uint8_t> none(mesh.n_edges(), 0);
  const CurvatureField field = compute_curvature(mesh, normals, areas, none, 2);
  double worst_ref = 0, worst_dir = 0, worst_kmax = 0, worst_kmin = 0;
  for (auto v : mesh.vertices()) {
    const auto i = static_cast<std::size_t>(v.idx());
    Vec3 n(0, 0, 0);
    for (auto f : mesh.vf_range(v)) n += areas[static_cast<std::size_t>(f.idx())] * normals[static_cast<std::size_t>(f.idx())];
    n.normalize();
    const test::PlainFit fit = test::plain_paraboloid_fit(mesh, v, n);
    const Vec3 &t1 = fit.t1, &t2 = fit.t2;
    Eigen::Matrix2d shape;
    shape << 2 * fit.a, fit.b, fit.b, 2 * fit.c;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(shape);
    const int big = std::abs(eig.eigenvalues()[1]) >= std::abs(eig.eigenvalues()[0]) ? 1 : 0;
    const double kmax = eig.eigenvalues()[big], kmin = eig.eigenvalues()[1 - big];
    const Vec3 dmax = eig.eigenvectors()(0, big) * t1 + eig.eigenvectors()(1, big) * t2;
    ASSERT_TRUE(field.defined[i]);
    worst_ref = std::max({worst_ref, std::abs(field.kmax[i] - kmax), std::abs(field.kmin[i] - kmin)});
    worst_dir = std::max(worst_dir, 1 - std::abs(OpenMesh::dot(field.dmax[i], dmax)));
    const Vec3 p = mesh.point(v);
    const double cos_v = (std::hypot(p[0], p[1]) - R) / r;
    worst_kmax = std::max(worst_kmax, std::abs(field.kmax[i] - 1 / r));
    worst_kmin = std::max(worst_kmin, std::abs(field.kmin[i] - cos_v / (R + r * cos_v)));
  }
  EXPECT_LT(worst_ref, 3e-8);  // the fit's 1e-9 ridge; measured 5.3e-9
  EXPECT_LT(worst_dir, 1e-9);
  // Analytic, on this 128 × 48 tessellation (edges 0.13 r around the tube, up to 0.2 r along
  // it): measured 0.0167 and 0.0042.
  EXPECT_LT(worst_kmax, 0.02 / r);
  EXPECT_LT(worst_kmin, 0.005 / r);
}

// Fits run several neighbourhoods side by side in SIMD lanes: a vertex's result must not depend
// on which neighbourhoods share its batch. Renumbering the vertices (reversed order) changes
// every batch; the curvatures agree to rounding (the sample order changes with the numbering).
TEST(Curvature, ResultDoesNotDependOnBatchPartners) {
  const TriangleSoup soup = test::cylinder(1.5, 0, 3, 64, 16);
  TriangleSoup reversed = soup;
  const std::size_t nv = soup.positions.size() / 3;
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) reversed.positions[3 * (nv - 1 - i) + k] = soup.positions[3 * i + k];
  for (auto& t : reversed.triangles) t = static_cast<std::uint32_t>(nv - 1 - t);
  auto field_of = [](const TriangleSoup& s, Mesh& mesh) {
    mesh = test::to_mesh(s);
    std::vector<Vec3> normals;
    std::vector<double> areas;
    compute_face_geometry(mesh, normals, areas);
    std::vector<std::uint8_t> feature(mesh.n_edges(), 0);
    for (auto e : mesh.edges()) feature[static_cast<std::size_t>(e.idx())] = mesh.is_boundary(e) || std::abs(mesh.calc_dihedral_angle(e)) > 0.5;
    return compute_curvature(mesh, normals, areas, feature, 2);
  };
  Mesh ma, mb;
  const CurvatureField a = field_of(soup, ma), b = field_of(reversed, mb);
  ASSERT_EQ(ma.n_vertices(), nv);
  ASSERT_EQ(mb.n_vertices(), nv);
  double worst = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    const std::size_t j = nv - 1 - i;
    ASSERT_EQ(ma.point(VertexHandle(static_cast<int>(i))), mb.point(VertexHandle(static_cast<int>(j))));
    EXPECT_EQ(a.defined[i], b.defined[j]);
    worst = std::max({worst, std::abs(a.kmax[i] - b.kmax[j]), std::abs(a.kmin[i] - b.kmin[j])});
  }
  EXPECT_LT(worst, 1e-12);
}

// Radial noise of ±0.2% of r on the icosphere (edge ≈ 0.08 r: the noise reaches 60% of the
// height 0.0032 r the curvature gives a 1-ring neighbour): the 2-ring fit averages it down, the
// 1-ring fit (five or six samples for five unknowns) hardly. Mean and 95th percentile of
// |κ - 1/r| · r.
TEST(Curvature, NoisySphereTwoRingsBeatOneRing) {
  const double r = 2;
  TriangleSoup s = test::sphere({0, 0, 0}, r, 4);
  std::uint64_t state = 12345;
  for (std::size_t i = 0; i < s.positions.size(); i += 3) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double u = static_cast<double>(state >> 11) * 0x1.0p-53 * 2 - 1;  // [-1, 1)
    const double scale = 1 + 0.002 * u;
    for (int k = 0; k < 3; ++k) s.positions[i + static_cast<std::size_t>(k)] *= scale;
  }
  Mesh mesh = test::to_mesh(s);
  std::vector<Vec3> normals;
  std::vector<double> areas;
  compute_face_geometry(mesh, normals, areas);
  const std::vector<std::uint8_t> none(mesh.n_edges(), 0);
  auto errors = [&](int rings) {
    const CurvatureField f = compute_curvature(mesh, normals, areas, none, rings);
    std::vector<double> e;
    for (std::size_t i = 0; i < f.kmax.size(); ++i) {
      e.push_back(std::abs(f.kmax[i] - 1 / r) * r);
      e.push_back(std::abs(f.kmin[i] - 1 / r) * r);
    }
    std::sort(e.begin(), e.end());
    return std::pair{std::accumulate(e.begin(), e.end(), 0.0) / static_cast<double>(e.size()), e[e.size() * 95 / 100]};
  };
  const auto [mean1, p95_1] = errors(1);
  const auto [mean2, p95_2] = errors(2);
  RecordProperty("mean_rel_error_1ring", std::to_string(mean1));
  RecordProperty("mean_rel_error_2rings", std::to_string(mean2));
  RecordProperty("p95_rel_error_1ring", std::to_string(p95_1));
  RecordProperty("p95_rel_error_2rings", std::to_string(p95_2));
  EXPECT_LT(mean2, 0.5 * mean1);
  EXPECT_LT(p95_2, 0.5 * p95_1);
  // Measured: mean 0.46 (1 ring) vs 0.12 (2 rings), 95th percentile 1.09 vs 0.28.
  EXPECT_LT(mean2, 0.15);
  EXPECT_LT(p95_2, 0.35);
}

}  // namespace
}  // namespace meshprep
