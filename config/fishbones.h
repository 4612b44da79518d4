// The resample_blends stage's structured fields, read and described here: the "fishbones" list
// (ManualFishbone, pipeline/resample_blends.h; the checks are ManualFishbone::violation(), which
// the stage runs too) and the spelling "profile": {"radius": r} of a new fillet radius.
#pragma once

#include "config/validation.h"
#include "pipeline/resample_blends.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace meshprep::config {

// Reads `value` (at JSON Pointer `pointer`) into `out`; every problem goes to diag.
void read_fishbones(const nlohmann::json& value, const std::string& pointer, std::vector<ManualFishbone>& out, Diagnostics& diag);
// Its JSON Schema.
nlohmann::json fishbones_schema();

// The stage object with every "profile": {"radius": r} (the stage's and each fishbone's) spelled
// as "profile": "radius" plus "profile_radius": r; a malformed object goes to diag.
nlohmann::json profile_objects_spelled_out(const nlohmann::json& stage, const std::string& pointer, Diagnostics& diag);
// The schema of "profile": the table's string choice, or {"radius": r}.
nlohmann::json profile_schema(const nlohmann::json& choice);

}  // namespace meshprep::config
