// libFuzzer target for the volume readers (NRRD, and legacy VTK when the input starts with
// "# vtk") and volume_dexels on what they return. Caps are small so a run explores parsing, not
// allocation; every meshprep::Error is an accepted outcome, anything else (crash, sanitizer
// report, other exception, hang) is a bug. Checked after a successful read: the sample count
// matches dims, samples are finite; and for small volumes the dexel invariants (sorted, even
// count per line, unit normals, vertex signs equal on all three axes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/volume_io.h"
#include "pipeline/core/error.h"
#include "pipeline/extract/volume_dexel.h"

namespace {

void check_dexels(const meshprep::Volume& v) {
  using namespace meshprep;
  float lo = v.values[0], hi = v.values[0];
  for (float x : v.values) lo = std::min(lo, x), hi = std::max(hi, x);
  const auto box = volume_bounds(v);
  GridParams gp = volume_grid_params(v);
  gp.max_resolution = 64;
  const Grid grid = make_grid(box.first, box.second, gp);
  const TriDexel d = volume_dexels(v, 0.5 * (double(lo) + double(hi)), grid);
  for (int a = 0; a < 3; ++a)
    for (std::size_t l = 0; l < d.line_count(a); ++l) {
      const auto line = d.line(a, l);
      if (line.size() % 2) __builtin_trap();
      for (std::size_t i = 0; i < line.size(); ++i) {
        if (!std::isfinite(line[i].s) || std::abs(line[i].normal.norm() - 1) > 1e-6) __builtin_trap();
        if (i && line[i].s < line[i - 1].s) __builtin_trap();
      }
    }
  for (int k = 0; k < grid.n[2]; ++k)
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) {
        const bool x = d.vertex_inside(0, i, j, k);
        if (x != d.vertex_inside(1, i, j, k) || x != d.vertex_inside(2, i, j, k)) __builtin_trap();
      }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  meshprep::io::VolumeReadOptions options;
  options.max_voxels = 1u << 22;
  options.max_file_bytes = 16u << 20;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const char* name = bytes.starts_with("# vtk") ? "fuzz.vtk" : "fuzz.nrrd";
  try {
    const meshprep::Volume v = meshprep::io::read_volume_bytes(bytes, name, options);
    if (v.values.size() != v.voxel_count()) __builtin_trap();
    for (float x : v.values)
      if (!std::isfinite(x)) __builtin_trap();
    if (v.voxel_count() <= 4096 && v.dims[0] >= 2 && v.dims[1] >= 2 && v.dims[2] >= 2) check_dexels(v);
  } catch (const meshprep::Error&) {
  }
  return 0;
}
