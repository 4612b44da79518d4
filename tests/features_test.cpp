// features stage: feature edges, classes and lines on shapes with known answers (box, cylinder,
// prism, regions, open grid), trimming, fandisk stability, plain vs robust precision/recall on
// the noisy fandisk, and the .eMesh / .obj writers parsed back.
#include "io/feature_lines.h"
#include "io/mesh_io.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/features.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>

namespace meshprep {
namespace {

FeaturesParams no_curvature() {
  FeaturesParams p;
  p.curvature = false;
  return p;
}

FeaturesResult run(Mesh& mesh, const FeaturesParams& p = no_curvature()) {
  Context ctx;
  return detect_features(mesh, p, ctx);
}

bool on_box_edge(const Vec3& p, double lo = 0, double hi = 1) {
  int at_bound = 0;
  for (int k = 0; k < 3; ++k) at_bound += std::abs(p[k] - lo) < 1e-12 || std::abs(p[k] - hi) < 1e-12;
  return at_bound >= 2;
}

TEST(Features, UnitBoxHasTwelveLinesAndEightCorners) {
  Mesh mesh = test::to_mesh(test::box());
  const FeaturesResult r = run(mesh);
  EXPECT_EQ(r.feature_edges, 12u);
  EXPECT_EQ(r.dihedral_edges, 12u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.region_border_edges, 0u);
  EXPECT_EQ(r.lines, 12u);
  EXPECT_EQ(r.closed_lines, 0u);
  EXPECT_EQ(r.corners, 8u);
  EXPECT_EQ(r.line_ends, 0u);
  EXPECT_NEAR(r.total_length, 12.0, 1e-12);
  // The face diagonals (0°) are no features.
  EXPECT_EQ(r.edges - r.feature_edges, 6u);
}

TEST(Features, SubdividedBoxHasNoFalseFeaturesOnFaces) {
  for (int n : {2, 3, 5}) {
    Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, n));
    const FeaturesResult r = run(mesh);
    EXPECT_EQ(r.feature_edges, 12u * static_cast<std::size_t>(n)) << n;
    EXPECT_EQ(r.lines, 12u) << n;
    EXPECT_EQ(r.corners, 8u) << n;
    EXPECT_EQ(r.line_vertices, 12u * static_cast<std::size_t>(n - 1)) << n;
    const FeatureHandles h = find_feature_properties(mesh);
    ASSERT_TRUE(h.edge_feature.is_valid() && h.edge_line.is_valid() && h.vertex_class.is_valid());
    for (auto e : mesh.edges()) {
      const auto heh = mesh.halfedge_handle(e, 0);
      const bool box_edge = on_box_edge(mesh.point(mesh.from_vertex_handle(heh))) &&
                            on_box_edge(mesh.point(mesh.to_vertex_handle(heh))) &&
                            std::abs(mesh.calc_dihedral_angle(e)) > 1;
      EXPECT_EQ(mesh.property(h.edge_feature, e), box_edge);
      EXPECT_EQ(mesh.property(h.edge_line, e) >= 0, box_edge);
    }
    for (auto v : mesh.vertices()) {
      const Vec3& p = mesh.point(v);
      int at_bound = 0;
      for (int k = 0; k < 3; ++k) at_bound += std::abs(p[k]) < 1e-12 || std::abs(p[k] - 1) < 1e-12;
      const VertexClass expect = at_bound == 3 ? VertexClass::Corner : at_bound == 2 ? VertexClass::Line : VertexClass::Smooth;
      EXPECT_EQ(vertex_class(mesh, v), expect);
    }
    // Each line runs corner to corner along one box edge: n edges, length 1.
    for (const FeatureLine& line : feature_lines(mesh)) {
      EXPECT_FALSE(line.closed);
      ASSERT_EQ(line.points.size(), static_cast<std::size_t>(n + 1));
      EXPECT_NEAR((line.points.front() - line.points.back()).norm(), 1.0, 1e-12);
    }
  }
}

TEST(Features, CylinderHasTwoClosedCircles) {
  const int segments = 32;
  Mesh mesh = test::to_mesh(test::cylinder(1, 0, 2, segments, 4));
  const FeaturesResult r = run(mesh);
  EXPECT_EQ(r.feature_edges, 2u * segments);
  EXPECT_EQ(r.lines, 2u);
  EXPECT_EQ(r.closed_lines, 2u);
  EXPECT_EQ(r.corners, 0u);
  EXPECT_EQ(r.line_ends, 0u);
  EXPECT_NEAR(r.total_length, 2 * segments * 2 * std::sin(std::numbers::pi / segments), 1e-9);
  const FeatureHandles h = find_feature_properties(mesh);
  for (auto e : mesh.edges()) {
    const auto heh = mesh.halfedge_handle(e, 0);
    const Vec3 a = mesh.point(mesh.from_vertex_handle(heh)), b = mesh.point(mesh.to_vertex_handle(heh));
    auto on_rim = [](const Vec3& q) { return std::hypot(q[0], q[1]) > 0.5 && (q[2] == 0 || q[2] == 2); };
    const bool rim = on_rim(a) && on_rim(b) && a[2] == b[2];
    EXPECT_EQ(mesh.property(h.edge_feature, e), rim);
  }
  const auto lines = feature_lines(mesh);
  ASSERT_EQ(lines.size(), 2u);
  for (const FeatureLine& line : lines) {
    EXPECT_TRUE(line.closed);
    EXPECT_EQ(line.points.size(), static_cast<std::size_t>(segments));
  }
}

// Box n=2 whose top half x < 0.5 is region 1: the border across the flat top is a feature.
TEST(Features, RegionBordersAreFeaturesEvenWhenFlat) {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  region_names(mesh) = {"body", "lid"};
  for (auto f : mesh.faces()) {
    Vec3 c(0, 0, 0);
    for (auto v : mesh.fv_range(f)) c += mesh.point(v) / 3.0;
    set_face_region(mesh, f, c[2] > 1 - 1e-9 && c[0] < 0.5 ? 1 : 0);
  }
  FeaturesResult r = run(mesh);
  // 2 flat border edges across the top + 4 box edges next to the lid (region border wins).
  EXPECT_EQ(r.region_border_edges, 6u);
  EXPECT_EQ(r.dihedral_edges, 20u);
  EXPECT_EQ(r.feature_edges, 26u);
  EXPECT_EQ(r.corners, 10u);  // 8 box corners + the two ends of the lid border
  EXPECT_EQ(r.lines, 15u);    // 12 box edges, two of them split at a lid corner, + the border
  // With the angle band closed to dihedral edges, only region borders remain.
  FeaturesParams p = no_curvature();
  p.angle_deg = 179;
  r = run(mesh, p);
  EXPECT_EQ(r.feature_edges, 6u);
  EXPECT_EQ(r.dihedral_edges, 0u);
  // Trimming never drops region borders.
  p.min_line_length = 10;
  r = run(mesh, p);
  EXPECT_EQ(r.feature_edges, 6u);
  EXPECT_EQ(r.lines_dropped, 0u);
}

// Right-triangle prism: long edges at 90° and 135° (2x) normal angle, cap edges at 90°.
Mesh prism() {
  TriangleSoup s;
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2, 1, 0, 2, 0, 1, 2};
  s.triangles = {0, 2, 1, 3, 4, 5,          // caps (outward: -z, +z)
                 0, 1, 4, 0, 4, 3,          // y = 0 side
                 1, 2, 5, 1, 5, 4,          // hypotenuse side
                 2, 0, 3, 2, 3, 5};         // x = 0 side
  return test::to_mesh(s);
}

TEST(Features, AngleBandSelectsEdgesBetweenTheBounds) {
  Mesh mesh = prism();
  FeaturesParams p = no_curvature();
  EXPECT_EQ(run(mesh, p).feature_edges, 9u);
  p.max_angle_deg = 100;
  FeaturesResult r = run(mesh, p);
  EXPECT_EQ(r.feature_edges, 7u);  // the 90° long edge + 6 cap edges
  EXPECT_EQ(r.lines, 7u);
  p.angle_deg = 100;
  p.max_angle_deg = 180;
  r = run(mesh, p);
  EXPECT_EQ(r.feature_edges, 2u);  // the two 135° edges
  EXPECT_EQ(r.lines, 2u);
  EXPECT_EQ(r.line_ends, 4u);
  EXPECT_EQ(r.corners, 0u);
}

TEST(Features, ShortLinesAreTrimmedAndCornersReclassified) {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {10, 1, 1}, 1));
  FeaturesParams p = no_curvature();
  p.min_line_length = 2;
  FeaturesResult r = run(mesh, p);
  EXPECT_EQ(r.lines_dropped, 8u);
  EXPECT_EQ(r.edges_dropped, 8u);
  EXPECT_EQ(r.lines, 4u);
  EXPECT_EQ(r.feature_edges, 4u);
  EXPECT_EQ(r.corners, 0u);
  EXPECT_EQ(r.line_ends, 8u);
  EXPECT_NEAR(r.total_length, 40.0, 1e-12);
  for (auto e : mesh.edges())
    if (is_feature_edge(mesh, e)) {
      EXPECT_NEAR(mesh.calc_edge_length(e), 10.0, 1e-12);
    }
  // Relative bound: 0.2 of the diagonal (~2.01) drops the same lines.
  p.min_line_length = 0;
  p.min_line_length_rel = 0.2;
  r = run(mesh, p);
  EXPECT_EQ(r.lines, 4u);
  EXPECT_NEAR(r.min_line_length_used, 0.2 * std::sqrt(102.0), 1e-12);
  // By edge count: a box with 2 edges per line loses all lines at min_line_edges = 3.
  Mesh box2 = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  p = no_curvature();
  p.min_line_edges = 3;
  r = run(box2, p);
  EXPECT_EQ(r.lines_dropped, 12u);
  EXPECT_EQ(r.feature_edges, 0u);
  EXPECT_EQ(r.corners, 0u);
}

TEST(Features, BoundaryLinesAreNeverTrimmed) {
  Mesh mesh = test::to_mesh(test::grid(1, 1, 4, 4));
  FeaturesParams p = no_curvature();
  p.min_line_length = 100;
  const FeaturesResult r = run(mesh, p);
  EXPECT_EQ(r.boundary_edges, 16u);
  EXPECT_EQ(r.feature_edges, 16u);
  EXPECT_EQ(r.lines, 4u);     // split at the four 90° turns
  EXPECT_EQ(r.corners, 4u);
  EXPECT_EQ(r.lines_dropped, 0u);
}

TEST(Features, CornerAngleSplitsTurningLines) {
  Mesh mesh = test::to_mesh(test::grid(1, 1, 4, 4));
  FeaturesParams p = no_curvature();
  p.corner_angle_deg = 95;  // the 90° turns are no corners now: one closed boundary loop
  const FeaturesResult r = run(mesh, p);
  EXPECT_EQ(r.lines, 1u);
  EXPECT_EQ(r.closed_lines, 1u);
  EXPECT_EQ(r.corners, 0u);
}

TEST(Features, InvalidParamsAreRejected) {
  Mesh mesh = test::to_mesh(test::box());
  Context ctx;
  auto bad = [&](const char* field, auto edit) {
    FeaturesParams p;
    edit(p);
    try {
      detect_features(mesh, p, ctx);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::InvalidJob);
      EXPECT_EQ(e.where(), std::string("features.") + field);
    }
  };
  bad("angle_deg", [](FeaturesParams& p) { p.angle_deg = -1; });
  bad("angle_deg", [](FeaturesParams& p) { p.angle_deg = std::nan(""); });
  bad("max_angle_deg", [](FeaturesParams& p) { p.max_angle_deg = 10; });
  bad("robust_iterations", [](FeaturesParams& p) { p.robust_iterations = 0; });
  bad("curvature_rings", [](FeaturesParams& p) { p.curvature_rings = 9; });
  bad("min_line_length_rel", [](FeaturesParams& p) { p.min_line_length_rel = 2; });
}

TEST(Features, EmptyMeshGivesZeroCounts) {
  Mesh mesh;
  FeaturesParams p;
  p.robust = true;
  const FeaturesResult r = run(mesh, p);
  EXPECT_EQ(r.feature_edges, 0u);
  EXPECT_EQ(r.lines, 0u);
  EXPECT_TRUE(feature_lines(mesh).empty());
}

// ---- shared meshes ----

std::filesystem::path shared(const char* name) { return std::filesystem::path(MESHPREP_SHARED_MESHES) / name; }

std::set<std::pair<int, int>> feature_pairs(const Mesh& mesh) {
  std::set<std::pair<int, int>> out;
  for (auto e : mesh.edges()) {
    if (!is_feature_edge(mesh, e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
    out.insert({std::min(a, b), std::max(a, b)});
  }
  return out;
}

TEST(Features, FandiskLinesAreCountedAndStable) {
  if (!std::filesystem::exists(shared("fandisk.off"))) GTEST_SKIP() << "shared meshes absent";
  const TriangleSoup soup = io::read_mesh(shared("fandisk.off"));
  Mesh a = build_mesh(soup), b = build_mesh(soup);
  FeaturesParams p;
  const FeaturesResult ra = run(a, p), rb = run(b, p);
  std::printf("fandisk: %zu feature edges, %zu lines (%zu closed), %zu corners, %zu ends, length %.4f\n",
              ra.feature_edges, ra.lines, ra.closed_lines, ra.corners, ra.line_ends, ra.total_length);
  // Measured once (fandisk.off, default params) and pinned: a change here is a behaviour change.
  EXPECT_EQ(ra.feature_edges, 722u);
  EXPECT_EQ(ra.lines, 35u);
  EXPECT_EQ(ra.corners, 23u);
  EXPECT_EQ(ra.line_ends, 2u);
  EXPECT_EQ(ra.boundary_edges, 0u);
  EXPECT_EQ(rb.lines, ra.lines);
  const FeatureHandles ha = find_feature_properties(a), hb = find_feature_properties(b);
  for (auto e : a.edges()) ASSERT_EQ(a.property(ha.edge_line, e), b.property(hb.edge_line, EdgeHandle(e.idx())));
  // feature_lines() numbers lines as e:feature_line: the first segment of line i is on an edge with id i.
  const auto lines = feature_lines(a);
  ASSERT_EQ(lines.size(), ra.lines);
  std::size_t segments = 0;
  for (const FeatureLine& line : lines) segments += line.points.size() - 1 + (line.closed ? 1 : 0);
  EXPECT_EQ(segments, ra.feature_edges);
}

struct PrecisionRecall {
  double precision = 0, recall = 0;
  std::size_t found = 0;
};
PrecisionRecall compare(const std::set<std::pair<int, int>>& found, const std::set<std::pair<int, int>>& truth) {
  std::size_t hit = 0;
  for (const auto& e : found) hit += truth.count(e);
  return {found.empty() ? 1.0 : static_cast<double>(hit) / static_cast<double>(found.size()),
          truth.empty() ? 1.0 : static_cast<double>(hit) / static_cast<double>(truth.size()), found.size()};
}

TEST(Features, RobustModeOnNoisyFandisk) {
  if (!std::filesystem::exists(shared("fandisk_noisy0.1.off"))) GTEST_SKIP() << "shared meshes absent";
  Mesh clean = build_mesh(io::read_mesh(shared("fandisk.off")));
  Mesh noisy = build_mesh(io::read_mesh(shared("fandisk_noisy0.1.off")));
  ASSERT_EQ(clean.n_vertices(), noisy.n_vertices());
  ASSERT_EQ(clean.n_faces(), noisy.n_faces());
  run(clean);
  const auto truth = feature_pairs(clean);
  FeaturesParams plain = no_curvature();
  run(noisy, plain);
  const PrecisionRecall p0 = compare(feature_pairs(noisy), truth);
  FeaturesParams robust = no_curvature();
  robust.robust = true;
  const FeaturesResult rr = run(noisy, robust);
  const PrecisionRecall p1 = compare(feature_pairs(noisy), truth);
  std::printf("noisy fandisk vs fandisk (%zu true feature edges):\n"
              "  plain : %zu found, precision %.3f recall %.3f\n"
              "  robust: %zu found, precision %.3f recall %.3f (mean normal change %.2f deg, %d iterations)\n",
              truth.size(), p0.found, p0.precision, p0.recall, p1.found, p1.precision, p1.recall,
              rr.robust_mean_normal_change_deg, robust.robust_iterations);
  EXPECT_GT(p1.precision, p0.precision);
  // Measured with the defaults: plain P 0.434 R 0.993; robust P 0.981 R 0.986 (floor: minus ~3%).
  EXPECT_GE(p1.precision, 0.95);
  EXPECT_GE(p1.recall, 0.95);
}

// ---- writers ----

std::vector<FeatureLine> box_lines() {
  Mesh mesh = test::to_mesh(test::box({0, 0, 0}, {1, 1, 1}, 2));
  run(mesh);
  return feature_lines(mesh);
}

// Parses `N ( (x y z) ... )` and `M ( (a b) ... )` after the FoamFile header.
struct EMesh {
  std::vector<Vec3> points;
  std::vector<std::pair<int, int>> edges;
};
EMesh parse_emesh(const std::string& text) {
  std::string body;
  std::istringstream in(text);
  std::string line;
  bool header_done = false;
  while (std::getline(in, line)) {
    if (!header_done) { header_done = line == "}"; continue; }
    if (line.rfind("//", 0) == 0) continue;
    for (char& c : line)
      if (c == '(' || c == ')') c = ' ';
    body += line + "\n";
  }
  std::istringstream b(body);
  EMesh m;
  std::size_t n = 0;
  b >> n;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    b >> p[0] >> p[1] >> p[2];
    m.points.push_back(p);
  }
  b >> n;
  for (std::size_t i = 0; i < n; ++i) {
    int x = -1, y = -1;
    b >> x >> y;
    m.edges.push_back({x, y});
  }
  EXPECT_FALSE(b.fail());
  return m;
}

TEST(FeatureLineWriters, EMeshListsSharedPointsAndEdges) {
  const auto lines = box_lines();
  ASSERT_EQ(lines.size(), 12u);
  const std::string text = io::feature_lines_emesh_text(lines, "box.eMesh");
  EXPECT_NE(text.find("class       featureEdgeMesh;"), std::string::npos);
  EXPECT_NE(text.find("object      box.eMesh;"), std::string::npos);
  EXPECT_NE(io::feature_lines_emesh_text(lines, "my box;.eMesh").find("object      my_box_.eMesh;"), std::string::npos);
  const EMesh m = parse_emesh(text);
  EXPECT_EQ(m.points.size(), 8u + 12u);  // corners once + one midpoint per box edge
  ASSERT_EQ(m.edges.size(), 24u);
  for (auto [a, b] : m.edges) {
    ASSERT_TRUE(a >= 0 && b >= 0 && a < 20 && b < 20);
    EXPECT_NEAR((m.points[static_cast<std::size_t>(a)] - m.points[static_cast<std::size_t>(b)]).norm(), 0.5, 1e-12);
  }
  // Every corner is shared by three edges.
  std::vector<int> degree(m.points.size(), 0);
  for (auto [a, b] : m.edges) ++degree[static_cast<std::size_t>(a)], ++degree[static_cast<std::size_t>(b)];
  EXPECT_EQ(std::count(degree.begin(), degree.end(), 3), 8);
  EXPECT_EQ(std::count(degree.begin(), degree.end(), 2), 12);
}

TEST(FeatureLineWriters, ObjHasOneGroupPerLineAndClosesLoops) {
  Mesh mesh = test::to_mesh(test::cylinder(1, 0, 2, 16, 2));
  run(mesh);
  const auto lines = feature_lines(mesh);
  ASSERT_EQ(lines.size(), 2u);
  const std::string text = io::feature_lines_obj_text(lines);
  std::istringstream in(text);
  std::string line;
  std::size_t v = 0;
  std::vector<std::string> groups;
  std::vector<std::vector<int>> polylines;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) ++v;
    if (line.rfind("g ", 0) == 0) groups.push_back(line.substr(2));
    if (line.rfind("l ", 0) == 0) {
      std::istringstream ls(line.substr(2));
      polylines.emplace_back();
      int id;
      while (ls >> id) polylines.back().push_back(id);
    }
  }
  EXPECT_EQ(v, 32u);
  EXPECT_EQ(groups, (std::vector<std::string>{"line_0", "line_1"}));
  ASSERT_EQ(polylines.size(), 2u);
  for (const auto& l : polylines) {
    ASSERT_EQ(l.size(), 17u);
    EXPECT_EQ(l.front(), l.back());
    for (int id : l) EXPECT_TRUE(id >= 1 && id <= 32);
  }
}

TEST(FeatureLineWriters, DispatchByExtensionWritesFiles) {
  const auto lines = box_lines();
  test::TempDir dir("feature_lines");
  io::write_feature_lines(lines, dir / "f.eMesh");
  io::write_feature_lines(lines, dir / "f.OBJ");
  EXPECT_EQ(parse_emesh(test::read_text(dir / "f.eMesh")).edges.size(), 24u);
  EXPECT_NE(test::read_text(dir / "f.OBJ").find("g line_11"), std::string::npos);
  try {
    io::write_feature_lines(lines, dir / "f.vtk");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::InvalidJob);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "f.vtk"));
}

// OpenFOAM's own reader, when installed: surfaceFeatureConvert reads the .eMesh.
TEST(FeatureLineWriters, OpenFoamReadsEMesh) {
  const char* bashrc = "/usr/share/openfoam/etc/bashrc";
  if (!std::filesystem::exists(bashrc)) GTEST_SKIP() << "OpenFOAM not installed";
  const auto lines = box_lines();
  test::TempDir dir("emesh_foam");
  io::write_feature_lines_emesh(lines, dir / "box.eMesh");
  const auto res = test::run_command("cd '" + dir.path().string() + "' && bash -c 'source " + bashrc +
                                     " >/dev/null 2>&1; surfaceFeatureConvert box.eMesh box_foam.obj'");
  if (res.exit_code == 127) GTEST_SKIP() << "surfaceFeatureConvert not found";
  ASSERT_EQ(res.exit_code, 0) << res.out << res.err;
  EXPECT_NE(res.out.find("points      : 20"), std::string::npos) << res.out;
  EXPECT_NE(res.out.find("edges       : 24"), std::string::npos) << res.out;
}

}  // namespace
}  // namespace meshprep
