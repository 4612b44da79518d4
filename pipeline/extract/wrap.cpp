// The `wrap` stage (wrap.h): bbox -> grid -> mesh_dexels -> extract_isosurface.
#include "pipeline/wrap.h"

#include "pipeline/core/error.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/timer.h"
#include "pipeline/extract/emc.h"
#include "pipeline/extract/mesh_dexel.h"

#include <algorithm>
#include <limits>

namespace meshprep {
namespace {

// The input as to_soup gives it (deleted elements skipped, order kept), copied in parallel when
// nothing is deleted (a mesh fresh from a reader).
TriangleSoup input_soup(const Mesh& mesh) {
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
  const bool deleted = parallel_reduce_range(std::max(nv, nf), false, [&](std::size_t b, std::size_t e) {
    bool d = false;
    for (std::size_t i = b; i < e; ++i)
      d |= (i < nv && mesh.status(VertexHandle(int(i))).deleted()) || (i < nf && mesh.status(FaceHandle(int(i))).deleted());
    return d;
  }, [](bool x, bool y) { return x || y; });
  if (deleted) return to_soup(mesh);
  // Reserved, marked for huge pages while untouched, then sized (first-touch faults in 2 MiB).
  TriangleSoup soup;
  soup.positions.reserve(3 * nv);
  soup.triangles.reserve(3 * nf);
  soup.face_region.reserve(nf);
  hint_huge_pages(soup.positions.data(), 3 * nv * sizeof(double));
  hint_huge_pages(soup.triangles.data(), 3 * nf * sizeof(std::uint32_t));
  hint_huge_pages(soup.face_region.data(), nf * sizeof(std::int32_t));
  soup.positions.resize(3 * nv);
  soup.triangles.resize(3 * nf);
  soup.face_region.resize(nf);
  parallel_for_each_index(nv, [&](std::size_t v) {
    const Vec3& q = mesh.point(VertexHandle(int(v)));
    for (int a = 0; a < 3; ++a) soup.positions[3 * v + a] = q[a];
  });
  OpenMesh::FPropHandleT<int> region;
  const bool has_region = mesh.get_property_handle(region, kFaceRegion);
  parallel_for_each_index(nf, [&](std::size_t f) {
    const FaceHandle fh{int(f)};
    std::size_t k = 3 * f;
    for (auto v : mesh.fv_range(fh)) soup.triangles[k++] = static_cast<std::uint32_t>(v.idx());
    soup.face_region[f] = has_region ? mesh.property(region, fh) : 0;
  });
  soup.region_names = region_names(mesh);
  return soup;
}

}  // namespace

WrapResult wrap(Mesh& mesh, const WrapParams& params, Context& ctx) {
  check_params(wrap_param_table(), params, "wrap");
  ctx.check_cancel();
  const Timer timer;
  WrapResult res;
  IsosurfaceParams ip = emc_params(params);
  ip.consistent_dexels = true;  // mesh_dexels rebuilds every line to the voted signs

  TriangleSoup soup = input_soup(mesh);
  res.faces_in = soup.triangle_count();
  if (soup.triangle_count() == 0) throw Error(ExitCode::InvalidInput, "wrap", "the mesh has no faces");
  if (!params.keep_regions) soup.face_region.clear();
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (std::size_t v = 0; v < soup.vertex_count(); ++v)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], soup.positions[3 * v + a]), hi[a] = std::max(hi[a], soup.positions[3 * v + a]);
  Grid grid = make_grid(lo, hi, grid_params(params));
  // make_grid puts the bbox faces of the longest axis on grid planes; flat faces there (a print
  // bed, a CAD block) would put crossings on grid vertices (clamped edge points, slivers). Shift
  // by fractions of a cell no dyadic or decimal coordinate hits (within the padding).
  static constexpr double kShift[3] = {0.3183098861837907, 0.2718281828459045, 0.1414213562373095};
  for (int a = 0; a < 3; ++a) grid.origin[a] -= kShift[a] * grid.h;
  res.grid_vertices = grid.n;
  res.voxel_size = grid.h;
  ctx.check_cancel();
  ctx.progress("wrap", 0.05);

  TriDexel dexels = mesh_dexels(soup, grid, &res.dexels, [&](double f) { ctx.progress("wrap", 0.05 + 0.35 * f); });
  res.time_dexels_s = res.dexels.time_s;
  ctx.check_cancel();
  ctx.progress("wrap", 0.4);
  const std::vector<std::string> names = soup.region_names;
  soup = TriangleSoup();

  // The input is in `soup` no more: extract straight into `mesh` (OpenMesh has no move).
  {
    const ProgressScope extraction(ctx, 0.4, 1.0);
    res.surface = extract_isosurface(dexels, ip, mesh, ctx);
  }
  if (params.keep_regions) region_names(mesh) = names;
  res.faces_out = mesh.n_faces();
  res.vertices_out = mesh.n_vertices();
  res.time_s = timer.elapsed_s();
  ctx.log().info("wrap: {} faces -> {} faces on a {}x{}x{} grid (h = {:.4g}), {} lines rebuilt, {} synthesized crossings, {:.3f} s",
                 res.faces_in, res.faces_out, grid.n[0], grid.n[1], grid.n[2], grid.h, res.dexels.lines_rebuilt,
                 res.dexels.synthesized, res.time_s);
  return res;
}

}  // namespace meshprep
