// A self-contained HTML page of a whole report (inline CSS and SVG histograms, and the 3D view of
// the output mesh when the job made one; no external files): people look rather than read. Every string taken from
// the report is HTML-escaped; missing sections are skipped.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace meshprep::report {

// `view_html`: the 3D view's fragment (report_view.h), or a sentence saying why there is none;
// empty: no 3D section (a page made from a JSON report alone).
std::string render_report_html(const nlohmann::json& report, const std::string& view_html = {});

// &, <, >, ", ' escaped for use in HTML text and attribute values.
std::string html_escape(std::string_view text);

}  // namespace meshprep::report
