// Sampled volumes: raw / NRRD / VTK readers (round trips of a synthetic sphere distance field in
// every voxel type, malformed headers, truncation and byte-flip robustness) and volume_dexels
// (exact crossings and normals of linear fields, a sampled sphere within the trilinear
// interpolation error, tie rule, grid-vertex consistency across axes, real files when present).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <unistd.h>

#include "io/detail/formats.h"
#include "io/volume_io.h"
#include "pipeline/core/error.h"
#include "pipeline/extract/volume_dexel.h"

namespace fs = std::filesystem;
using namespace meshprep;
using io::Endian;
using io::VoxelType;

namespace {

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("meshprep_volume_test_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

void write_file(const fs::path& p, std::string_view bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Signed distance to a sphere (positive inside) on a lattice.
Volume sphere_volume(std::array<int, 3> dims, Vec3 spacing, Vec3 origin, Vec3 centre, double radius) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  v.values.resize(v.voxel_count());
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Vec3 p = origin + Vec3(i * spacing[0], j * spacing[1], k * spacing[2]);
        v.values[v.index(i, j, k)] = static_cast<float>(radius - (p - centre).norm());
      }
  return v;
}

// The sphere field quantised to what `type` holds exactly (so a round trip must be exact).
std::vector<double> quantised(const Volume& v, VoxelType t) {
  std::vector<double> q(v.values.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double x = v.values[i];
    switch (t) {
      case VoxelType::U8: q[i] = std::clamp(std::round(100 + 100 * x), 0.0, 255.0); break;
      case VoxelType::I8: q[i] = std::clamp(std::round(100 * x), -128.0, 127.0); break;
      case VoxelType::U16: q[i] = std::round(30000 + 5000 * x); break;
      case VoxelType::I16: q[i] = std::round(5000 * x); break;
      case VoxelType::U32: q[i] = std::round(1e6 + 1e5 * x); break;
      case VoxelType::I32: q[i] = std::round(1e5 * x); break;
      case VoxelType::F32:
      case VoxelType::F64: q[i] = x; break;
    }
  }
  return q;
}

template <class T>
void append_as(std::string& out, double x, Endian e) {
  const T v = static_cast<T>(x);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if ((e == Endian::Big) != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string encode(const std::vector<double>& q, VoxelType t, Endian e) {
  std::string out;
  for (double x : q) {
    switch (t) {
      case VoxelType::U8: append_as<std::uint8_t>(out, x, e); break;
      case VoxelType::I8: append_as<std::int8_t>(out, x, e); break;
      case VoxelType::U16: append_as<std::uint16_t>(out, x, e); break;
      case VoxelType::I16: append_as<std::int16_t>(out, x, e); break;
      case VoxelType::U32: append_as<std::uint32_t>(out, x, e); break;
      case VoxelType::I32: append_as<std::int32_t>(out, x, e); break;
      case VoxelType::F32: append_as<float>(out, x, e); break;
      case VoxelType::F64: append_as<double>(out, x, e); break;
    }
  }
  return out;
}

void expect_values(const Volume& v, const std::vector<double>& q) {
  ASSERT_EQ(v.values.size(), q.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < q.size(); ++i) bad += v.values[i] != static_cast<float>(q[i]);
  EXPECT_EQ(bad, 0u) << (bad ? std::to_string(v.values[0]) + " vs " + std::to_string(q[0]) : "");
}

const std::array<int, 3> kDims{7, 6, 5};
const Vec3 kSpacing(0.5, 0.25, 2.0);
const Vec3 kOrigin(-1.5, -0.5, -4.0);

Volume test_sphere() { return sphere_volume(kDims, kSpacing, kOrigin, Vec3(0.1, 0.2, 0.3), 1.2); }

std::string ascii_values(const std::vector<double>& q) {
  std::string s;
  for (std::size_t i = 0; i < q.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g%c", q[i], i % 7 == 6 ? '\n' : ' ');
    s += buf;
  }
  return s + "\n";
}

ExitCode code_of(const std::function<void()>& f, std::string* reason = nullptr, std::string* where = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (reason) *reason = e.reason();
    if (where) *where = e.where();
    return e.code();
  }
  return ExitCode::Ok;
}

const char* kNrrdHead =
    "NRRD0004\n# a comment\ntype: %s\ndimension: 3\nsizes: 7 6 5\n"
    "space directions: (0.5,0,0) (0,0.25,0) (0,0,2)\nspace origin: (-1.5,-0.5,-4)\nkinds: domain domain domain\n"
    "my key:=my value\n";

}  // namespace

TEST(VolumeRead, RawRoundTripEveryTypeAndEndianness) {
  TempDir dir;
  const Volume s = test_sphere();
  for (VoxelType t : {VoxelType::U8, VoxelType::I8, VoxelType::U16, VoxelType::I16, VoxelType::U32, VoxelType::I32,
                      VoxelType::F32, VoxelType::F64})
    for (Endian e : {Endian::Little, Endian::Big}) {
      const std::vector<double> q = quantised(s, t);
      const fs::path p = dir / "v.raw";
      write_file(p, encode(q, t, e));
      const Volume v = io::read_volume_raw(p, kDims, kSpacing, kOrigin, t, e);
      EXPECT_EQ(v.dims, kDims);
      EXPECT_EQ(v.spacing, kSpacing);
      EXPECT_EQ(v.origin, kOrigin);
      expect_values(v, q);
    }
  io::VoxelType t;
  EXPECT_TRUE(io::parse_voxel_type("uint16", t) && t == VoxelType::U16);
  EXPECT_FALSE(io::parse_voxel_type("int64", t));
}

TEST(VolumeRead, RawRejectsWrongSizeAndBadGeometry) {
  TempDir dir;
  const fs::path p = dir / "v.raw";
  write_file(p, std::string(7 * 6 * 5 * 2 - 1, '\0'));
  std::string reason;
  EXPECT_EQ(code_of([&] { io::read_volume_raw(p, kDims, kSpacing, kOrigin, VoxelType::U16); }, &reason),
            ExitCode::InvalidInput);
  EXPECT_NE(reason.find("419 bytes"), std::string::npos) << reason;
  EXPECT_EQ(code_of([&] { io::read_volume_raw(p, {0, 6, 5}, kSpacing, kOrigin, VoxelType::U8); }), ExitCode::InvalidInput);
  write_file(p, std::string(7 * 6 * 5, '\0'));
  EXPECT_EQ(code_of([&] { io::read_volume_raw(p, kDims, Vec3(1, 0, 1), kOrigin, VoxelType::U8); }), ExitCode::InvalidInput);
  EXPECT_EQ(code_of([&] { io::read_volume_raw(dir / "absent.raw", kDims, kSpacing, kOrigin, VoxelType::U8); }),
            ExitCode::InvalidInput);
  io::VolumeReadOptions small;
  small.max_voxels = 100;
  EXPECT_EQ(code_of([&] { io::read_volume_raw(p, kDims, kSpacing, kOrigin, VoxelType::U8, Endian::Little, small); }),
            ExitCode::ResourceLimit);
  // A NaN float sample is invalid input, with its byte offset.
  std::vector<double> q(7 * 6 * 5, 1.0);
  q[17] = std::nan("");
  write_file(p, encode(q, VoxelType::F32, Endian::Little));
  std::string where;
  EXPECT_EQ(code_of([&] { io::read_volume_raw(p, kDims, kSpacing, kOrigin, VoxelType::F32); }, &reason, &where),
            ExitCode::InvalidInput);
  EXPECT_NE(where.find("byte 68"), std::string::npos) << where;
}

TEST(VolumeRead, NrrdRawGzipAsciiAndDetached) {
  TempDir dir;
  const Volume s = test_sphere();
  char head[512];
  struct Case {
    const char* type_name;
    VoxelType type;
    Endian endian;
    const char* encoding;
  };
  for (const Case& c : {Case{"short", VoxelType::I16, Endian::Big, "raw"}, Case{"float", VoxelType::F32, Endian::Little, "gzip"},
                        Case{"unsigned char", VoxelType::U8, Endian::Little, "raw"},
                        Case{"double", VoxelType::F64, Endian::Big, "gz"}, Case{"int", VoxelType::I32, Endian::Little, "ascii"}}) {
    const std::vector<double> q = quantised(s, c.type);
    std::snprintf(head, sizeof head, kNrrdHead, c.type_name);
    std::string hdr = std::string(head) + "endian: " + (c.endian == Endian::Big ? "big" : "little") + "\nencoding: " +
                      c.encoding + "\n";
    const std::string enc = c.encoding;
    std::string body = enc == "ascii" ? ascii_values(q) : encode(q, c.type, c.endian);
    if (enc == "gzip" || enc == "gz") body = io::gzip(body);
    // Attached.
    const fs::path p = dir / "v.nrrd";
    write_file(p, hdr + "\n" + body);
    Volume v = io::read_volume(p);
    EXPECT_EQ(v.dims, kDims);
    EXPECT_EQ(v.spacing, kSpacing);
    EXPECT_EQ(v.origin, kOrigin);
    expect_values(v, q);
    // Detached, with the data file relative to the header.
    write_file(dir / "v.data", body);
    write_file(dir / "v.nhdr", hdr + "data file: v.data\n");
    v = io::read_volume(dir / "v.nhdr");
    expect_values(v, q);
    // In memory (the fuzzer's path).
    v = io::read_volume_bytes(hdr + "\n" + body, "mem.nrrd");
    expect_values(v, q);
  }
  // "spacings" instead of space directions, CRLF line ends, byte skip and line skip.
  const std::vector<double> q = quantised(s, VoxelType::U8);
  const std::string hdr = "NRRD0001\r\ntype: uchar\r\ndimension: 3\r\nsizes: 7 6 5\r\nspacings: 0.5 0.25 2\r\n"
                          "encoding: raw\r\nline skip: 1\r\nbyte skip: 3\r\n\r\n";
  const Volume v = io::read_volume_bytes(hdr + "junk line\nabc" + encode(q, VoxelType::U8, Endian::Little), "m.nrrd");
  EXPECT_EQ(v.spacing, kSpacing);
  EXPECT_EQ(v.origin, Vec3(0, 0, 0));
  expect_values(v, q);
  // byte skip -1: the data is the end of the file.
  const Volume w = io::read_volume_bytes(
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: raw\nbyte skip: -1\n\nxyz" +
          encode(q, VoxelType::U8, Endian::Little),
      "m.nrrd");
  expect_values(w, q);
}

TEST(VolumeRead, NrrdNegativeDirectionsAreFlippedIntoPositiveSpacing) {
  // Axis 0 runs towards -x: sample i sits at x = 3 - 0.5 i.
  std::string data;
  std::vector<double> q(4 * 2 * 2);
  for (std::size_t n = 0; n < q.size(); ++n) q[n] = static_cast<double>(n % 4) * 10 + static_cast<double>(n / 4);
  data = encode(q, VoxelType::U8, Endian::Little);
  const Volume v = io::read_volume_bytes(
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 2 2\nspace directions: (-0.5,0,0) (0,1,0) (0,0,1)\n"
      "space origin: (3,0,0)\nendian: little\nencoding: raw\n\n" + data,
      "f.nrrd");
  EXPECT_EQ(v.spacing, Vec3(0.5, 1, 1));
  EXPECT_DOUBLE_EQ(v.origin[0], 1.5);
  // The sample at x = 1.5 (file index 3) is now index 0.
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 4; ++i) EXPECT_EQ(v.at(i, j, k), static_cast<float>((3 - i) * 10 + j + 2 * k));
}

TEST(VolumeRead, VtkAsciiAndBinary) {
  const Volume s = test_sphere();
  const std::string head = "# vtk DataFile Version 3.0\nsphere distance\n";
  const std::string geo = "DATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nSPACING 0.5 0.25 2\nORIGIN -1.5 -0.5 -4\n"
                          "POINT_DATA 210\n";
  for (VoxelType t : {VoxelType::F32, VoxelType::I16, VoxelType::U8, VoxelType::F64}) {
    const std::vector<double> q = quantised(s, t);
    const char* name = t == VoxelType::F32 ? "float" : t == VoxelType::I16 ? "short" : t == VoxelType::U8 ? "unsigned_char" : "double";
    const std::string scalars = std::string("SCALARS dist ") + name + " 1\nLOOKUP_TABLE default\n";
    Volume v = io::read_volume_bytes(head + "BINARY\n" + geo + scalars + encode(q, t, Endian::Big) + "\n", "b.vtk");
    EXPECT_EQ(v.dims, kDims);
    EXPECT_EQ(v.spacing, kSpacing);
    EXPECT_EQ(v.origin, kOrigin);
    expect_values(v, q);
    v = io::read_volume_bytes(head + "ASCII\n" + geo + scalars + ascii_values(q), "a.vtk");
    expect_values(v, q);
  }
  // Lower-case keywords, ASPECT_RATIO, no LOOKUP_TABLE line, through a file.
  TempDir dir;
  const std::vector<double> q = quantised(s, VoxelType::U8);
  write_file(dir / "v.vtk", head + "binary\ndataset structured_points\ndimensions 7 6 5\naspect_ratio 0.5 0.25 2\n"
                                   "point_data 210\nscalars d unsigned_char\n" + encode(q, VoxelType::U8, Endian::Big));
  const Volume v = io::read_volume(dir / "v.vtk");
  EXPECT_EQ(v.spacing, kSpacing);
  expect_values(v, q);
}

TEST(VolumeRead, MalformedHeadersAreInvalidInputWithAPlace) {
  const std::string ok_tail = "endian: little\nencoding: raw\n\n";
  const std::string d8(210, '\x01');
  struct Bad {
    std::string name, bytes, reason;
  };
  const std::vector<Bad> cases = {
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\n" + ok_tail + d8, "no 'sizes'"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4000000000 4000000000 4000000000\n" + ok_tail + d8, "outside [1"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2000000000 2000000000 2000000000\n" + ok_tail + d8, "overflow"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100000\n" + ok_tail + d8, "truncated"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\n" + ok_tail + d8.substr(1), "truncated"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\n" + ok_tail + d8 + "x", "need 210"},
      {"a.nrrd", "NRRD0004\ntype: quaternion\ndimension: 3\nsizes: 7 6 5\n" + ok_tail + d8, "unsupported NRRD type"},
      {"a.nrrd", "NRRD0004\ntype: int64\ndimension: 3\nsizes: 7 6 5\n" + ok_tail + d8, "unsupported NRRD type"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 7 6\n" + ok_tail + d8, "dimension 2"},
      {"a.nrrd", "\x89PNG garbage\n\x01\x02", "not a NRRD file"},
      {"a.nrrd", "", "empty file"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 -5\n" + ok_tail + d8, "outside [1"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 x\n" + ok_tail + d8, "expected an integer"},
      {"a.nrrd", "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 7 6 5\nencoding: raw\n\n" + d8 + d8, "no 'endian'"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: bzip2\n\n" + d8, "unsupported NRRD encoding"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: gzip\n\n" + d8, "gzip"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: gzip\n\n" + io::gzip(d8 + d8), "inflates to more"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nspace directions: (1,1,0) (0,1,0) (0,0,1)\n" + ok_tail + d8, "axis-aligned"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nspace directions: (1,0) (0,1,0) (0,0,1)\n" + ok_tail + d8, "malformed"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nspacings: 1 0 1\n" + ok_tail + d8, "spacing"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nspacings: 1 nan 1\n" + ok_tail + d8, "finite"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\ndata file: LIST\n" + ok_tail, "LIST"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\ndata file: x.raw\n" + ok_tail, "from memory"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nno colon here\n" + ok_tail + d8, "field: value"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: ascii\n\n1 2 3\n", "truncated"},
      {"a.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\nencoding: raw", "no data"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nPOINT_DATA 211\n", "does not match"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nPOINT_DATA 210\n"
                "SCALARS s float 1\nLOOKUP_TABLE default\n" + d8, "truncated"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n", "not supported"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nPOINT_DATA 210\n"
                "SCALARS s float 3\n", "single-component"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nPOINT_DATA 210\n"
                "SCALARS s long\n", "unsupported VTK scalar type"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nPOINT_DATA 210\n"
                "SCALARS s float\n1 2 3\n", "truncated"},
      {"a.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\nSPACING 1 -1 1\n"
                "POINT_DATA 210\nSCALARS s float\n" + std::string(420, '1'), "spacing"},
      {"a.vtk", "solid garbage\n", "not a legacy VTK file"},
      {"a.mhd", "x", "unsupported volume format"},
  };
  for (const Bad& b : cases) {
    std::string reason, where;
    EXPECT_EQ(code_of([&] { io::read_volume_bytes(b.bytes, b.name); }, &reason, &where), ExitCode::InvalidInput)
        << b.reason;
    EXPECT_NE(reason.find(b.reason), std::string::npos) << "expected '" << b.reason << "', got '" << reason << "'";
    EXPECT_EQ(where.rfind(b.name, 0), 0u) << where;
  }
  // Header errors name the line.
  std::string where;
  code_of([&] { io::read_volume_bytes("NRRD0004\ntype: uint8\ndimension: 2\n", "l.nrrd"); }, nullptr, &where);
  EXPECT_EQ(where, "l.nrrd: line 3");
  // Within the data but over the cap: ResourceLimit.
  io::VolumeReadOptions small;
  small.max_voxels = 100;
  EXPECT_EQ(code_of([&] { io::read_volume_bytes("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 7 6 5\n" + ok_tail + d8, "c.nrrd", small); }),
            ExitCode::ResourceLimit);
}

TEST(VolumeRead, TruncatedAndCorruptedFilesNeverEscapeAsAnythingButError) {
  const Volume s = test_sphere();
  const std::vector<double> q = quantised(s, VoxelType::I16);
  char head[512];
  std::snprintf(head, sizeof head, kNrrdHead, "short");
  const std::string nrrd = std::string(head) + "endian: big\nencoding: gzip\n\n" + io::gzip(encode(q, VoxelType::I16, Endian::Big));
  const std::string vtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 7 6 5\n"
                          "SPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 210\nSCALARS s short\nLOOKUP_TABLE default\n" + ascii_values(q);
  std::size_t errors = 0, reads = 0;
  for (const auto& [bytes, name] : {std::pair{nrrd, "t.nrrd"}, std::pair{vtk, "t.vtk"}}) {
    for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
      const ExitCode c = code_of([&] { io::read_volume_bytes(std::string_view(bytes).substr(0, cut), name); });
      errors += c == ExitCode::InvalidInput;
      reads += c == ExitCode::Ok;
    }
    std::uint32_t rng = 12345;
    for (int n = 0; n < 3000; ++n) {
      std::string m = bytes;
      for (int f = 0; f < 3; ++f) {
        rng = rng * 1664525u + 1013904223u;
        m[(rng >> 8) % m.size()] = static_cast<char>(rng >> 24);
      }
      const ExitCode c = code_of([&] { io::read_volume_bytes(m, name); });
      EXPECT_TRUE(c == ExitCode::Ok || c == ExitCode::InvalidInput || c == ExitCode::ResourceLimit);
    }
  }
  // Every strict prefix of the NRRD (gzip data is checked) fails; VTK ascii prefixes that end
  // mid-number but after the last value may still read.
  EXPECT_GE(errors + 8, nrrd.size() + vtk.size());
  EXPECT_LE(reads, 8u);
}

namespace {

Volume field_volume(std::array<int, 3> dims, Vec3 spacing, Vec3 origin, const std::function<double(const Vec3&)>& f) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  v.values.resize(v.voxel_count());
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
        v.values[v.index(i, j, k)] = static_cast<float>(f(origin + Vec3(i * spacing[0], j * spacing[1], k * spacing[2])));
  return v;
}

struct LineStats {
  std::size_t crossings = 0;
  std::size_t bad_lines = 0;         // unsorted, odd count, or non-unit normal
  std::size_t inconsistent_vertices = 0;  // vertex_inside differs between the three axes
  double volume = 0;                 // enclosed volume measured along axis 0
};

LineStats check_invariants(const TriDexel& d) {
  LineStats st;
  const Grid& g = d.grid();
  for (int a = 0; a < 3; ++a)
    for (std::size_t l = 0; l < d.line_count(a); ++l) {
      const auto line = d.line(a, l);
      st.crossings += line.size();
      bool ok = line.size() % 2 == 0;
      for (std::size_t i = 0; i < line.size(); ++i) {
        ok = ok && std::isfinite(line[i].s) && std::abs(line[i].normal.norm() - 1) < 1e-9;
        if (i > 0) ok = ok && line[i].s >= line[i - 1].s;
        if (a == 0 && i % 2 == 1) st.volume += (line[i].s - line[i - 1].s) * g.h * g.h * g.h;
      }
      st.bad_lines += !ok;
    }
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const bool x = d.vertex_inside(0, i, j, k);
        st.inconsistent_vertices += x != d.vertex_inside(1, i, j, k) || x != d.vertex_inside(2, i, j, k);
      }
  return st;
}

// The crossing at p on a line along axis a is where the line leaves or enters the volume box.
bool on_box_end(const Vec3& p, int a, const std::pair<Vec3, Vec3>& box) {
  return std::abs(p[a] - box.first[a]) < 1e-9 || std::abs(p[a] - box.second[a]) < 1e-9;
}

}  // namespace

TEST(VolumeDexels, LinearFieldCrossingsAndNormalsAreExact) {
  // f = n·p - c on an anisotropic lattice; the grid is not aligned with the lattice.
  const Vec3 n = Vec3(0.6, -0.3, 0.2).normalized();
  const double c = 0.15;
  const Volume v = field_volume({9, 7, 6}, Vec3(0.25, 0.35, 0.3), Vec3(-1, -1.1, -0.8),
                                [&](const Vec3& p) { return n.dot(p) - c; });
  const auto box = volume_bounds(v);
  GridParams gp;
  gp.resolution = 23;
  const Grid grid = make_grid(box.first, box.second, gp);
  for (bool above : {true, false}) {
    const TriDexel d = volume_dexels(v, 0.0, grid, above);
    const LineStats st = check_invariants(d);
    EXPECT_EQ(st.bad_lines, 0u);
    EXPECT_EQ(st.inconsistent_vertices, 0u);
    double max_dist = 0, max_normal = 0, max_box_normal = 0;
    std::size_t plane = 0;
    for (int a = 0; a < 3; ++a)
      for (int ic = 0; ic < grid.n[TriDexel::axis_c(a)]; ++ic)
        for (int ib = 0; ib < grid.n[TriDexel::axis_b(a)]; ++ib)
          for (const Crossing& x : d.line(a, ib, ic)) {
            const Vec3 p = d.point(a, ib, ic, x.s);
            if (on_box_end(p, a, box)) {
              Vec3 e(0, 0, 0);
              e[a] = x.normal[a] > 0 ? 1 : -1;
              max_box_normal = std::max(max_box_normal, (x.normal - e).norm());
              continue;
            }
            ++plane;
            max_dist = std::max(max_dist, std::abs(n.dot(p) - c));
            max_normal = std::max(max_normal, (x.normal - (above ? -n : n)).norm());
          }
    EXPECT_GT(plane, 300u);
    // float samples: the plane is exact to float rounding of the values.
    EXPECT_LT(max_dist, 1e-6);
    EXPECT_LT(max_normal, 1e-6);
    EXPECT_LT(max_box_normal, 1e-12);
    std::printf("linear field (inside %s): %zu plane crossings, max |n.p - c| %.2e, max normal error %.2e\n",
                above ? "above" : "below", plane, max_dist, max_normal);
  }
}

TEST(VolumeDexels, AxisPlaneCrossingsAtTheExactPosition) {
  // f = x - 0.3 sampled with spacing 0.5 from x = -1: crossings at x = 0.3 exactly (to float).
  const Volume v = field_volume({6, 4, 4}, Vec3(0.5, 0.5, 0.5), Vec3(-1, 0, 0), [](const Vec3& p) { return p[0] - 0.3; });
  const auto box = volume_bounds(v);
  const Grid grid = make_grid(box.first, box.second, volume_grid_params(v));
  EXPECT_DOUBLE_EQ(grid.h, 0.5);
  const TriDexel d = volume_dexels(v, 0.0, grid);
  std::size_t lines = 0;
  for (int ic = 0; ic < grid.n[2]; ++ic)
    for (int ib = 0; ib < grid.n[1]; ++ib) {
      const auto l = d.line(0, ib, ic);
      if (l.empty()) continue;
      ++lines;
      ASSERT_EQ(l.size(), 2u);
      EXPECT_NEAR(d.point(0, ib, ic, l[0].s)[0], 0.3, 1e-7);
      EXPECT_NEAR((l[0].normal - Vec3(-1, 0, 0)).norm(), 0, 1e-12);
      EXPECT_NEAR(d.point(0, ib, ic, l[1].s)[0], 1.5, 1e-12);  // the box end
      EXPECT_NEAR((l[1].normal - Vec3(1, 0, 0)).norm(), 0, 1e-12);
    }
  EXPECT_EQ(lines, 16u);  // the 4 x 4 lattice lines inside the box
}

TEST(VolumeDexels, SampledSphereWithinInterpolationError) {
  const double r = 0.7, h = 0.05;
  const Vec3 centre(0.013, -0.021, 0.008);
  const Volume v = sphere_volume({41, 41, 41}, Vec3(h, h, h), Vec3(-1, -1, -1), centre, r);
  const auto box = volume_bounds(v);
  GridParams misaligned;
  misaligned.resolution = 37;
  for (const GridParams& gp : {volume_grid_params(v), misaligned}) {
    const Grid grid = make_grid(box.first, box.second, gp);
    const TriDexel d = volume_dexels(v, 0.0, grid);
    const LineStats st = check_invariants(d);
    EXPECT_EQ(st.bad_lines, 0u);
    EXPECT_EQ(st.inconsistent_vertices, 0u);
    double max_dist = 0, max_angle_deg = 0;
    for (int a = 0; a < 3; ++a)
      for (int ic = 0; ic < grid.n[TriDexel::axis_c(a)]; ++ic)
        for (int ib = 0; ib < grid.n[TriDexel::axis_b(a)]; ++ib)
          for (const Crossing& x : d.line(a, ib, ic)) {
            const Vec3 p = d.point(a, ib, ic, x.s);
            max_dist = std::max(max_dist, std::abs((p - centre).norm() - r));
            const Vec3 radial = (p - centre).normalized();
            max_angle_deg = std::max(max_angle_deg, std::acos(std::clamp(x.normal.dot(radial), -1.0, 1.0)) * 180 / std::numbers::pi);
          }
    // Trilinear interpolation of |p| errs by at most ~ 3 h^2 / (8 r) = 1.3e-3 here.
    EXPECT_LT(max_dist, 3 * h * h / (8 * r));
    EXPECT_LT(max_angle_deg, 1.0);
    const double exact_volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    EXPECT_NEAR(st.volume / exact_volume, 1, 0.01);
    // Each axis sees the disc pi r^2 twice per h^2 of lines.
    EXPECT_NEAR(double(d.crossing_count(0)) / (2 * std::numbers::pi * r * r / (grid.h * grid.h)), 1, 0.03);
    std::printf("sphere r=%.2f h=%.3f grid h=%.4f n=%d: %zu crossings, max |dist| %.2e, max normal %.3f deg, "
                "volume ratio %.5f\n",
                r, h, grid.h, grid.n[0], st.crossings, max_dist, max_angle_deg, st.volume / exact_volume);
  }
}

TEST(VolumeDexels, TiesPlateausAndTheBox) {
  // Integer samples f = i: iso 2 lies exactly on the samples of plane i = 2 (outside by the tie rule).
  const Volume v = field_volume({5, 3, 3}, Vec3(1, 1, 1), Vec3(0, 0, 0), [](const Vec3& p) { return p[0]; });
  const auto box = volume_bounds(v);
  const Grid grid = make_grid(box.first, box.second, volume_grid_params(v));
  const TriDexel d = volume_dexels(v, 2.0, grid);
  const LineStats st = check_invariants(d);
  EXPECT_EQ(st.bad_lines, 0u);
  EXPECT_EQ(st.inconsistent_vertices, 0u);
  const int pad = 2;  // default padding: lattice index i is grid index i + 2
  for (int a = 0; a < 3; ++a) {
    EXPECT_FALSE(d.vertex_inside(a, pad + 2, pad + 1, pad + 1));  // f == iso: outside
    EXPECT_TRUE(d.vertex_inside(a, pad + 3, pad + 1, pad + 1));
    EXPECT_FALSE(d.vertex_inside(a, pad + 1, pad + 1, pad + 1));
  }
  const auto l = d.line(0, pad + 1, pad + 1);
  ASSERT_EQ(l.size(), 2u);
  // The entering crossing is at the tied vertex itself, which "crossings before s" leaves outside.
  EXPECT_EQ(l[0].s, pad + 2);
  EXPECT_NEAR((l[0].normal - Vec3(-1, 0, 0)).norm(), 0, 1e-12);
  // Inside below the iso value: the tied plane is outside again, the solid is x < 2.
  const TriDexel below = volume_dexels(v, 2.0, grid, false);
  EXPECT_EQ(check_invariants(below).inconsistent_vertices, 0u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_FALSE(below.vertex_inside(a, pad + 2, pad + 1, pad + 1));
    EXPECT_TRUE(below.vertex_inside(a, pad + 1, pad + 1, pad + 1));
  }
  // A constant field: equal to iso -> empty; above -> the box, with box normals.
  Volume flat = v;
  std::fill(flat.values.begin(), flat.values.end(), 2.0f);
  EXPECT_EQ(volume_dexels(flat, 2.0, grid).crossing_count(), 0u);
  const TriDexel full = volume_dexels(flat, 1.0, grid);
  const LineStats fs = check_invariants(full);
  EXPECT_EQ(fs.inconsistent_vertices, 0u);
  EXPECT_NEAR(fs.volume, 3 * 3 * 4, 1e-9);  // 3 x 3 lattice lines along x, each 4 long
  EXPECT_EQ(full.crossing_count(0), 2u * 3 * 3);
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < grid.n[0]; ++i)
      EXPECT_EQ(full.vertex_inside(a, i, pad + 1, pad + 1), i >= pad && i <= pad + 4) << a << " " << i;
}

TEST(VolumeDexels, VolumeFinerThanTheGrid) {
  // A slab thinner than one grid cell along x: no grid vertex inside it along x, so the lines
  // cross it between two vertices (enter at x = 0.3, leave at x = 0.4).
  Volume slab = field_volume({2, 3, 3}, Vec3(0.1, 1, 1), Vec3(0.3, 0, 0), [](const Vec3&) { return 1.0; });
  Grid g;
  g.origin = Vec3(-2, -2, -2);
  g.h = 1;
  g.n = {7, 7, 7};
  const TriDexel d = volume_dexels(slab, 0.0, g);
  EXPECT_EQ(check_invariants(d).bad_lines, 0u);
  for (int ic = 2; ic <= 4; ++ic)
    for (int ib = 2; ib <= 4; ++ib) {
      const auto l = d.line(0, ib, ic);
      ASSERT_EQ(l.size(), 2u);
      EXPECT_NEAR(l[0].s, 2.3, 1e-12);
      EXPECT_NEAR(l[1].s, 2.4, 1e-12);
    }
  EXPECT_EQ(d.crossing_count(0), 18u);
  EXPECT_EQ(d.crossing_count(1) + d.crossing_count(2), 0u);  // no y or z line runs through the slab
  // A sphere sampled much finer than the grid: several crossings can share one grid edge.
  const double r = 0.7;
  const Volume v = sphere_volume({41, 41, 41}, Vec3(0.05, 0.05, 0.05), Vec3(-1, -1, -1), Vec3(0.01, 0.02, 0.03), r);
  const auto box = volume_bounds(v);
  GridParams coarse;
  coarse.resolution = 9;
  const Grid grid = make_grid(box.first, box.second, coarse);
  const LineStats st = check_invariants(volume_dexels(v, 0.0, grid));
  EXPECT_EQ(st.bad_lines, 0u);
  EXPECT_EQ(st.inconsistent_vertices, 0u);
  EXPECT_GT(st.crossings, 50u);
}

TEST(VolumeDexels, RejectsBadVolumes) {
  Volume v = field_volume({1, 3, 3}, Vec3(1, 1, 1), Vec3(0, 0, 0), [](const Vec3& p) { return p[0]; });
  Grid g;
  g.n = {4, 4, 4};
  EXPECT_EQ(code_of([&] { volume_dexels(v, 0, g); }), ExitCode::InvalidInput);
  v = field_volume({3, 3, 3}, Vec3(1, 1, 1), Vec3(0, 0, 0), [](const Vec3& p) { return p[0]; });
  v.values[4] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(code_of([&] { volume_dexels(v, 0, g); }), ExitCode::InvalidInput);
  v.values.pop_back();
  EXPECT_EQ(code_of([&] { volume_dexels(v, 0, g); }), ExitCode::InvalidInput);
}

namespace {
fs::path shared(const char* name) { return fs::path(MESHPREP_SHARED_MESHES) / name; }
}  // namespace

TEST(VolumeRealFiles, BallToothNeghip) {
  if (!fs::exists(MESHPREP_SHARED_MESHES)) GTEST_SKIP() << "no shared meshes folder";
  struct Real {
    const char* file;
    double iso;
    std::array<int, 3> dims;
  };
  for (const Real& r : {Real{"BallBinary30x30x30.nrrd", 0.5, {30, 30, 30}}, Real{"tooth_103x94x161_uint8.raw", 100, {103, 94, 161}},
                        Real{"neghip_64x64x64_uint8.raw", 40, {64, 64, 64}}}) {
    const fs::path p = shared(r.file);
    if (!fs::exists(p)) continue;
    const Volume v = p.extension() == ".nrrd" ? io::read_volume(p)
                                              : io::read_volume_raw(p, r.dims, Vec3(1, 1, 1), Vec3(0, 0, 0), VoxelType::U8);
    EXPECT_EQ(v.dims, r.dims);
    std::size_t above = 0;
    for (float x : v.values) above += x > r.iso;
    const auto box = volume_bounds(v);
    const Grid grid = make_grid(box.first, box.second, volume_grid_params(v));
    const TriDexel d = volume_dexels(v, r.iso, grid);
    const LineStats st = check_invariants(d);
    EXPECT_EQ(st.bad_lines, 0u) << r.file;
    EXPECT_EQ(st.inconsistent_vertices, 0u) << r.file;
    EXPECT_GT(st.crossings, 1000u) << r.file;
    // The enclosed volume is close to the count of samples above iso (one cell each).
    EXPECT_NEAR(st.volume / double(above), 1, 0.15) << r.file;
    std::printf("%s iso %.1f: %zu samples above, %zu crossings, enclosed volume %.0f, %zu KiB dexels\n", r.file, r.iso,
                above, st.crossings, st.volume, d.memory_bytes() / 1024);
  }
}
