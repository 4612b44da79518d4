// The `isosurface` stage: a solid (a CSG tree, csg_tree.h, whose surface crossings on the grid
// lines are computed exactly; or a sampled volume, volume.h, whose trilinear interpolant is
// linear along them) into a closed, manifold, outward-oriented mesh with sharp features: exact
// tri-dexel Hermite data of the solid on a padded cubic grid, then Extended Marching Cubes
// (Kobbelt et al. 2001), with the parameters every grid extraction shares (extraction.h).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/csg_tree.h"
#include "pipeline/extraction.h"
#include "pipeline/volume.h"

#include <cstddef>
#include <memory>

namespace meshprep {

// The solid to extract: a CSG tree or a sampled volume (exactly one set).
struct Solid {
  std::shared_ptr<const CsgTree> csg;    // every mesh primitive's soup loaded
  std::shared_ptr<const Volume> volume;
  double iso = 0;                        // volume: the iso value
  bool inside_above = true;              // volume: the solid is {f > iso} (else {f < iso})
};

struct IsosurfaceStageParams : ExtractionParams {
  // `resolution` defaults to 0 here: automatic, 64 cells for a CSG input and the volume's own
  // sample spacing for a volume. Range 0 or [4, 2048].
  IsosurfaceStageParams() { resolution = 0; }
};

// Names, units, ranges and docs of IsosurfaceStageParams' fields (extract/params.cpp).
const ParamTable<IsosurfaceStageParams>& isosurface_stage_param_table();

struct IsosurfaceStageResult {
  Grid grid;
  std::size_t crossings = 0;
  std::size_t dexel_bytes = 0;
  double dexel_time_s = 0;
  IsosurfaceResult surface;
  double time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("grid", grid, "", "the grid");
    v("crossings", crossings, "", "tri-dexel crossings (Hermite samples)");
    v("dexel_bytes", dexel_bytes, "bytes", "memory of the tri-dexels");
    v("dexel_time_s", dexel_time_s, "s", "tri-dexels of the solid");
    v("surface", surface, "", "the Extended Marching Cubes extraction");
    v("time_s", time_s, "s", "wall time of the stage");
  }
};

// Replaces `mesh` by the surface of `solid`. The grid's cubic cells cover the solid's bounding box
// (the CSG tree's, or the volume's sample box) centred, padding_cells more on every side. Throws Error(InvalidJob) on bad params or a solid
// with neither CSG nor volume, Error(InvalidInput) on an invalid volume, Error(ResourceLimit)
// past the grid, crossing or face caps, Cancelled.
IsosurfaceStageResult isosurface(Mesh& mesh, const IsosurfaceStageParams& params, const Solid& solid, Context& ctx);

}  // namespace meshprep
