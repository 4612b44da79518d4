// The `isosurface` stage (isosurface.h): solid -> grid -> exact tri-dexels (CSG: csg_dexel.h,
// volume: volume_dexel.h) -> extract_isosurface (emc.h).
#include "pipeline/isosurface.h"

#include "pipeline/core/error.h"
#include "pipeline/core/timer.h"
#include "pipeline/csg.h"
#include "pipeline/extract/csg_dexel.h"
#include "pipeline/extract/dexel.h"
#include "pipeline/extract/emc.h"
#include "pipeline/extract/volume_dexel.h"

namespace meshprep {

IsosurfaceStageResult isosurface(Mesh& mesh, const IsosurfaceStageParams& params, const Solid& solid, Context& ctx) {
  check_params(isosurface_stage_param_table(), params, "isosurface");
  ctx.check_cancel();
  const Timer timer;
  IsosurfaceStageResult r;
  TriDexel dexels;
  // resolution 0 = automatic: 64 cells for CSG, the volume's own sample spacing for a volume.
  GridParams gp = grid_params(params);
  const bool automatic = params.resolution == 0 && params.voxel_size == 0;
  // The dexels (slab by slab) are the first half of the stage's progress, the extraction the second.
  const TriDexel::Progress dexel_progress = [&](double f) { ctx.progress("isosurface", 0.5 * f); };
  if (solid.csg) {
    if (automatic) gp.resolution = 64;
    const auto [lo, hi] = csg_bounds(*solid.csg);
    r.grid = make_grid(lo, hi, gp);
    dexels = csg_dexels(*solid.csg, r.grid, dexel_progress);
  } else if (solid.volume) {
    if (automatic) gp.voxel_size = volume_grid_params(*solid.volume).voxel_size;
    const auto [lo, hi] = volume_bounds(*solid.volume);
    r.grid = make_grid(lo, hi, gp);
    dexels = volume_dexels(*solid.volume, solid.iso, r.grid, solid.inside_above, dexel_progress);
  } else {
    throw Error(ExitCode::InvalidJob, "isosurface", "needs a CSG or volume input");
  }
  r.crossings = dexels.crossing_count();
  r.dexel_bytes = dexels.memory_bytes();
  r.dexel_time_s = timer.elapsed_s();
  ctx.log().info("isosurface: {} on a {}x{}x{} grid (cell {:g}): {} crossings in {:.3f} s", solid.csg ? "CSG" : "volume",
                 r.grid.n[0] - 1, r.grid.n[1] - 1, r.grid.n[2] - 1, r.grid.h, r.crossings, r.dexel_time_s);
  ctx.check_cancel();
  {
    const ProgressScope extraction(ctx, 0.5, 1.0);
    r.surface = extract_isosurface(dexels, emc_params(params), mesh, ctx);
  }
  r.time_s = timer.elapsed_s();
  return r;
}

}  // namespace meshprep
