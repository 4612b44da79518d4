// Internal interface between the volume dispatcher (volume_io.cpp) and the NRRD / VTK readers:
// size checks, sample decoding and the ascii number reader they share.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "io/detail/text_scanner.h"
#include "io/volume_io.h"
#include "pipeline/core/error.h"

namespace meshprep::io::volume_detail {

// Voxel count of `sizes` (each in [1, INT_MAX], product without 64-bit overflow), else
// Error(InvalidInput, where). The cap is checked separately (check_voxel_cap) so a header that
// promises more data than the file holds is reported as such.
std::uint64_t checked_voxel_count(const std::array<std::int64_t, 3>& sizes, const std::string& where);
// Error(ResourceLimit, where) when count > options.max_voxels or count·voxel bytes > max_file_bytes.
void check_voxel_cap(std::uint64_t count, std::size_t voxel_bytes, const VolumeReadOptions& options,
                     const std::string& where);
// Spacing finite > 0 and origin finite, else Error(InvalidInput, where).
void check_geometry(const Vec3& spacing, const Vec3& origin, const std::string& where);

// Decodes count samples of `type` from `data` (at least count·voxel_size bytes) into out.
// Non-finite floating-point samples: Error(InvalidInput, "<name>: byte <base + offset>").
void decode_samples(const char* data, std::size_t count, VoxelType type, Endian endian, float* out,
                    const std::string& name, std::uint64_t base_offset);
// Reads `count` whitespace-separated numbers starting at the scanner's current line (the
// scanner stands on the line before the first data line; lines may hold any number of values).
void read_ascii_samples(TextScanner& s, std::size_t count, float* out, const std::string& name);

// The whole file, capped at max_bytes (Error(ResourceLimit)), Error(InvalidInput) when unreadable.
std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes);

// Readers over an in-memory file. `dir` is the header's folder for detached NRRD data files
// (nullptr: reading from memory, a detached data file is an error).
Volume read_nrrd(std::string_view bytes, const std::string& name, const VolumeReadOptions& options,
                 const std::filesystem::path* dir);
Volume read_vtk(std::string_view bytes, const std::string& name, const VolumeReadOptions& options);

}  // namespace meshprep::io::volume_detail
