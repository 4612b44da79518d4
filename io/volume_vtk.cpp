// Legacy VTK (VTK User's Guide, "VTK File Formats", simple legacy format): DATASET
// STRUCTURED_POINTS with DIMENSIONS, SPACING (or ASPECT_RATIO), ORIGIN, then POINT_DATA n and
// the first SCALARS array (one component; optional LOOKUP_TABLE line), ASCII or BINARY
// (big-endian by definition). Keywords are case-insensitive; anything after the first scalar
// array is ignored.
#include <algorithm>
#include <cctype>

#include "io/detail/volume.h"

namespace meshprep::io::volume_detail {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return r;
}

bool vtk_type(const std::string& t, VoxelType& type) {
  static const std::pair<const char*, VoxelType> names[] = {
      {"unsigned_char", VoxelType::U8},  {"char", VoxelType::I8},     {"signed_char", VoxelType::I8},
      {"unsigned_short", VoxelType::U16}, {"short", VoxelType::I16},  {"unsigned_int", VoxelType::U32},
      {"int", VoxelType::I32},           {"float", VoxelType::F32},   {"double", VoxelType::F64}};
  for (const auto& [n, ty] : names)
    if (t == n) {
      type = ty;
      return true;
    }
  return false;
}

Vec3 read_vec3(TextScanner& s, const char* what) {
  Vec3 v;
  for (int a = 0; a < 3; ++a) v[a] = s.read_double(what);
  if (!s.at_eol()) s.fail(std::string("more than 3 values for ") + what);
  return v;
}

// Next line holding a token (blank lines skipped); false at the end of the file.
bool next_keyword_line(TextScanner& s) {
  while (s.next_line())
    if (!s.at_eol()) return true;
  return false;
}

}  // namespace

Volume read_vtk(std::string_view bytes, const std::string& name, const VolumeReadOptions& options) {
  TextScanner s(bytes, name);
  if (!s.next_line()) throw Error(ExitCode::InvalidInput, name + ": byte 0", "empty file");
  if (!lower(s.rest()).starts_with("# vtk datafile"))
    s.fail("not a legacy VTK file (the first line must be '# vtk DataFile Version x.x')");
  if (!s.next_line()) s.fail("file ends before the title line");
  s.skip_line();  // title
  if (!next_keyword_line(s)) s.fail("file ends before ASCII/BINARY");
  const std::string enc = lower(s.token());
  if (enc != "ascii" && enc != "binary") s.fail("expected ASCII or BINARY, found '" + enc.substr(0, 40) + "'");
  const bool binary = enc == "binary";

  bool have_dataset = false, have_dims = false;
  std::array<std::int64_t, 3> dims{0, 0, 0};
  Vec3 spacing(1, 1, 1), origin(0, 0, 0);
  std::uint64_t count = 0;
  bool have_point_data = false;
  for (;;) {
    if (!next_keyword_line(s)) s.fail("file ends before a SCALARS array of POINT_DATA");
    const std::string kw = lower(s.token());
    if (kw == "dataset") {
      const std::string t = lower(s.token());
      if (t != "structured_points")
        s.fail("dataset '" + t.substr(0, 40) + "' is not supported (only STRUCTURED_POINTS volumes)");
      have_dataset = true;
    } else if (kw == "dimensions") {
      for (int a = 0; a < 3; ++a) dims[a] = s.read_int_token("DIMENSIONS");
      if (!s.at_eol()) s.fail("more than 3 values for DIMENSIONS");
      count = checked_voxel_count(dims, s.where());
      have_dims = true;
    } else if (kw == "spacing" || kw == "aspect_ratio") {
      spacing = read_vec3(s, "SPACING");
    } else if (kw == "origin") {
      origin = read_vec3(s, "ORIGIN");
    } else if (kw == "point_data") {
      if (!have_dataset || !have_dims) s.fail("POINT_DATA before DATASET STRUCTURED_POINTS and DIMENSIONS");
      const std::int64_t n = s.read_int_token("POINT_DATA count");
      if (n < 0 || static_cast<std::uint64_t>(n) != count)
        s.fail("POINT_DATA " + std::to_string(n) + " does not match DIMENSIONS (" + std::to_string(count) + " points)");
      have_point_data = true;
    } else if (kw == "scalars") {
      if (!have_point_data) s.fail("SCALARS outside POINT_DATA (CELL_DATA volumes are not supported)");
      s.token();  // array name
      const std::string t = lower(s.token());
      VoxelType type;
      if (!vtk_type(t, type)) s.fail("unsupported VTK scalar type '" + t.substr(0, 40) + "'");
      if (!s.at_eol() && s.read_int_token("SCALARS components") != 1)
        s.fail("only single-component SCALARS are supported");
      check_geometry(spacing, origin, s.where());
      // Optional LOOKUP_TABLE line (looked for in the raw bytes: binary data may follow).
      std::size_t line_after = s.line();
      {
        std::string_view next = bytes.substr(std::min(bytes.size(), s.next_offset(bytes.data())));
        while (!next.empty() && (is_space(next.front()) || next.front() == '\n')) next.remove_prefix(1);
        if (next.size() >= 12 && lower(next.substr(0, 12)) == "lookup_table") {
          next_keyword_line(s);
          s.skip_line();
          line_after = s.line();
        }
      }
      const std::size_t vs = voxel_size(type);
      Volume v;
      v.dims = {static_cast<int>(dims[0]), static_cast<int>(dims[1]), static_cast<int>(dims[2])};
      v.spacing = spacing;
      v.origin = origin;
      if (binary) {
        const std::size_t base = std::min(bytes.size(), s.next_offset(bytes.data()));
        const std::uint64_t need = count * vs;
        if (bytes.size() - base < need)
          throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(base),
                      "the binary data has " + std::to_string(bytes.size() - base) + " bytes, " +
                          std::to_string(count) + " " + t + " values need " + std::to_string(need) + " (truncated?)");
        check_voxel_cap(count, vs, options, name + ": line " + std::to_string(line_after));
        v.values.resize(count);
        decode_samples(bytes.data() + base, count, type, Endian::Big, v.values.data(), name, base);
      } else {
        if (count > s.remaining_bytes() / 2 + 1)
          s.fail("the " + std::to_string(s.remaining_bytes()) + " bytes left cannot hold the " +
                 std::to_string(count) + " ascii values POINT_DATA needs (truncated?)");
        check_voxel_cap(count, vs, options, s.where());
        v.values.resize(count);
        s.skip_line();
        read_ascii_samples(s, count, v.values.data(), name);
      }
      return v;
    } else if (kw == "field" || kw == "cell_data" || kw == "color_scalars" || kw == "vectors" ||
               kw == "normals" || kw == "tensors" || kw == "texture_coordinates" || kw == "lookup_table") {
      s.fail("'" + kw.substr(0, 40) + "' before the first POINT_DATA SCALARS array is not supported");
    } else {
      s.fail("unknown VTK keyword '" + kw.substr(0, 40) + "'");
    }
  }
}

}  // namespace meshprep::io::volume_detail
