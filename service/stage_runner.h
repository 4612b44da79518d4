// Runs one stage of a job on the mesh and returns what it achieved as JSON (the report's
// `stages[i].details`). The one place that maps a stage's Params type to its function.
#pragma once

#include "config/stages.h"
#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"
#include "service/solid_input.h"

#include <nlohmann/json.hpp>

namespace meshprep::service {

// `solid` is the job's CSG or volume input (null for a mesh input); only `isosurface` reads it.
nlohmann::json run_stage(const config::StageSpec& stage, Mesh& mesh, Context& ctx, const SolidInput* solid = nullptr);

}  // namespace meshprep::service
