// Sampled-volume readers: headerless raw files, NRRD (attached .nrrd and detached .nhdr headers;
// raw, gzip and ascii encodings) and legacy VTK STRUCTURED_POINTS (ASCII and big-endian BINARY).
// Every header is validated before anything is allocated: voxel count capped, data size checked
// against the bytes present; bad input throws meshprep::Error(InvalidInput) naming the file, the
// line (header) or byte offset (data) and the reason.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "pipeline/core/mesh.h"
#include "pipeline/volume.h"

namespace meshprep::io {

enum class VoxelType { U8, I8, U16, I16, U32, I32, F32, F64 };
enum class Endian { Little, Big };

struct VolumeReadOptions {
  // Largest accepted voxel count; more -> Error(ResourceLimit). Default 2^31, range >= 1.
  std::uint64_t max_voxels = std::uint64_t{1} << 31;
  // Largest accepted file (or inflated gzip data) in bytes; more -> Error(ResourceLimit). Default 16 GiB.
  std::uint64_t max_file_bytes = std::uint64_t{16} << 30;
};

// Size of one voxel in bytes (1, 2, 4 or 8).
std::size_t voxel_size(VoxelType type);
// "uint8" "int8" "uint16" "int16" "uint32" "int32" "float32" "float64" (also "uchar" "char"
// "ushort" "short" "uint" "int" "float" "double"); false for anything else.
bool parse_voxel_type(std::string_view name, VoxelType& type);
// "little" / "big"; false for anything else.
bool parse_endian(std::string_view name, Endian& endian);

// A headerless file of dims[0]·dims[1]·dims[2] samples of `type`, x fastest. The file size must
// equal that product times the voxel size; dims >= 1, spacing finite > 0, origin finite
// (otherwise Error(InvalidInput)). Floating-point samples must be finite.
Volume read_volume_raw(const std::filesystem::path& path, std::array<int, 3> dims, Vec3 spacing, Vec3 origin,
                       VoxelType type, Endian endian = Endian::Little, const VolumeReadOptions& options = {});

// NRRD (.nrrd, .nhdr) or legacy VTK (.vtk) by extension (case-insensitive).
Volume read_volume(const std::filesystem::path& path, const VolumeReadOptions& options = {});
// Same from bytes in memory; `name` gives the format (by extension) and the name in messages. A
// NRRD header naming a detached data file is an error here (no file system access). For fuzzers.
Volume read_volume_bytes(std::string_view bytes, const std::string& name, const VolumeReadOptions& options = {});

// True for .nrrd .nhdr .vtk (case-insensitive).
bool is_supported_volume_path(const std::filesystem::path& path);

}  // namespace meshprep::io
