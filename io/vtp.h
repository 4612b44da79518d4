// VTK XML PolyData (.vtp) for ParaView: points, triangles or polylines, and named cell, point and
// field arrays, binary in one raw appended block (header_type UInt64, little-endian), so a 1M-face
// mesh with five arrays is one sequential write and loads without base64 decoding. What the
// arrays mean is the caller's (service/vtk_output.h assembles a job's mesh and its quality fields).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace meshprep::io {

// One data array: `components` values per tuple (1 scalar, 3 vector), tuples in cell or point
// order. The element type is the vector's: Float32, Float64, Int32 or UInt8 in the file.
struct VtpArray {
  std::string name;
  int components = 1;
  std::variant<std::vector<float>, std::vector<double>, std::vector<std::int32_t>, std::vector<std::uint8_t>> values;
  std::size_t size() const;  // number of values (tuples × components)
};

// A string array of the file's FieldData (one per mesh, e.g. region names by region id).
struct VtpStrings {
  std::string name;
  std::vector<std::string> values;
};

struct VtpPolyData {
  std::vector<double> points;                      // x y z per point
  std::vector<std::uint32_t> triangles;            // 3 point indices per triangle (the Polys cells)
  std::vector<std::vector<std::uint32_t>> lines;   // polylines (the Lines cells), each ≥ 2 points
  std::vector<VtpArray> cell_data;                 // one tuple per cell: lines first, then triangles (VTK's order)
  std::vector<VtpArray> point_data;                // one tuple per point
  std::vector<VtpStrings> field_data;
};

// The file's bytes. Throws Error(Processing) when an array's size does not match its cells or
// points, an index is out of range, or a name is empty or has characters XML would need escaped
// in an attribute (<, >, &, ").
std::string vtp_bytes(const VtpPolyData& data);

// Writes atomically (io::AtomicFile). Throws Error(Processing) as vtp_bytes, or when the file
// cannot be written.
void write_vtp(const VtpPolyData& data, const std::filesystem::path& path);

}  // namespace meshprep::io
