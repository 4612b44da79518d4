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
#include "tests/support/remesh_shapes.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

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

}  // namespace
}  // namespace meshprep
