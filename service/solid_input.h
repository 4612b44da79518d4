// Solid inputs of a job — a CSG tree (`input.csg`) or a sampled volume (`input.volume`) — and
// the `isosurface` stage that turns them into a mesh. Loading reads every file the solid names
// (CSG mesh primitives, the volume) and records them for the report and the job hash.
#pragma once

#include "config/job_spec.h"
#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "pipeline/csg_tree.h"
#include "pipeline/isosurface_stage.h"
#include "pipeline/volume.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace meshprep::service {

struct SolidInput {
  std::shared_ptr<const CsgTree> csg;   // every mesh primitive loaded
  std::shared_ptr<const Volume> volume;
  double iso = 0;
  bool inside_above = true;
  nlohmann::json info;                  // the report's "input"
  std::string sha256;                   // over the files read (empty when none)
};

bool has_solid_input(const config::JobSpec& spec);
// SHA-256 identifying the job's input files, as the job hash uses it: the mesh's or volume's
// bytes; for CSG the digests of its mesh primitives in order ("" when it names no file).
std::string input_sha256(const config::JobSpec& spec);
SolidInput load_solid(const config::JobSpec& spec, Context& ctx);

struct IsosurfaceStageResult {
  Grid grid;
  std::size_t crossings = 0;    // tri-dexel crossings (Hermite samples)
  std::size_t dexel_bytes = 0;  // memory of the tri-dexels
  double dexel_time_s = 0;
  IsosurfaceResult surface;
  double time_s = 0;
};

// The isosurface stage: tri-dexels of the solid on the grid, then Extended Marching Cubes into
// `mesh` (replaced).
IsosurfaceStageResult run_isosurface(const IsosurfaceStageParams& params, const SolidInput& solid, Mesh& mesh,
                                     Context& ctx);

}  // namespace meshprep::service
