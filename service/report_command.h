// `meshprep report MESH [--reference REF]`: the quality report of a mesh outside any job.
#pragma once

#include "pipeline/core/context.h"

#include <nlohmann/json.hpp>

#include <string>

namespace meshprep::service {

struct ReportRequest {
  std::string mesh;
  std::string reference;  // empty: no normal deviation / distance sections
  std::string json_out;   // empty: not written to a file
  std::string html_out;   // empty: no HTML
};

// Computes the report; writes json_out/html_out atomically when given. Throws meshprep::Error.
nlohmann::json make_report(const ReportRequest& request, Context& ctx);

}  // namespace meshprep::service
