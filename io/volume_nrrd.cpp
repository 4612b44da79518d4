// NRRD (teem, http://teem.sourceforge.net/nrrd/format.html), versions NRRD0001-NRRD0005, 3-D
// scalar volumes: attached (.nrrd) or detached (.nhdr + "data file") data; encodings raw, gzip
// and ascii; "spacings" or axis-aligned "space directions" (negative directions are flipped into
// positive spacing), "space origin", "line skip", "byte skip" (-1 for raw). Comments and
// key:=value pairs are skipped, unknown fields ignored, anything unsupported is an error naming
// its header line.
#include <algorithm>
#include <charconv>
#include <cctype>
#include <cmath>

#include "io/detail/formats.h"
#include "io/detail/volume.h"

namespace meshprep::io::volume_detail {

namespace {

enum class Encoding { Raw, Gzip, Ascii };

struct Header {
  int dimension = 0;
  std::array<std::int64_t, 3> sizes{0, 0, 0};
  bool have_type = false, have_sizes = false, have_endian = false;
  VoxelType type = VoxelType::U8;
  Endian endian = Endian::Little;
  Encoding encoding = Encoding::Raw;
  bool have_encoding = false;
  Vec3 spacing{1, 1, 1};
  Vec3 origin{0, 0, 0};
  std::array<double, 3> direction_sign{1, 1, 1};
  std::string data_file;
  std::int64_t line_skip = 0, byte_skip = 0;
};

std::string lower(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return r;
}

bool nrrd_type(const std::string& t, VoxelType& type) {
  static const std::pair<const char*, VoxelType> names[] = {
      {"signed char", VoxelType::I8},         {"int8", VoxelType::I8},
      {"int8_t", VoxelType::I8},              {"uchar", VoxelType::U8},
      {"unsigned char", VoxelType::U8},       {"uint8", VoxelType::U8},
      {"uint8_t", VoxelType::U8},             {"short", VoxelType::I16},
      {"short int", VoxelType::I16},          {"signed short", VoxelType::I16},
      {"signed short int", VoxelType::I16},   {"int16", VoxelType::I16},
      {"int16_t", VoxelType::I16},            {"ushort", VoxelType::U16},
      {"unsigned short", VoxelType::U16},     {"unsigned short int", VoxelType::U16},
      {"uint16", VoxelType::U16},             {"uint16_t", VoxelType::U16},
      {"int", VoxelType::I32},                {"signed int", VoxelType::I32},
      {"int32", VoxelType::I32},              {"int32_t", VoxelType::I32},
      {"uint", VoxelType::U32},               {"unsigned int", VoxelType::U32},
      {"uint32", VoxelType::U32},             {"uint32_t", VoxelType::U32},
      {"float", VoxelType::F32},              {"double", VoxelType::F64}};
  for (const auto& [n, ty] : names)
    if (t == n) {
      type = ty;
      return true;
    }
  return false;
}

// Reads numbers and "(x,y,z)" vectors out of one field value, failing with the header line.
class ValueParser {
 public:
  ValueParser(std::string_view v, const TextScanner& s) : v_(v), s_(s) {}
  void skip_space() {
    while (!v_.empty() && is_space(v_.front())) v_.remove_prefix(1);
  }
  bool done() {
    skip_space();
    return v_.empty();
  }
  std::string_view word() {
    skip_space();
    std::size_t n = 0;
    while (n < v_.size() && !is_space(v_[n]) && v_[n] != '(' && v_[n] != ',' && v_[n] != ')') ++n;
    const std::string_view w = v_.substr(0, n);
    v_.remove_prefix(n);
    return w;
  }
  std::int64_t integer(const char* what) {
    const std::string_view w = word();
    std::int64_t x = 0;
    auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
    if (w.empty() || ec != std::errc() || p != w.data() + w.size())
      s_.fail(std::string("expected an integer for ") + what + ", found '" + std::string(w.substr(0, 40)) + "'");
    return x;
  }
  double number(const char* what) {
    const std::string_view w = word();
    double x = 0;
    const char* b = w.data() + (!w.empty() && w[0] == '+' ? 1 : 0);
    auto [p, ec] = std::from_chars(b, w.data() + w.size(), x);
    if (w.empty() || ec != std::errc() || p != w.data() + w.size() || !std::isfinite(x))
      s_.fail(std::string("expected a finite number for ") + what + ", found '" + std::string(w.substr(0, 40)) + "'");
    return x;
  }
  // "(x,y,z)"; false for "none".
  bool vector(Vec3& out, const char* what) {
    skip_space();
    if (v_.starts_with("none")) {
      v_.remove_prefix(4);
      return false;
    }
    expect('(', what);
    for (int i = 0; i < 3; ++i) {
      out[i] = number(what);
      skip_space();
      expect(i < 2 ? ',' : ')', what);
    }
    return true;
  }

 private:
  void expect(char c, const char* what) {
    skip_space();
    if (v_.empty() || v_.front() != c)
      s_.fail(std::string("malformed ") + what + ": expected '" + c + "' in a 3-vector like (1,0,0)");
    v_.remove_prefix(1);
  }
  std::string_view v_;
  const TextScanner& s_;
};

void parse_field(const std::string& key, std::string_view value, Header& h, TextScanner& s) {
  ValueParser p(value, s);
  if (key == "type") {
    const std::string t = lower(value);
    if (!nrrd_type(t, h.type))
      s.fail("unsupported NRRD type '" + t.substr(0, 40) +
             "' (supported: 8, 16 and 32-bit integers, float, double)");
    h.have_type = true;
  } else if (key == "dimension") {
    const std::int64_t d = p.integer("dimension");
    if (d != 3) s.fail("dimension " + std::to_string(d) + " is not supported (only 3-D scalar volumes)");
    h.dimension = 3;
  } else if (key == "sizes") {
    if (h.dimension != 3) s.fail("'sizes' before 'dimension: 3'");
    for (int a = 0; a < 3; ++a) h.sizes[a] = p.integer("sizes");
    if (!p.done()) s.fail("'sizes' has more than 3 values");
    h.have_sizes = true;
  } else if (key == "spacings") {
    for (int a = 0; a < 3; ++a) h.spacing[a] = p.number("spacings");
  } else if (key == "space directions") {
    for (int a = 0; a < 3; ++a) {
      Vec3 d(0, 0, 0);
      if (!p.vector(d, "space directions")) s.fail("space direction 'none' for a spatial axis is not supported");
      for (int b = 0; b < 3; ++b)
        if (b != a && d[b] != 0)
          s.fail("space directions are not axis-aligned (rotated or permuted volumes are not supported)");
      if (d[a] == 0) s.fail("space direction of axis " + std::to_string(a) + " has zero length");
      h.spacing[a] = std::abs(d[a]);
      h.direction_sign[a] = d[a] < 0 ? -1 : 1;
    }
  } else if (key == "space origin") {
    if (!p.vector(h.origin, "space origin")) s.fail("space origin 'none' is not supported");
  } else if (key == "space dimension") {
    if (p.integer("space dimension") != 3) s.fail("only space dimension 3 is supported");
  } else if (key == "endian") {
    if (!parse_endian(lower(value), h.endian)) s.fail("endian must be 'little' or 'big'");
    h.have_endian = true;
  } else if (key == "encoding") {
    const std::string e = lower(value);
    if (e == "raw") h.encoding = Encoding::Raw;
    else if (e == "gzip" || e == "gz") h.encoding = Encoding::Gzip;
    else if (e == "ascii" || e == "text" || e == "txt") h.encoding = Encoding::Ascii;
    else s.fail("unsupported NRRD encoding '" + e.substr(0, 40) + "' (supported: raw, gzip, ascii)");
    h.have_encoding = true;
  } else if (key == "data file" || key == "datafile") {
    const std::string_view f = p.word();
    if (f.empty()) s.fail("empty data file name");
    if (f == "LIST" || !p.done() || f.find('%') != std::string_view::npos)
      s.fail("multi-file data ('LIST' or a file name pattern) is not supported");
    h.data_file = std::string(f);
  } else if (key == "line skip" || key == "lineskip") {
    h.line_skip = p.integer("line skip");
    if (h.line_skip < 0) s.fail("line skip must be >= 0");
  } else if (key == "byte skip" || key == "byteskip") {
    h.byte_skip = p.integer("byte skip");
    if (h.byte_skip < -1) s.fail("byte skip must be >= -1");
  }
  // Every other field (space, kinds, units, centers, content, ...) does not change the samples.
}

// Reverses the samples along the axes whose space direction is negative.
void flip_negative_axes(Volume& v, const std::array<double, 3>& sign) {
  const int nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  for (int a = 0; a < 3; ++a) {
    if (sign[a] > 0) continue;
    v.origin[a] -= (v.dims[a] - 1) * v.spacing[a];
    for (int k = 0; k < (a == 2 ? nz / 2 : nz); ++k)
      for (int j = 0; j < (a == 1 ? ny / 2 : ny); ++j)
        for (int i = 0; i < (a == 0 ? nx / 2 : nx); ++i) {
          std::array<int, 3> m{i, j, k};
          m[a] = v.dims[a] - 1 - m[a];
          std::swap(v.values[v.index(i, j, k)], v.values[v.index(m[0], m[1], m[2])]);
        }
  }
}

}  // namespace

Volume read_nrrd(std::string_view bytes, const std::string& name, const VolumeReadOptions& options,
                 const std::filesystem::path* dir) {
  TextScanner s(bytes, name);
  if (!s.next_line()) throw Error(ExitCode::InvalidInput, name + ": byte 0", "empty file");
  {
    const std::string_view magic = s.rest();
    if (magic.size() != 8 || !magic.starts_with("NRRD000") || magic[7] < '1' || magic[7] > '5')
      s.fail("not a NRRD file (the first line must be NRRD0001 ... NRRD0005)");
  }
  Header h;
  std::size_t last_line = 1;
  bool blank = false;
  while (s.next_line()) {
    last_line = s.line();
    const std::string_view line = s.rest();
    if (line.empty()) {
      blank = true;  // end of the header; attached data follows
      break;
    }
    if (line.front() == '#') continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) s.fail("expected 'field: value', found '" + std::string(line.substr(0, 40)) + "'");
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value pair
    std::string_view value = line.substr(colon + 1);
    while (!value.empty() && is_space(value.front())) value.remove_prefix(1);
    parse_field(lower(line.substr(0, colon)), value, h, s);
  }
  const std::string at_header = name + ": line " + std::to_string(last_line);
  if (h.dimension != 3) throw Error(ExitCode::InvalidInput, at_header, "the header has no 'dimension: 3'");
  if (!h.have_type) throw Error(ExitCode::InvalidInput, at_header, "the header has no 'type'");
  if (!h.have_sizes) throw Error(ExitCode::InvalidInput, at_header, "the header has no 'sizes'");
  if (!h.have_encoding) throw Error(ExitCode::InvalidInput, at_header, "the header has no 'encoding'");
  const std::size_t vs = voxel_size(h.type);
  if (vs > 1 && h.encoding != Encoding::Ascii && !h.have_endian)
    throw Error(ExitCode::InvalidInput, at_header, "the header has no 'endian' (needed for multi-byte types)");
  const std::uint64_t count = checked_voxel_count(h.sizes, at_header);
  check_geometry(h.spacing, h.origin, at_header);
  if (h.byte_skip == -1 && h.encoding != Encoding::Raw)
    throw Error(ExitCode::InvalidInput, at_header, "byte skip -1 is only supported with raw encoding");

  // The data: the rest of this file, or the detached data file.
  std::string detached;
  std::string data_name = name;
  std::string_view data;
  std::uint64_t data_base = 0;
  if (!h.data_file.empty()) {
    if (!dir)
      throw Error(ExitCode::InvalidInput, at_header, "a detached data file cannot be read from memory");
    std::filesystem::path p(h.data_file);
    if (p.is_relative()) p = *dir / p;
    data_name = p.string();
    detached = read_file(p, options.max_file_bytes);
    data = detached;
  } else {
    if (!blank)
      throw Error(ExitCode::InvalidInput, at_header, "no data: neither a blank line before attached data nor a 'data file'");
    data_base = s.next_offset(bytes.data());
    data = bytes.substr(std::min<std::size_t>(data_base, bytes.size()));
  }
  for (std::int64_t l = 0; l < h.line_skip; ++l) {
    const std::size_t nl = data.find('\n');
    if (nl == std::string_view::npos)
      throw Error(ExitCode::InvalidInput, data_name + ": byte " + std::to_string(data_base + data.size()),
                  "the data ends inside the " + std::to_string(h.line_skip) + " lines to skip");
    data.remove_prefix(nl + 1);
    data_base += nl + 1;
  }
  const std::uint64_t need = count * vs;
  if (h.byte_skip == -1) {
    if (data.size() < need)
      throw Error(ExitCode::InvalidInput, data_name + ": byte " + std::to_string(data_base),
                  "the data has " + std::to_string(data.size()) + " bytes, the header needs " + std::to_string(need));
    data_base += data.size() - need;
    data.remove_prefix(data.size() - need);
  } else if (h.byte_skip > 0) {
    if (static_cast<std::uint64_t>(h.byte_skip) > data.size())
      throw Error(ExitCode::InvalidInput, data_name + ": byte " + std::to_string(data_base + data.size()),
                  "the data ends inside the " + std::to_string(h.byte_skip) + " bytes to skip");
    data.remove_prefix(static_cast<std::size_t>(h.byte_skip));
    data_base += static_cast<std::uint64_t>(h.byte_skip);
  }

  Volume v;
  v.dims = {static_cast<int>(h.sizes[0]), static_cast<int>(h.sizes[1]), static_cast<int>(h.sizes[2])};
  v.spacing = h.spacing;
  v.origin = h.origin;
  const std::string at_data = data_name + ": byte " + std::to_string(data_base);
  if (h.encoding == Encoding::Ascii) {
    // Every value takes at least one digit and one separator.
    if (count > data.size() / 2 + 1)
      throw Error(ExitCode::InvalidInput, at_data,
                  "the " + std::to_string(data.size()) + " bytes of ascii data cannot hold the " +
                      std::to_string(count) + " values the header needs (truncated?)");
    check_voxel_cap(count, vs, options, at_header);
    v.values.resize(count);
    TextScanner ds(data, data_name);
    read_ascii_samples(ds, count, v.values.data(), data_name);
  } else {
    std::string inflated;
    if (h.encoding == Encoding::Gzip) {
      check_voxel_cap(count, vs, options, at_header);
      try {
        inflated = gunzip(data, need, data_name);
      } catch (const Error& e) {
        if (e.code() != ExitCode::ResourceLimit) throw;
        throw Error(ExitCode::InvalidInput, at_data,
                    "the gzip data inflates to more than the " + std::to_string(need) + " bytes the header needs");
      }
      data = inflated;
    }
    if (data.size() != need)
      throw Error(ExitCode::InvalidInput, at_data,
                  std::string(h.encoding == Encoding::Gzip ? "the inflated data has " : "the data has ") +
                      std::to_string(data.size()) + " bytes, sizes " + std::to_string(h.sizes[0]) + " " +
                      std::to_string(h.sizes[1]) + " " + std::to_string(h.sizes[2]) + " of " + std::to_string(vs) +
                      "-byte voxels need " + std::to_string(need) + (data.size() < need ? " (truncated?)" : ""));
    check_voxel_cap(count, vs, options, at_header);
    v.values.resize(count);
    decode_samples(data.data(), count, h.type, h.endian, v.values.data(), data_name,
                   h.encoding == Encoding::Gzip ? 0 : data_base);
  }
  flip_negative_axes(v, h.direction_sign);
  return v;
}

}  // namespace meshprep::io::volume_detail
