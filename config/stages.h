// The stage registry of the job spec: each JSON `type` with its Params struct and the table
// that reads it. Adding a stage = one Params struct in pipeline/, one table here, one line in
// the variant, one visit case in service/stage_runner.cpp.
#pragma once

#include "config/validation.h"
#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/isosurface.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "pipeline/wrap.h"
#include "pipeline/quality.h"

#include <nlohmann/json.hpp>

#include <string>
#include <variant>
#include <vector>

namespace meshprep::config {

using StageParams = std::variant<CleanParams, FeaturesParams, DecimateParams, ResampleBlendsParams, RemeshParams, IsosurfaceStageParams,
                                 WrapParams>;

struct StageSpec {
  std::string type;     // the JSON `type`
  StageParams params;
  std::string pointer;  // JSON Pointer of the stage in the job ("/stages/0")
};

struct StageInfo {
  std::string type;
  std::string doc;
};

// All stage types the parser accepts, in the order of the docs.
const std::vector<StageInfo>& stage_catalogue();

// Read one element of `stages`; problems go to diag. Returns false if the stage is unusable.
bool parse_stage(const nlohmann::json& obj, const std::string& pointer, StageSpec& out, Diagnostics& diag);

// JSON Schema of one stage object per type (for job_schema()).
nlohmann::json stage_schemas();

// The quality section of the job (`quality`: report parameters).
void parse_quality(const nlohmann::json& obj, const std::string& pointer, QualityParams& out, Diagnostics& diag);
nlohmann::json quality_schema();

}  // namespace meshprep::config
