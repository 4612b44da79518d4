// remesh stage, narrow strips and the angle polish: a unit box whose top-back edge is cut by a
// 45° chamfer, tessellated as a CAD export does (each planar polygon fanned, so the chamfer is
// two 1 × w slivers). Remeshed at L = 0.1, a chamfer much narrower than L cannot keep both of its
// lines without slivers across it: it is folded onto one line (the surface moves by less than
// the chamfer's width); a chamfer of about half of L keeps both lines and gets smaller triangles
// across it. Either way no face away from the corners stays under 25°; the folded chamfer's end
// corners, closer than a quarter of L, merge.
#include "pipeline/remesh.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace meshprep {
namespace {

// The unit box with its edge {y = 1, z = 1} chamfered by legs c: seven planar faces, each
// polygon fanned from its first corner, outward.
TriangleSoup chamfered_box(double c) {
  TriangleSoup s;
  const std::vector<Vec3> p = {
      {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},                  // 0-3 bottom
      {0, 0, 1}, {1, 0, 1}, {1, 1 - c, 1}, {0, 1 - c, 1},          // 4-7 top
      {1, 1, 1 - c}, {0, 1, 1 - c}};                               // 8-9 back, under the chamfer
  for (const Vec3& q : p) s.positions.insert(s.positions.end(), {q[0], q[1], q[2]});
  auto polygon = [&](std::vector<std::uint32_t> v) {
    for (std::size_t k = 1; k + 1 < v.size(); ++k) s.triangles.insert(s.triangles.end(), {v[0], v[k], v[k + 1]});
  };
  polygon({0, 3, 2, 1});     // bottom, -z
  polygon({4, 5, 6, 7});     // top, +z
  polygon({0, 1, 5, 4});     // front, -y
  polygon({3, 9, 8, 2});     // back, +y
  polygon({7, 6, 8, 9});     // chamfer, (0, 1, 1)/√2
  polygon({0, 4, 7, 9, 3});  // left, -x
  polygon({1, 2, 8, 6, 5});  // right, +x
  return s;
}

struct StripRun {
  RemeshResult r;
  QualityReport q;
  std::size_t chamfer_line_edges = 0;  // feature edges on either chamfer line
  double worst_face_offset = 0;        // largest distance of a face centroid from the input
};

StripRun remesh_box(double c, double gap_ratio, double polish_deg = 30) {
  Context ctx;
  const Mesh input = test::to_mesh(chamfered_box(c));
  Mesh m = input;
  RemeshParams p;
  p.target_edge_length = 0.1;
  p.feature_gap_ratio = gap_ratio;
  p.polish_angle_deg = polish_deg;
  StripRun run;
  run.r = remesh(m, p, ctx);
  ReferenceSurface ref(input);
  QualityParams qp;
  run.q = compute_quality(m, qp, &ref, ctx);
  const FeatureHandles fh = find_feature_properties(m);
  for (auto e : m.edges()) {
    if (!m.property(fh.edge_feature, e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    const Vec3 a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    auto on_line = [&](const Vec3& q, double y, double z) { return std::abs(q[1] - y) < 1e-9 && std::abs(q[2] - z) < 1e-9; };
    if ((on_line(a, 1 - c, 1) && on_line(b, 1 - c, 1)) || (on_line(a, 1, 1 - c) && on_line(b, 1, 1 - c)))
      ++run.chamfer_line_edges;
  }
  for (auto f : m.faces()) {
    Vec3 centroid(0, 0, 0);
    for (auto v : m.fv_range(f)) centroid += m.point(v) / 3.0;
    run.worst_face_offset = std::max(run.worst_face_offset, (ref.closest_point(centroid).point - centroid).norm());
  }
  std::printf("chamfer %.3f, gap ratio %.2f, polish %.0f: %zu -> %zu faces, released %zu, strip-sized %zu, polish %zu, "
              "merged %zu, min angle %.2f (non-corner %.2f), chamfer line edges %zu, worst offset %.2e, val6 %.3f\n",
              c, gap_ratio, polish_deg, run.r.faces_in, run.r.faces_out, run.r.released_feature_edges,
              run.r.strip_sized_vertices, run.r.polish_operations, run.r.merged_fixed_vertices, run.r.min_angle_deg, run.r.min_angle_non_corner_deg,
              run.chamfer_line_edges, run.worst_face_offset, run.r.valence6_share);
  return run;
}

void expect_closed_manifold_clean(const QualityReport& q) {
  EXPECT_TRUE(q.topology.closed);
  EXPECT_TRUE(q.topology.manifold);
  EXPECT_EQ(q.topology.genus, 0);
  EXPECT_EQ(q.topology.components, 1u);
  EXPECT_EQ(q.triangle_quality.degenerate_faces, 0u);
  EXPECT_EQ(q.topology.self_intersecting_pairs, 0u);
}

TEST(RemeshStrips, NarrowChamferFoldsOntoOneLineWithoutSlivers) {
  const double c = 0.01;  // chamfer width c·√2 = 0.014, a seventh of L
  const StripRun kept = remesh_box(c, 0.0);
  // Both lines kept at L = 0.1: slivers of about atan(2 · 0.014 / 0.1) = 16° across the strip.
  EXPECT_LT(kept.r.min_angle_non_corner_deg, 20.0);
  EXPECT_EQ(kept.r.released_feature_edges, 0u);

  const StripRun folded = remesh_box(c, 0.25);
  EXPECT_GT(folded.r.released_feature_edges, 0u);
  EXPECT_GT(folded.r.min_angle_non_corner_deg, 25.0);
  // The chamfer's end corners (0.014 apart on each end face) merge: no sliver pinned between them.
  EXPECT_GE(folded.r.merged_fixed_vertices, 2u);
  EXPECT_GT(folded.r.min_angle_deg, 25.0);
  EXPECT_EQ(kept.r.merged_fixed_vertices, 0u);
  // One chamfer line is left (about 1 / L = 10 edges), not two.
  EXPECT_GE(folded.chamfer_line_edges, 7u);
  EXPECT_LE(folded.chamfer_line_edges, 14u);
  // The surface moved by less than the chamfer's width.
  EXPECT_LT(folded.worst_face_offset, c * std::sqrt(2.0));
  EXPECT_LT(folded.r.max_distance, c * std::sqrt(2.0));
  expect_closed_manifold_clean(folded.q);
}

TEST(RemeshStrips, ChamferOfHalfTheSizeKeepsBothLinesWithSmallerTriangles) {
  const double c = 0.03;  // width 0.042: over 0.25 L, under L
  const StripRun run = remesh_box(c, 0.25);
  EXPECT_EQ(run.r.released_feature_edges, 0u);
  EXPECT_GT(run.r.strip_sized_vertices, 0u);
  // Both lines, each of about 1 / (1.5 · 0.042) = 16 edges.
  EXPECT_GE(run.chamfer_line_edges, 2u * 12);
  EXPECT_GT(run.r.min_angle_non_corner_deg, 25.0);
  EXPECT_LT(run.r.max_distance, 1e-9);  // every plane kept: nothing moves off the input
  expect_closed_manifold_clean(run.q);
}

TEST(RemeshStrips, PolishRaisesTheSmallestAngleAwayFromCorners) {
  const StripRun raw = remesh_box(0.03, 0.25, 0.0), polished = remesh_box(0.03, 0.25, 30.0);
  EXPECT_EQ(raw.r.polish_operations, 0u);
  EXPECT_GE(polished.r.min_angle_non_corner_deg, raw.r.min_angle_non_corner_deg);
  expect_closed_manifold_clean(polished.q);
}

TEST(RemeshStrips, RejectsOutOfRangeParams) {
  Context ctx;
  Mesh m = test::to_mesh(chamfered_box(0.01));
  RemeshParams p;
  p.feature_gap_ratio = 0.6;
  EXPECT_THROW(remesh(m, p, ctx), Error);
  p.feature_gap_ratio = 0.25;
  p.polish_angle_deg = -1;
  EXPECT_THROW(remesh(m, p, ctx), Error);
}

}  // namespace
}  // namespace meshprep
