// The resample_blends stage's "fishbones" list (ManualFishbone, pipeline/resample_blends.h): a
// structured field the parameter table does not hold, read and described here; the checks are
// ManualFishbone::violation(), which the stage runs too.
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

}  // namespace meshprep::config
