// Tests of build_mesh / to_soup and of the clean stage on shapes with known answers.
#include "pipeline/clean.h"
#include "pipeline/core/error.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#if __has_include("io/mesh_io.h")
#include "io/mesh_io.h"
#define MESHPREP_HAVE_IO 1
#endif

namespace meshprep {
namespace {

// ---------- helpers ----------

// Every triangle with its own three vertices, as an STL file stores it.
TriangleSoup unweld(const TriangleSoup& s) {
  TriangleSoup out;
  out.face_region = s.face_region;
  out.region_names = s.region_names;
  for (std::size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto p = s.vertex(s.triangles[3 * t + k]);
      out.positions.insert(out.positions.end(), p.begin(), p.end());
      out.triangles.push_back(static_cast<std::uint32_t>(3 * t + k));
    }
  return out;
}

void flip_triangle(TriangleSoup& s, std::size_t t) { std::swap(s.triangles[3 * t + 1], s.triangles[3 * t + 2]); }

void append_triangle(TriangleSoup& s, std::size_t t, bool reversed, int region) {
  const std::uint32_t a = s.triangles[3 * t], b = s.triangles[3 * t + 1], c = s.triangles[3 * t + 2];
  if (reversed) s.triangles.insert(s.triangles.end(), {a, c, b});
  else s.triangles.insert(s.triangles.end(), {a, b, c});
  if (!s.face_region.empty()) s.face_region.push_back(region);
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (auto f : m.faces()) {
    auto h = m.halfedge_handle(f);
    const Vec3 a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h)),
               c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    v += OpenMesh::dot(a, OpenMesh::cross(b, c)) / 6.0;
  }
  return v;
}

double total_area(const Mesh& m) {
  double a = 0;
  for (auto f : m.faces()) a += m.calc_face_area(f);
  return a;
}

std::size_t boundary_edges(const Mesh& m) {
  std::size_t n = 0;
  for (auto e : m.edges()) n += m.is_boundary(e);
  return n;
}

double min_angle_deg(const Mesh& m) {
  double best = 180;
  for (auto h : m.halfedges()) {
    if (m.is_boundary(h)) continue;
    const Vec3 u = m.point(m.to_vertex_handle(h)) - m.point(m.from_vertex_handle(h));
    const Vec3 w = m.point(m.from_vertex_handle(m.prev_halfedge_handle(h))) - m.point(m.from_vertex_handle(h));
    best = std::min(best, std::atan2(OpenMesh::cross(u, w).norm(), OpenMesh::dot(u, w)) * 180 / std::numbers::pi);
  }
  return best;
}

Mesh mesh_of(const TriangleSoup& s) { return build_mesh(s); }

// Box with one region per side (test::box emits two triangles per side, side by side).
TriangleSoup box_with_regions() {
  TriangleSoup s = test::box();
  s.face_region.resize(s.triangle_count());
  for (std::size_t t = 0; t < s.triangle_count(); ++t) s.face_region[t] = static_cast<int>(t / 2);
  s.region_names = {"x0", "x1", "y0", "y1", "z0", "z1"};
  return s;
}

// The side region a unit-box face belongs to, from its outward normal.
int side_of_normal(const Vec3& n) {
  for (int a = 0; a < 3; ++a)
    if (std::abs(n[a]) > 0.99) return 2 * a + (n[a] > 0 ? 1 : 0);
  return -1;
}

// ---------- build_mesh / to_soup ----------

TEST(BuildMesh, InconsistentPairKeepsBothFaces) {
  TriangleSoup s;
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, -1, 0};
  s.triangles = {0, 1, 2, 0, 1, 3};  // both walk 0 -> 1
  BuildStats st;
  Mesh m = build_mesh(s, &st);
  EXPECT_EQ(m.n_faces(), 2u);
  EXPECT_EQ(st.faces_added, 2u);
  EXPECT_EQ(st.nonmanifold_edges, 1u);
  EXPECT_EQ(st.vertices_split, 2u);  // vertices 0 and 1 each get a copy
  EXPECT_EQ(st.faces_isolated, 0u);
  EXPECT_EQ(m.n_vertices(), 6u);
  EXPECT_EQ(boundary_edges(m), 6u);
}

TEST(BuildMesh, BookOfThreePagesSplitsTheSpine) {
  TriangleSoup s;
  s.positions = {0, 0, 0, 0, 0, 1, 1, 0, 0.5, -1, 0, 0.5, 0, 1, 0.5};
  s.triangles = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  BuildStats st;
  Mesh m = build_mesh(s, &st);
  EXPECT_EQ(m.n_faces(), 3u);
  EXPECT_EQ(st.faces_added, 3u);
  EXPECT_EQ(st.nonmanifold_edges, 1u);
  EXPECT_EQ(st.vertices_split, 4u);  // the spine's two vertices, 3 fans each
  EXPECT_EQ(st.faces_isolated, 0u);
  EXPECT_EQ(m.n_vertices(), 9u);
  EXPECT_EQ(boundary_edges(m), 9u);
}

TEST(BuildMesh, BowTieVertexIsSplit) {
  TriangleSoup s;
  // Two tetrahedra sharing vertex 0 only.
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  s.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6};
  BuildStats st;
  Mesh m = build_mesh(s, &st);
  EXPECT_EQ(m.n_faces(), 8u);
  EXPECT_EQ(st.nonmanifold_edges, 0u);
  EXPECT_EQ(st.vertices_split, 1u);
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(boundary_edges(m), 0u);
  for (auto v : m.vertices()) EXPECT_TRUE(m.is_manifold(v));
}

TEST(BuildMesh, RepeatedIndexFacesAreSkippedAndCounted) {
  TriangleSoup s;
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.triangles = {0, 0, 1, 0, 1, 2, 2, 2, 2};
  BuildStats st;
  Mesh m = build_mesh(s, &st);
  EXPECT_EQ(m.n_faces(), 1u);
  EXPECT_EQ(st.invalid_faces_skipped, 2u);
  EXPECT_EQ(st.faces_added, 1u);
}

TEST(BuildMesh, IndexOutOfRangeIsAnError) {
  TriangleSoup s;
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.triangles = {0, 1, 3};
  try {
    build_mesh(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidInput);
  }
}

TEST(BuildMesh, RoundTripKeepsRegions) {
  const TriangleSoup s = box_with_regions();
  const TriangleSoup r = to_soup(build_mesh(s));
  EXPECT_EQ(r.vertex_count(), 8u);
  ASSERT_EQ(r.triangle_count(), 12u);
  EXPECT_EQ(r.triangles, s.triangles);
  EXPECT_EQ(r.positions, s.positions);
  EXPECT_EQ(r.face_region, s.face_region);
  EXPECT_EQ(r.region_names, s.region_names);
}

// ---------- clean ----------

TEST(Clean, StlStyleBoxWeldsClosed) {
  Mesh m = mesh_of(unweld(test::box()));
  ASSERT_EQ(m.n_vertices(), 36u);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.faces_in, 12u);
  EXPECT_EQ(r.vertices_in, 36u);
  EXPECT_EQ(r.vertices_welded, 28u);
  EXPECT_EQ(r.vertices_welded_tolerance, 0u);  // STL corners are bit-identical
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_EQ(r.faces_out, 12u);
  EXPECT_EQ(r.vertices_out, 8u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.nonmanifold_edges_found, 0u);
  EXPECT_EQ(r.degenerate_faces_found, 0u);
  EXPECT_EQ(boundary_edges(m), 0u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TEST(Clean, DuplicateFacesOfBothOrientationsRemoved) {
  TriangleSoup s = test::box();
  for (std::size_t t = 0; t < 12; ++t) append_triangle(s, t, /*reversed=*/t % 2 == 1, 0);
  Mesh m = mesh_of(s);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.faces_in, 24u);
  EXPECT_EQ(r.duplicate_faces_removed, 12u);
  EXPECT_EQ(r.opposite_duplicate_faces_removed, 6u);
  EXPECT_EQ(r.nonmanifold_edges_found, 0u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(boundary_edges(m), 0u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TEST(Clean, DuplicatesKeptWhenDisabledAreSplitNotLost) {
  TriangleSoup s = test::box();
  for (std::size_t t = 0; t < 12; ++t) append_triangle(s, t, false, 0);
  Mesh m = mesh_of(s);
  Context ctx;
  CleanParams p;
  p.remove_duplicate_faces = false;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.duplicate_faces_removed, 0u);
  EXPECT_EQ(m.n_faces(), 24u);              // nothing dropped silently
  EXPECT_EQ(r.nonmanifold_edges_found, 18u);  // every box edge has 4 faces
}

TEST(Clean, OneFlippedFaceIsReoriented) {
  TriangleSoup s = test::box();
  flip_triangle(s, 5);
  Mesh m = mesh_of(s);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.faces_reoriented, 1u);
  EXPECT_EQ(r.components_flipped, 0u);
  EXPECT_EQ(r.nonmanifold_edges_found, 0u);
  EXPECT_EQ(boundary_edges(m), 0u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TEST(Clean, InsideOutBoxIsTurnedOutward) {
  TriangleSoup s = test::box();
  for (std::size_t t = 0; t < 12; ++t) flip_triangle(s, t);
  Mesh m = mesh_of(s);
  ASSERT_NEAR(signed_volume(m), -1.0, 1e-12);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.components_flipped, 1u);
  EXPECT_EQ(r.faces_reoriented, 12u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TriangleSoup jittered_stl_box() {
  TriangleSoup s = unweld(test::box());
  for (std::size_t i = 0; i < s.vertex_count(); ++i)
    for (int a = 0; a < 3; ++a)  // distinct offsets in [-0.5e-9, 0.5e-9], at least 1e-11 apart
      s.positions[3 * i + a] += 1e-9 * (static_cast<double>((i * 37 + a * 11) % 101) / 101.0 - 0.5);
  return s;
}

TEST(Clean, ToleranceWeldMergesJitteredCorners) {
  Mesh m = mesh_of(jittered_stl_box());
  Context ctx;
  CleanParams p;
  p.weld_tolerance = 1e-7;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_DOUBLE_EQ(r.weld_tolerance_used, 1e-7);
  EXPECT_EQ(r.vertices_welded, 28u);
  EXPECT_EQ(r.vertices_welded_tolerance, 28u);
  EXPECT_EQ(m.n_vertices(), 8u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_EQ(boundary_edges(m), 0u);
}

TEST(Clean, ToleranceWeldBelowJitterKeepsVerticesApart) {
  Mesh m = mesh_of(jittered_stl_box());
  Context ctx;
  CleanParams p;
  p.weld_tolerance = 1e-12;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.vertices_welded, 0u);
  EXPECT_EQ(m.n_vertices(), 36u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_EQ(r.components, 12u);
  EXPECT_EQ(r.boundary_loops, 12u);
}

TEST(Clean, RelativeToleranceDefaultWeldsWithinDiagonalFraction) {
  Mesh m = mesh_of(jittered_stl_box());
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);  // 1e-6 * sqrt(3)
  EXPECT_NEAR(r.weld_tolerance_used, 1e-6 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(m.n_vertices(), 8u);
}

// A 6x6 grid (spacing 1/6) in two regions split at x = 0.5, with a cap (vertex (1,1) moved onto
// the middle of the edge (2,1)-(2,2), making a 180-degree triangle) and a needle (vertex (4,4)
// moved to 1e-5 from (3,3), which lies on the region border).
TriangleSoup grid_with_needle_and_cap() {
  TriangleSoup s = test::grid(1, 1, 6, 6);
  auto id = [](int i, int j) { return static_cast<std::size_t>(j * 7 + i); };
  s.positions[3 * id(1, 1)] = 2.0 / 6;
  s.positions[3 * id(1, 1) + 1] = 1.5 / 6;
  const double off = 1e-5 / std::sqrt(2.0);
  s.positions[3 * id(4, 4)] = 3.0 / 6 + off;
  s.positions[3 * id(4, 4) + 1] = 3.0 / 6 + off;
  s.face_region.resize(s.triangle_count());
  for (std::size_t t = 0; t < s.triangle_count(); ++t) s.face_region[t] = (t / 2) % 6 < 3 ? 0 : 1;
  s.region_names = {"left", "right"};
  return s;
}

std::set<std::pair<double, double>> boundary_points(const Mesh& m) {
  std::set<std::pair<double, double>> pts;
  for (auto v : m.vertices())
    if (m.is_boundary(v)) pts.insert({m.point(v)[0], m.point(v)[1]});
  return pts;
}

TEST(Clean, NeedleCollapsedAndCapFlipped) {
  Mesh m = mesh_of(grid_with_needle_and_cap());
  const auto boundary_before = boundary_points(m);
  ASSERT_LT(min_angle_deg(m), 0.01);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.degenerate_faces_found, 3u);
  EXPECT_EQ(r.needles_collapsed, 1u);
  EXPECT_EQ(r.degenerate_faces_removed, 2u);
  EXPECT_EQ(r.caps_flipped, 1u);
  EXPECT_EQ(r.degenerate_faces_remaining, 0u);
  EXPECT_EQ(m.n_faces(), 70u);
  EXPECT_EQ(m.n_vertices(), 48u);
  EXPECT_GE(min_angle_deg(m), CleanParams{}.degenerate_angle_deg);
  EXPECT_NEAR(total_area(m), 1.0, 1e-12);
  EXPECT_EQ(boundary_points(m), boundary_before);
  EXPECT_EQ(boundary_edges(m), 24u);
  // The needle's border vertex (3,3)/6 stayed put, and every face kept its side's region.
  bool found_border_vertex = false;
  for (auto v : m.vertices())
    found_border_vertex |= m.point(v) == Vec3(0.5, 0.5, 0);
  EXPECT_TRUE(found_border_vertex);
  for (auto f : m.faces()) EXPECT_EQ(face_region(m, f), m.calc_face_centroid(f)[0] < 0.5 ? 0 : 1);
  EXPECT_EQ(region_names(m), (std::vector<std::string>{"left", "right"}));
}

TEST(Clean, DegenerateRepairOffCountsOnly) {
  Mesh m = mesh_of(grid_with_needle_and_cap());
  Context ctx;
  CleanParams p;
  p.remove_degenerate_faces = false;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.degenerate_faces_found, 3u);
  EXPECT_EQ(r.degenerate_faces_remaining, 3u);
  EXPECT_EQ(m.n_faces(), 72u);
}

TriangleSoup box_small_box_and_triangle() {
  TriangleSoup s = test::box();
  const TriangleSoup small = test::box({5, 5, 5}, {5.1, 5.1, 5.1});
  const auto off = static_cast<std::uint32_t>(s.vertex_count());
  s.positions.insert(s.positions.end(), small.positions.begin(), small.positions.end());
  for (auto i : small.triangles) s.triangles.push_back(i + off);
  const auto base = static_cast<std::uint32_t>(s.vertex_count());
  s.positions.insert(s.positions.end(), {10, 0, 0, 11, 0, 0, 10, 1, 0});
  s.triangles.insert(s.triangles.end(), {base, base + 1, base + 2});
  return s;
}

TEST(Clean, SmallComponentsDroppedByFaceCount) {
  Mesh m = mesh_of(box_small_box_and_triangle());
  Context ctx;
  CleanParams p;
  p.min_component_faces = 2;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.components_removed, 1u);
  EXPECT_EQ(r.faces_in_removed_components, 1u);
  EXPECT_EQ(r.unreferenced_vertices_removed, 3u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(m.n_faces(), 24u);
  EXPECT_EQ(m.n_vertices(), 16u);
}

TEST(Clean, SmallComponentsDroppedByArea) {
  Mesh m = mesh_of(box_small_box_and_triangle());
  Context ctx;
  CleanParams p;
  p.min_component_area_rel = 0.05;  // small box: 0.06 of 6.56 total; triangle: 0.5 of 6.56
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.components_removed, 1u);
  EXPECT_EQ(r.faces_in_removed_components, 12u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(m.n_faces(), 13u);
  p.min_component_area_rel = 0.1;  // now the triangle (0.5 of 6.5) goes too
  const CleanResult r2 = clean(m, p, ctx);
  EXPECT_EQ(r2.components_removed, 1u);
  EXPECT_EQ(r2.components, 1u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TEST(Clean, HoleOfOneBoxSideIsFilled) {
  TriangleSoup s = box_with_regions();
  s.triangles.erase(s.triangles.begin(), s.triangles.begin() + 6);  // side x0 (region 0)
  s.face_region.erase(s.face_region.begin(), s.face_region.begin() + 2);
  Mesh m = mesh_of(s);
  ASSERT_EQ(boundary_edges(m), 4u);
  Context ctx;
  CleanParams p;
  p.fill_holes = true;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.holes_filled, 1u);
  EXPECT_EQ(r.hole_faces_added, 2u);
  EXPECT_EQ(r.holes_left_open, 0u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(m.n_faces(), 12u);
  EXPECT_EQ(boundary_edges(m), 0u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
  EXPECT_NEAR(total_area(m), 6.0, 1e-12);
  for (auto f : m.faces()) {
    const int side = side_of_normal(m.calc_face_normal(f));
    if (side == 0) EXPECT_GE(face_region(m, f), 1);  // taken from a neighbouring side
    else EXPECT_EQ(face_region(m, f), side);
  }
}

TEST(Clean, HoleLongerThanLimitStaysOpen) {
  TriangleSoup s = test::box();
  s.triangles.erase(s.triangles.begin(), s.triangles.begin() + 6);
  Mesh m = mesh_of(s);
  Context ctx;
  CleanParams p;
  p.fill_holes = true;
  p.max_hole_edges = 3;
  const CleanResult r = clean(m, p, ctx);
  EXPECT_EQ(r.holes_filled, 0u);
  EXPECT_EQ(r.holes_left_open, 1u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(m.n_faces(), 10u);
}

TEST(Clean, RegionsSurviveEveryPass) {
  TriangleSoup s = unweld(box_with_regions());
  flip_triangle(s, 3);
  append_triangle(s, 7, false, 3);
  append_triangle(s, 8, true, 4);
  Mesh m = mesh_of(s);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.duplicate_faces_removed, 2u);
  EXPECT_EQ(r.opposite_duplicate_faces_removed, 1u);
  EXPECT_EQ(r.faces_reoriented, 1u);
  ASSERT_EQ(m.n_faces(), 12u);
  std::vector<int> per_region(6, 0);
  for (auto f : m.faces()) {
    const int reg = face_region(m, f);
    EXPECT_EQ(reg, side_of_normal(m.calc_face_normal(f)));
    ++per_region.at(reg);
  }
  EXPECT_EQ(per_region, std::vector<int>(6, 2));
  EXPECT_EQ(region_names(m), box_with_regions().region_names);
}

TEST(Clean, SphereIsUntouched) {
  Mesh m = mesh_of(test::sphere({0, 0, 0}, 1, 3));
  const double area = total_area(m), volume = signed_volume(m);
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.faces_out, r.faces_in);
  EXPECT_EQ(r.vertices_out, r.vertices_in);
  EXPECT_EQ(r.vertices_welded + r.duplicate_faces_removed + r.faces_reoriented + r.needles_collapsed + r.caps_flipped, 0u);
  EXPECT_DOUBLE_EQ(total_area(m), area);
  EXPECT_DOUBLE_EQ(signed_volume(m), volume);
}

TEST(Clean, EmptyMeshIsFine) {
  Mesh m;
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(r.faces_out, 0u);
  EXPECT_EQ(r.vertices_out, 0u);
}

TEST(Clean, BadParamsAreJobErrors) {
  Mesh m = mesh_of(test::box());
  Context ctx;
  CleanParams p;
  p.weld_tolerance = -1;
  try {
    clean(m, p, ctx);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidJob);
    EXPECT_EQ(e.where(), "clean.weld_tolerance");
  }
  p = CleanParams{};
  p.max_hole_edges = 2;
  EXPECT_THROW(clean(m, p, ctx), Error);
  EXPECT_EQ(m.n_faces(), 12u);  // untouched
}

TEST(Clean, CancelledBeforeWorkThrows) {
  Mesh m = mesh_of(test::box());
  Context ctx;
  ctx.request_cancel();
  EXPECT_THROW(clean(m, CleanParams{}, ctx), Cancelled);
}

TEST(Clean, ReportsProgress) {
  Mesh m = mesh_of(test::box());
  Context ctx;
  std::vector<double> seen;
  ctx.set_progress_callback([&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "clean");
    seen.push_back(f);
  });
  clean(m, CleanParams{}, ctx);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

#ifdef MESHPREP_HAVE_IO
// The OpenFOAM motorBike: 331,653 faces, 67,326 duplicate faces (double-sided parts, all of them
// the same triangle with opposite orientation) and 100,089 non-manifold edges (SOURCES.md).
TEST(CleanRealData, MotorBike) {
  const std::filesystem::path path = std::filesystem::path(MESHPREP_SHARED_MESHES) / "motorBike.obj.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const TriangleSoup soup = io::read_mesh(path);
  ASSERT_EQ(soup.triangle_count(), 331653u);
  BuildStats st;
  Mesh m = build_mesh(soup, &st);
  EXPECT_EQ(st.faces_added, 331653u);  // nothing dropped
  EXPECT_EQ(st.nonmanifold_edges, 100089u);
  const std::size_t regions = soup.region_names.size();
  Context ctx;
  const CleanResult r = clean(m, CleanParams{}, ctx);
  std::printf("motorBike clean: %.3f s; %zu -> %zu faces, %zu duplicates (%zu opposite), %zu non-manifold edges "
              "split, %zu vertex copies, %zu faces reoriented, %zu components flipped, %zu degenerate found / %zu "
              "remaining, %zu components, %zu boundary loops\n",
              r.time_s, r.faces_in, r.faces_out, r.duplicate_faces_removed, r.opposite_duplicate_faces_removed,
              r.nonmanifold_edges_found, r.nonmanifold_vertices_split, r.faces_reoriented, r.components_flipped,
              r.degenerate_faces_found, r.degenerate_faces_remaining, r.components, r.boundary_loops);
  EXPECT_EQ(r.duplicate_faces_removed, 67326u);
  EXPECT_EQ(r.opposite_duplicate_faces_removed, 67326u);
  EXPECT_EQ(r.faces_out + r.duplicate_faces_removed + r.degenerate_faces_removed + r.repeated_vertex_faces_removed +
                r.faces_in_removed_components,
            r.faces_in + r.hole_faces_added);
  EXPECT_EQ(r.faces_isolated, 0u);
  for (auto v : m.vertices()) ASSERT_TRUE(m.is_manifold(v));
  EXPECT_EQ(region_names(m).size(), regions);
  for (auto f : m.faces()) ASSERT_LT(static_cast<std::size_t>(face_region(m, f)), regions);
  // Cleaning again changes nothing (the weld re-merges the split copies by position, and the
  // same edges are split again).
  const CleanResult again = clean(m, CleanParams{}, ctx);
  EXPECT_EQ(again.duplicate_faces_removed, 0u);
  EXPECT_EQ(again.nonmanifold_edges_found, r.nonmanifold_edges_found);
  EXPECT_EQ(again.nonmanifold_vertices_split, r.nonmanifold_vertices_split);
  EXPECT_EQ(again.faces_reoriented, 0u);
  EXPECT_EQ(again.faces_out, r.faces_out);
}

// Issue 16: the degenerate repair moved the wheel part's needles across the crack beside them
// (0.008 to 0.08 wide, under a change bound of 0.12) and made 23 self-intersecting pairs. On every
// shared CAD part, scan and dirty export: the repair makes no crossing (those between faces that
// both touch one of the input's own crossings are the input's), and the output crosses itself no
// more than the input.
TEST(CleanRealData, DegenerateRepairMakesNoCrossing) {
  const std::filesystem::path dir(MESHPREP_SHARED_MESHES);
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found";
  for (const char* name : {"091_wheel_assembly_part.stl", "abc3.stl", "abc8.stl", "block.off", "flange.stl.gz", "rocker-arm.off",
                           "joint.off", "fandisk.off", "thingi10k_1038439.stl", "ahmed_body.stl"}) {
    if (!std::filesystem::exists(dir / name)) continue;
    Mesh m = build_mesh(io::read_mesh(dir / name));
    const std::size_t in = find_mesh_crossings(m).pairs;
    Context ctx;
    const CleanResult r = clean(m, CleanParams{}, ctx);
    const std::size_t out = find_mesh_crossings(m).pairs;
    std::printf("%s: crossing pairs %zu -> %zu; degenerate %zu found, %zu remaining, %zu vertices frozen, %zu repairs undone\n", name, in,
                out, r.degenerate_faces_found, r.degenerate_faces_remaining, r.degenerate_vertices_frozen, r.degenerate_attempts_undone);
    EXPECT_EQ(r.degenerate_crossings_made, 0u) << name;
    EXPECT_LE(out, in) << name;
    for (auto v : m.vertices()) ASSERT_TRUE(m.is_manifold(v)) << name;
  }
}

// Issue 16: each repair kept to the bound, but repairs one after another walked the wheel part's
// needle vertices along a crack by 0.55 with a bound of 0.12 (7.3e-3 of the diagonal), which the
// report hid while the reference was the cleaned mesh. Against the file as read, at several
// bounds, on the shared CAD parts and dirty exports: the two-sided distance stays within the bound.
TEST(CleanRealData, DegenerateRepairStaysWithinItsBoundAgainstTheFileAsRead) {
  const std::filesystem::path dir(MESHPREP_SHARED_MESHES);
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found";
  struct Case { const char* name; double bound_rel; };
  std::vector<Case> cases;
  for (const char* name : {"091_wheel_assembly_part.stl", "abc3.stl", "abc8.stl", "block.off", "flange.stl.gz", "rocker-arm.off",
                           "joint.off", "thingi10k_1038439.stl", "ahmed_body.stl"})
    cases.push_back({name, 1e-3});
  for (const char* name : {"091_wheel_assembly_part.stl", "abc8.stl", "thingi10k_1038439.stl"})
    for (double b : {2e-4, 4e-3}) cases.push_back({name, b});
  for (const Case& c : cases) {
    if (!std::filesystem::exists(dir / c.name)) continue;
    TriangleSoup soup = io::read_mesh(dir / c.name);
    Mesh m = build_mesh(soup);
    const ReferenceSurface as_read(soup.positions, soup.triangles);
    Context ctx;
    CleanParams p;
    p.degenerate_max_change_rel = c.bound_rel;
    const CleanResult r = clean(m, p, ctx);
    const QualityReport q = compute_quality(m, QualityParams{}, &as_read, ctx);
    const double bound = c.bound_rel * as_read.bbox_diagonal();
    std::printf("%s bound %g: hausdorff %.3g of the bound (repair's own measure %.3g), %zu of %zu degenerate faces left\n", c.name,
                c.bound_rel, q.distance->hausdorff / bound, r.degenerate_max_distance / bound, r.degenerate_faces_remaining,
                r.degenerate_faces_found);
    EXPECT_LE(r.degenerate_max_distance, bound) << c.name;
    EXPECT_EQ(r.degenerate_faces_beyond_bound, 0u) << c.name;
    // The report samples other points than the repair's check: 5% slack.
    EXPECT_LE(q.distance->hausdorff, 1.05 * bound) << c.name << " bound " << c.bound_rel;
  }
}
#endif

}  // namespace
}  // namespace meshprep
