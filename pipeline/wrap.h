// The `wrap` stage: any triangle mesh, however dirty (holes, self-intersections, overlapping
// parts, inner faces, flipped faces), becomes one closed, manifold, outward-oriented surface with
// sharp features: tri-dexels of the mesh on a grid around it (mesh_dexels, made consistent by a
// three-axis vote), then Extended Marching Cubes (isosurface.h).
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/soup.h"
#include "pipeline/dexel.h"
#include "pipeline/extraction.h"
#include "pipeline/isosurface.h"

#include <cstddef>

namespace meshprep {

struct MeshDexelStats {
  std::size_t triangles = 0;          // triangles projected (degenerate ones skipped)
  std::size_t raw_hits = 0;           // triangle / grid line intersections
  std::size_t crossings = 0;          // crossings kept (one per sign-change edge)
  std::size_t disagreeing_vertices = 0;  // grid vertices where one axis was outvoted
  std::size_t lines_rebuilt = 0;      // lines whose crossings did not already match the vote
  std::size_t synthesized = 0;        // sign-change edges without a hit (midpoint, axis normal)
  std::size_t dropped = 0;            // hits removed (no sign change on their edge, or not chosen)
  std::size_t memory_peak_bytes = 0;  // estimate: raw hits + vote bitsets + output
  double time_s = 0;
};

// Tri-dexels of a triangle soup on `grid`: each triangle is projected along every axis onto the
// grid lines it covers (exact edge tie rule: a line through a shared edge or vertex is counted by
// exactly one triangle of a consistent fan), s from the barycentric coordinates, the unit face
// normal. Inside rule per line: nonzero signed crossing count (the winding number along the
// line; overlapping parts are unions, inverted parts count), then the majority of the three
// lines through every grid vertex (holes and stray faces disturb only one axis locally), grid
// boundary outside. Every line is rebuilt to one crossing per voted sign-change edge: the hit
// that makes that transition on its own line (entering: the first, leaving: the last, so
// overlapping parts unite), else a hit oriented that way, else any hit in the edge (normal
// flipped), else the edge midpoint with the axis normal. Crossing tags are face regions.
// Throws Error(InvalidInput) on indices out of range, Error(ResourceLimit) past the dexel cap.
TriDexel mesh_dexels(const TriangleSoup& soup, const Grid& grid, MeshDexelStats* stats = nullptr);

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
};

// Replaces `mesh` by its wrap. The grid is make_grid's around the bbox, shifted by a fixed
// irrational fraction of a cell per axis so flat faces at the bbox do not lie on grid planes. Throws Error(InvalidJob) on bad params, Error(InvalidInput) on an
// empty mesh, Error(ResourceLimit) past the grid or face caps, Cancelled.
WrapResult wrap(Mesh& mesh, const WrapParams& params, Context& ctx);
// The same with a default Context (no log, progress, cancellation or reference; default_context.cpp).
WrapResult wrap(Mesh& mesh, const WrapParams& params = {});

}  // namespace meshprep
