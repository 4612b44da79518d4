// decimate stage: feature lines and corners of a box kept exactly, target reached on a sphere,
// the distance bound enforced (measured by the quality report), regions and boundaries kept,
// cancellation and parameter checks; the projection certificate of the self-intersection test
// gives the exact test's verdicts.
#include "pipeline/decimate.h"

#include "io/mesh_io.h"
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/decimate/detail.h"
#include "pipeline/quality.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <set>

namespace meshprep {
namespace {

// A mesh of ../shared/data/meshes, or none when that folder is absent (the test then skips).
std::optional<Mesh> shared_mesh(const char* file) {
  const auto path = std::filesystem::path(MESHPREP_SHARED_MESHES) / file;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return build_mesh(io::read_mesh(path));
}

QualityReport quality_of(const Mesh& m, const Mesh& input, Context& ctx) {
  ReferenceSurface ref(input);
  return compute_quality(m, QualityParams{}, &ref, ctx);
}

// Distance of p to the surface of the unit box, and whether it is inside the box's bounds.
double box_surface_distance(const Vec3& p) {
  double d = INFINITY;
  for (int k = 0; k < 3; ++k) d = std::min({d, std::abs(p[k]), std::abs(p[k] - 1)});
  return d;
}

std::size_t flipped_faces_on_sphere(const Mesh& m) {
  std::size_t flipped = 0;
  for (auto f : m.faces()) {
    Vec3 q[3];
    int k = 0;
    for (auto v : m.fv_range(f)) q[k++] = m.point(v);
    flipped += OpenMesh::dot(geom::triangle_normal(q[0], q[1], q[2]), q[0] + q[1] + q[2]) <= 0;
  }
  return flipped;
}

TEST(Decimate, BoxToItsMinimumKeepsFeatureLinesAndCorners) {
  Context ctx;
  const Mesh input = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 8));
  Mesh m = input;
  DecimateParams p;
  p.target_faces = 1;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_EQ(r.faces_in, 6u * 8 * 8 * 2);
  EXPECT_EQ(r.corners, 8u);
  EXPECT_EQ(r.faces_out, 12u);  // the fewest a box with its 8 corners fixed can have
  EXPECT_EQ(m.n_vertices(), 8u);
  std::set<std::array<double, 3>> corners;
  for (auto v : m.vertices()) {
    const Vec3 p3 = m.point(v);
    EXPECT_EQ(box_surface_distance(p3), 0.0);
    corners.insert({p3[0], p3[1], p3[2]});
  }
  for (int c = 0; c < 8; ++c) EXPECT_TRUE(corners.count({double(c & 1), double(c >> 1 & 1), double(c >> 2 & 1)}));
  // The 12 box edges survive as feature edges of total length 12, each on a box edge.
  OpenMesh::EPropHandleT<bool> feature;
  ASSERT_TRUE(m.get_property_handle(feature, kEdgeFeature));
  double feature_length = 0;
  for (auto e : m.edges()) {
    if (!m.property(feature, e)) continue;
    const Vec3 a = m.point(m.from_vertex_handle(m.halfedge_handle(e, 0)));
    const Vec3 b = m.point(m.to_vertex_handle(m.halfedge_handle(e, 0)));
    int same = 0;
    for (int k = 0; k < 3; ++k) same += a[k] == b[k];
    EXPECT_EQ(same, 2);  // axis-parallel, between two corners
    feature_length += (a - b).norm();
  }
  EXPECT_NEAR(feature_length, 12.0, 1e-12);
  EXPECT_EQ(r.feature_edges_out, 12u);
  const QualityReport q = quality_of(m, input, ctx);
  EXPECT_TRUE(q.topology.closed);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(q.topology.self_intersecting_pairs, 0u);
  ASSERT_TRUE(q.normal_deviation.has_value());
  EXPECT_LT(q.normal_deviation->all.max_deg, 1e-6);
  EXPECT_LT(q.distance->hausdorff, 1e-12);
}

TEST(Decimate, LockedFeaturesKeepEveryInputFeatureEdge) {
  Context ctx;
  Mesh m = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 6));
  DecimateParams p;
  p.target_faces = 1;
  p.lock_features = true;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_EQ(r.feature_edges_in, 12u * 6);
  EXPECT_EQ(r.feature_edges_out, 12u * 6);
  std::size_t on_box_edges = 0;
  for (auto v : m.vertices()) {
    int extreme = 0;
    for (int k = 0; k < 3; ++k) extreme += m.point(v)[k] == 0 || m.point(v)[k] == 1;
    on_box_edges += extreme >= 2;
  }
  EXPECT_EQ(on_box_edges, 8u + 12u * 5);  // every line vertex of the input is still there
  EXPECT_GT(r.refused_by_feature, 0u);
}

TEST(Decimate, SphereReachesTargetClosedManifoldNoFlips) {
  Context ctx;
  const Mesh input = test::to_mesh(test::sphere({0, 0, 0}, 1, 5));
  ctx.set_reference(std::make_shared<ReferenceSurface>(input));
  Mesh m = input;
  DecimateParams p;
  p.target_ratio = 0.1;
  p.project_onto = "reference";  // measured against the job's reference (without a bound: only then)
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_EQ(r.faces_in, 20480u);
  EXPECT_EQ(r.target_faces, 2048u);
  EXPECT_TRUE(r.reached_target);
  EXPECT_NEAR(double(r.faces_out), 2048.0, 0.01 * 2048);
  EXPECT_EQ(flipped_faces_on_sphere(m), 0u);
  const QualityReport q = quality_of(m, input, ctx);
  EXPECT_TRUE(q.topology.closed);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(q.topology.components, 1u);
  EXPECT_EQ(q.topology.genus, 0);
  EXPECT_EQ(q.topology.self_intersecting_pairs, 0u);
  EXPECT_EQ(q.triangle_quality.degenerate_faces, 0u);
  EXPECT_GE(q.triangle_quality.min_angle_deg, p.degenerate_angle_deg);
  // 2048 faces on a unit sphere: chord sagitta of edges ~0.08 long is ~1e-3.
  EXPECT_LT(q.distance->hausdorff, 5e-3);
  EXPECT_LT(q.normal_deviation->all.p95_deg, 5.0);
  // Measured at 7 points per face, as the report's forward distance (its sample points differ).
  EXPECT_NEAR(r.achieved_max_error, q.distance->forward_max, 0.25 * q.distance->forward_max);
}

TEST(Decimate, MaxErrorIsEnforced) {
  Context ctx;
  const Mesh input = test::to_mesh(test::sphere({0, 0, 0}, 1, 4));
  for (double bound : {2e-3, 1e-2}) {
    Mesh m = input;
    DecimateParams p;
    p.target_ratio = 0.01;  // unreachable within the bound: the bound stops the decimation
    p.max_error = bound;
    const DecimateResult r = decimate(m, p, ctx);
    EXPECT_FALSE(r.reached_target);
    EXPECT_LT(r.faces_out, r.faces_in / 2);
    EXPECT_GT(r.refused_by_error, 0u);
    EXPECT_LE(r.achieved_max_error, bound);
    const QualityReport q = quality_of(m, input, ctx);
    EXPECT_LE(q.distance->hausdorff, bound) << "bound " << bound;
    EXPECT_TRUE(q.topology.closed);
  }
}

// A CAD export's faces are large: with only the input vertices held within the bound, points
// inside the input faces ended farther from the output (the thin-walled abc8 lid at 6e-3 of the
// diagonal: 1.02e-2 by the quality report). The bound holds the report's own samples too.
TEST(Decimate, MaxErrorHoldsInsideLargeCadFaces) {
  const std::optional<Mesh> input = shared_mesh("abc8.stl");
  if (!input) GTEST_SKIP() << "shared meshes absent";
  Context ctx;
  Mesh m = *input;
  DecimateParams p;
  p.target_ratio = 0.1;
  p.max_error_rel = 6e-3;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_GT(r.refused_by_error, 0u);
  EXPECT_LT(r.faces_out, r.faces_in / 4);
  const QualityReport q = quality_of(m, *input, ctx);
  EXPECT_LE(q.distance->backward_max, r.max_error_bound);
  EXPECT_LE(q.distance->forward_max, r.max_error_bound);
}

TEST(Decimate, RelativeMaxErrorUsesTheBboxDiagonal) {
  Context ctx;
  Mesh m = test::to_mesh(test::sphere({0, 0, 0}, 1, 3));
  DecimateParams p;
  p.max_error_rel = 1e-3;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_NEAR(r.max_error_bound, 1e-3 * 2 * std::sqrt(3.0), 1e-6);  // icosphere bbox ≈ [-1,1]³
}

// A "car-like" body: a sphere whose faces are labelled roof / body / floor by height.
TEST(Decimate, RegionsAndTheirBordersAreKept) {
  Context ctx;
  TriangleSoup soup = test::sphere({0, 0, 0}, 1, 4);
  soup.region_names = {"body", "roof", "floor"};
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    double z = 0;
    for (int k = 0; k < 3; ++k) z += soup.positions[3 * soup.triangles[3 * t + k] + 2] / 3;
    soup.face_region.push_back(z > 0.4 ? 1 : z < -0.4 ? 2 : 0);
  }
  const Mesh input = test::to_mesh(soup);
  auto border_points = [](const Mesh& mesh) {
    std::set<std::array<double, 3>> pts;
    for (auto e : mesh.edges()) {
      const auto h = mesh.halfedge_handle(e, 0);
      if (face_region(mesh, mesh.face_handle(h)) == face_region(mesh, mesh.opposite_face_handle(h))) continue;
      for (auto v : {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)})
        pts.insert({mesh.point(v)[0], mesh.point(v)[1], mesh.point(v)[2]});
    }
    return pts;
  };
  auto region_areas = [](const Mesh& mesh) {
    std::vector<double> area(3, 0);
    for (auto f : mesh.faces()) {
      Vec3 q[3];
      int k = 0;
      for (auto v : mesh.fv_range(f)) q[k++] = mesh.point(v);
      area[face_region(mesh, f)] += geom::triangle_area(q[0], q[1], q[2]);
    }
    return area;
  };
  Mesh m = input;
  DecimateParams p;
  p.target_ratio = 0.1;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_LT(r.faces_out, r.faces_in / 4);
  const QualityReport q = quality_of(m, input, ctx);
  EXPECT_TRUE(q.topology.closed);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(region_names(m), soup.region_names);
  const auto in_border = border_points(input), out_border = border_points(m);
  EXPECT_GE(out_border.size(), 6u);
  for (const auto& pt : out_border) EXPECT_TRUE(in_border.count(pt)) << "border vertex left the input border";
  const auto a_in = region_areas(input), a_out = region_areas(m);
  for (int g = 0; g < 3; ++g) EXPECT_NEAR(a_out[g], a_in[g], 0.03 * a_in[g]) << "region " << g;
}

TEST(Decimate, OpenGridKeepsItsBoundary) {
  Context ctx;
  Mesh m = test::to_mesh(test::grid(1, 1, 24, 24));
  DecimateParams p;
  p.target_ratio = 0.05;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_TRUE(r.reached_target);
  double boundary_length = 0;
  std::size_t corners = 0;
  for (auto v : m.vertices()) {
    const Vec3 x = m.point(v);
    EXPECT_EQ(x[2], 0.0);
    const bool on_x = x[0] == 0 || x[0] == 1, on_y = x[1] == 0 || x[1] == 1;
    if (m.is_boundary(v)) {
      EXPECT_TRUE(on_x || on_y);
    }
    corners += on_x && on_y;
  }
  for (auto e : m.edges())
    if (m.is_boundary(e)) boundary_length += m.calc_edge_length(e);
  EXPECT_EQ(corners, 4u);
  EXPECT_NEAR(boundary_length, 4.0, 1e-12);
  const QualityReport q = compute_quality(m, QualityParams{}, nullptr, ctx);
  EXPECT_EQ(q.topology.boundary_loops, 1u);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(q.topology.components, 1u);
}

TEST(Decimate, CancellationLeavesTheMeshUnchanged) {
  Context ctx;
  Mesh m = test::to_mesh(test::sphere({0, 0, 0}, 1, 3));
  const std::size_t faces = m.n_faces();
  ctx.request_cancel();
  EXPECT_THROW(decimate(m, DecimateParams{}, ctx), Cancelled);
  EXPECT_EQ(m.n_faces(), faces);
}

TEST(Decimate, BadParamsAreInvalidJob) {
  Context ctx;
  Mesh m = test::to_mesh(test::sphere({0, 0, 0}, 1, 1));
  auto code_of = [&](auto set) {
    DecimateParams p;
    set(p);
    try {
      decimate(m, p, ctx);
    } catch (const Error& e) {
      return e.code();
    }
    return ExitCode::Ok;
  };
  EXPECT_EQ(code_of([](DecimateParams& p) { p.target_ratio = 0; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_error = -1; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_normal_deviation_deg = 120; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_fold_angle_deg = 181; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_plane_distance_rel = -0.1; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_aspect_ratio = 0.5; }), ExitCode::InvalidJob);
  EXPECT_EQ(code_of([](DecimateParams& p) { p.max_passes = 0; }), ExitCode::InvalidJob);
}

// Every vertex moved by up to `amount` times the mean edge length in each coordinate (seeded).
TriangleSoup crumpled(TriangleSoup soup, double amount, unsigned seed) {
  double length = 0;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = soup.triangles[3 * t + k], b = soup.triangles[3 * t + (k + 1) % 3];
      double d2 = 0;
      for (int i = 0; i < 3; ++i) d2 += std::pow(soup.positions[3 * a + i] - soup.positions[3 * b + i], 2);
      length += std::sqrt(d2);
    }
  length /= double(3 * soup.triangle_count());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount * length, amount * length);
  for (double& x : soup.positions) x += u(rng);
  return soup;
}

// Every edge's planned collapse gets the same verdict with the projection certificate (which
// clears 2-ring faces without the exact pair tests) as with the exact test alone, on smooth and
// crumpled shapes; on the smooth ones the certificate clears the whole 2-ring of many collapses
// (55% on the sphere, 19% on the coarse torus, whose grid lines make flat link corners), on the
// crumpled ones the exact test refuses some.
TEST(Decimate, EmbeddingCertificateGivesTheExactVerdicts) {
  using namespace decimate_detail;
  DecimateParams p;
  p.feature_angle_deg = 180;  // no dihedral features: every edge plans a free collapse
  for (const double amount : {0.0, 0.3, 0.6})
    for (const TriangleSoup& shape : {test::sphere({0, 0, 0}, 1, 4), test::torus(3, 1, 48, 24)}) {
      SCOPED_TRACE(amount);
      const Mesh mesh = test::to_mesh(crumpled(shape, amount, 7));
      State s;
      s.params = &p;
      prepare_state(s, mesh);
      std::size_t edges = 0, cleared = 0, refused = 0;
      for (std::size_t f = 0; f < s.tri.size() / 3; ++f)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = s.tri[3 * f + k], b = s.tri[3 * f + (k + 1) % 3];
          if (a > b) continue;
          const Candidate c = plan_collapse(s, a, b);
          ++edges;
          s.certify_embedding = true;
          const Verdict with = check_collapse(s, s.serial, c);
          s.certify_embedding = false;
          const Verdict exact = check_collapse(s, s.serial, c);
          ASSERT_EQ(int(with), int(exact)) << "edge " << a << "-" << b;
          refused += exact == Verdict::SelfIntersection;
          if (link_ok(s, s.serial, c) && fan_embedding_certified(s, s.serial, c) && s.serial.ring2_ids.empty()) ++cleared;
        }
      if (amount == 0) {
        EXPECT_GT(cleared, edges / 6);
        EXPECT_EQ(refused, 0u);
      }
      if (amount == 0.6) {
        EXPECT_GT(refused, 0u);
      }
      std::printf("amount %.1f: %zu edges, %zu cleared by the certificate, %zu refused as self-intersecting\n", amount,
                  edges, cleared, refused);
    }
}

// The slab cuts of the concurrent passes: a vertex is left off the cut bands exactly when every
// vertex within kCutRings rings (breadth first over the pass's adjacency) is of its own slab, which
// keeps concurrently checked collapses of two slabs 2·kCutRings + 1 rings apart.
TEST(Decimate, SlabCutBandsAreExactlyTheRingsAroundOtherSlabs) {
  using namespace decimate_detail;
  DecimateParams p;
  const Mesh mesh = test::to_mesh(test::torus(3, 1, 96, 48));
  State s;
  s.params = &p;
  prepare_state(s, mesh);
  mark_slab_cuts(s, 0, 0);
  const std::size_t n = s.pos.size();
  std::array<std::size_t, kSlabs> per_slab{};
  for (std::uint8_t g : s.slab) ++per_slab[g];
  for (std::size_t count : per_slab) EXPECT_NEAR(double(count), double(n) / kSlabs, 0.05 * double(n));
  std::size_t banded = 0;
  std::vector<int> depth(n, -1);
  for (std::uint32_t v = 0; v < n; ++v) {
    std::vector<std::uint32_t> ball{v};
    depth[v] = 0;
    bool other = false;
    for (std::size_t i = 0; i < ball.size(); ++i) {
      const std::uint32_t w = ball[i];
      other = other || s.slab[w] != s.slab[v];
      if (depth[w] == kCutRings) continue;
      for (std::uint32_t j = s.adj_offset[w]; j < s.adj_offset[w + 1]; ++j)
        for (int k = 0; k < 3; ++k)
          if (const std::uint32_t x = s.tri[3 * s.adj_faces[j] + k]; depth[x] < 0) {
            depth[x] = depth[w] + 1;
            ball.push_back(x);
          }
    }
    for (std::uint32_t w : ball) depth[w] = -1;
    ASSERT_EQ(bool(s.near_cut[v]), other) << "vertex " << v;
    banded += other;
  }
  // Three cut planes, each crossing the tube twice: bands of 2·kCutRings + 1 rings of 48 vertices.
  EXPECT_EQ(banded, 3u * 2 * (2 * kCutRings + 1) * 48);
}

// The slabs run concurrently, yet the output is the one of a single thread, bit for bit: on a
// crumpled torus (refusals happen), with and without the enforced distance bound.
TEST(Decimate, OutputDoesNotDependOnTheThreadCount) {
  const Mesh input = test::to_mesh(crumpled(test::torus(3, 1, 240, 120), 0.2, 3));
  for (const double bound : {0.0, 2e-3}) {
    SCOPED_TRACE(bound);
    DecimateParams p;
    p.feature_angle_deg = 180;  // the crumpling would make dihedral features everywhere
    p.max_error_rel = bound;
    auto run = [&](int threads, DecimateResult& r) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
      Context ctx;
      Mesh m = input;
      r = decimate(m, p, ctx);
      return m;
    };
    DecimateResult r1, r2;
    const Mesh one = run(1, r1), many = run(8, r2);
    EXPECT_TRUE(r2.reached_target || bound > 0);
    // 69% here: the cut bands cover more of the coarser passes, and the last ~2000 collapses run serially.
    EXPECT_GT(r2.concurrent_collapses, r2.collapses * 6 / 10);
    EXPECT_EQ(r1.concurrent_collapses, r2.concurrent_collapses);
    EXPECT_EQ(r1.collapses, r2.collapses);
    EXPECT_EQ(r1.refused_by_flip + r1.refused_by_degenerate + r1.refused_by_error,
              r2.refused_by_flip + r2.refused_by_degenerate + r2.refused_by_error);
    ASSERT_EQ(one.n_vertices(), many.n_vertices());
    ASSERT_EQ(one.n_faces(), many.n_faces());
    for (auto v : one.vertices()) ASSERT_EQ(one.point(v), many.point(OpenMesh::VertexHandle(v.idx())));
    for (auto f : one.faces()) {
      auto a = one.cfv_begin(f);
      auto b = many.cfv_begin(OpenMesh::FaceHandle(f.idx()));
      for (int k = 0; k < 3; ++k, ++a, ++b) ASSERT_EQ(a->idx(), b->idx());
    }
    std::printf("%zu passes, bound %.0e: %zu collapses (%zu concurrent), %zu faces, refused flip %zu degenerate %zu error %zu\n", r2.passes,
                bound, r2.collapses, r2.concurrent_collapses, r2.faces_out, r2.refused_by_flip,
                r2.refused_by_degenerate, r2.refused_by_error);
  }
}

// Largest dihedral angle (between face normals) over the interior edges, in degrees.
double max_dihedral_deg(Mesh& m) {
  m.request_face_normals();
  m.update_face_normals();
  double worst = 0;
  for (auto e : m.edges())
    if (!m.is_boundary(e)) worst = std::max(worst, std::abs(m.calc_dihedral_angle(e)) * 180 / M_PI);
  return worst;
}

// A coarse torus (16 x 8 quads, largest dihedral 45°) taken to 10%: every face turns by under
// 90° (no flip), yet without the fold test two neighbours close into fins of up to 168°. With it
// no edge ends above the limit plus the 5° a link edge may gain from a face that turned less.
TEST(Decimate, NoFinsBeyondTheFoldAngle) {
  Context ctx;
  for (double fold : {150.0, 120.0, 0.0}) {
    Mesh m = test::to_mesh(test::torus(3, 1, 16, 8));
    DecimateParams p;
    p.max_fold_angle_deg = fold;
    p.max_plane_distance_rel = 0;  // the fold test alone (the plane bound and the normal bound
    p.max_normal_deviation_deg = 0;  // refuse these fins too)
    const DecimateResult r = decimate(m, p, ctx);
    if (fold > 0) {
      EXPECT_LE(max_dihedral_deg(m), fold + 5) << fold;
      EXPECT_GT(r.refused_by_fold, 0u) << fold;
    } else {
      EXPECT_GT(max_dihedral_deg(m), 150.0);  // the fins the test stops
      EXPECT_EQ(r.refused_by_fold, 0u);
    }
  }
}

// The Ahmed body (the CFD reference shape: flat sides, 90° edges and the 25° roof/slant crease,
// unmarked at the default 30° feature angle) taken to 10%: before the fold test 15 edges folded
// beyond 150° (at 20%), before the plane bound the count target flattened the crease (a face 5.4%
// of the diagonal from the surface), and before thin faces could collapse into no thinner ones the
// coarse CAD tessellation's slivers stopped it at 610 faces, 1% of the diagonal off. OpenMesh's
// Decimater (ModQuadric + ModNormalFlipping) reaches 270 faces at 1.8e-3 (bench/decimate_bench).
TEST(Decimate, AhmedBodyKeepsItsSlantAndNoFins) {
  const std::optional<Mesh> input = shared_mesh("ahmed_body.stl");
  if (!input) GTEST_SKIP() << "shared meshes absent";
  Context ctx;
  Mesh m = *input;
  ASSERT_LE(max_dihedral_deg(m), 91.0);
  DecimateParams p;
  p.target_ratio = 0.1;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_TRUE(r.reached_target);
  EXPECT_LE(max_dihedral_deg(m), 155.0);  // the default limit plus the 5° slack of link edges
  const ReferenceSurface ref(*input);
  const double diagonal = bbox_diagonal(*input);
  double worst = 0;  // vertices and face centroids against the input
  for (auto f : m.faces()) {
    Vec3 c(0, 0, 0);
    for (auto v : m.fv_range(f)) {
      c += m.point(v) / 3.0;
      worst = std::max(worst, ref.closest_point(m.point(v)).distance);
    }
    worst = std::max(worst, ref.closest_point(c).distance);
  }
  EXPECT_LT(worst, 2e-3 * diagonal);
}

// Smallest interior angle over the faces of m, in degrees, as the quality report measures it.
double min_angle_deg(const Mesh& m) {
  Context ctx;
  QualityParams qp;
  qp.self_intersections = false;
  return compute_quality(m, qp, nullptr, ctx).triangle_quality.min_angle_deg;
}

// A CAD-style cylinder, 100 long and of radius 1 with 64 segments in one ring: every side face
// is a 0.06° sliver. Coarsening a cap circle widens the slivers beside it, but they stay under the
// 1° degenerate angle, so a rule refusing every face under it froze the whole mesh. Faces no
// thinner than the thinnest one they replace are taken (with a slack of 0.05% in angle): the
// target is reached, the smallest angle falls by under 1%, and the circles' vertices stay on the
// circles.
TEST(Decimate, CadSliversDoNotFreezeTheirNeighbourhood) {
  Context ctx;
  const Mesh input = test::to_mesh(test::cylinder(1, 0, 100, 64, 1));
  const double input_min_angle = min_angle_deg(input);
  ASSERT_LT(input_min_angle, 0.1);
  Mesh m = input;
  DecimateParams p;
  p.target_ratio = 0.25;
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_TRUE(r.reached_target) << r.faces_out << " faces";
  EXPECT_GE(min_angle_deg(m), 0.99 * input_min_angle);
  for (auto v : m.vertices()) {
    const Vec3 x = m.point(v);
    const double radius = std::hypot(x[0], x[1]);
    EXPECT_TRUE(x[2] == 0 || x[2] == 100) << "a vertex left the caps' planes";
    if (radius > 1e-9) {
      EXPECT_NEAR(radius, 1.0, 1e-12);
    }
  }
  const QualityReport q = quality_of(m, input, ctx);
  EXPECT_TRUE(q.topology.closed);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(q.topology.self_intersecting_pairs, 0u);
}

// A line of feature edges ending in the middle of a flat grid (given as "e:feature", as a crease
// found by the features stage that fades out), decimated as far as it goes: its ends are not
// corners, so they move in along the line, and every line vertex is an input vertex of the line.
// Fixed ends pinned the spurious short lines of a curved CAD tessellation (rocker-arm: 987 ends
// and corners, 1.6% of the diagonal at 10%, against 0.36% with moving ends).
TEST(Decimate, LineEndsMoveOnlyAlongTheirLine) {
  Context ctx;
  Mesh m = test::to_mesh(test::grid(1, 1, 24, 24));
  OpenMesh::EPropHandleT<bool> feature;
  m.add_property(feature, kEdgeFeature);
  std::size_t marked = 0;
  auto on_line = [](const Vec3& x) { return std::abs(x[1] - 0.5) < 1e-12 && x[0] > 0.25 - 1e-12 && x[0] < 0.75 + 1e-12; };
  for (auto e : m.edges()) {
    const Vec3 a = m.point(m.from_vertex_handle(m.halfedge_handle(e, 0)));
    const Vec3 b = m.point(m.to_vertex_handle(m.halfedge_handle(e, 0)));
    m.property(feature, e) = on_line(a) && on_line(b);
    marked += m.property(feature, e);
  }
  ASSERT_EQ(marked, 12u);
  DecimateParams p;
  p.target_faces = 1;  // as far as it goes
  const DecimateResult r = decimate(m, p, ctx);
  EXPECT_TRUE(r.features_from_property);
  EXPECT_LE(r.faces_out, 4u);
  OpenMesh::VPropHandleT<std::uint8_t> cls;
  ASSERT_TRUE(m.get_property_handle(cls, kVertexClass));
  ASSERT_TRUE(m.get_property_handle(feature, kEdgeFeature));
  std::size_t line_edges = 0;
  for (auto e : m.edges()) {
    if (!m.property(feature, e) || m.is_boundary(e)) continue;
    ++line_edges;
    EXPECT_TRUE(on_line(m.point(m.from_vertex_handle(m.halfedge_handle(e, 0)))));
    EXPECT_TRUE(on_line(m.point(m.to_vertex_handle(m.halfedge_handle(e, 0)))));
  }
  // On a flat grid moving along the line costs nothing: the ends meet and the line is gone (with
  // fixed ends one edge stayed between them).
  EXPECT_EQ(line_edges, 0u);
  for (auto v : m.vertices()) {
    const auto c = VertexClass(m.property(cls, v));
    if (m.is_boundary(v) || c == VertexClass::Smooth) continue;
    const Vec3 x = m.point(v);
    EXPECT_TRUE(on_line(x)) << x[0] << " " << x[1];
    EXPECT_NEAR(x[0] * 24, std::round(x[0] * 24), 1e-9) << "not an input vertex of the line";
  }
}

// Real CAD parts against the distances OpenMesh's Decimater (ModQuadric + ModNormalFlipping)
// reaches at 10% on the same input (bench/decimate_bench): rocker-arm 5.8e-3 of the diagonal
// (a curved part whose coarse facets make short spurious feature lines), the DeFillet wheel part
// 1.06e-3 (a tessellation full of sub-degree slivers). Each must be reached, and at least matched.
TEST(Decimate, CadPartsMatchOpenMeshDistance) {
  const struct {
    const char* file;
    double openmesh_hausdorff_rel;
  } parts[] = {{"rocker-arm.off", 5.8e-3}, {"091_wheel_assembly_part.stl", 1.06e-3}};
  for (const auto& part : parts) {
    const std::optional<Mesh> input = shared_mesh(part.file);
    if (!input) GTEST_SKIP() << "shared meshes absent";
    Context ctx;
    Mesh m = *input;
    DecimateParams p;
    p.target_ratio = 0.1;
    const DecimateResult r = decimate(m, p, ctx);
    EXPECT_TRUE(r.reached_target) << part.file << ": " << r.faces_out << " faces";
    const QualityReport q = quality_of(m, *input, ctx);
    EXPECT_LE(q.distance->hausdorff_rel, part.openmesh_hausdorff_rel) << part.file;
    EXPECT_GE(q.triangle_quality.min_angle_deg, 0.99 * std::min(min_angle_deg(*input), p.degenerate_angle_deg))
        << part.file;
  }
}

TEST(Decimate, EmptyMeshIsANoOp) {
  Context ctx;
  Mesh m;
  const DecimateResult r = decimate(m, DecimateParams{}, ctx);
  EXPECT_EQ(r.faces_out, 0u);
  EXPECT_TRUE(r.reached_target);
}

// Issue 16: the collapse check sees the 2-ring only; at 10% of a thin CAD part, faces farther
// apart crossed (abc8: 19 pairs at 374 faces). The output is searched and decimated again with
// the vertices of new crossings frozen: no crossing on any shared part (the input's own may stay),
// at the cost of more faces where it was needed (abc8: 564 instead of the 305 asked for).
TEST(DecimateRealData, TenPercentMakesNoCrossing) {
  bool any = false;
  for (const char* name : {"abc8.stl", "abc3.stl", "091_wheel_assembly_part.stl", "fandisk.off", "flange.stl.gz", "block.off", "joint.off"}) {
    std::optional<Mesh> m = shared_mesh(name);
    if (!m) continue;
    any = true;
    Context ctx;
    const std::size_t in = find_mesh_crossings(*m).pairs;
    DecimateParams p;
    p.target_ratio = 0.1;
    const DecimateResult r = decimate(*m, p, ctx);
    const std::size_t out = find_mesh_crossings(*m).pairs;
    std::printf("%s at 10%%: %zu -> %zu faces (target %zu), crossing pairs %zu -> %zu, %zu decimations undone, %zu vertices frozen\n",
                name, r.faces_in, r.faces_out, r.target_faces, in, out, r.attempts_undone, r.frozen_vertices);
    EXPECT_EQ(r.crossings_made, 0u) << name;
    EXPECT_LE(out, in) << name;
    EXPECT_LT(r.faces_out, r.faces_in / 4) << name;  // still a decimation
  }
  if (!any) GTEST_SKIP() << "shared meshes absent";
}

}  // namespace
}  // namespace meshprep
