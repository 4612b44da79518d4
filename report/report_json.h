// The quality report as JSON (schema config/report.schema.json, "meshprep.report/1"). The job
// runner wraps this object into the full report (tool, job, input, stages, gates; job_report.h)
// and reads its keys for the quality gates, so key names are part of the contract. Non-finite
// numbers are written as null.
#pragma once

#include "pipeline/csg.h"
#include "pipeline/quality.h"

#include <nlohmann/json.hpp>

namespace meshprep::report {

// The report's "schema" value.
inline constexpr const char* kReportSchema = "meshprep.report/1";

// The JSON Schema of the report (config/report.schema.json, compiled in).
nlohmann::json report_schema();

// {topology, normal_jump, normal_deviation (null without reference), distance (null without
// reference), triangle_quality, valence, time_s}.
nlohmann::json quality_to_json(const QualityReport& report);

// The output against the exact CSG surface (the report's `exact_deviation`, CSG inputs only).
nlohmann::json exact_deviation_to_json(const CsgDeviation& deviation);

// A finite number, or null for NaN / infinity (JSON has neither).
nlohmann::json finite_or_null(double x);

}  // namespace meshprep::report
