// libFuzzer entry for the mesh readers. MESHPREP_FUZZ_FORMAT picks the reader ("stl" ... or
// "gz": the first byte picks the inner format, the rest is read as a .gz file). Caps are small so
// a run explores parsing, not allocation; every meshprep::Error is an accepted outcome, anything
// else (crash, sanitizer report, other exception, hang) is a bug. What reaches a report must go
// into JSON as it is: region names and every error's place and reason are valid UTF-8 (the strict
// dump below throws otherwise).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "io/mesh_io.h"
#include "pipeline/core/error.h"

#include <nlohmann/json.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  meshprep::io::ReadOptions options;
  options.max_triangles = 1'000'000;
  options.max_file_bytes = 16u << 20;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::string name = "fuzz." MESHPREP_FUZZ_FORMAT;
  if (name == "fuzz.gz") {
    if (bytes.empty()) return 0;
    static const char* const inner[] = {"fuzz.stl.gz", "fuzz.obj.gz", "fuzz.ply.gz", "fuzz.off.gz"};
    name = inner[static_cast<unsigned char>(bytes[0]) % 4];
    bytes.remove_prefix(1);
  }
  try {
    meshprep::io::ReadInfo info;
    const meshprep::TriangleSoup soup = meshprep::io::read_mesh_bytes(bytes, name, options, &info);
    // What the rest of meshprep relies on: indices in range, regions consistent.
    for (std::uint32_t idx : soup.triangles)
      if (idx >= soup.vertex_count()) __builtin_trap();
    if (!soup.face_region.empty() && soup.face_region.size() != soup.triangle_count()) __builtin_trap();
    for (std::int32_t r : soup.face_region)
      if (r < 0 || static_cast<std::size_t>(r) >= soup.region_names.size()) __builtin_trap();
    (void)nlohmann::json(soup.region_names).dump();
  } catch (const meshprep::Error& e) {
    (void)nlohmann::json{{"where", e.where()}, {"reason", e.reason()}, {"message", e.what()}}.dump();
  }
  return 0;
}
