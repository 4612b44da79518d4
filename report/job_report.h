// The job's own sections of the full report (beside the quality report, report_json.h): one
// entry per stage run and the faces per region. The job runner (service/job_runner.cpp)
// assembles the report from these; key names are part of the contract (config/report.schema.json).
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/quality.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace meshprep::report {

// One element of `stages`: {type, time_s, faces_in, faces_out, details} (`details`: what the
// stage achieved, its Result as JSON).
nlohmann::json stage_entry(const std::string& type, double time_s, std::size_t faces_in, std::size_t faces_out,
                           nlohmann::json details);

// `regions`: [{id, name, faces, min_angle_deg, normal_deviation_p95_deg, normal_deviation_max_deg,
// area_fraction_over_5deg}] per region (CFD patch) of the mesh, so a region that lost all its
// faces, or one much worse than the rest, is visible (the quality figures from `quality`).
nlohmann::json region_summary(const Mesh& mesh, const std::vector<RegionQuality>& quality = {});

}  // namespace meshprep::report
