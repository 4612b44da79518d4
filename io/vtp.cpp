// VTK XML PolyData writer (vtp.h). The XML head lists every array with its offset into the one
// appended block; the block follows `_` and holds, per array, a UInt64 byte count and the raw
// little-endian values (VTK's "appended raw" encoding). String arrays are their strings each
// followed by a NUL, as VTK writes them.
#include "io/vtp.h"

#include "io/atomic_file.h"
#include "pipeline/core/error.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

namespace meshprep::io {

static_assert(std::endian::native == std::endian::little, "the .vtp writer writes native bytes as LittleEndian");

std::size_t VtpArray::size() const {
  return std::visit([](const auto& v) { return v.size(); }, values);
}

namespace {

const char* type_name(const std::vector<float>&) { return "Float32"; }
const char* type_name(const std::vector<double>&) { return "Float64"; }
const char* type_name(const std::vector<std::int32_t>&) { return "Int32"; }
const char* type_name(const std::vector<std::uint8_t>&) { return "UInt8"; }
const char* type_name(const std::vector<std::int64_t>&) { return "Int64"; }

void fail(const std::string& what) { throw Error(ExitCode::Processing, ".vtp output", what); }

void check_name(const std::string& name) {
  if (name.empty()) fail("an array has no name");
  for (char c : name)
    if (c == '<' || c == '>' || c == '&' || c == '"' || static_cast<unsigned char>(c) < 0x20)
      fail("array name '" + name + "' has a character XML would need escaped");
}

// The appended block and the XML that points into it.
class Writer {
 public:
  template <class T>
  void array(const char* type, const std::string& name_attr, int components, const std::vector<T>& v) {
    block(v.data(), v.size() * sizeof(T));
    head_ += "<DataArray type=\"" + std::string(type) + "\"" + name_attr + " NumberOfComponents=\"" + std::to_string(components) +
             "\" format=\"appended\" offset=\"" + std::to_string(offset_) + "\"/>\n";
    offset_ = block_.size();
  }
  void strings(const VtpStrings& s) {
    std::string bytes;
    for (const std::string& v : s.values) {
      if (v.find('\0') != std::string::npos) fail("string array '" + s.name + "' holds a NUL byte");
      bytes += v;
      bytes += '\0';
    }
    block(bytes.data(), bytes.size());
    head_ += "<DataArray type=\"String\" Name=\"" + s.name + "\" NumberOfTuples=\"" + std::to_string(s.values.size()) +
             "\" format=\"appended\" offset=\"" + std::to_string(offset_) + "\"/>\n";
    offset_ = block_.size();
  }
  void named(const VtpArray& a) {
    check_name(a.name);
    std::visit([&](const auto& v) { array(type_name(v), " Name=\"" + a.name + "\"", a.components, v); }, a.values);
  }
  void text(const std::string& s) { head_ += s; }
  std::string finish() {
    std::string out = std::move(head_);
    out += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
    out += block_;
    out += "\n</AppendedData>\n</VTKFile>\n";
    return out;
  }

 private:
  void block(const void* data, std::size_t bytes) {
    const std::uint64_t n = bytes;
    block_.append(reinterpret_cast<const char*>(&n), sizeof n);
    if (bytes > 0) block_.append(static_cast<const char*>(data), bytes);
  }
  std::string head_, block_;
  std::size_t offset_ = 0;
};

// Connectivity and offsets of cells given as index runs, in Int32 when every index fits.
template <class Index>
void cells(Writer& w, const char* tag, const std::vector<std::vector<std::uint32_t>>* runs, const std::vector<std::uint32_t>* tris) {
  std::vector<Index> connectivity, offsets;
  if (runs) {
    for (const auto& r : *runs) {
      connectivity.insert(connectivity.end(), r.begin(), r.end());
      offsets.push_back(static_cast<Index>(connectivity.size()));
    }
  } else {
    connectivity.assign(tris->begin(), tris->end());
    offsets.resize(tris->size() / 3);
    for (std::size_t i = 0; i < offsets.size(); ++i) offsets[i] = static_cast<Index>(3 * (i + 1));
  }
  const char* type = type_name(connectivity);
  w.text(std::string("<") + tag + ">\n");
  w.array(type, " Name=\"connectivity\"", 1, connectivity);
  w.array(type, " Name=\"offsets\"", 1, offsets);
  w.text(std::string("</") + tag + ">\n");
}

}  // namespace

std::string vtp_bytes(const VtpPolyData& d) {
  if (d.points.size() % 3 != 0) fail("point coordinates are not a multiple of 3");
  if (d.triangles.size() % 3 != 0) fail("triangle indices are not a multiple of 3");
  const std::size_t np = d.points.size() / 3, nt = d.triangles.size() / 3, nl = d.lines.size();
  std::size_t line_points = 0;
  for (std::uint32_t i : d.triangles)
    if (i >= np) fail("a triangle refers to point " + std::to_string(i) + " of " + std::to_string(np));
  for (const auto& l : d.lines) {
    if (l.size() < 2) fail("a polyline has fewer than 2 points");
    for (std::uint32_t i : l)
      if (i >= np) fail("a polyline refers to point " + std::to_string(i) + " of " + std::to_string(np));
    line_points += l.size();
  }
  auto check_tuples = [](const VtpArray& a, std::size_t tuples, const char* of) {
    if (a.components < 1 || a.size() != tuples * static_cast<std::size_t>(a.components))
      fail("array '" + a.name + "' has " + std::to_string(a.size()) + " values for " + std::to_string(tuples) + " " + of);
  };
  for (const VtpArray& a : d.cell_data) check_tuples(a, nt + nl, "cells");
  for (const VtpArray& a : d.point_data) check_tuples(a, np, "points");

  Writer w;
  w.text(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<PolyData>\n");
  if (!d.field_data.empty()) {
    w.text("<FieldData>\n");
    for (const VtpStrings& s : d.field_data) {
      check_name(s.name);
      w.strings(s);
    }
    w.text("</FieldData>\n");
  }
  w.text("<Piece NumberOfPoints=\"" + std::to_string(np) + "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(nl) +
         "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(nt) + "\">\n");
  w.text("<PointData>\n");
  for (const VtpArray& a : d.point_data) w.named(a);
  w.text("</PointData>\n<CellData>\n");
  for (const VtpArray& a : d.cell_data) w.named(a);
  w.text("</CellData>\n<Points>\n");
  w.array("Float64", " Name=\"Points\"", 3, d.points);
  w.text("</Points>\n");
  const auto int32_max = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  const bool small = np <= int32_max && std::max(3 * nt, line_points) <= int32_max;
  if (nl > 0) small ? cells<std::int32_t>(w, "Lines", &d.lines, nullptr) : cells<std::int64_t>(w, "Lines", &d.lines, nullptr);
  if (nt > 0) small ? cells<std::int32_t>(w, "Polys", nullptr, &d.triangles) : cells<std::int64_t>(w, "Polys", nullptr, &d.triangles);
  return w.finish();
}

void write_vtp(const VtpPolyData& data, const std::filesystem::path& path) { write_file_atomic(path, vtp_bytes(data)); }

}  // namespace meshprep::io
