#include "pipeline/extract/dexel.h"

#include "pipeline/core/error.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace meshprep {

Grid make_grid(const Vec3& lo, const Vec3& hi, const GridParams& params) {
  if (params.max_resolution < 4 || params.max_resolution > 8192)
    throw Error(ExitCode::InvalidJob, "grid", "max_resolution must be in [4, 8192]");
  if (params.padding_cells < 1 || params.padding_cells > 16)
    throw Error(ExitCode::InvalidJob, "grid", "padding_cells must be in [1, 16]");
  if (!(params.voxel_size >= 0) || !std::isfinite(params.voxel_size))
    throw Error(ExitCode::InvalidJob, "grid", "voxel_size must be finite and >= 0");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || hi[a] < lo[a])
      throw Error(ExitCode::InvalidInput, "grid", "the bounding box is empty or not finite");
  const Vec3 size = hi - lo;
  const double longest = std::max({size[0], size[1], size[2]});
  if (!(longest > 0)) throw Error(ExitCode::InvalidInput, "grid", "the bounding box has zero size");

  Grid grid;
  if (params.voxel_size > 0) {
    grid.h = params.voxel_size;
  } else {
    if (params.resolution < 4 || params.resolution > params.max_resolution)
      throw Error(params.resolution > params.max_resolution ? ExitCode::ResourceLimit : ExitCode::InvalidJob, "grid.resolution",
                  "resolution " + std::to_string(params.resolution) + " is outside [4, " +
                      std::to_string(params.max_resolution) + "]");
    // resolution cells span the longest side plus the padding on both ends.
    const int inner = std::max(1, params.resolution - 2 * params.padding_cells);
    grid.h = longest / inner;
  }
  for (int a = 0; a < 3; ++a) {
    const double cells_inner = std::ceil(size[a] / grid.h - 1e-9);
    const double cells = std::max(1.0, cells_inner) + 2.0 * params.padding_cells;
    if (cells > params.max_resolution)
      throw Error(ExitCode::ResourceLimit, params.voxel_size > 0 ? "grid.voxel_size" : "grid.resolution",
                  "the grid would need " + std::to_string(static_cast<long long>(cells)) + " cells along axis " +
                      std::to_string(a) + ", over the cap of " + std::to_string(params.max_resolution));
    grid.n[a] = static_cast<int>(cells) + 1;
    // Centre the box in the grid.
    const double span = (grid.n[a] - 1) * grid.h;
    grid.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * span;
  }
  return grid;
}

TriDexel::TriDexel(const Grid& grid) : grid_(grid) {
  for (int a = 0; a < 3; ++a) offsets_[a].assign(line_count(a) + 1, 0);
}

bool TriDexel::inside(int a, std::size_t index, double s) const {
  const auto l = line(a, index);
  const auto it = std::lower_bound(l.begin(), l.end(), s, [](const Crossing& c, double v) { return c.s < v; });
  return ((it - l.begin()) & 1) != 0;
}

bool TriDexel::vertex_inside(int a, int i, int j, int k) const {
  const std::array<int, 3> v{i, j, k};
  return inside(a, line_index(a, v[axis_b(a)], v[axis_c(a)]), static_cast<double>(v[a]));
}

Vec3 TriDexel::point(int a, int ib, int ic, double s) const {
  Vec3 p = grid_.origin;
  p[a] += s * grid_.h;
  p[axis_b(a)] += ib * grid_.h;
  p[axis_c(a)] += ic * grid_.h;
  return p;
}

void TriDexel::build_axis(int a, const FillFn& fill, const Progress& progress, std::size_t max_crossings) {
  const int nb = grid_.n[axis_b(a)], nc = grid_.n[axis_c(a)];
  auto& off = offsets_[a];
  off.assign(line_count(a) + 1, 0);
  // One buffer per ic slab, concatenated afterwards in order.
  std::vector<std::vector<Crossing>> slabs(static_cast<std::size_t>(std::max(nc, 0)));
  const auto slab = [&](int ic) {
    auto& out = slabs[ic];
    for (int ib = 0; ib < nb; ++ib) {
      fill(ib, ic, out);
      off[line_index(a, ib, ic) + 1] = out.size();  // slab-local end, fixed up below
    }
  };
  if (progress) parallel_for_each_task(nc, slab, [&](int done) { progress((a + double(done) / nc) / 3); });
  else parallel_for_each_task(nc, slab);
  std::vector<std::size_t> first(slabs.size() + 1, 0);
  for (std::size_t ic = 0; ic < slabs.size(); ++ic) first[ic + 1] = first[ic] + slabs[ic].size();
  const std::size_t total = first.back();
  if (total > max_crossings)
    throw Error(ExitCode::ResourceLimit, "grid",
                "the surface crosses the grid " + std::to_string(total) + " times along axis " + std::to_string(a) +
                    ", over the cap of " + std::to_string(max_crossings));
  // Slabs concatenated in order, in parallel (each slab's lines are one contiguous offset range).
  crossings_[a] = make_buffer<Crossing>(total);
  count_[a] = total;
  Crossing* cr = crossings_[a].get();
  parallel_for_each_task(nc, [&](int ic) {
    std::copy(slabs[ic].begin(), slabs[ic].end(), cr + first[ic]);
    for (int ib = 0; ib < nb; ++ib) off[line_index(a, ib, ic) + 1] += first[ic];
    std::vector<Crossing>().swap(slabs[ic]);
  });
}

std::size_t TriDexel::memory_bytes() const {
  std::size_t bytes = 0;
  for (int a = 0; a < 3; ++a)
    bytes += offsets_[a].capacity() * sizeof(std::uint64_t) + count_[a] * sizeof(Crossing);
  return bytes;
}

}  // namespace meshprep
