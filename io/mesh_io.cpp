// Format dispatch by extension, gzip handling, size caps, and the checks shared by all readers.
#include "io/mesh_io.h"

#include "pipeline/core/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

#include "io/atomic_file.h"
#include "io/detail/formats.h"

namespace meshprep::io {

namespace {

struct FormatName {
  std::string format;  // "stl" ... or empty when unsupported
  bool gz = false;
};

FormatName format_of(const std::string& filename) {
  std::string lower(filename);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  FormatName f;
  if (lower.size() > 3 && lower.ends_with(".gz")) {
    f.gz = true;
    lower.resize(lower.size() - 3);
  }
  for (const char* ext : {"stl", "obj", "ply", "off"})
    if (lower.size() > 4 && lower.ends_with(std::string(".") + ext)) f.format = ext;
  return f;
}

// UTF-16 text: it starts with a UTF-16 byte-order mark (Windows tools write it).
bool starts_with_utf16_bom(std::string_view b) {
  return b.size() >= 2 && ((b[0] == '\xFF' && b[1] == '\xFE') || (b[0] == '\xFE' && b[1] == '\xFF'));
}

// What the first 4 KiB (`head`) of a file of `size` bytes already rule out, refused before the
// whole file is read (a sparse 2 GB file of zeros cost 3.6 GB before its error): gzip without
// its magic bytes, a binary STL whose size does not match its count, NUL bytes in OBJ or OFF
// text. UTF-16 text is left to read_mesh_bytes, which names it.
void check_start(std::string_view head, std::uint64_t size, const std::string& name, const FormatName& f, const ReadOptions& options) {
  ReadInfo info;
  const ReadContext ctx{name, options, info};
  if (f.gz) return check_gzip_magic(head, name);
  if (starts_with_utf16_bom(head)) return;
  if (f.format == "stl") {
    check_stl_start(head, size, ctx);
  } else if (f.format == "obj" || f.format == "off") {
    if (const std::size_t nul = head.find('\0'); nul != std::string::npos)
      ctx.fail_byte(nul, "a NUL byte in " + f.format + " text (a binary or zero-filled file?)");
  }
}

// The file's bytes; its first 4 KiB pass check_start before the rest is read.
std::string read_whole_file(const std::filesystem::path& path, const FormatName& format, const ReadOptions& options) {
  const std::string name = path.string();
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(ExitCode::InvalidInput, name, "cannot open file for reading");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(ExitCode::InvalidInput, name, "is a directory");
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ExitCode::InvalidInput, name, "cannot determine file size: " + ec.message());
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 4096)), '\0');
  if (std::fread(head.data(), 1, head.size(), f.get()) != head.size())
    throw Error(ExitCode::InvalidInput, name, "read error (file changed or I/O failure)");
  check_start(head, size, name, format, options);
  const std::uint64_t max_bytes = options.max_file_bytes;
  if (size > max_bytes)
    throw Error(ExitCode::ResourceLimit, name + ": byte " + std::to_string(max_bytes),
                "file is " + std::to_string(size) + " bytes, over max_file_bytes = " + std::to_string(max_bytes));
  std::string data(size, '\0');
  std::copy(head.begin(), head.end(), data.begin());
  const std::uint64_t rest = size - head.size();
  if (rest > 0 && std::fread(data.data() + head.size(), 1, rest, f.get()) != rest)
    throw Error(ExitCode::InvalidInput, name, "read error (file changed or I/O failure)");
  return data;
}

}  // namespace

TriangleSoup read_mesh_bytes(std::string_view bytes, const std::string& name, const ReadOptions& options,
                             ReadInfo* info_out) {
  const std::string base = std::filesystem::path(name).filename().string();
  const FormatName f = format_of(base.empty() ? name : base);
  if (f.format.empty())
    throw Error(ExitCode::InvalidInput, name, "unsupported mesh format (expected .stl .obj .ply .off, optional .gz)");
  ReadInfo info;
  info.format = f.format;
  info.gzip = f.gz;
  if (bytes.size() > options.max_file_bytes)
    throw Error(ExitCode::ResourceLimit, name + ": byte " + std::to_string(options.max_file_bytes),
                "input is " + std::to_string(bytes.size()) + " bytes, over max_file_bytes = " +
                    std::to_string(options.max_file_bytes));
  std::string inflated;
  if (f.gz) {
    inflated = gunzip(bytes, options.max_file_bytes, name, options.max_decompression_ratio);
    bytes = inflated;
  }
  const ReadContext ctx{name, options, info};
  // UTF-16 text (a byte-order mark; Windows tools write it) is not read: say so, rather than
  // report it as a cut-off binary file. A binary STL of the right size is binary whatever its
  // header's first bytes.
  if (starts_with_utf16_bom(bytes) && !(f.format == "stl" && looks_like_binary_stl(bytes)))
    ctx.fail_byte(0, "the file is UTF-16 text (it starts with a UTF-16 byte-order mark); save it as UTF-8 or ASCII" +
                         std::string(f.format == "stl" ? " (or binary) STL" : ""));
  TriangleSoup soup;
  if (f.format == "stl") soup = read_stl(bytes, ctx);
  else if (f.format == "obj") soup = read_obj(bytes, ctx);
  else if (f.format == "ply") soup = read_ply(bytes, ctx);
  else soup = read_off(bytes, ctx);
  if (info_out) *info_out = info;
  return soup;
}

TriangleSoup read_mesh(const std::filesystem::path& path, const ReadOptions& options, ReadInfo* info) {
  const FormatName format = format_of(path.filename().string());
  if (format.format.empty())
    throw Error(ExitCode::InvalidInput, path.string(),
                "unsupported mesh format (expected .stl .obj .ply .off, optional .gz)");
  // Compressed input is capped again after inflating, inside read_mesh_bytes.
  const std::string data = read_whole_file(path, format, options);
  return read_mesh_bytes(data, path.string(), options, info);
}

bool is_supported_mesh_path(const std::filesystem::path& path) {
  return !format_of(path.filename().string()).format.empty();
}

void write_mesh(const TriangleSoup& soup, const std::filesystem::path& path, const WriteOptions& options) {
  const FormatName f = format_of(path.filename().string());
  if (f.format.empty())
    throw Error(ExitCode::InvalidJob, path.string(),
                "unsupported output mesh format (expected .stl .obj .ply .off, optional .gz)");
  for (std::uint32_t idx : soup.triangles)
    if (idx >= soup.vertex_count())
      throw Error(ExitCode::Processing, path.string(), "triangle refers to a missing vertex");
  for (std::int32_t r : soup.face_region)
    if (r < 0) throw Error(ExitCode::Processing, path.string(), "negative face region id");
  if (!soup.face_region.empty() && soup.face_region.size() != soup.triangle_count())
    throw Error(ExitCode::Processing, path.string(), "face region array does not match the triangles");
  if (soup.triangle_count() > 0xFFFFFFFFu)
    throw Error(ExitCode::Processing, path.string(), "too many triangles for the output format");
  std::string content;
  if (f.format == "stl") content = options.stl_ascii ? write_stl_ascii(soup) : write_stl_binary(soup);
  else if (f.format == "obj") content = write_obj(soup);
  else if (f.format == "ply") content = write_ply(soup);
  else content = write_off(soup);
  if (f.gz) content = gzip(content);
  write_file_atomic(path, content);
}

// ---- shared reader helpers ----

int SoupBuilder::region_id(std::string_view raw) {
  // Names are UTF-8 when valid, else Latin-1 (counted: ReadInfo::names_from_latin1).
  bool latin1 = false;
  std::string name = utf8_or_latin1(raw, &latin1);
  auto [it, inserted] = regions_.try_emplace(name, static_cast<int>(soup.region_names.size()));
  if (inserted) {
    soup.region_names.push_back(std::move(name));
    ctx_.info.names_from_latin1 += latin1;
  }
  return it->second;
}

// Coordinates the geometry can work with: finite, within ±kMaxCoordinate (squared lengths and the
// reference surface's float BVH stay finite), and a bounding box at least kMinDiagonal across
// (its largest extent; smaller, products of lengths underflow and distinct points become equal). Else exit 3,
// naming the file and the vertex (1-based, in the order the file gives them).
namespace {
constexpr double kMaxCoordinate = 1e30, kMinDiagonal = 1e-30;
void check_coordinate_range(const TriangleSoup& soup, const std::string& name) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  const std::size_t n = soup.vertex_count();
  for (std::size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) {
      const double c = soup.positions[3 * v + static_cast<std::size_t>(k)];
      if (!(std::abs(c) <= kMaxCoordinate)) {
        char text[160];
        std::snprintf(text, sizeof text, "coordinate %g is beyond +-%g, the largest the geometry works with", c, kMaxCoordinate);
        throw Error(ExitCode::InvalidInput, name + ": vertex " + std::to_string(v + 1), text);
      }
      lo[k] = std::min(lo[k], c);
      hi[k] = std::max(hi[k], c);
    }
  // The largest extent (a squared diagonal would underflow first).
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (n > 0 && extent > 0 && extent < kMinDiagonal) {
    char text[200];
    std::snprintf(text, sizeof text, "the bounding box is %g across: below %g its points cannot be told apart (scale the mesh)", extent,
                  kMinDiagonal);
    throw Error(ExitCode::InvalidInput, name, text);
  }
}
}  // namespace

void finish_soup(TriangleSoup& soup, const ReadContext& ctx, const std::string& end_where, bool welded) {
  const std::size_t m = soup.triangle_count();
  if (m == 0)
    throw Error(ExitCode::InvalidInput, end_where,
                soup.vertex_count() ? "file has " + std::to_string(soup.vertex_count()) + " points but no faces"
                                    : "no faces (empty mesh)");
  if (!soup.face_region.empty() && soup.face_region.size() != m)
    throw Error(ExitCode::InvalidInput, end_where, "internal: region array does not match the faces");
  check_coordinate_range(soup, ctx.name);
  const double* p = soup.positions.data();
  bool any_area = false;
  for (std::size_t t = 0; t < m && !any_area; ++t) {
    const double* a = p + 3 * soup.triangles[3 * t];
    const double* b = p + 3 * soup.triangles[3 * t + 1];
    const double* c = p + 3 * soup.triangles[3 * t + 2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    any_area = n[0] != 0 || n[1] != 0 || n[2] != 0;
  }
  if (!any_area)
    throw Error(ExitCode::InvalidInput, end_where,
                "no non-degenerate faces: all " + std::to_string(m) + " faces have zero area");
  if (ctx.options.weld && !welded) ctx.info.vertices_welded = weld_exact(soup);
  ctx.info.triangles = m;
  ctx.info.vertices = soup.vertex_count();
  ctx.info.regions = soup.region_names.size();
}

// ---- shared writer helpers ----

void append_double(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? ptr : buf);
}

void append_uint(std::string& out, std::uint64_t v) {
  char buf[24];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? ptr : buf);
}

std::vector<std::string> sanitized_region_names(const TriangleSoup& soup) {
  int max_region = 0;
  for (std::int32_t r : soup.face_region) max_region = std::max(max_region, r);
  const std::size_t count = std::max<std::size_t>(soup.region_names.size(), static_cast<std::size_t>(max_region) + 1);
  std::vector<std::string> names(count);
  for (std::size_t r = 0; r < count; ++r) {
    std::string s = r < soup.region_names.size() ? soup.region_names[r] : std::string();
    for (char& c : s)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
    if (s.empty()) s = "patch" + std::to_string(r);
    // Two names that sanitise alike would merge on reading: keep them apart.
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(r), s) != names.begin() + static_cast<std::ptrdiff_t>(r))
      s.append(1, '_').append(std::to_string(r));
    names[r] = std::move(s);
  }
  return names;
}

}  // namespace meshprep::io
