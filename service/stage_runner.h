// Runs one stage of a job on the mesh and returns what it achieved as JSON (the report's
// `stages[i].details`). The one place that maps a stage's Params type to its function.
#pragma once

#include "config/stages.h"
#include "pipeline/core/context.h"
#include "pipeline/core/mesh.h"

#include <nlohmann/json.hpp>

namespace meshprep::service {

nlohmann::json run_stage(const config::StageSpec& stage, Mesh& mesh, Context& ctx);

}  // namespace meshprep::service
