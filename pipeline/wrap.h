// The `wrap` stage: any triangle mesh, however dirty (holes, self-intersections, overlapping
// parts, inner faces, flipped faces), becomes one closed, manifold, outward-oriented surface with
// sharp features: tri-dexels of the mesh on a grid around it (triangles projected onto the grid
// lines, made consistent by a three-axis inside vote), then Extended Marching Cubes (Kobbelt et
// al. 2001), with the parameters every grid extraction shares (extraction.h).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/extraction.h"

#include <array>
#include <cstddef>

namespace meshprep {

// What the projection of the mesh onto the grid lines did (WrapResult::dexels).
struct MeshDexelStats {
  std::size_t triangles = 0;
  std::size_t raw_hits = 0;
  std::size_t crossings = 0;
  std::size_t disagreeing_vertices = 0;
  std::size_t lines_rebuilt = 0;
  std::size_t synthesized = 0;
  std::size_t dropped = 0;
  std::size_t memory_peak_bytes = 0;
  double time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("triangles", triangles, "", "triangles projected (degenerate ones skipped)");
    v("raw_hits", raw_hits, "", "triangle / grid line intersections");
    v("crossings", crossings, "", "crossings kept (one per sign-change edge)");
    v("disagreeing_vertices", disagreeing_vertices, "", "grid vertices where one axis was outvoted");
    v("lines_rebuilt", lines_rebuilt, "", "lines whose crossings did not already match the vote");
    v("synthesized", synthesized, "", "sign-change edges without a hit (midpoint, axis normal)");
    v("dropped", dropped, "", "hits removed (no sign change on their edge, or not chosen)");
    v("memory_peak_bytes", memory_peak_bytes, "bytes", "estimate: raw hits + vote bitsets + output");
    v("time_s", time_s, "s", "tri-dexel construction");
  }
};

// Grid and extraction parameters: see ExtractionParams (resolution 128 by default).
struct WrapParams : ExtractionParams {
  // Keep the input's face regions (each output face takes the region of the input face hit
  // at one of its edge points; names kept). false: one region. Default true.
  bool keep_regions = true;
};

// Names, units, ranges and docs of WrapParams' fields (extract/params.cpp).
const ParamTable<WrapParams>& wrap_param_table();

struct WrapResult {
  std::size_t faces_in = 0, faces_out = 0, vertices_out = 0;
  std::array<int, 3> grid_vertices{0, 0, 0};
  double voxel_size = 0;
  MeshDexelStats dexels;
  IsosurfaceResult surface;
  double time_dexels_s = 0, time_s = 0;

  // The report's fields (pipeline/core/results.h): v(name, value, unit, doc) once per member.
  template <class V>
  void fields(V&& v) const {
    v("faces_in", faces_in, "", "faces before the stage");
    v("faces_out", faces_out, "", "faces after the stage");
    v("vertices_out", vertices_out, "", "vertices after the stage");
    v("grid_vertices", grid_vertices, "", "grid vertices per axis");
    v("voxel_size", voxel_size, "input units", "cell size");
    v("dexels", dexels, "", "tri-dexels of the input");
    v("surface", surface, "", "the Extended Marching Cubes extraction");
    v("time_dexels_s", time_dexels_s, "s", "tri-dexels");
    v("time_s", time_s, "s", "wall time of the stage");
  }
};

// Replaces `mesh` by its wrap. The grid's cubic cells cover the bbox centred, padding_cells more
// on every side, shifted by a fixed irrational fraction of a cell per axis so flat faces at the
// bbox do not lie on grid planes. Throws Error(InvalidJob) on bad params, Error(InvalidInput) on
// an empty mesh, Error(ResourceLimit) past the grid or face caps, Cancelled.
WrapResult wrap(Mesh& mesh, const WrapParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
WrapResult wrap(Mesh& mesh, const WrapParams& params = {});

}  // namespace meshprep
