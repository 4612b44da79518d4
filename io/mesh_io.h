// Mesh readers and writers: STL (ASCII/binary), OBJ, PLY (ASCII/binary LE/BE), OFF, each
// optionally gzip-compressed. Readers parse from one in-memory buffer with std::from_chars, never
// allocate from an unchecked header count and never trust an index; bad input throws
// meshprep::Error naming the file, the place (byte offset or line) and the reason.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "pipeline/core/soup.h"

namespace meshprep::io {

struct ReadOptions {
  // Largest accepted (uncompressed) input in bytes; larger -> Error ResourceLimit. Default 4 GiB.
  std::uint64_t max_file_bytes = 4ull << 30;
  // Largest ratio of a gzip file's decompressed size to its own (meshes compress 3-15x; deflate
  // reaches ~1000x on zeros, a zip bomb's trick): beyond it (and past 64 MiB) reading stops with
  // ResourceLimit before more memory is taken. 0 = no ratio cap. Default 100.
  double max_decompression_ratio = 100;
  // Largest accepted triangle count (after triangulating polygons); more -> ResourceLimit. Default 1e8.
  std::uint64_t max_triangles = 100'000'000;
  // Weld bit-identical vertices (weld_exact) after reading. Default on.
  bool weld = true;
};

// What the reader found. Counts are of the returned soup.
struct ReadInfo {
  std::string format;                     // "stl", "obj", "ply" or "off"
  bool binary = false;                    // binary encoding (STL, PLY)
  bool gzip = false;                      // input was gzip-compressed
  std::size_t triangles = 0;              // triangles returned
  std::size_t vertices = 0;               // vertices returned (after welding, if on)
  std::size_t polygons_triangulated = 0;  // input faces with more than 3 corners
  std::size_t vertices_welded = 0;        // vertices removed by the exact weld
  std::size_t regions = 0;                // region names returned
  std::size_t names_from_latin1 = 0;      // of them: not valid UTF-8, read as Latin-1
};

// Reads a mesh file; the format comes from the extension (.stl .obj .ply .off, optional .gz).
TriangleSoup read_mesh(const std::filesystem::path& path, const ReadOptions& options = {},
                       ReadInfo* info = nullptr);
// Same, from bytes in memory; `name` supplies the format (by extension, ".gz" allowed) and the
// file name in error messages. Used by fuzzers and tests.
TriangleSoup read_mesh_bytes(std::string_view bytes, const std::string& name,
                             const ReadOptions& options = {}, ReadInfo* info = nullptr);

struct WriteOptions {
  // STL only: write ASCII (one `solid <region>` per region) instead of binary. Default binary.
  bool stl_ascii = false;
};

// Writes atomically (temp file + rename): format and gzip come from the extension
// (.stl .obj .ply .off, optional .gz). Text formats keep full double precision (shortest
// round-trip); binary STL is float by definition; PLY is binary little endian with doubles and
// a face `region` property. Throws Error(InvalidJob) for an unknown extension and
// Error(Processing) when the file cannot be written; then no output file is left behind.
void write_mesh(const TriangleSoup& soup, const std::filesystem::path& path,
                const WriteOptions& options = {});

// True for .stl .obj .ply .off, optionally followed by .gz (case-insensitive).
bool is_supported_mesh_path(const std::filesystem::path& path);

}  // namespace meshprep::io
