// io/: round trips per format, regions, real meshes, and every bad-input case of the contract
// (each must give an Error with the right exit code, naming the file and a place).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <set>

#include "io/atomic_file.h"
#include "io/detail/formats.h"
#include "io/mesh_io.h"
#include "pipeline/core/error.h"
#include "pipeline/core/text.h"
#include "tests/support/shapes.h"

namespace fs = std::filesystem;
using namespace meshprep;
using meshprep::io::read_mesh_bytes;

namespace {

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("meshprep_io_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `f`, expects meshprep::Error with `code` whose message names `name` and a place.
void expect_error(const std::function<void()>& f, ExitCode code, const std::string& name,
                  const std::string& place, const std::string& reason_part = "") {
  try {
    f();
    ADD_FAILURE() << "no error thrown for " << name;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(code)) << msg;
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find(place), std::string::npos) << msg;
    if (!reason_part.empty()) {
      EXPECT_NE(msg.find(reason_part), std::string::npos) << msg;
    }
  }
}
void expect_bad(std::string_view bytes, const std::string& name, const std::string& place,
                const std::string& reason_part = "", ExitCode code = ExitCode::InvalidInput,
                const io::ReadOptions& opt = {}) {
  expect_error([&] { read_mesh_bytes(bytes, name, opt); }, code, name, place, reason_part);
}

// Binary STL with `n_records` records of the given triangles and `header_count` in the header.
std::string binary_stl(const std::vector<std::array<float, 9>>& tris, std::uint32_t header_count,
                       const std::string& header = "meshprep test") {
  std::string s = header;
  s.resize(80, ' ');
  s.append(reinterpret_cast<const char*>(&header_count), 4);
  for (const auto& t : tris) {
    const float n[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(n), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}
const std::vector<std::array<float, 9>> kTwoTris = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}};

// A sphere and box with three contiguous, named regions.
TriangleSoup shape_with_regions(bool sphere) {
  TriangleSoup s = sphere ? test::sphere({0.1, -0.2, 0.3}, 1.7, 2) : test::box({-1, -2, -3}, {1.5, 2.5, 3.5}, 2);
  const std::size_t m = s.triangle_count();
  s.face_region.resize(m);
  for (std::size_t t = 0; t < m; ++t) s.face_region[t] = static_cast<std::int32_t>(3 * t / m);
  s.region_names = {"inlet", "outlet", "wall"};
  return s;
}

// Same triangles, in the same order, with the same corner coordinates and region names.
void expect_same_triangles(const TriangleSoup& a, const TriangleSoup& b, bool exact, bool regions) {
  ASSERT_EQ(a.triangle_count(), b.triangle_count());
  for (std::size_t t = 0; t < a.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto pa = a.vertex(a.triangles[3 * t + k]), pb = b.vertex(b.triangles[3 * t + k]);
      for (int c = 0; c < 3; ++c) {
        const double want = exact ? pa[c] : static_cast<double>(static_cast<float>(pa[c]));
        ASSERT_EQ(want, pb[c]) << "triangle " << t << " corner " << k;
      }
    }
    if (regions) {
      ASSERT_EQ(a.region_names[a.region(t)], b.region_names[b.region(t)]) << "triangle " << t;
    }
  }
}

void round_trip(const std::string& file, bool exact, bool regions, bool same_vertex_order,
                const io::WriteOptions& wopt = {}) {
  for (bool sphere : {false, true}) {
    const TriangleSoup in = shape_with_regions(sphere);
    const fs::path p = temp_dir() / file;
    io::write_mesh(in, p, wopt);
    io::ReadInfo info;
    const TriangleSoup out = io::read_mesh(p, {}, &info);
    EXPECT_EQ(out.vertex_count(), in.vertex_count()) << file;
    EXPECT_EQ(info.vertices, in.vertex_count());
    EXPECT_EQ(info.triangles, in.triangle_count());
    expect_same_triangles(in, out, exact, regions);
    if (regions) {
      EXPECT_EQ(out.region_names, in.region_names) << file;
    }
    if (same_vertex_order) {
      EXPECT_EQ(out.positions, in.positions) << file;
      EXPECT_EQ(out.triangles, in.triangles) << file;
    }
    fs::remove(p);
  }
}

}  // namespace

// ---------------------------------------------------------------- round trips

TEST(IoRoundTrip, StlBinaryKeepsFloatCoordinates) { round_trip("rt.stl", false, false, false); }
TEST(IoRoundTrip, StlAsciiKeepsDoublesAndRegions) {
  io::WriteOptions w;
  w.stl_ascii = true;
  round_trip("rt_ascii.stl", true, true, false, w);
}
TEST(IoRoundTrip, ObjExactWithGroups) { round_trip("rt.obj", true, true, true); }
TEST(IoRoundTrip, PlyExactWithRegions) { round_trip("rt.ply", true, true, true); }
TEST(IoRoundTrip, OffExact) { round_trip("rt.off", true, false, true); }
TEST(IoRoundTrip, GzipOfEachFormat) {
  round_trip("rt.stl.gz", false, false, false);
  round_trip("rt.obj.gz", true, true, true);
  round_trip("rt.ply.gz", true, true, true);
  round_trip("rt.off.gz", true, false, true);
  io::ReadInfo info;
  io::write_mesh(test::box(), temp_dir() / "i.obj.gz");
  io::read_mesh(temp_dir() / "i.obj.gz", {}, &info);
  EXPECT_TRUE(info.gzip);
  EXPECT_EQ(info.format, "obj");
}

TEST(IoRoundTrip, StlAsciiSanitizesRegionNames) {
  TriangleSoup s = shape_with_regions(false);
  s.region_names = {"front wing", "front/wing", ""};
  io::WriteOptions w;
  w.stl_ascii = true;
  io::write_mesh(s, temp_dir() / "names.stl", w);
  const std::string text = slurp(temp_dir() / "names.stl");
  EXPECT_NE(text.find("solid front_wing\n"), std::string::npos);
  EXPECT_NE(text.find("solid front_wing_1\n"), std::string::npos);
  EXPECT_NE(text.find("solid patch2\n"), std::string::npos);
  const TriangleSoup r = io::read_mesh(temp_dir() / "names.stl");
  EXPECT_EQ(r.region_names.size(), 3u);
}

TEST(IoRoundTrip, WritersLeaveNoTempFiles) {
  const fs::path dir = temp_dir() / "clean";
  fs::create_directories(dir);
  for (const char* f : {"a.stl", "b.obj", "c.ply", "d.off", "e.stl.gz"}) io::write_mesh(test::box(), dir / f);
  io::write_mesh(test::box(), dir / "a.stl");  // overwrite replaces atomically
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"a.stl", "b.obj", "c.ply", "d.off", "e.stl.gz"}));
}

TEST(IoWrite, UnwritableDirectoryThrowsAndLeavesNoFile) {
  const fs::path dir = temp_dir() / "readonly";
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  const bool root = ::geteuid() == 0;  // root ignores permissions; use a missing folder too
  if (!root) {
    expect_error([&] { io::write_mesh(test::box(), dir / "x.stl"); }, ExitCode::Processing, "x.stl", "x.stl");
    EXPECT_FALSE(fs::exists(dir / "x.stl"));
    EXPECT_TRUE(fs::is_empty(dir));
  }
  fs::permissions(dir, fs::perms::owner_all);
  const fs::path missing = temp_dir() / "no_such_dir" / "y.obj";
  expect_error([&] { io::write_mesh(test::box(), missing); }, ExitCode::Processing, "y.obj", "temporary");
  EXPECT_FALSE(fs::exists(missing));
  expect_error([&] { io::write_mesh(test::box(), temp_dir() / "z.xyz"); }, ExitCode::InvalidJob, "z.xyz", "z.xyz");
  // A failing rename (the target is a directory) must also leave no temp file behind; this
  // path fails even for root, which ignores permission bits.
  const fs::path parent = temp_dir() / "rename_fails";
  fs::create_directories(parent / "out.stl");
  expect_error([&] { io::write_mesh(test::box(), parent / "out.stl"); }, ExitCode::Processing, "out.stl", "rename");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(parent)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out.stl"});
  EXPECT_TRUE(fs::is_directory(parent / "out.stl"));
}

TEST(IoWrite, AtomicFileWithoutCommitLeavesNothing) {
  const fs::path target = temp_dir() / "report.json";
  fs::path temp;
  {
    io::AtomicFile f(target);
    f.write("{\"partial\":");
    temp = f.temp_path();
    EXPECT_TRUE(fs::exists(temp));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(target));
  io::write_file_atomic(target, "{}\n");
  EXPECT_EQ(slurp(target), "{}\n");
}

TEST(IoFormats, SupportedPaths) {
  EXPECT_TRUE(io::is_supported_mesh_path("a/b.STL"));
  EXPECT_TRUE(io::is_supported_mesh_path("motorBike.obj.gz"));
  EXPECT_TRUE(io::is_supported_mesh_path("x.ply"));
  EXPECT_TRUE(io::is_supported_mesh_path("x.off.GZ"));
  EXPECT_FALSE(io::is_supported_mesh_path("x.gz"));
  EXPECT_FALSE(io::is_supported_mesh_path("x.vtk"));
  EXPECT_FALSE(io::is_supported_mesh_path("stl"));
}

// ---------------------------------------------------------------- format features

// CAD exports write Latin-1 names (`solid Geh\xe4use`, `g B\xfcro`): they are read as Latin-1
// and counted; valid UTF-8 names stay as they are.
TEST(IoNames, Latin1NamesAreConvertedUtf8Kept) {
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  io::ReadInfo info;
  TriangleSoup s = read_mesh_bytes("solid Geh\xe4use\n" + facet + "endsolid Geh\xe4use\nsolid Stra\xc3\x9f" "e\n" + facet +
                                       "endsolid\n",
                                   "latin.stl", {}, &info);
  EXPECT_EQ(s.region_names, (std::vector<std::string>{"Geh\xc3\xa4use", "Stra\xc3\x9f" "e"}));
  EXPECT_EQ(info.names_from_latin1, 1u);
  s = read_mesh_bytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng B\xfcro\nf 1 2 3\ng B\xfcro\nf 2 4 3\n", "latin.obj", {}, &info);
  EXPECT_EQ(s.region_names, (std::vector<std::string>{"B\xc3\xbcro"}));
  EXPECT_EQ(info.names_from_latin1, 1u);
  EXPECT_EQ(s.face_region, (std::vector<std::int32_t>{0, 0}));
}

TEST(IoStl, MultiSolidAsciiGivesRegions) {
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  const std::string facet2 =
      "  facet normal 0 0 1\n outer loop\n vertex 1 0 0\n vertex 1 1 0\n vertex 0 1 0\n endloop\n endfacet\n";
  const std::string text = "solid inlet\n" + facet + "endsolid inlet\nsolid wall\n" + facet2 + facet +
                           "endsolid wall\n\nsolid inlet\n" + facet2 + "endsolid\n";
  io::ReadInfo info;
  const TriangleSoup s = read_mesh_bytes(text, "multi.stl", {}, &info);
  EXPECT_FALSE(info.binary);
  ASSERT_EQ(s.triangle_count(), 4u);
  EXPECT_EQ(s.region_names, (std::vector<std::string>{"inlet", "wall"}));
  EXPECT_EQ(s.face_region, (std::vector<std::int32_t>{0, 1, 1, 0}));
  EXPECT_EQ(s.vertex_count(), 4u);  // welded
  EXPECT_EQ(info.vertices_welded, 8u);
}

TEST(IoStl, BinaryWithSolidHeaderReadsAsBinary) {
  const std::string bytes = binary_stl(kTwoTris, 2, "solid exported by a CAD tool");
  io::ReadInfo info;
  const TriangleSoup s = read_mesh_bytes(bytes, "cad.stl", {}, &info);
  EXPECT_TRUE(info.binary);
  EXPECT_EQ(s.triangle_count(), 2u);
  EXPECT_EQ(s.vertex_count(), 4u);
  EXPECT_EQ(s.vertex(s.triangles[4])[1], 1.0);
}

TEST(IoObj, GroupsNegativeIndicesAndPolygons) {
  // An L-shaped hexagon (non-convex; a fan from corner 0 would leave the polygon) and a quad
  // with relative indices; `o`/`g` with the same name share a region.
  const std::string text =
      "# comment\nmtllib x.mtl\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
      "vt 0 0\nvn 0 0 1\ng body\nusemtl red\ns 1\nf 4/1/1 5/1/1 6/1/1 1/1/1 2/1/1 3/1/1\n"
      "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\ng lid\nf -4//1 -3//1 -2//1 -1//1\no body\nf 1 2 3\n";
  io::ReadInfo info;
  const TriangleSoup s = read_mesh_bytes(text, "groups.obj", {}, &info);
  ASSERT_EQ(s.triangle_count(), 4u + 2u + 1u);
  EXPECT_EQ(info.polygons_triangulated, 2u);
  EXPECT_EQ(s.region_names, (std::vector<std::string>{"body", "lid"}));
  EXPECT_EQ(s.face_region, (std::vector<std::int32_t>{0, 0, 0, 0, 1, 1, 0}));
  // The hexagon's triangles must cover exactly its area 3 with consistent (+z) orientation.
  double area = 0;
  for (std::size_t t = 0; t < 4; ++t) {
    const auto a = s.vertex(s.triangles[3 * t]), b = s.vertex(s.triangles[3 * t + 1]), c = s.vertex(s.triangles[3 * t + 2]);
    const double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(z, 0) << "triangle " << t;
    area += 0.5 * z;
  }
  EXPECT_DOUBLE_EQ(area, 3.0);
  // Convex polygons come out as the fan from their first corner.
  EXPECT_EQ(s.vertex(s.triangles[12]), (std::array<double, 3>{0, 0, 1}));
  EXPECT_EQ(s.vertex(s.triangles[14]), (std::array<double, 3>{1, 1, 1}));
  EXPECT_EQ(s.vertex(s.triangles[17]), (std::array<double, 3>{0, 1, 1}));
}

TEST(IoObj, NoGroupsMeansNoRegions) {
  const TriangleSoup s = read_mesh_bytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "plain.obj");
  EXPECT_TRUE(s.face_region.empty());
  EXPECT_TRUE(s.region_names.empty());
}

namespace {
template <class T>
void put_be(std::string& s, T v) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  std::reverse(b, b + sizeof v);
  s.append(b, sizeof v);
}
}  // namespace

TEST(IoPly, BigEndianWithExtraPropertiesAndLabels) {
  std::string s =
      "ply\nformat binary_big_endian 1.0\ncomment made by hand\nobj_info x\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property list uchar float extra\nelement face 2\nproperty list uint short vertex_index\n"
      "property int label\nproperty double quality\nelement edge 1\nproperty int vertex1\nend_header\n";
  const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {0, 1, 0}};
  for (const auto& p : v) {
    for (float x : p) put_be(s, x);
    put_be<std::uint8_t>(s, 200);
    put_be<std::uint8_t>(s, 2);
    put_be(s, 1.5f);
    put_be(s, -2.5f);
  }
  put_be<std::uint32_t>(s, 4);  // a quad, label 7
  for (short i : {0, 1, 2, 3}) put_be<std::int16_t>(s, i);
  put_be<std::int32_t>(s, 7);
  put_be(s, 0.25);
  put_be<std::uint32_t>(s, 3);  // a triangle, label 3
  for (short i : {0, 2, 3}) put_be<std::int16_t>(s, i);
  put_be<std::int32_t>(s, 3);
  put_be(s, 0.5);
  put_be<std::int32_t>(s, 1);
  io::ReadInfo info;
  const TriangleSoup m = read_mesh_bytes(s, "be.ply", {}, &info);
  EXPECT_TRUE(info.binary);
  ASSERT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.vertex(2), (std::array<double, 3>{1, 1, 0.5}));
  EXPECT_EQ(m.region_names, (std::vector<std::string>{"region7", "region3"}));
  EXPECT_EQ(m.face_region, (std::vector<std::int32_t>{0, 0, 1}));
}

TEST(IoPly, AsciiWithRegionComments) {
  const std::string s =
      "ply\nformat ascii 1.0\ncomment region 0 hull\ncomment region 1 deck\nelement vertex 4\nproperty double x\n"
      "property double y\nproperty double z\nelement face 2\nproperty list uchar int vertex_indices\n"
      "property int region\nend_header\n0 0 0\n1 0 0\n1 1 0\n0.1 1 0.30000000000000004\n3 0 1 2 1\n3 0 2 3 0\n";
  const TriangleSoup m = read_mesh_bytes(s, "a.ply");
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.region_names, (std::vector<std::string>{"hull", "deck"}));
  EXPECT_EQ(m.face_region, (std::vector<std::int32_t>{1, 0}));
  EXPECT_EQ(m.vertex(3)[2], 0.30000000000000004);
}

TEST(IoOff, ColoredVariantsAndComments) {
  const std::string s =
      "COFF\n# comment\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n\n1 1 0 0 255 0 255\n0 1 0 0 0 255 255\n"
      "4 0 1 2 3 0.5 0.5 0.5\n3 0 2 1\n";
  io::ReadInfo info;
  const TriangleSoup m = read_mesh_bytes(s, "c.off", {}, &info);
  EXPECT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(info.polygons_triangulated, 1u);
  const TriangleSoup n = read_mesh_bytes("NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n", "n.off");
  EXPECT_EQ(n.triangle_count(), 1u);
  EXPECT_EQ(n.vertex(1), (std::array<double, 3>{1, 0, 0}));
}

// Every OFF header variant (issue 21: a valid 4OFF was read as its counts line, and a
// homogeneous w near 0 let infinite coordinates through): 4OFF divides by w, C4OFF / STNOFF skip
// what follows the coordinates, nOFF reads its dimension; w = 0 or a w that makes the point
// infinite is refused with its line.
TEST(IoOff, HomogeneousAndPrefixedHeaders) {
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  TriangleSoup m = read_mesh_bytes("4OFF\n4 4 0\n0 0 0 1\n2 0 0 2\n0 4 0 4\n0 0 -3 -3\n" + faces, "h.off");
  ASSERT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.vertex(1), (std::array<double, 3>{1, 0, 0}));
  EXPECT_EQ(m.vertex(2), (std::array<double, 3>{0, 1, 0}));
  EXPECT_EQ(m.vertex(3), (std::array<double, 3>{0, 0, 1}));
  m = read_mesh_bytes("C4OFF\n4 4 0\n0 0 0 1 9 9 9 1\n1 0 0 1 9 9 9 1\n0 1 0 1 9 9 9 1\n0 0 1 1 9 9 9 1\n" + faces, "c4.off");
  EXPECT_EQ(m.triangle_count(), 4u);
  m = read_mesh_bytes("STNOFF\n4 4 0\n0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n0 1 0 0 0 1 0 1\n0 0 1 0 0 1 1 1\n" + faces, "stn.off");
  EXPECT_EQ(m.vertex(3), (std::array<double, 3>{0, 0, 1}));
  m = read_mesh_bytes("nOFF\n4\n4 4 0\n0 0 0 7\n1 0 0 7\n0 1 0 7\n0 0 1 7\n" + faces, "n4.off");
  EXPECT_EQ(m.vertex(1), (std::array<double, 3>{1, 0, 0}));
  m = read_mesh_bytes("4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces, "bare.off");  // no keyword: the counts first
  EXPECT_EQ(m.triangle_count(), 4u);
  expect_bad("4OFF\n4 4 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n0 0 1 1\n" + faces, "w0.off", "line 4", "w = 0");
  expect_bad("C4OFF\n4 4 0\n0 0 0 1\n1 0 0 1e-320\n0 1 0 1\n0 0 1 1\n" + faces, "wtiny.off", "line 4", "not finite");
}

// Coordinates the geometry cannot work with are refused with the file and the vertex (issue 21:
// a tetrahedron at 1e154 "succeeded" with no faces, one at 1e-100 kept 2 of its 4): finite and
// within +-1e30, and a bounding box at least 1e-30 across. Both ends of the range are read.
TEST(IoBadInput, CoordinatesBeyondTheGeometrysRange) {
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  auto tet = [&](const std::string& s) {
    return "OFF\n4 4 0\n0 0 0\n" + s + " 0 0\n0 " + s + " 0\n0 0 " + s + "\n" + faces;
  };
  for (const char* ok : {"1e30", "-1e30", "1e-29", "1"}) EXPECT_EQ(read_mesh_bytes(tet(ok), "ok.off").triangle_count(), 4u) << ok;
  for (const char* huge : {"1e31", "1e50", "1e154", "-1e300"}) expect_bad(tet(huge), "huge.off", "vertex 2", "beyond");
  for (const char* tiny : {"1e-31", "1e-100", "1e-300"}) expect_bad(tet(tiny), "tiny.off", "tiny.off", "cannot be told apart");
  expect_bad("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e40 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n",
             "huge.stl", "huge.stl: vertex", "beyond");
}

// UTF-16 text is named as such (issue 21: a UTF-16 STL was "binary STL is cut off"); a binary
// STL whose header happens to start with the same two bytes is still binary.
TEST(IoBadInput, Utf16TextIsNamed) {
  std::string utf16 = "\xFF\xFE";
  for (char c : std::string("solid x\nfacet normal 0 0 1\n")) utf16 += std::string{c, '\0'};
  expect_bad(utf16, "w.stl", "byte 0", "UTF-16");
  expect_bad(utf16, "w.obj", "byte 0", "UTF-16");
  expect_bad("\xFE\xFF\0v\0 \0001", "w.off", "byte 0", "UTF-16");
  EXPECT_EQ(read_mesh_bytes(binary_stl(kTwoTris, 2, "\xFF\xFE header"), "bom.stl").triangle_count(), 2u);
}

// An error quotes at most 40 bytes of the file, printable ASCII as it is and other bytes escaped
// (issue 21: through a symlink to a secret, a binary file's bytes were echoed verbatim).
TEST(IoBadInput, QuotedContentIsCappedAndEscaped) {
  try {
    read_mesh_bytes("v 0 0 \x01\x02secret\xff\xfe" + std::string(100, 'A') + "\nf 1 1 1\n", "bin.obj");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("\\x01\\x02secret\\xFF\\xFE"), std::string::npos) << msg;
    EXPECT_EQ(msg.find(std::string(40, 'A')), std::string::npos) << msg;  // capped at 40 bytes
    EXPECT_TRUE(is_valid_utf8(msg));
  }
}

// ---------------------------------------------------------------- bad input

TEST(IoBadInput, BinaryStlCountDisagreesWithSize) {
  expect_bad(binary_stl(kTwoTris, 3), "count.stl", "byte 80", "says 3 triangles");
  expect_bad(binary_stl(kTwoTris, 1), "count.stl", "byte 80");
}
TEST(IoBadInput, BinaryStlCountNear2To32) {
  expect_bad(binary_stl(kTwoTris, 0xFFFFFFF0u), "huge.stl", "byte 80", "4294967280");
  io::ReadOptions big;
  big.max_triangles = ~0ull;
  expect_bad(binary_stl(kTwoTris, 0xFFFFFFF0u), "huge.stl", "byte 80", "4294967280", ExitCode::InvalidInput, big);
}
TEST(IoBadInput, BinaryStlCountOverflows32BitsTimes50) {
  // 84 + 50 * (2 + 2^31) wraps to 84 + 50 * 2 in 32-bit arithmetic: must not be accepted.
  io::ReadOptions big;
  big.max_triangles = ~0ull;
  expect_bad(binary_stl(kTwoTris, 2u + (1u << 31)), "wrap.stl", "byte 80", "2147483650", ExitCode::InvalidInput, big);
  expect_bad(binary_stl(kTwoTris, 0x05000000u), "wrap.stl", "byte 80");
}
TEST(IoBadInput, BinaryStlSolidHeaderWrongSize) {
  std::string bytes = binary_stl(kTwoTris, 2, "solid part");
  bytes.resize(bytes.size() - 7);
  expect_bad(bytes, "solidhdr.stl", "byte 80", "starts with 'solid'");
}
TEST(IoBadInput, TruncatedFiles) {
  std::string bin = binary_stl(kTwoTris, 2);
  expect_bad(bin.substr(0, bin.size() - 20), "cut.stl", "byte 80", "truncated");
  expect_bad(bin.substr(0, 50), "cut.stl", "byte 50", "cut off");
  const std::string ascii = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid a\n";
  for (std::size_t cut : {10u, 40u, 60u, 90u, 100u}) expect_bad(ascii.substr(0, cut), "cut_ascii.stl", "line");
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_bad(off.substr(0, off.size() - 4), "cut.off", "line");
  io::write_mesh(test::box(), temp_dir() / "cut.ply");
  const std::string ply = slurp(temp_dir() / "cut.ply");
  expect_bad(ply.substr(0, ply.size() - 5), "cut.ply", "byte");
  expect_bad(ply.substr(0, ply.find("end_header")), "cut.ply", "line", "header");
}
TEST(IoBadInput, PlyAndOffCountsFarLargerThanData) {
  expect_bad("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\1\2\3",
             "big.ply", "line 3", "larger than");
  expect_bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 999999999999\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
             "bigface.ply", "line 7", "larger than");
  expect_bad("OFF\n2000000000 1 0\n0 0 0\n", "big.off", "line 2", "larger than");
  expect_bad("OFF\n3 9000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "big.off", "line 2");
}
TEST(IoBadInput, PlyListLength0xFFFFFFFF) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  const std::uint32_t n = 0xFFFFFFFFu;
  s.append(reinterpret_cast<const char*>(&n), 4);
  const std::int32_t ids[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(ids), sizeof ids);
  expect_bad(s, "list.ply", "byte", "list length 4294967295");
}
TEST(IoBadInput, ObjFaceIndexZeroPastEndNegativeBeforeStart) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_bad(v + "f 0 1 2\n", "zero.obj", "line 4", "index 0");
  expect_bad(v + "f 1 2 4\n", "past.obj", "line 4", "past the end");
  expect_bad(v + "f -1 -2 -4\n", "neg.obj", "line 4", "before the first vertex");
  expect_bad(v + "f 1 2 99999999999999999999\n", "overflow.obj", "line 4");
  expect_bad(v + "f 1 2\n", "two.obj", "line 4", "2 corners");
  expect_bad(v + "f 1 2 3x\n", "junk.obj", "line 4", "malformed");
}
TEST(IoBadInput, OneMegabyteLine) {
  const std::string longline = "v 0 0 0\nv 1 0 0\nv 0 1 0\n# " + std::string(1100000, 'a') + "\nf 1 2 3\n";
  expect_bad(longline, "long.obj", "line 4", "1 MiB");
  expect_bad("OFF\n3 1 0\n" + std::string(1200000, ' ') + "0 0 0\n", "long.off", "line 3", "1 MiB");
  expect_bad("solid " + std::string(2000000, 'x'), "long.stl", "line 1", "1 MiB");  // no newline at all
}
TEST(IoBadInput, NulBytesInText) {
  using namespace std::string_literals;
  expect_bad("v 0 0 0\nv 1 0\0 0\nv 0 1 0\nf 1 2 3\n"s, "nul.obj", "line 2", "NUL");
  expect_bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\0 2\n"s, "nul.off", "line 6", "NUL");
  expect_bad("solid x\n\0\0\0"s, "nul.stl", "line 2", "NUL");
}
TEST(IoBadInput, Utf16Text) {
  std::string u16le = "\xFF\xFE";
  for (char c : std::string("v 0 0 0\n")) u16le += std::string(1, c) + '\0';
  expect_bad(u16le, "utf16.obj", "byte 0", "UTF-16");
  expect_bad("\xFE\xFF" + std::string("\0O\0F\0F", 6), "utf16.off", "byte 0", "UTF-16");
  expect_bad(u16le.substr(2), "utf16_nobom.obj", "line 1", "UTF-16");
  expect_bad(u16le.substr(2), "utf16_nobom.stl", "byte", "");
}
TEST(IoBadInput, NonFiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999", "NaN", "infinity"}) {
    expect_bad("v 0 0 0\nv 1 " + std::string(bad) + " 0\nv 0 1 0\nf 1 2 3\n", "nf.obj", "line 2", "non-finite");
    expect_bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 " + std::string(bad) + " 0\n3 0 1 2\n", "nf.off", "line 5", "non-finite");
    expect_bad("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 " + std::string(bad) +
                   "\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid a\n",
               "nf.stl", "line 4", "non-finite");
    expect_bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n" + std::string(bad) +
                   " 0 0\n0 1 0\n3 0 1 2\n",
               "nf.ply", "line 11", "non-finite");
  }
  auto tris = kTwoTris;
  tris[1][4] = std::numeric_limits<float>::quiet_NaN();
  expect_bad(binary_stl(tris, 2), "nf_bin.stl", "byte " + std::to_string(84 + 50 + 12 + 16), "non-finite");
  // Underflow is not an error: it reads as (nearly) zero.
  const TriangleSoup s = read_mesh_bytes("v 1e-400 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tiny.obj");
  EXPECT_EQ(s.vertex(0)[0], 0.0);
}
TEST(IoBadInput, EmptyFiles) {
  for (const char* name : {"e.stl", "e.obj", "e.ply", "e.off"}) expect_bad("", name, "byte 0", "empty");
  expect_bad("\n\n  \n", "blank.obj", "line", "no faces");
  expect_bad("solid empty\nendsolid empty\n", "empty_solid.stl", "line", "no faces");
  expect_bad(binary_stl({}, 0), "zero.stl", "byte 84", "no faces");
}
TEST(IoBadInput, PointsButNoFaces) {
  expect_bad("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "pts.obj", "line 3", "3 points but no faces");
  expect_bad("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "pts.off", "line 5", "no faces");
  expect_bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n",
             "pts.ply", "byte", "no faces");
}
TEST(IoBadInput, AllFacesDegenerate) {
  expect_bad("v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 3 2 1\n", "degen.obj", "line", "no non-degenerate faces");
  const std::vector<std::array<float, 9>> same = {{1, 2, 3, 1, 2, 3, 1, 2, 3}};
  expect_bad(binary_stl(same, 1), "degen.stl", "byte", "no non-degenerate faces");
  expect_bad("OFF\n3 1 0\n0 0 0\n0 0 0\n0 0 0\n3 0 1 2\n", "degen.off", "line", "no non-degenerate faces");
}
TEST(IoBadInput, GzipNotGzipOrCutOff) {
  expect_bad("solid x\nendsolid x\n", "plain.stl.gz", "byte 0", "not gzip");
  const std::string gz = io::gzip(std::string(20000, 'v'));
  expect_bad(gz.substr(0, gz.size() / 2), "cut.obj.gz", "byte", "cut off");
  std::string corrupt = gz;
  corrupt[12] ^= 0x55;
  corrupt[13] ^= 0x55;
  expect_error([&] { read_mesh_bytes(corrupt, "corrupt.obj.gz"); }, ExitCode::InvalidInput, "corrupt.obj.gz", "byte");
}
TEST(IoBadInput, SizeCapsGiveResourceLimit) {
  io::ReadOptions small;
  small.max_file_bytes = 100000;
  // A zip bomb: 10 MB of spaces compresses to ~10 kB.
  const std::string bomb = io::gzip(std::string(10'000'000, ' '));
  ASSERT_LT(bomb.size(), small.max_file_bytes);
  expect_bad(bomb, "bomb.obj.gz", "byte", "max_file_bytes", ExitCode::ResourceLimit, small);
  expect_bad(std::string(200000, ' '), "big.obj", "byte", "max_file_bytes", ExitCode::ResourceLimit, small);
  io::ReadOptions few;
  few.max_triangles = 1;
  expect_bad(binary_stl(kTwoTris, 2), "cap.stl", "byte 80", "max_triangles", ExitCode::ResourceLimit, few);
  expect_bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n", "cap.obj", "line 5", "max_triangles",
             ExitCode::ResourceLimit, few);
  expect_bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", "capq.obj", "line 5", "max_triangles",
             ExitCode::ResourceLimit, few);
  const fs::path p = temp_dir() / "capfile.stl";
  io::write_mesh(test::sphere(), p);
  small.max_file_bytes = 1000;
  expect_error([&] { io::read_mesh(p, small); }, ExitCode::ResourceLimit, "capfile.stl", "byte");
  expect_error([&] { io::read_mesh(temp_dir() / "missing.stl"); }, ExitCode::InvalidInput, "missing.stl", "missing.stl");
}
TEST(IoBadInput, UnknownExtension) {
  expect_error([&] { read_mesh_bytes("x", "mesh.vtk"); }, ExitCode::InvalidInput, "mesh.vtk", "mesh.vtk");
}

// ---------------------------------------------------------------- real meshes

namespace {
struct RealMesh {
  const char* file;
  std::size_t vertices, faces, regions;
  bool binary;
};
}  // namespace

TEST(IoRealMeshes, CountsMatchSources) {
  const fs::path dir = MESHPREP_SHARED_MESHES;
  if (!fs::exists(dir)) GTEST_SKIP() << "no shared meshes at " << dir;
  const RealMesh meshes[] = {
      {"fandisk.off", 6475, 12946, 0, false},
      {"motorBike.obj.gz", 132871, 331653, 67, false},
      {"bunny000.ply", 40256, 79312, 0, true},
      {"flange.stl.gz", 3228, 6468, 4, false},  // solids patch1..patch4
      {"091_wheel_assembly_part.stl", 11334, 22680, 0, true},
      {"ahmed_body.stl", 1366, 2712, 1, false},
      {"propeller.obj.gz", 19097, 37240, 2, false},  // the file has 2 `g` lines (stem, tip)
      {"abc3.stl", 18646, 37288, 0, true},
  };
  for (const RealMesh& m : meshes) {
    if (!fs::exists(dir / m.file)) continue;
    io::ReadInfo info;
    const TriangleSoup s = io::read_mesh(dir / m.file, {}, &info);
    EXPECT_EQ(s.vertex_count(), m.vertices) << m.file;
    EXPECT_EQ(s.triangle_count(), m.faces) << m.file;
    EXPECT_EQ(s.region_names.size(), m.regions) << m.file;
    EXPECT_EQ(info.binary, m.binary) << m.file;
    EXPECT_EQ(info.polygons_triangulated, 0u) << m.file;
    for (std::uint32_t idx : s.triangles) ASSERT_LT(idx, s.vertex_count()) << m.file;
  }
}

TEST(IoRealMeshes, AllSharedMeshesRead) {
  const fs::path dir = MESHPREP_SHARED_MESHES;
  if (!fs::exists(dir)) GTEST_SKIP() << "no shared meshes at " << dir;
  int read = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!io::is_supported_mesh_path(e.path())) continue;
    const TriangleSoup s = io::read_mesh(e.path());
    EXPECT_GT(s.triangle_count(), 0u) << e.path();
    ++read;
  }
  EXPECT_GE(read, 10);
}

// ---------------------------------------------------------------- welding and seeds

TEST(IoStl, BinaryWeldMatchesWeldExactAndMergesSignedZero) {
  std::vector<std::array<float, 9>> tris = kTwoTris;
  tris[1][0] = 1.0f;  // (1, -0, 0) is the same point as (1, 0, 0)
  tris[1][1] = -0.0f;
  const std::string bytes = binary_stl(tris, 2);
  io::ReadOptions raw;
  raw.weld = false;
  io::ReadInfo info;
  TriangleSoup unwelded = read_mesh_bytes(bytes, "w.stl", raw, &info);
  EXPECT_EQ(unwelded.vertex_count(), 6u);
  EXPECT_EQ(info.vertices_welded, 0u);
  const TriangleSoup welded = read_mesh_bytes(bytes, "w.stl", {}, &info);
  EXPECT_EQ(welded.vertex_count(), 4u);
  EXPECT_EQ(info.vertices_welded, 2u);
  weld_exact(unwelded);
  EXPECT_EQ(welded.triangles, unwelded.triangles);
  EXPECT_EQ(welded.positions, unwelded.positions);
}

TEST(IoFuzzSeeds, EverySeedReads) {
  const fs::path dir = fs::path(MESHPREP_TEST_DATA).parent_path() / "fuzz" / "corpus";
  if (!fs::exists(dir)) GTEST_SKIP() << "no seed corpus at " << dir;
  int seeds = 0;
  for (const char* fmt : {"stl", "obj", "ply", "off", "gz"}) {
    for (const auto& e : fs::directory_iterator(dir / fmt)) {
      std::string bytes = slurp(e.path());
      std::string name = "seed." + std::string(fmt);
      if (std::string(fmt) == "gz") {  // first byte picks the inner format, as in the fuzzer
        static const char* const inner[] = {"seed.stl.gz", "seed.obj.gz", "seed.ply.gz", "seed.off.gz"};
        name = inner[static_cast<unsigned char>(bytes[0]) % 4];
        bytes.erase(0, 1);
      }
      const TriangleSoup s = read_mesh_bytes(bytes, name);
      EXPECT_GE(s.triangle_count(), 1u) << e.path();
      ++seeds;
    }
  }
  EXPECT_GE(seeds, 12);
}

TEST(IoBadInput, PlyVertexWithoutCoordinatesOrHugeEmptyElements) {
  expect_bad("ply\nformat ascii 1.0\nelement vertex 99999999999\nelement face 0\nend_header\n", "noxyz.ply",
             "line 3", "x, y and z");
  // An element without properties takes no bytes: its count must not make the reader loop.
  const TriangleSoup s = read_mesh_bytes(
      "ply\nformat ascii 1.0\nelement junk 999999999999999\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
      "empty_elem.ply");
  EXPECT_EQ(s.triangle_count(), 1u);
}

TEST(IoObj, StarPolygonEarClippedExactly) {
  // A 2k-pointed star (radii 1 and 0.4): non-convex, so a fan would overlap. Ear clipping must
  // give 2k-2 positively oriented triangles whose areas add up to k R r sin(pi/k).
  const int k = 60;
  std::string text;
  for (int i = 0; i < 2 * k; ++i) {
    const double a = std::numbers::pi * i / k, r = i % 2 ? 0.4 : 1.0;
    text += "v " + std::to_string(r * std::cos(a)) + " " + std::to_string(r * std::sin(a)) + " 0\n";
  }
  text += "f";
  for (int i = 1; i <= 2 * k; ++i) text += " " + std::to_string(i);
  text += "\n";
  const TriangleSoup s = read_mesh_bytes(text, "star.obj");
  ASSERT_EQ(s.triangle_count(), static_cast<std::size_t>(2 * k - 2));
  double area = 0;
  for (std::size_t t = 0; t < s.triangle_count(); ++t) {
    const auto a = s.vertex(s.triangles[3 * t]), b = s.vertex(s.triangles[3 * t + 1]), c = s.vertex(s.triangles[3 * t + 2]);
    const double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(z, 0) << "triangle " << t;
    area += 0.5 * z;
  }
  EXPECT_NEAR(area, k * 1.0 * 0.4 * std::sin(std::numbers::pi / k), 1e-5);  // to_string keeps 6 decimals
}

// A polygon too large to ear-clip becomes a strip, not a fan (issue 21: a fan's triangles all meet
// at one corner, every pair of their bounding boxes overlaps, and the self-intersection search
// took 39 s on a 32,768-corner face): n - 2 triangles of the polygon's orientation, covering its
// area, no corner in more than 4 of them. Sizes around the ear-clipping limit.
TEST(IoObj, LargePolygonsBecomeStrips) {
  for (const int n : {257, 1000, 4097}) {
    std::string text;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      char line[96];
      std::snprintf(line, sizeof line, "v %.17g %.17g 0\n", std::cos(a), std::sin(a));
      text += line;
    }
    text += "f";
    for (int i = 1; i <= n; ++i) text += " " + std::to_string(i);
    text += "\n";
    const TriangleSoup s = read_mesh_bytes(text, "disk.obj");
    ASSERT_EQ(s.triangle_count(), static_cast<std::size_t>(n - 2)) << n;
    std::vector<int> uses(s.vertex_count(), 0);
    double area = 0;
    for (std::size_t t = 0; t < s.triangle_count(); ++t) {
      const auto a = s.vertex(s.triangles[3 * t]), b = s.vertex(s.triangles[3 * t + 1]), c = s.vertex(s.triangles[3 * t + 2]);
      const double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      EXPECT_GT(z, 0) << n << " triangle " << t;
      area += 0.5 * z;
      for (int k = 0; k < 3; ++k) ++uses[s.triangles[3 * t + static_cast<std::size_t>(k)]];
    }
    EXPECT_NEAR(area, 0.5 * n * std::sin(2 * std::numbers::pi / n), 1e-9) << n;
    EXPECT_LE(*std::max_element(uses.begin(), uses.end()), 4) << n;
  }
}

TEST(IoText, CrlfLineEndingsAndUtf8Bom) {
  const TriangleSoup obj = read_mesh_bytes("\xEF\xBB\xBFv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\ng top\r\nf 1/1 2/2 3/3\r\n", "crlf.obj");
  EXPECT_EQ(obj.triangle_count(), 1u);
  EXPECT_EQ(obj.region_names, std::vector<std::string>{"top"});
  const TriangleSoup stl = read_mesh_bytes(
      "solid a\r\nfacet normal 0 0 1\r\nouter loop\r\nvertex 0 0 0\r\nvertex 1 0 0\r\nvertex 0 1 0\r\nendloop\r\n"
      "endfacet\r\nendsolid a\r\n", "crlf.stl");
  EXPECT_EQ(stl.region_names, std::vector<std::string>{"a"});
  const TriangleSoup off = read_mesh_bytes("OFF 3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n", "crlf.off");
  EXPECT_EQ(off.vertex(2), (std::array<double, 3>{0, 1, 0}));
}
