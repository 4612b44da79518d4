// The job's `isosurface` stage: a solid input (CSG: exact tri-dexels, csg.h; sampled volume:
// volume.h) on a padded cubic grid, extracted by Extended Marching Cubes (isosurface.h), with the
// parameters every grid extraction shares (extraction.h).
#pragma once

#include "pipeline/extraction.h"

namespace meshprep {

struct IsosurfaceStageParams : ExtractionParams {
  // `resolution` defaults to 0 here: automatic, 64 cells for a CSG input and the volume's own
  // sample spacing for a volume. Range 0 or [4, 2048].
  IsosurfaceStageParams() { resolution = 0; }
};

// Names, units, ranges and docs of IsosurfaceStageParams' fields (extract/params.cpp).
const ParamTable<IsosurfaceStageParams>& isosurface_stage_param_table();

}  // namespace meshprep
