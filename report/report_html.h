// A self-contained HTML page of a whole report (inline CSS and SVG histograms, no scripts, no
// external files): people look at histograms rather than read them. Every string taken from
// the report is HTML-escaped; missing sections are skipped.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace meshprep::report {

std::string render_report_html(const nlohmann::json& report);

// &, <, >, ", ' escaped for use in HTML text and attribute values.
std::string html_escape(std::string_view text);

}  // namespace meshprep::report
