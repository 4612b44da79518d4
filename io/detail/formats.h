// Internal interface between the dispatcher (mesh_io.cpp) and the per-format readers/writers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "io/mesh_io.h"
#include "pipeline/core/error.h"
#include "pipeline/core/soup.h"

namespace meshprep::io {

// What every reader gets: the file name for messages, the caps, and the info to fill.
struct ReadContext {
  std::string name;
  const ReadOptions& options;
  ReadInfo& info;

  std::string at_byte(std::uint64_t offset) const { return name + ": byte " + std::to_string(offset); }
  [[noreturn]] void fail_byte(std::uint64_t offset, const std::string& reason,
                              ExitCode code = ExitCode::InvalidInput) const {
    throw Error(code, at_byte(offset), reason);
  }
};

// Collects triangles, triangulating polygons and enforcing the triangle cap. Regions are
// interned by name (same name -> same region). `where` callbacks give the place for errors.
class SoupBuilder {
 public:
  explicit SoupBuilder(const ReadContext& ctx) : ctx_(ctx) {}
  TriangleSoup soup;

  // Adds a polygon over already validated vertex ids (3 or more). Returns false when a
  // polygon has fewer than 3 corners (the caller reports it with its place).
  template <class Fail>
  void add_polygon(const std::uint32_t* ids, std::size_t n, int region, Fail&& fail) {
    if (n < 3) fail(ExitCode::InvalidInput, "face with " + std::to_string(n) + " corners (needs at least 3)");
    const std::size_t tris = n - 2;
    if (soup.triangles.size() / 3 + tris > ctx_.options.max_triangles)
      fail(ExitCode::ResourceLimit, "more than max_triangles = " + std::to_string(ctx_.options.max_triangles) + " triangles");
    if (n == 3) {
      soup.triangles.insert(soup.triangles.end(), ids, ids + 3);
    } else {
      ++ctx_.info.polygons_triangulated;
      triangulate_polygon(soup.positions, ids, n, soup.triangles, scratch_);
    }
    if (region >= 0) soup.face_region.insert(soup.face_region.end(), tris, region);
  }
  int region_id(std::string_view name);

 private:
  const ReadContext& ctx_;
  std::unordered_map<std::string, int> regions_;
  std::vector<std::uint32_t> scratch_;

 public:
  // Ear clipping in the plane of the polygon's Newell normal (fan for large polygons).
  static void triangulate_polygon(const std::vector<double>& positions, const std::uint32_t* ids,
                                  std::size_t n, std::vector<std::uint32_t>& out,
                                  std::vector<std::uint32_t>& scratch);
};

// Final checks shared by all readers: faces present, at least one with non-zero area, region
// arrays consistent; then the optional exact weld and the info counts. `end_where` is the
// place reported for "no faces" (end of the file). `welded`: the reader already welded exactly
// (and set info.vertices_welded).
void finish_soup(TriangleSoup& soup, const ReadContext& ctx, const std::string& end_where, bool welded = false);

// Readers: parse `bytes` (already decompressed) into a soup (not yet welded or checked).
// A binary STL: its header's triangle count matches its size exactly.
bool looks_like_binary_stl(std::string_view bytes);
// What the first bytes (`head`, at least 84 when the file has them) of an STL of `size` bytes
// rule out, before the whole file is read: a binary STL whose size does not match its count
// (read_stl's own error).
void check_stl_start(std::string_view head, std::uint64_t size, const ReadContext& ctx);
[[noreturn]] void fail_binary_size(std::string_view head, std::uint64_t size, const ReadContext& ctx);
TriangleSoup read_stl(std::string_view bytes, const ReadContext& ctx);
TriangleSoup read_obj(std::string_view bytes, const ReadContext& ctx);
TriangleSoup read_ply(std::string_view bytes, const ReadContext& ctx);
TriangleSoup read_off(std::string_view bytes, const ReadContext& ctx);

// Writers: the file content for a soup.
std::string write_stl_binary(const TriangleSoup& soup);
std::string write_stl_ascii(const TriangleSoup& soup);
std::string write_obj(const TriangleSoup& soup);
std::string write_ply(const TriangleSoup& soup);
std::string write_off(const TriangleSoup& soup);

// Region names made safe for STL solids and OBJ groups: [A-Za-z0-9_], unique, non-empty.
std::vector<std::string> sanitized_region_names(const TriangleSoup& soup);
// Appends the shortest decimal that reads back as exactly `v`.
void append_double(std::string& out, double v);
void append_uint(std::string& out, std::uint64_t v);

// gzip (zlib's gzip mode). Decompression stops with ResourceLimit past `max_bytes`.
bool looks_like_gzip(std::string_view bytes);
// Error(InvalidInput) at byte 0 unless `bytes` starts with the gzip magic.
void check_gzip_magic(std::string_view bytes, const std::string& name);
// max_ratio > 0: also stop once the output passes max(64 MiB, max_ratio x the input's size).
std::string gunzip(std::string_view bytes, std::uint64_t max_bytes, const std::string& name, double max_ratio = 0);
std::string gzip(std::string_view bytes);

}  // namespace meshprep::io
