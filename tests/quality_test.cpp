// The quality report on shapes with known answers: the seed's Fig. 2 cylinder (two normal-jump
// values), boxes (feature edges, volume, zero deviation against themselves), spheres against
// finer spheres, equilateral and needle triangles, self-intersections, open grids.
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

using namespace meshprep;

namespace {

QualityReport quality(const Mesh& mesh, const ReferenceSurface* ref = nullptr, QualityParams params = {},
                      bool verbose = false) {
  std::shared_ptr<spdlog::logger> logger;
  if (verbose) {
    logger = spdlog::stderr_color_mt("quality_bench_" + std::to_string(mesh.n_faces()));
    logger->set_level(spdlog::level::debug);
  }
  Context ctx(logger);
  return compute_quality(mesh, params, ref, ctx);
}

Mesh mesh_of(const TriangleSoup& s) { return test::to_mesh(s); }

}  // namespace

TEST(NormalJump, CylinderHasExactlyTwoNonFeatureValues) {
  const int segments = 32, rings = 4;
  const QualityReport q = quality(mesh_of(test::cylinder(1, 0, 2, segments, rings)));
  const double ring_step = 360.0 / segments;
  const AngleStats& nf = q.normal_jump.non_feature;
  // Diagonals (seg·rings), ring edges between rings (seg·(rings-1)), cap spokes (2·seg): 0°;
  // the vertical edges between columns (seg·rings): 360/segments.
  const std::size_t zeros = segments * rings + segments * (rings - 1) + 2 * segments;
  const std::size_t steps = segments * rings;
  EXPECT_EQ(nf.count, zeros + steps);
  EXPECT_NEAR(nf.min_deg, 0.0, 1e-9);
  EXPECT_NEAR(nf.max_deg, ring_step, 1e-9);
  EXPECT_NEAR(nf.p50_deg, 0.0, 1e-9);
  EXPECT_NEAR(nf.p95_deg, ring_step, 1e-9);
  EXPECT_NEAR(nf.mean_deg, ring_step * steps / (zeros + steps), 1e-9);
  std::size_t in_spikes = 0;
  for (std::size_t b = 0; b < nf.histogram.counts.size(); ++b) {
    if (b == 0) EXPECT_EQ(nf.histogram.counts[b], zeros);
    else if (b == static_cast<std::size_t>(ring_step)) EXPECT_EQ(nf.histogram.counts[b], steps);
    else EXPECT_EQ(nf.histogram.counts[b], 0u) << "bin " << b;
    in_spikes += nf.histogram.counts[b];
  }
  EXPECT_EQ(in_spikes, nf.count);
  // The cap rims are feature edges at exactly 90°.
  const AngleStats& f = q.normal_jump.feature;
  EXPECT_EQ(f.count, 2u * segments);
  EXPECT_NEAR(f.min_deg, 90.0, 1e-9);
  EXPECT_NEAR(f.max_deg, 90.0, 1e-9);
  EXPECT_NEAR(f.std_deg, 0.0, 1e-9);
  EXPECT_EQ(f.histogram.counts[90], 2u * segments);
}

TEST(NormalJump, FeaturePropertyDecides) {
  Mesh mesh = mesh_of(test::box({0, 0, 0}, {1, 1, 1}, 2));
  OpenMesh::EPropHandleT<bool> prop;
  mesh.add_property(prop, kEdgeFeature);
  std::size_t marked = 0;
  for (auto e : mesh.edges()) mesh.property(prop, e) = (e.idx() % 5 == 0) && (++marked > 0);
  const QualityReport q = quality(mesh);
  EXPECT_TRUE(q.normal_jump.features_from_property);
  EXPECT_EQ(q.normal_jump.feature.count, marked);
  EXPECT_EQ(q.normal_jump.non_feature.count + marked, mesh.n_edges());
}

TEST(Quality, BoxTopologyFeaturesAndVolume) {
  const int k = 3;
  const Mesh mesh = mesh_of(test::box({-1, 0, 1}, {1, 3, 5}, k));
  const QualityReport q = quality(mesh);
  const TopologyReport& t = q.topology;
  EXPECT_EQ(t.faces, 6u * k * k * 2);
  EXPECT_EQ(t.vertices, 6u * k * k + 2);  // V - E + F = 2 with E = 3F/2
  EXPECT_EQ(t.edges, t.faces * 3 / 2);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.boundary_loops, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(t.genus, 0);
  EXPECT_EQ(t.self_intersecting_pairs, 0u);
  ASSERT_TRUE(t.volume.has_value());
  EXPECT_NEAR(*t.volume, 2.0 * 3.0 * 4.0, 1e-12);
  EXPECT_EQ(q.normal_jump.feature.count, 12u * k);
  EXPECT_NEAR(q.normal_jump.feature.min_deg, 90, 1e-9);
  EXPECT_NEAR(q.normal_jump.feature.max_deg, 90, 1e-9);
  EXPECT_NEAR(q.normal_jump.non_feature.max_deg, 0, 1e-9);
  // Valence: sum of valences is 2E; every face-interior vertex of a regular grid has valence 6.
  std::size_t sum = 0, count = 0;
  for (std::size_t v = 0; v < q.valence.interior_histogram.size(); ++v) {
    sum += v * q.valence.interior_histogram[v];
    count += q.valence.interior_histogram[v];
  }
  EXPECT_EQ(count, t.vertices);
  EXPECT_EQ(sum, 2 * t.edges);
  EXPECT_EQ(q.valence.boundary_vertices, 0u);
  EXPECT_GE(q.valence.interior_histogram[6], 6u * (k - 1) * (k - 1));
  EXPECT_NEAR(q.valence.valence6_share, static_cast<double>(q.valence.interior_histogram[6]) / t.vertices, 1e-15);
  EXPECT_FALSE(q.normal_deviation.has_value());
  EXPECT_FALSE(q.distance.has_value());
}

TEST(Quality, BoxAgainstItselfHasZeroDeviationAndDistance) {
  const Mesh mesh = mesh_of(test::box({0, 0, 0}, {2, 1, 1}, 2));
  const ReferenceSurface ref(mesh);
  const QualityReport q = quality(mesh, &ref);
  ASSERT_TRUE(q.normal_deviation && q.distance);
  EXPECT_EQ(q.normal_deviation->all.max_deg, 0.0);
  EXPECT_EQ(q.normal_deviation->all.p95_deg, 0.0);
  EXPECT_EQ(q.normal_deviation->all.samples, mesh.n_faces() * 7);
  EXPECT_NEAR(q.normal_deviation->all.area, 10.0, 1e-12);  // the box's surface area
  EXPECT_EQ(q.normal_deviation->all.area_fraction_over_1deg, 0.0);
  EXPECT_LE(q.distance->hausdorff, 1e-12);
  EXPECT_LE(q.distance->rms, 1e-12);
  EXPECT_NEAR(q.distance->reference_bbox_diagonal, std::sqrt(6.0), 1e-12);
  // Every face of a box touches a feature edge (through a vertex) or is flat.
  const auto& d = *q.normal_deviation;
  EXPECT_EQ(d.flat.samples + d.blend.samples + d.feature.samples, d.all.samples);
  EXPECT_EQ(d.blend.samples, 0u);
  EXPECT_GT(d.feature.samples, 0u);
}

TEST(Quality, SphereAgainstFinerSphere) {
  const Mesh coarse = mesh_of(test::sphere({0, 0, 0}, 1, 3));
  const ReferenceSurface ref(mesh_of(test::sphere({0, 0, 0}, 1, 6)));
  const QualityReport q = quality(coarse, &ref);
  ASSERT_TRUE(q.normal_deviation && q.distance);
  // A flat face on the unit sphere deviates from the sphere normal by at most the angular
  // radius of the face, ≈ its circumradius (edge / √3); the longest subdivision-3 edge is ~0.18.
  double max_edge = 0;
  for (auto e : coarse.edges()) max_edge = std::max(max_edge, coarse.calc_edge_length(e));
  const double bound_deg = (max_edge / std::sqrt(3.0)) * 180 / M_PI;
  const DeviationStats& all = q.normal_deviation->all;
  EXPECT_GT(all.mean_deg, 0.2 * bound_deg);
  EXPECT_LT(all.max_deg, bound_deg * 1.1);
  EXPECT_LE(all.p50_deg, all.p95_deg);
  EXPECT_LE(all.p95_deg, all.p99_deg);
  EXPECT_LE(all.p99_deg, all.max_deg + 1e-6);
  EXPECT_GE(all.rms_deg, all.mean_deg);
  // Almost everything is "blend" (curved everywhere, below the feature angle).
  EXPECT_GT(q.normal_deviation->blend.samples, all.samples * 9 / 10);
  // Distance: the coarse sphere lies inside the fine one, at most its sagitta away.
  const double sagitta = 1 - std::sqrt(1 - max_edge * max_edge / 3);
  EXPECT_GT(q.distance->hausdorff, 0.0);
  EXPECT_LT(q.distance->hausdorff, sagitta * 1.1);
  EXPECT_NEAR(q.distance->hausdorff_rel, q.distance->hausdorff / ref.bbox_diagonal(), 1e-15);
  EXPECT_LE(q.distance->rms, q.distance->hausdorff);
  EXPECT_LE(q.distance->mean, q.distance->rms);

  // Vertex noise makes the normals noisier: p95 grows.
  TriangleSoup noisy = test::sphere({0, 0, 0}, 1, 3);
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.01);
  for (double& x : noisy.positions) x += g(rng);
  const QualityReport qn = quality(mesh_of(noisy), &ref);
  EXPECT_GT(qn.normal_deviation->all.p95_deg, all.p95_deg * 1.2);
  EXPECT_GT(qn.normal_jump.non_feature.std_deg, q.normal_jump.non_feature.std_deg);
}

TEST(TriangleQuality, EquilateralAndNeedle) {
  TriangleSoup s;
  const double h = std::sqrt(3.0) / 2;
  s.positions = {0, 0, 0, 1, 0, 0, 0.5, h, 0};
  s.triangles = {0, 1, 2};
  QualityReport q = quality(mesh_of(s));
  EXPECT_NEAR(q.triangle_quality.min_angle_deg, 60, 1e-9);
  EXPECT_NEAR(q.triangle_quality.max_angle_deg, 60, 1e-9);
  EXPECT_NEAR(q.triangle_quality.max_aspect_ratio, 1, 1e-12);
  EXPECT_EQ(q.triangle_quality.count_min_angle_below_20deg, 0u);
  EXPECT_EQ(q.triangle_quality.min_angle_histogram.counts.back(), 1u);  // the 55..60 bin holds 60
  EXPECT_EQ(q.topology.boundary_loops, 1u);

  const double eps = 1e-3;
  s.positions = {0, 0, 0, 1, 0, 0, 0.5, eps, 0};
  q = quality(mesh_of(s));
  const double base = std::atan(eps / 0.5) * 180 / M_PI;
  EXPECT_NEAR(q.triangle_quality.min_angle_deg, base, 1e-9);
  EXPECT_NEAR(q.triangle_quality.max_angle_deg, 180 - 2 * base, 1e-9);
  const double side = std::sqrt(0.25 + eps * eps), area = 0.5 * eps, inradius = 2 * area / (1 + 2 * side);
  EXPECT_NEAR(q.triangle_quality.max_aspect_ratio, 1 / (2 * std::sqrt(3.0) * inradius), 1e-6);
  EXPECT_EQ(q.triangle_quality.count_min_angle_below_1deg, 1u);
  EXPECT_EQ(q.triangle_quality.count_max_angle_above_170deg, 1u);
  EXPECT_EQ(q.triangle_quality.count_aspect_above_100, 1u);
  EXPECT_EQ(q.triangle_quality.degenerate_faces, 0u);

  s.positions = {0, 0, 0, 1, 0, 0, 2, 0, 0};  // collinear: zero area
  q = quality(mesh_of(s));
  EXPECT_EQ(q.triangle_quality.degenerate_faces, 1u);
  EXPECT_EQ(q.triangle_quality.count_aspect_above_100, 1u);
  EXPECT_EQ(q.triangle_quality.max_aspect_ratio, 0.0);  // over non-degenerate faces only
}

TEST(Quality, SelfIntersectionsAndComponents) {
  const TriangleSoup a = test::box({0, 0, 0}, {1, 1, 1}, 2);
  const QualityReport two = quality(mesh_of(test::concat(a, test::box({0.45, 0.45, 0.45}, {1.45, 1.45, 1.45}, 2))));
  EXPECT_GT(two.topology.self_intersecting_pairs, 0u);
  EXPECT_EQ(two.topology.components, 2u);
  EXPECT_EQ(two.topology.connected_parts, 2u);
  EXPECT_EQ(two.topology.closed_components, 2u);
  EXPECT_TRUE(two.topology.closed);
  EXPECT_NEAR(*two.topology.volume, 2.0, 1e-12);
  EXPECT_EQ(two.topology.euler_characteristic, 4);
  // Offset by half a box, their tessellations share edges (4 faces each), as surfaceCheck counts
  // them: not closed, one connected part of two zones (components), no boundary edge.
  const QualityReport sharing = quality(mesh_of(test::concat(a, test::box({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}, 2))));
  EXPECT_GT(sharing.topology.nonmanifold_edges, 0u);
  EXPECT_EQ(sharing.topology.boundary_edges, 0u);
  EXPECT_FALSE(sharing.topology.closed);
  EXPECT_EQ(sharing.topology.components, 2u);
  EXPECT_EQ(sharing.topology.connected_parts, 1u);
  TriangleSoup grid = test::grid(4, 4, 4, 4);
  grid.positions[3 * 6] = 2.6;  // drag vertex (1,1) across its neighbours: the grid folds over
  grid.positions[3 * 6 + 1] = 2.4;
  EXPECT_GT(quality(mesh_of(grid)).topology.self_intersecting_pairs, 0u);
  QualityParams off;
  off.self_intersections = false;
  const QualityReport skipped = quality(mesh_of(grid), nullptr, off);
  EXPECT_FALSE(skipped.topology.self_intersections_checked);
}

TEST(Quality, OpenGridBoundary) {
  const int n = 5;
  const QualityReport q = quality(mesh_of(test::grid(1, 1, n, n)));
  EXPECT_EQ(q.topology.boundary_loops, 1u);
  EXPECT_EQ(q.topology.boundary_edges, 4u * n);
  // Right isosceles triangles: OpenFOAM's quality area / (3 sqrt(3)/4 R²), R half the hypotenuse.
  EXPECT_NEAR(q.triangle_quality.min_quality, 4.0 / (3.0 * std::sqrt(3.0)), 1e-12);
  EXPECT_EQ(q.triangle_quality.count_quality_below_0_1, 0u);
  EXPECT_FALSE(q.topology.closed);
  EXPECT_FALSE(q.topology.volume.has_value());
  EXPECT_EQ(q.topology.closed_components, 0u);
  EXPECT_EQ(q.topology.euler_characteristic, 1);
  EXPECT_EQ(q.valence.boundary_vertices, 4u * n);
  EXPECT_EQ(q.valence.interior_vertices, static_cast<std::size_t>((n - 1) * (n - 1)));
  EXPECT_DOUBLE_EQ(q.valence.valence6_share, 1.0);
  EXPECT_EQ(q.normal_jump.feature.count, 0u);
  EXPECT_EQ(q.normal_jump.non_feature.count, q.topology.edges - q.topology.boundary_edges);
}

TEST(Quality, NonManifoldVertexIsCounted) {
  // Two triangles touching at one vertex only: one vertex with two fans.
  TriangleSoup s;
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  s.triangles = {0, 1, 2, 0, 3, 4};
  const QualityReport q = quality(mesh_of(s));
  EXPECT_EQ(q.topology.components, 2u);
  EXPECT_FALSE(q.topology.manifold);
  EXPECT_EQ(q.topology.nonmanifold_vertices, 1u);  // counted once, however the builder split it
  EXPECT_EQ(q.topology.nonmanifold_edges, 0u);
  EXPECT_EQ(q.topology.boundary_loops, 2u);
}

TEST(Quality, EmptyMeshAndBadParams) {
  const Mesh empty;
  const QualityReport q = quality(empty);
  EXPECT_EQ(q.topology.faces, 0u);
  EXPECT_FALSE(q.topology.closed);
  EXPECT_EQ(q.normal_jump.non_feature.count, 0u);
  QualityParams bad;
  bad.histogram_bin_deg = 0;
  EXPECT_THROW(quality(empty, nullptr, bad), Error);
  bad = {};
  bad.samples_per_face = 0;
  EXPECT_THROW(quality(empty, nullptr, bad), Error);
}

TEST(Quality, MoreSamplesPerFaceUseASquareRule) {
  const Mesh mesh = mesh_of(test::box({0, 0, 0}, {1, 1, 1}, 1));
  const ReferenceSurface ref(mesh);
  QualityParams p;
  p.samples_per_face = 10;  // rounded up to 16 = 4²
  const QualityReport q = quality(mesh, &ref, p);
  EXPECT_EQ(q.normal_deviation->all.samples, 12u * 16);
  EXPECT_NEAR(q.normal_deviation->all.area, 6.0, 1e-12);
}

// Timing on ~1.3M faces; run with --gtest_also_run_disabled_tests --gtest_filter=*Bench*.
TEST(Quality, DISABLED_Bench1M) {
  const Mesh mesh = mesh_of(test::sphere({0, 0, 0}, 1, 8));
  const ReferenceSurface ref(mesh_of(test::sphere({0, 0, 0}, 1, 7)));
  const QualityReport q = quality(mesh, &ref, {}, true);
  std::printf("faces %zu, reference faces %zu: compute_quality %.3f s (deviation p95 %.4f deg, hausdorff %.3g)\n",
              q.topology.faces, ref.face_count(), q.time_s, q.normal_deviation->all.p95_deg, q.distance->hausdorff);
  const QualityReport q0 = quality(mesh);
  std::printf("without reference: %.3f s\n", q0.time_s);
  EXPECT_EQ(q.topology.faces, 20u << 16);
}
