// Volume reading: format dispatch, the headerless raw reader, and the size checks and sample
// decoding shared by the NRRD and VTK readers. Sizes are validated before any allocation.
#include "io/volume_io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "io/detail/volume.h"

namespace meshprep::io {

std::size_t voxel_size(VoxelType type) {
  switch (type) {
    case VoxelType::U8:
    case VoxelType::I8: return 1;
    case VoxelType::U16:
    case VoxelType::I16: return 2;
    case VoxelType::U32:
    case VoxelType::I32:
    case VoxelType::F32: return 4;
    case VoxelType::F64: return 8;
  }
  return 1;
}

bool parse_voxel_type(std::string_view name, VoxelType& type) {
  static const std::pair<const char*, VoxelType> names[] = {
      {"uint8", VoxelType::U8},   {"uchar", VoxelType::U8},    {"int8", VoxelType::I8},
      {"char", VoxelType::I8},    {"uint16", VoxelType::U16},  {"ushort", VoxelType::U16},
      {"int16", VoxelType::I16},  {"short", VoxelType::I16},   {"uint32", VoxelType::U32},
      {"uint", VoxelType::U32},   {"int32", VoxelType::I32},   {"int", VoxelType::I32},
      {"float32", VoxelType::F32}, {"float", VoxelType::F32},  {"float64", VoxelType::F64},
      {"double", VoxelType::F64}};
  for (const auto& [n, t] : names)
    if (name == n) {
      type = t;
      return true;
    }
  return false;
}

bool parse_endian(std::string_view name, Endian& endian) {
  if (name == "little") endian = Endian::Little;
  else if (name == "big") endian = Endian::Big;
  else return false;
  return true;
}

namespace volume_detail {

std::uint64_t checked_voxel_count(const std::array<std::int64_t, 3>& sizes, const std::string& where) {
  std::uint64_t count = 1;
  for (int a = 0; a < 3; ++a) {
    if (sizes[a] < 1 || sizes[a] > INT_MAX)
      throw Error(ExitCode::InvalidInput, where,
                  "size " + std::to_string(sizes[a]) + " along axis " + std::to_string(a) + " is outside [1, " +
                      std::to_string(INT_MAX) + "]");
    const auto s = static_cast<std::uint64_t>(sizes[a]);
    if (count > UINT64_MAX / s / 8)
      throw Error(ExitCode::InvalidInput, where, "sizes overflow: the voxel count does not fit in 64 bits");
    count *= s;
  }
  return count;
}

void check_voxel_cap(std::uint64_t count, std::size_t voxel_bytes, const VolumeReadOptions& options,
                     const std::string& where) {
  if (count > options.max_voxels)
    throw Error(ExitCode::ResourceLimit, where,
                std::to_string(count) + " voxels, over max_voxels = " + std::to_string(options.max_voxels));
  if (count * voxel_bytes > options.max_file_bytes)
    throw Error(ExitCode::ResourceLimit, where,
                std::to_string(count * voxel_bytes) + " bytes of samples, over max_file_bytes = " +
                    std::to_string(options.max_file_bytes));
}

void check_geometry(const Vec3& spacing, const Vec3& origin, const std::string& where) {
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]))
      throw Error(ExitCode::InvalidInput, where,
                  "spacing along axis " + std::to_string(a) + " must be finite and > 0");
    if (!std::isfinite(origin[a])) throw Error(ExitCode::InvalidInput, where, "origin must be finite");
  }
}

namespace {

template <class U>
U load(const char* p, bool swap) {
  U u;
  std::memcpy(&u, p, sizeof(U));
  if (swap) {
    unsigned char b[sizeof(U)];
    std::memcpy(b, &u, sizeof(U));
    std::reverse(b, b + sizeof(U));
    std::memcpy(&u, b, sizeof(U));
  }
  return u;
}

template <class T, class U>
void decode_ints(const char* data, std::size_t count, bool swap, float* out) {
  for (std::size_t i = 0; i < count; ++i)
    out[i] = static_cast<float>(std::bit_cast<T>(load<U>(data + i * sizeof(U), swap)));
}

template <class T, class U>
void decode_floats(const char* data, std::size_t count, bool swap, float* out, const std::string& name,
                   std::uint64_t base) {
  for (std::size_t i = 0; i < count; ++i) {
    const T v = std::bit_cast<T>(load<U>(data + i * sizeof(U), swap));
    if (!std::isfinite(v) || std::abs(v) > static_cast<T>(std::numeric_limits<float>::max()))
      throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(base + i * sizeof(U)),
                  "sample " + std::to_string(i) + " is not a finite float");
    out[i] = static_cast<float>(v);
  }
}

}  // namespace

void decode_samples(const char* data, std::size_t count, VoxelType type, Endian endian, float* out,
                    const std::string& name, std::uint64_t base_offset) {
  const bool swap = (endian == Endian::Big) != (std::endian::native == std::endian::big);
  switch (type) {
    case VoxelType::U8: decode_ints<std::uint8_t, std::uint8_t>(data, count, false, out); break;
    case VoxelType::I8: decode_ints<std::int8_t, std::uint8_t>(data, count, false, out); break;
    case VoxelType::U16: decode_ints<std::uint16_t, std::uint16_t>(data, count, swap, out); break;
    case VoxelType::I16: decode_ints<std::int16_t, std::uint16_t>(data, count, swap, out); break;
    case VoxelType::U32: decode_ints<std::uint32_t, std::uint32_t>(data, count, swap, out); break;
    case VoxelType::I32: decode_ints<std::int32_t, std::uint32_t>(data, count, swap, out); break;
    case VoxelType::F32: decode_floats<float, std::uint32_t>(data, count, swap, out, name, base_offset); break;
    case VoxelType::F64: decode_floats<double, std::uint64_t>(data, count, swap, out, name, base_offset); break;
  }
}

void read_ascii_samples(TextScanner& s, std::size_t count, float* out, const std::string& name) {
  (void)name;
  std::size_t n = 0;
  while (n < count) {
    if (s.at_eol()) {
      if (!s.next_line())
        s.fail("the data ends after " + std::to_string(n) + " of " + std::to_string(count) + " values (truncated?)");
      continue;
    }
    const double v = s.read_double("sample value");
    if (std::abs(v) > std::numeric_limits<float>::max()) s.fail("sample value out of the float range");
    out[n++] = static_cast<float>(v);
  }
}

std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(ExitCode::InvalidInput, name, "is a directory");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(ExitCode::InvalidInput, name, "cannot open file for reading");
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ExitCode::InvalidInput, name, "cannot determine file size: " + ec.message());
  if (size > max_bytes)
    throw Error(ExitCode::ResourceLimit, name,
                "file is " + std::to_string(size) + " bytes, over max_file_bytes = " + std::to_string(max_bytes));
  std::string data(size, '\0');
  if (size > 0 && std::fread(data.data(), 1, size, f.get()) != size)
    throw Error(ExitCode::InvalidInput, name, "read error (file changed or I/O failure)");
  return data;
}

}  // namespace volume_detail

Volume read_volume_raw(const std::filesystem::path& path, std::array<int, 3> dims, Vec3 spacing, Vec3 origin,
                       VoxelType type, Endian endian, const VolumeReadOptions& options) {
  using namespace volume_detail;
  const std::string name = path.string();
  const std::uint64_t count = checked_voxel_count({dims[0], dims[1], dims[2]}, name);
  check_geometry(spacing, origin, name);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(ExitCode::InvalidInput, name, "is a directory");
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ExitCode::InvalidInput, name, "cannot determine file size: " + ec.message());
  const std::size_t vs = voxel_size(type);
  if (size != count * vs)
    throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(std::min(size, count * vs)),
                "the file has " + std::to_string(size) + " bytes, dims " + std::to_string(dims[0]) + "x" +
                    std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " of " + std::to_string(vs) +
                    "-byte voxels need " + std::to_string(count * vs));
  check_voxel_cap(count, vs, options, name);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(ExitCode::InvalidInput, name, "cannot open file for reading");
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  v.values.resize(count);
  // Decode in chunks: the file is never held in memory beside the samples.
  const std::size_t chunk_voxels = (std::size_t{4} << 20) / vs;
  std::string buf(chunk_voxels * vs, '\0');
  for (std::uint64_t done = 0; done < count;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_voxels, count - done));
    if (std::fread(buf.data(), 1, n * vs, f.get()) != n * vs)
      throw Error(ExitCode::InvalidInput, name + ": byte " + std::to_string(done * vs),
                  "read error (file changed or I/O failure)");
    decode_samples(buf.data(), n, type, endian, v.values.data() + done, name, done * vs);
    done += n;
  }
  return v;
}

namespace {

std::string lower_name(const std::filesystem::path& p) {
  std::string s = p.filename().string();
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

enum class Format { None, Nrrd, Vtk };

Format format_of(const std::filesystem::path& p) {
  const std::string s = lower_name(p);
  if (s.size() > 5 && (s.ends_with(".nrrd") || s.ends_with(".nhdr"))) return Format::Nrrd;
  if (s.size() > 4 && s.ends_with(".vtk")) return Format::Vtk;
  return Format::None;
}

[[noreturn]] void unsupported(const std::string& name) {
  throw Error(ExitCode::InvalidInput, name, "unsupported volume format (expected .nrrd .nhdr .vtk)");
}

}  // namespace

bool is_supported_volume_path(const std::filesystem::path& path) { return format_of(path) != Format::None; }

Volume read_volume(const std::filesystem::path& path, const VolumeReadOptions& options) {
  const Format f = format_of(path);
  if (f == Format::None) unsupported(path.string());
  const std::string bytes = volume_detail::read_file(path, options.max_file_bytes);
  if (f == Format::Vtk) return volume_detail::read_vtk(bytes, path.string(), options);
  const std::filesystem::path dir = path.parent_path();
  return volume_detail::read_nrrd(bytes, path.string(), options, &dir);
}

Volume read_volume_bytes(std::string_view bytes, const std::string& name, const VolumeReadOptions& options) {
  const Format f = format_of(name);
  if (f == Format::None) unsupported(name);
  if (bytes.size() > options.max_file_bytes)
    throw Error(ExitCode::ResourceLimit, name,
                "input is " + std::to_string(bytes.size()) + " bytes, over max_file_bytes = " +
                    std::to_string(options.max_file_bytes));
  if (f == Format::Vtk) return volume_detail::read_vtk(bytes, name, options);
  return volume_detail::read_nrrd(bytes, name, options, nullptr);
}

}  // namespace meshprep::io
