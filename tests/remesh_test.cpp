// remesh stage: on analytic shapes (a CAD-like box and a needle-tessellated cylinder) flat faces
// stay exactly flat, feature lines and corners exact, angles and valences regular, topology and
// distance kept; boundaries and regions kept; adaptive sizes follow the curvature; chamfered
// (marching-tetrahedra) box edges are recovered. Real data: clean → features → remesh on fandisk
// and the wheel part gives a closed manifold mesh without degenerate or self-intersecting faces.
#include "pipeline/remesh.h"

#include "io/mesh_io.h"
#include "pipeline/clean.h"
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "pipeline/remesh/detail.h"
#include "tests/support/remesh_shapes.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <filesystem>
#include <string>

namespace meshprep {
namespace {

Vec3 face_normal(const Mesh& m, FaceHandle f) {
  Vec3 q[3];
  int k = 0;
  for (auto v : m.fv_range(f)) q[k++] = m.point(v);
  return geom::triangle_normal(q[0], q[1], q[2]);
}

// Angle (rad) between n and the nearest of the six axis directions.
double axis_deviation(const Vec3& n) {
  double best = M_PI;
  for (int k = 0; k < 3; ++k)
    for (double sgn : {-1.0, 1.0}) {
      Vec3 a(0, 0, 0);
      a[k] = sgn;
      best = std::min(best, geom::angle_between(n, a));
    }
  return best;
}

// Share of the area whose face normal is more than `deg` off the nearest axis.
double area_share_off_axis(const Mesh& m, double deg) {
  double off = 0, total = 0;
  for (auto f : m.faces()) {
    const double a = m.calc_face_area(f);
    total += a;
    if (axis_deviation(face_normal(m, f)) > geom::deg_to_rad(deg)) off += a;
  }
  return off / total;
}

QualityReport quality(const Mesh& m, const Mesh& reference, bool self_intersections = true) {
  Context ctx;
  ReferenceSurface ref(reference);
  QualityParams qp;
  qp.self_intersections = self_intersections;
  return compute_quality(m, qp, &ref, ctx);
}

void expect_same_topology(const QualityReport& out, const QualityReport& in) {
  EXPECT_EQ(out.topology.euler_characteristic, in.topology.euler_characteristic);
  EXPECT_EQ(out.topology.components, in.topology.components);
  EXPECT_EQ(out.topology.boundary_loops, in.topology.boundary_loops);
  EXPECT_EQ(out.topology.genus, in.topology.genus);
  EXPECT_TRUE(out.topology.manifold);
  EXPECT_EQ(out.triangle_quality.degenerate_faces, 0u);
  EXPECT_EQ(out.topology.self_intersecting_pairs, 0u);
}

// A size that needs more memory than the job may use is refused before any allocation (issue 21:
// target_edge_length 1e-9 on fandisk grew to 24 GB until the kernel killed it): exit 5 naming
// the parameter, on boxes of several sizes, for the absolute and the relative size; a size that
// fits runs.
TEST(Remesh, SizeNeedingMoreMemoryThanAvailableIsRefused) {
  for (const double side : {1e-3, 1.0, 1e3}) {
    for (const bool relative : {false, true}) {
      Mesh m = build_mesh(test::box({0, 0, 0}, {side, side, side}, 2));
      RemeshParams p;
      if (relative) p.target_edge_length_rel = 1e-7;
      else p.target_edge_length = 1e-7 * side;
      try {
        remesh(m, p);
        ADD_FAILURE() << "no error for side " << side;
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ExitCode::ResourceLimit) << e.what();
        EXPECT_EQ(e.where(), relative ? "remesh.target_edge_length_rel" : "remesh.target_edge_length") << e.what();
        EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
      }
      Mesh ok = build_mesh(test::box({0, 0, 0}, {side, side, side}, 2));
      RemeshParams q;
      q.target_edge_length = 0.1 * side;
      EXPECT_GT(remesh(ok, q).faces_out, 0u);
    }
  }
}

TEST(Remesh, CadBoxFlatFacesExactFeaturesExactCornersKept) {
  Context ctx;
  const Mesh input = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 1));
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.1;
  const RemeshResult r = remesh(m, p, ctx);
  std::printf("box: %zu -> %zu faces, %zu splits %zu collapses %zu flips, min angle %.2f (non-corner %.2f), valence-6 %.3f\n",
              r.faces_in, r.faces_out, r.splits, r.collapses, r.flips, r.min_angle_deg, r.min_angle_non_corner_deg,
              r.valence6_share);
  EXPECT_EQ(r.corners, 8u);
  EXPECT_EQ(r.feature_edges_in, 12u);
  // Every face lies in a box face: its normal is an axis within 1e-6 rad.
  double worst = 0;
  for (auto f : m.faces()) worst = std::max(worst, axis_deviation(face_normal(m, f)));
  EXPECT_LT(worst, 1e-6);
  // Vertices of feature edges lie exactly on the box edges (two coordinates exactly 0 or 1).
  const FeatureHandles fh = find_feature_properties(m);
  ASSERT_TRUE(fh.edge_feature.is_valid());
  ASSERT_TRUE(fh.vertex_class.is_valid());
  std::size_t corners = 0, line_vertices = 0;
  for (auto v : m.vertices()) {
    const Vec3 q = m.point(v);
    int on = 0;
    for (int k = 0; k < 3; ++k) on += q[k] == 0.0 || q[k] == 1.0;
    const auto c = VertexClass(m.property(fh.vertex_class, v));
    if (c == VertexClass::Corner) {
      ++corners;
      EXPECT_EQ(on, 3);
    } else if (c == VertexClass::Line) {
      ++line_vertices;
      EXPECT_EQ(on, 2) << q;
    }
  }
  EXPECT_EQ(corners, 8u);
  EXPECT_GE(line_vertices, 12u * 6);  // edges in [4/5, 4/3] L = 0.1: at least 7 segments per unit edge
  EXPECT_GT(r.min_angle_non_corner_deg, 25.0);
  EXPECT_GT(r.valence6_share, 0.6);
  EXPECT_LT(r.max_distance, 1e-12);
  const QualityReport qi = quality(input, input), qo = quality(m, input);
  expect_same_topology(qo, qi);
  EXPECT_TRUE(qo.topology.closed);
}

// Distance from p to the closed polygon of `segments` points on the circle of radius 1 at height z.
double polygon_distance(const Vec3& p, int segments, double z) {
  double best = INFINITY;
  for (int k = 0; k < segments; ++k) {
    const double a0 = 2 * M_PI * k / segments, a1 = 2 * M_PI * (k + 1) / segments;
    const Vec3 a(std::cos(a0), std::sin(a0), z), b(std::cos(a1), std::sin(a1), z);
    const Vec3 ab = b - a;
    const double t = std::clamp(OpenMesh::dot(p - a, ab) / ab.sqrnorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

TEST(Remesh, NeedleCylinderBecomesRegularWithExactCapsAndRims) {
  Context ctx;
  // One ring: the side is 64 needles of 2 x 0.098 pairs, the caps are fans of slivers.
  const Mesh input = test::to_mesh(test::cylinder(1, 0, 2, 64, 1));
  const QualityReport qi = quality(input, input);
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.1;
  const RemeshResult r = remesh(m, p, ctx);
  std::printf("cylinder: input min angle %.2f -> %zu faces, min angle %.2f, valence-6 %.3f, max distance %.2e\n",
              qi.triangle_quality.min_angle_deg, r.faces_out, r.min_angle_deg, r.valence6_share, r.max_distance);
  EXPECT_LT(qi.triangle_quality.min_angle_deg, 5.0);
  EXPECT_EQ(r.corners, 0u);  // the rims turn by 5.6° per vertex: closed lines without corners
  const FeatureHandles fh = find_feature_properties(m);
  for (auto v : m.vertices()) {
    const Vec3 q = m.point(v);
    if (VertexClass(m.property(fh.vertex_class, v)) == VertexClass::Line) {
      ASSERT_TRUE(q[2] == 0.0 || q[2] == 2.0) << q;
      EXPECT_LT(polygon_distance(q, 64, q[2]), 1e-12);  // on the input's rim polygon
    }
  }
  // Cap faces: exactly ±z.
  std::size_t cap_faces = 0;
  for (auto f : m.faces()) {
    const Vec3 n = face_normal(m, f);
    if (std::abs(n[2]) < 0.5) continue;
    ++cap_faces;
    EXPECT_LT(geom::angle_between(n, Vec3(0, 0, n[2] > 0 ? 1 : -1)), 1e-6);
  }
  EXPECT_GT(cap_faces, 500u);
  EXPECT_GT(r.min_angle_deg, 25.0);
  EXPECT_GT(r.valence6_share, 0.7);
  double vertex_distance = 0;
  const ReferenceSurface ref(input);
  for (auto v : m.vertices()) vertex_distance = std::max(vertex_distance, ref.closest_point(m.point(v)).distance);
  EXPECT_LT(vertex_distance, 1e-9);  // every vertex projected onto the input prism
  // Centroids: a face of ~0.1 across one of the prism's 64 edges (turning 5.6°) sags by up to
  // 0.05 sin 2.8° = 2.4e-3 (measured 2.04e-3 since the first round flips slivers between its
  // split passes; 1.9e-3 before).
  EXPECT_LT(r.max_distance, 2.5e-3);
  const QualityReport qo = quality(m, input);
  expect_same_topology(qo, qi);
  EXPECT_LT(qo.distance->hausdorff, 2.5e-3);
}

TEST(Remesh, OpenGridKeepsItsBoundaryAndRegionsKeepTheirSides) {
  Context ctx;
  TriangleSoup soup = test::box({0, 0, 0}, {1, 1, 1}, 3);
  soup.face_region.resize(soup.triangle_count());
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) soup.face_region[t] = int(t / 18);  // one region per side
  Mesh m = test::to_mesh(soup);
  RemeshParams p;
  p.target_edge_length = 0.15;
  remesh(m, p, ctx);
  std::size_t wrong = 0;
  for (auto f : m.faces()) {
    const Vec3 n = face_normal(m, f);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    // test::box emits the sides in the order -x, +x, -y, +y, -z, +z.
    wrong += face_region(m, f) != 2 * axis + (n[axis] > 0);
  }
  EXPECT_EQ(wrong, 0u);

  Mesh g = test::to_mesh(test::grid(1, 1, 3, 3));
  const Mesh g_in = g;
  remesh(g, p, ctx);
  const QualityReport qi = quality(g_in, g_in), qo = quality(g, g_in);
  expect_same_topology(qo, qi);
  EXPECT_EQ(qo.topology.boundary_loops, 1u);
  for (auto v : g.vertices()) {
    const Vec3 q = g.point(v);
    EXPECT_EQ(q[2], 0.0);
    if (g.is_boundary(v)) {
      EXPECT_TRUE(q[0] == 0.0 || q[0] == 1.0 || q[1] == 0.0 || q[1] == 1.0) << q;
    }
  }
  EXPECT_GT(qo.triangle_quality.min_angle_deg, 25.0);
}

TEST(Remesh, SmoothTorusBecomesRegular) {
  Context ctx;
  const Mesh input = test::to_mesh(test::torus(3, 1, 128, 64));
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.12;
  const RemeshResult r = remesh(m, p, ctx);
  const QualityReport qi = quality(input, input), qo = quality(m, input);
  std::printf("torus: %zu -> %zu faces, min angle %.2f, faces under 20 deg %zu, valence-6 %.3f, hausdorff %.2e\n",
              r.faces_in, r.faces_out, r.min_angle_deg, qo.triangle_quality.count_min_angle_below_20deg, r.valence6_share,
              qo.distance->hausdorff);
  EXPECT_EQ(r.feature_edges_out, 0u);
  EXPECT_GT(r.min_angle_deg, 25.0);
  EXPECT_GT(r.valence6_share, 0.9);
  expect_same_topology(qo, qi);
  EXPECT_EQ(qo.topology.genus, 1);
}

// A square tessellated as 200 strips of needles (1 x 0.005, angles 0.3°) with L = 0.05: its long
// edges lie side by side 0.1 L apart, so splitting them first would add ~20 times the target's
// vertices (split_excess); the needles' short edges are collapsed first instead. The result is a
// regular flat grid with its boundary (min angle 30.8°; 20.8° when split first), and the splits stay
// within a small multiple of the output.
TEST(Remesh, NeedleStripsAreCollapsedBeforeTheyAreSplit) {
  Context ctx;
  const Mesh input = test::to_mesh(test::grid(1, 1, 200, 1));
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.05;
  const RemeshResult r = remesh(m, p, ctx);
  const QualityReport qi = quality(input, input), qo = quality(m, input);
  std::printf("needle strips: %zu -> %zu faces, %zu splits, %zu collapses, min angle %.2f, valence-6 %.3f\n", r.faces_in,
              r.faces_out, r.splits, r.collapses, r.min_angle_deg, r.valence6_share);
  expect_same_topology(qo, qi);
  EXPECT_EQ(qo.topology.boundary_loops, 1u);
  for (auto v : m.vertices()) EXPECT_EQ(m.point(v)[2], 0.0);
  EXPECT_GT(r.min_angle_deg, 25.0);
  EXPECT_LT(r.splits, 5 * r.vertices_out);  // 18797 splits for 577 vertices when split first
}

// Mean length of the edges whose midpoint is within `radius` + 1e-3 of `center`.
double mean_edge_on_sphere(const Mesh& m, const Vec3& center, double radius) {
  double sum = 0;
  std::size_t n = 0;
  for (auto e : m.edges()) {
    const auto h = m.halfedge_handle(e, 0);
    const Vec3 a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    if (std::abs((0.5 * (a + b) - center).norm() - radius) > 0.05 * radius) continue;
    sum += (a - b).norm();
    ++n;
  }
  return n ? sum / double(n) : 0;
}

TEST(Remesh, AdaptiveSizesFollowCurvature) {
  Context ctx;
  const Vec3 big(0, 0, 0), small(3, 0, 0);
  const Mesh input = test::to_mesh(test::concat(test::sphere(big, 1, 4), test::sphere(small, 0.25, 4)));
  Mesh m = input;
  RemeshParams p;
  p.adaptive = true;
  p.approximation_error = 1e-3;
  p.min_edge_length = 0.01;
  p.max_edge_length = 0.5;
  const RemeshResult r = remesh(m, p, ctx);
  const double lb = mean_edge_on_sphere(m, big, 1), ls = mean_edge_on_sphere(m, small, 0.25);
  // Chord with sagitta 1e-3: 2·sqrt(1e-3·(2r − 1e-3)) = 0.0894 (r = 1), 0.0447 (r = 0.25).
  std::printf("adaptive: sizes %.4f..%.4f, mean edge big sphere %.4f, small sphere %.4f, %zu faces, max distance %.2e\n",
              r.min_size, r.max_size, lb, ls, r.faces_out, r.max_distance);
  EXPECT_NEAR(lb, 0.0894, 0.2 * 0.0894);
  EXPECT_NEAR(ls, 0.0447, 0.2 * 0.0447);
  EXPECT_LT(ls / lb, 0.65);
  const QualityReport qi = quality(input, input), qo = quality(m, input);
  expect_same_topology(qo, qi);
  EXPECT_GT(qo.triangle_quality.min_angle_deg, 25.0);
  EXPECT_LT(qo.distance->hausdorff, 3e-3);
}

TEST(Remesh, AliasedBoxGetsItsSharpEdgesBack) {
  Context ctx;
  const Mesh input = test::to_mesh(test::aliased_box(0, 1, 24, 0.37));
  const double before = area_share_off_axis(input, 5);
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.04;
  p.recover_features = true;  // aliased input (off by default: CAD chamfers look the same)
  const RemeshResult r = remesh(m, p, ctx);
  const double after = area_share_off_axis(m, 5);
  std::printf("aliased box: %zu faces, %.2f%% of the area > 5 deg off; recovered %zu points (%zu corners), %zu flips, "
              "%zu feature edges -> %zu faces, %.4f%% off, min angle %.2f (non-corner %.2f), corners %zu\n",
              input.n_faces(), 100 * before, r.recovered_feature_vertices, r.recovered_corners, r.recovery_flips,
              r.recovered_feature_edges, r.faces_out, 100 * after, r.min_angle_deg, r.min_angle_non_corner_deg, r.corners);
  EXPECT_GT(before, 0.005);  // one grid cell wide chamfers along all 12 edges
  EXPECT_LT(after, 1e-3);
  EXPECT_GE(r.recovered_corners, 1u);
  EXPECT_GE(r.corners, 8u);
  // A vertex at each of the 8 box corners (recovered plane intersections, kept as corners).
  double corner_gap = 0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    double d = INFINITY;
    for (auto v : m.vertices()) d = std::min(d, (m.point(v) - corner).norm());
    corner_gap = std::max(corner_gap, d);
  }
  std::printf("aliased box: largest distance from a box corner to the nearest vertex %.2e\n", corner_gap);
  EXPECT_LT(corner_gap, 1e-12);
  EXPECT_GT(r.min_angle_non_corner_deg, 20.0);
  const QualityReport qi = quality(input, input), qo = quality(m, input);
  expect_same_topology(qo, qi);
  // Every vertex on the box surface (the recovered edges are the box's own).
  double worst = 0;
  for (auto v : m.vertices()) {
    const Vec3 q = m.point(v);
    double d = INFINITY;
    for (int k = 0; k < 3; ++k) d = std::min({d, std::abs(q[k]), std::abs(q[k] - 1)});
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst, 1e-9);
}

// A designed chamfer one tessellation row wide along an edge of a box (the edge x = y = 1 cut at
// x + y = 2 - w) looks like an aliased band; remeshing keeps it by default (recovery would cut it
// back to the sharp edge: abc3's chamfers moved the surface by 1.2e-2 of the diagonal, here up to
// 0.18 w). Three tessellations and widths, two sizes: every output vertex lies on the chamfered
// box; with recover_features on, the detector takes the chamfer for aliasing (8-32 points).
TEST(Remesh, CadChamferIsKeptByDefault) {
  for (int n : {8, 12, 20}) {
    const double w = 1.0 / n;
    // The prism over the square with the corner (1, 1) cut: its ring sampled every 1/n, the cut one
    // segment; sides in rows of quads (split), caps fanned from the centre (long CAD fans).
    std::vector<std::array<double, 2>> ring;
    for (int i = 0; i < n; ++i) ring.push_back({double(i) / n, 0});
    for (int i = 0; i < n; ++i) ring.push_back({1, double(i) / n});
    // (1, 1 - w) is the last point of the side x = 1 already (w = 1/n).
    for (int i = n - 1; i > 0; --i) ring.push_back({double(i) / n, 1});
    for (int i = n; i > 0; --i) ring.push_back({0, double(i) / n});
    // ring now runs (0,0) .. (1, 1 - w), (1 - w, 1) .. (0, 1/n): the cut is the segment between.
    TriangleSoup s;
    auto add = [&](double x, double y, double z) {
      s.positions.push_back(x);
      s.positions.push_back(y);
      s.positions.push_back(z);
      return static_cast<std::uint32_t>(s.vertex_count() - 1);
    };
    auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      s.triangles.push_back(a);
      s.triangles.push_back(b);
      s.triangles.push_back(c);
    };
    const std::size_t R = ring.size();
    std::vector<std::uint32_t> id((n + 1) * R);
    for (int k = 0; k <= n; ++k)
      for (std::size_t i = 0; i < R; ++i) id[k * R + i] = add(ring[i][0], ring[i][1], double(k) / n);
    for (int k = 0; k < n; ++k)
      for (std::size_t i = 0; i < R; ++i) {
        const std::size_t j = (i + 1) % R;
        tri(id[k * R + i], id[k * R + j], id[(k + 1) * R + j]);
        tri(id[k * R + i], id[(k + 1) * R + j], id[(k + 1) * R + i]);
      }
    const std::uint32_t c0 = add(0.5, 0.5, 0), c1 = add(0.5, 0.5, 1);
    for (std::size_t i = 0; i < R; ++i) {
      const std::size_t j = (i + 1) % R;
      tri(c0, id[j], id[i]);
      tri(c1, id[n * R + i], id[n * R + j]);
    }
    // Distance to the chamfered box (every point of the surface is within the unit box).
    auto off = [&](const Vec3& q) {
      const double faces = std::min({std::abs(q[0]), std::abs(q[1]), std::abs(q[2]), std::abs(q[0] - 1), std::abs(q[1] - 1),
                                     std::abs(q[2] - 1)});
      return std::min(faces, std::abs(q[0] + q[1] - (2 - w)) / std::sqrt(2.0));
    };
    for (double cells : {0.7, 1.5}) {
      for (bool recover : {false, true}) {
        Mesh m = test::to_mesh(s);
        ASSERT_TRUE(m.n_faces() == s.triangle_count());
        Context ctx;
        RemeshParams p;
        p.target_edge_length = cells / n;
        p.recover_features = recover;
        const RemeshResult r = remesh(m, p, ctx);
        double worst = 0;
        for (auto v : m.vertices()) worst = std::max(worst, off(m.point(v)));
        std::printf("chamfered box n %d, L %.2f cells, recovery %d: %zu points recovered, largest distance from the chamfered box %.2e (w %.3f)\n",
                    n, cells, int(recover), r.recovered_feature_vertices, worst, w);
        if (!recover) {
          EXPECT_EQ(r.recovered_feature_vertices, 0u);
          EXPECT_LT(worst, 1e-9) << "n " << n << " L " << cells;
        } else {
          EXPECT_GT(r.recovered_feature_vertices, 0u) << "n " << n << " L " << cells;  // the detector takes it for aliasing
        }
      }
    }
  }
}

TEST(Remesh, RejectsBadParams) {
  Context ctx;
  Mesh m = test::to_mesh(test::box());
  RemeshParams p;
  p.iterations = 0;
  EXPECT_THROW(remesh(m, p, ctx), Error);
  p = RemeshParams{};
  p.target_edge_length_rel = 0;
  EXPECT_THROW(remesh(m, p, ctx), Error);
  p = RemeshParams{};
  p.gradation = 0.5;
  EXPECT_THROW(remesh(m, p, ctx), Error);
  EXPECT_EQ(m.n_faces(), 12u);
}

// The local-walk projection (remesh_detail::ReferenceWalk) against Embree's closest point: points
// near a sphere, a box and a torus (half within 1% of an edge, half up to 2% of the diagonal away,
// both sides), each walk
// started from the face Embree gives for a point moved tangentially by about two edge lengths (the
// stale hint of a vertex that relaxation moved). The answers must be the same closest point
// within 1e-12 of the diagonal, and most of them must come from the walk alone.
void expect_walk_matches_embree(const TriangleSoup& soup, double edge, const char* name) {
  const ReferenceSurface ref(soup.positions, soup.triangles);
  remesh_detail::ReferenceWalk walk;
  walk.build(ref);
  walk.walk_only = true;
  const double diag = ref.bbox_diagonal();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::size_t walked = 0, n = 0;
  for (std::uint32_t f = 0; f < ref.face_count(); f += 3) {
    const Vec3 c = (ref.vertex(soup.triangles[3 * f]) + ref.vertex(soup.triangles[3 * f + 1]) +
                    ref.vertex(soup.triangles[3 * f + 2])) / 3.0;
    const Vec3 nrm = ref.face_normal(f);
    // Every other point close (as a relaxed vertex: 1% of an edge off), the others far.
    const double off = (f / 3) % 2 ? 0.02 * diag : 0.01 * edge;
    Vec3 t(u(rng), u(rng), u(rng));
    t -= OpenMesh::dot(t, nrm) * nrm;
    const Vec3 p = c + off * u(rng) * nrm + 0.3 * edge * t;
    const Vec3 stale = c + 2.0 * edge * Vec3(u(rng), u(rng), u(rng));
    const std::uint32_t hint = ref.closest_point(stale).face;
    for (const Vec3* preferred : {static_cast<const Vec3*>(nullptr), &nrm}) {
      ReferenceSurface::QueryOptions o;
      o.preferred_normal = preferred;
      const ClosestPoint e = ref.closest_point(p, o);
      const ClosestPoint w = walk.closest_point(p, hint, preferred);
      ASSERT_TRUE(w.found);
      EXPECT_NEAR(w.distance, e.distance, 1e-12 * diag) << name << " face " << f;
      EXPECT_LT((w.point - e.point).norm(), 1e-12 * diag) << name << " face " << f << " walk " << w.point << " embree " << e.point;
      const remesh_detail::ReferenceWalk::Walk alone = walk.walk(p, hint, preferred);
      walked += alone.converged && alone.cp.distance <= remesh_detail::ReferenceWalk::kCertificate * walk.min_altitude[alone.cp.face];
      ++n;
    }
  }
  std::printf("%s: %zu of %zu queries answered by the walk alone\n", name, walked, n);
  EXPECT_GT(double(walked), 0.4 * double(n)) << name;
}

TEST(Remesh, LocalWalkProjectionGivesEmbreesClosestPoint) {
  expect_walk_matches_embree(test::sphere({0, 0, 0}, 1, 4), 0.08, "sphere");
  expect_walk_matches_embree(test::box({0, 0, 0}, {1, 1, 1}, 8), 0.125, "box");
  expect_walk_matches_embree(test::torus(3, 1, 96, 48), 0.15, "torus");
}

// ---- shared meshes: a job clean -> features -> remesh ----

std::filesystem::path shared(const char* name) { return std::filesystem::path(MESHPREP_SHARED_MESHES) / name; }

// `cad_quality`: also no self-intersections and the minimum angle away from corners above 20°
// (the wheel part does not meet these yet: see the printed counts).
// A shared mesh as a job's remesh stage gets it: read, cleaned, its features detected.
Mesh cleaned_with_features(const char* name, Context& ctx) {
  Mesh m = build_mesh(io::read_mesh(shared(name)));
  clean(m, CleanParams{}, ctx);
  detect_features(m, FeaturesParams{}, ctx);
  return m;
}

void remesh_real(const char* name, double rel, bool cad_quality) {
  if (!std::filesystem::exists(shared(name))) GTEST_SKIP() << "shared meshes absent";
  Context ctx;
  Mesh m = cleaned_with_features(name, ctx);
  const Mesh input = m;
  const QualityReport qi = quality(input, input);
  RemeshParams p;
  p.target_edge_length_rel = rel;
  const RemeshResult r = remesh(m, p, ctx);
  const QualityReport qo = quality(m, input);
  // Where the small angles are: faces under 20° by the classes of their vertices.
  const FeatureHandles fh = find_feature_properties(m);
  std::size_t small_smooth = 0, small_line = 0, small_corner = 0;
  for (auto f : m.faces()) {
    Vec3 q[3];
    int k = 0, worst = 0;
    for (auto v : m.fv_range(f)) {
      q[k++] = m.point(v);
      const auto c = VertexClass(m.property(fh.vertex_class, v));
      worst = std::max(worst, c == VertexClass::Smooth ? 0 : c == VertexClass::Line ? 1 : 2);
    }
    if (geom::triangle_angles(q[0], q[1], q[2]).min() >= geom::deg_to_rad(20)) continue;
    (worst == 0 ? small_smooth : worst == 1 ? small_line : small_corner)++;
  }
  std::printf("%s: faces under 20 deg: %zu with only smooth vertices, %zu with line vertices, %zu with a corner; "
              "%zu splits, %zu collapses, %zu flips, %zu relaxation moves undone, %zu feature edges, %zu corners\n", name,
              small_smooth, small_line, small_corner, r.splits, r.collapses, r.flips, r.relax_reverted, r.feature_edges_out,
              r.corners);
  std::printf("%s: %zu -> %zu faces, %.3f s (%.3f s/iteration); min angle %.2f -> %.2f (non-corner %.2f), "
              "faces < 20 deg: %zu; valence-6 %.3f -> %.3f; normal deviation p95 %.2f deg; hausdorff %.2e rel; "
              "recovered %zu\n",
              name, r.faces_in, r.faces_out, r.time_s, r.time_s / r.iterations, qi.triangle_quality.min_angle_deg,
              r.min_angle_deg, r.min_angle_non_corner_deg, qo.triangle_quality.count_min_angle_below_20deg,
              qi.valence.valence6_share, r.valence6_share, qo.normal_deviation->all.p95_deg, qo.distance->hausdorff_rel,
              r.recovered_feature_vertices);
  std::printf("%s: %zu self-intersecting face pairs (input %zu), %zu degenerate faces\n", name,
              qo.topology.self_intersecting_pairs, qi.topology.self_intersecting_pairs, qo.triangle_quality.degenerate_faces);
  EXPECT_EQ(qo.topology.euler_characteristic, qi.topology.euler_characteristic);
  EXPECT_EQ(qo.topology.components, qi.topology.components);
  EXPECT_EQ(qo.topology.genus, qi.topology.genus);
  EXPECT_TRUE(qo.topology.manifold);
  EXPECT_TRUE(qo.topology.closed);
  EXPECT_EQ(qo.topology.nonmanifold_edges, 0u);
  EXPECT_EQ(qo.triangle_quality.degenerate_faces, 0u);
  // No crossing made (untangle_rounds): the input's own may stay.
  EXPECT_LE(qo.topology.self_intersecting_pairs, qi.topology.self_intersecting_pairs);
  EXPECT_EQ(r.crossings_left, qo.topology.self_intersecting_pairs);
  if (cad_quality) {
    EXPECT_EQ(qo.topology.self_intersecting_pairs, 0u);
    EXPECT_GT(r.min_angle_non_corner_deg, 20.0);
    EXPECT_GE(r.valence6_share, qi.valence.valence6_share);
    EXPECT_LT(qo.distance->hausdorff_rel, 2e-3);
  }
  EXPECT_LT(qo.distance->hausdorff_rel, 5e-3);
  if (const char* out = std::getenv("MESHPREP_REMESH_OUT"))
    io::write_mesh(to_soup(m), std::filesystem::path(out) / (std::string(name) + ".remeshed.stl"));
}

TEST(Remesh, FandiskJob) { remesh_real("fandisk.off", 0.01, true); }
TEST(Remesh, WheelPartJob) { remesh_real("091_wheel_assembly_part.stl", 0.01, false); }
// Where the chords of L cross another sheet (fandisk at half the default size had 1 crossing
// pair, the wheel part 6 after clean and 45 before clean stopped making 23): untangled.
TEST(Remesh, HalfSizeJobsMakeNoCrossing) {
  remesh_real("fandisk.off", 0.005, false);
  remesh_real("flange.stl.gz", 0.005, false);
}

// CAD tessellations of caps and needles at half the default size: split to L in one go, their
// new edges to the far corners were split again and again (abc3: 5.7M splits for 176k output
// faces, 67 s; abc8: 3.7M for 144k, 40 s; the wheel part 0.93M for 131k). The first round flips
// slivers between its split passes: the work stays a small multiple of the output (measured
// 4.2x, 1.7x, 2.1x over all ten rounds), and the outputs are the same kind of mesh.
TEST(Remesh, NeedleCadInputsAreNotOverSplit) {
  for (const char* name : {"abc3.stl", "abc8.stl", "091_wheel_assembly_part.stl"}) {
    if (!std::filesystem::exists(shared(name))) GTEST_SKIP() << "shared meshes absent";
    Context ctx;
    Mesh m = cleaned_with_features(name, ctx);
    const Mesh input = m;
    RemeshParams p;
    p.target_edge_length_rel = 0.005;
    const RemeshResult r = remesh(m, p, ctx);
    const QualityReport q = quality(m, input);
    std::printf("%s at 0.005: %zu splits, %zu collapses for %zu faces (%.1f splits per face); min angle %.2f (non-corner %.2f), "
                "valence-6 %.3f, %zu crossing pairs\n", name, r.splits, r.collapses, r.faces_out,
                static_cast<double>(r.splits) / static_cast<double>(r.faces_out), r.min_angle_deg, r.min_angle_non_corner_deg,
                r.valence6_share, q.topology.self_intersecting_pairs);
    EXPECT_LT(r.splits, 6 * r.faces_out) << name;
    EXPECT_GT(r.min_angle_non_corner_deg, 25.0) << name;
    EXPECT_GT(r.valence6_share, 0.75) << name;
    EXPECT_EQ(q.topology.self_intersecting_pairs, 0u) << name;
    EXPECT_TRUE(q.topology.closed && q.topology.manifold) << name;
  }
}

// A face of nearly collinear corners (a CAD cap) whose short side is long for the size: split at
// its midpoint, the new edge to the far corner is as long again and is split in turn, pass after
// pass (the propeller beside its resampled blends: 2 splits a pass for 64 passes, a fan of 412
// zero-area faces). Here the cap's long side is a resampled grid's (locked: never split or
// flipped), so the cap itself stays. Planar fans around such caps, at several positions, heights
// and sizes: the splits stay under 3 per output face (measured 1.7-2.7; 3.1-7.7 before, the
// runaway), and at most a few flat faces are left at the cap (0-4; 0-3 before).
TEST(Remesh, CollinearCapIsNotSplitIntoAFan) {
  for (double x : {0.2, 0.35, 0.5}) {
    for (double height : {1e-9, 1e-7, 1e-6}) {
      for (double L : {0.05, 0.12}) {
        // The cap (a, b, c) with c just above ab; a ring of outer points closes the fan.
        TriangleSoup s;
        auto add = [&](double px, double py) {
          s.positions.push_back(px);
          s.positions.push_back(py);
          s.positions.push_back(0.0);
          return static_cast<std::uint32_t>(s.vertex_count() - 1);
        };
        const std::uint32_t a = add(0, 0), b = add(1, 0), c = add(x, height), t = add(0.5, 1), u = add(0.5, -1);
        const std::uint32_t l = add(-0.5, 0), r = add(1.5, 0);
        for (const auto& f : {std::array<std::uint32_t, 3>{a, u, b}, {a, b, c}, {a, c, t}, {c, b, t}, {l, u, a}, {l, a, t},
                              {b, u, r}, {b, r, t}})
          for (const std::uint32_t i : f) s.triangles.push_back(i);
        Mesh m = build_mesh(s);
        // The faces below ab form a locked grid strip, as resample_blends marks it.
        OpenMesh::FPropHandleT<int> grid;
        m.add_property(grid, kFaceBlend);
        for (auto f : m.faces()) {
          bool below = true;
          for (auto v : m.fv_range(f)) below = below && m.point(v)[1] <= 0;
          m.property(grid, f) = below ? 1 : 0;
        }
        const Mesh input = m;
        Context ctx;
        RemeshParams p;
        p.target_edge_length = L;
        const RemeshResult res = remesh(m, p, ctx);
        std::size_t collinear = 0;
        for (auto f : m.faces()) {
          Vec3 q[3];
          int k = 0;
          for (auto v : m.fv_range(f)) q[k++] = m.point(v);
          collinear += geom::rad_to_deg(geom::triangle_angles(q[0], q[1], q[2]).min()) < 0.05;
        }
        std::printf("x %.2f height %g L %.2f: %zu faces under 0.05 deg, %zu splits for %zu faces\n", x, height, L, collinear, res.splits, res.faces_out);
        EXPECT_LE(collinear, 4u) << "x " << x << " height " << height << " L " << L;
        EXPECT_LT(res.splits, 3 * res.faces_out) << "x " << x << " height " << height << " L " << L;
        EXPECT_TRUE(m.n_faces() > input.n_faces());
      }
    }
  }
}

// A hollow ball (two concentric spheres, the inner one facing inwards) whose wall is thinner than
// the chords of L sag (L^2 / 8R): the outer sphere's faces cut the inner's until untangling halves
// the sizes there. Three walls and sizes; no crossing is left, and the output stays within a
// chord's sagitta L^2/8 of the spheres (measured 2.3e-3, 5.1e-3, 1.4e-3).
TEST(Remesh, ThinWallIsUntangled) {
  auto hollow_ball = [](double wall) {
    TriangleSoup inner = test::sphere({0, 0, 0}, 1 - wall, 5);
    for (std::size_t t = 0; t < inner.triangle_count(); ++t) std::swap(inner.triangles[3 * t + 1], inner.triangles[3 * t + 2]);
    return build_mesh(test::concat(test::sphere({0, 0, 0}, 1, 5), inner));
  };
  for (const auto& [wall, L] : {std::pair{0.002, 0.2}, std::pair{0.004, 0.3}, std::pair{0.001, 0.15}}) {
    Mesh m = hollow_ball(wall);
    const Mesh input = m;
    Context ctx;
    RemeshParams p;
    p.target_edge_length = L;
    const RemeshResult r = remesh(m, p, ctx);
    const QualityReport q = quality(m, input);
    std::printf("wall %g at L %g: %zu crossing pairs after the rounds, %zu left after %d untangle rounds (%zu sizes halved); "
                "%zu faces, min angle %.1f, hausdorff %.2e\n", wall, L, r.crossings_found, r.crossings_left, r.untangle_rounds,
                r.untangle_shrunk_vertices, r.faces_out, r.min_angle_deg, q.distance->hausdorff);
    EXPECT_GT(r.crossings_found, 0u);  // the case is what it is meant to be
    EXPECT_EQ(r.crossings_left, 0u);
    EXPECT_EQ(q.topology.self_intersecting_pairs, 0u);
    EXPECT_TRUE(q.topology.closed && q.topology.manifold);
    EXPECT_EQ(q.topology.components, 2u);
    EXPECT_EQ(q.triangle_quality.degenerate_faces, 0u);
    EXPECT_GT(r.min_angle_deg, 10.0);
    EXPECT_LT(q.distance->hausdorff, L * L / 8);
  }
  // untangle_rounds 0: no search, the crossings stay (the case needs the fix).
  Mesh m = hollow_ball(0.002);
  const Mesh input = m;
  Context ctx;
  RemeshParams p;
  p.target_edge_length = 0.2;
  p.untangle_rounds = 0;
  const RemeshResult r = remesh(m, p, ctx);
  EXPECT_EQ(r.crossings_found, 0u);
  EXPECT_GT(quality(m, input).topology.self_intersecting_pairs, 0u);
}

}  // namespace
}  // namespace meshprep
