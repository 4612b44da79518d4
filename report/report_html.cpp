// HTML rendering of the report: tables of the scalar values and inline SVG bar charts of the
// histograms (normal jump, normal deviation, triangle angles, valence). Pure string building;
// all report strings pass through html_escape, numbers through one formatter.
#include "report/report_html.h"

#include "report/json_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace meshprep::report {

using nlohmann::json;

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

std::string number(double x) {
  if (!std::isfinite(x)) return "&mdash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// Any JSON value as escaped display text.
std::string text(const json& v) {
  if (v.is_null()) return "&mdash;";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer() || v.is_number_unsigned()) return html_escape(json_text(v));
  if (v.is_number()) return number(v.get<double>());
  if (v.is_string()) return html_escape(v.get<std::string>());
  return html_escape(json_text(v));
}

const json* find(const json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

// Two-column table of an object's scalar members (nested objects and arrays are skipped).
std::string scalar_table(const json& obj) {
  std::string s = "<table class=\"kv\">";
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (it->is_object() || it->is_array()) continue;
    s += "<tr><th>" + html_escape(it.key()) + "</th><td>" + text(*it) + "</td></tr>";
  }
  return s + "</table>";
}

// Bar chart of `counts` (bar i covers [lo + i·w, lo + (i+1)·w)); labels in degrees or raw.
std::string svg_bars(const std::vector<double>& counts, const std::vector<std::string>& labels, const std::string& title,
                     const std::string& color) {
  const double width = 640, height = 200, left = 50, bottom = 30, top = 20;
  const double plot_w = width - left - 10, plot_h = height - bottom - top;
  const double peak = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
  std::string s = "<figure><svg class=\"hist\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(width) +
                  "\" height=\"" + number(height) + "\" viewBox=\"0 0 " + number(width) + " " + number(height) +
                  "\" role=\"img\" aria-label=\"" + html_escape(title) + "\">";
  s += "<line x1=\"" + number(left) + "\" y1=\"" + number(top + plot_h) + "\" x2=\"" + number(left + plot_w) + "\" y2=\"" +
       number(top + plot_h) + "\" stroke=\"#444\"/>";
  s += "<text x=\"4\" y=\"" + number(top + 4) + "\" class=\"ax\">" + number(peak) + "</text>";
  const double bar_w = counts.empty() ? 0 : plot_w / static_cast<double>(counts.size());
  const std::size_t label_every = std::max<std::size_t>(1, counts.size() / 12);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double h = peak > 0 ? plot_h * counts[i] / peak : 0;
    const double x = left + bar_w * static_cast<double>(i);
    if (h > 0) {
      s += "<rect x=\"" + number(x) + "\" y=\"" + number(top + plot_h - h) + "\" width=\"" + number(std::max(bar_w - 0.5, 0.5)) +
           "\" height=\"" + number(h) + "\" fill=\"" + color + "\"><title>" + html_escape(labels[i]) + ": " + number(counts[i]) +
           "</title></rect>";
    }
    if (i % label_every == 0)
      s += "<text x=\"" + number(x) + "\" y=\"" + number(height - 12) + "\" class=\"ax\">" + html_escape(labels[i]) + "</text>";
  }
  return s + "</svg><figcaption>" + html_escape(title) + "</figcaption></figure>";
}

// A report histogram {lo_deg, bin_width_deg, counts[, area_fractions]} as a bar chart.
std::string histogram_svg(const json* h, const std::string& title, const std::string& color, bool area = false) {
  if (!h || !h->is_object()) return "";
  const json* counts = find(*h, area ? "area_fractions" : "counts");
  if (!counts || !counts->is_array()) counts = find(*h, "counts");
  if (!counts || !counts->is_array()) return "";
  const double lo = h->value("lo_deg", 0.0), bw = h->value("bin_width_deg", 1.0);
  std::vector<double> values;
  std::vector<std::string> labels;
  // Trim trailing empty bins so a 0..180 range with everything under 12 deg stays readable.
  std::size_t n = counts->size();
  while (n > 1 && (*counts)[n - 1].is_number() && (*counts)[n - 1].get<double>() == 0) --n;
  for (std::size_t i = 0; i < n; ++i) {
    values.push_back((*counts)[i].is_number() ? (*counts)[i].get<double>() : 0.0);
    labels.push_back(number(lo + bw * static_cast<double>(i)) + "°");
  }
  return svg_bars(values, labels, title, color);
}

std::string section(const std::string& title, const std::string& body) {
  return body.empty() ? "" : "<section><h2>" + html_escape(title) + "</h2>" + body + "</section>";
}

std::string header_html(const json& r) {
  std::string s = "<header><h1>meshprep report";
  if (const json* job = find(r, "job")) {
    const json* name = job->is_object() ? find(*job, "name") : job;
    if (name) s += ": " + text(*name);
  }
  s += "</h1><p>";
  if (const json* tool = find(r, "tool")) {
    const json* version = tool->is_object() ? find(*tool, "version") : tool;
    s += "tool " + (version ? text(*version) : text(*tool));
  }
  if (const json* input = find(r, "input")) {
    const json* path = input->is_object() ? find(*input, "path") : input;
    s += " &middot; input <code>" + (path ? text(*path) : text(*input)) + "</code>";
  }
  if (const json* schema = find(r, "schema")) s += " &middot; schema " + text(*schema);
  return s + "</p></header>";
}

std::string gates_html(const json& r) {
  const json* gates = find(r, "gates");
  if (!gates || !gates->is_array() || gates->empty()) return "";
  std::size_t failed = 0;
  std::string rows;
  for (const json& g : *gates) {
    const bool passed = g.is_object() && g.value("passed", false);
    failed += !passed;
    rows += std::string("<tr class=\"") + (passed ? "pass" : "fail") + "\"><td>" + text(g.value("name", json())) + "</td><td>" +
            text(g.value("value", json())) + "</td><td>" + text(g.value("limit", json())) + "</td><td>" +
            (passed ? "pass" : "FAIL") + "</td></tr>";
  }
  std::string s = std::string("<p class=\"summary ") + (failed ? "fail" : "pass") + "\">" +
                  (failed ? std::to_string(failed) + " of " + std::to_string(gates->size()) + " gates failed"
                          : "all " + std::to_string(gates->size()) + " gates passed") +
                  "</p>";
  return s + "<table><tr><th>gate</th><th>value</th><th>limit</th><th>result</th></tr>" + rows + "</table>";
}

std::string normal_jump_html(const json& r) {
  const json* nj = find(r, "normal_jump");
  if (!nj) return "";
  std::string s = scalar_table(*nj);
  const char* names[2] = {"non_feature", "feature"};
  const char* titles[2] = {"Normal jump, non-feature edges (deg)", "Normal jump, feature edges (deg)"};
  for (int k = 0; k < 2; ++k) {
    const json* part = find(*nj, names[k]);
    if (!part) continue;
    s += "<div class=\"pair\">" + histogram_svg(find(*part, "histogram"), titles[k], k ? "#c0392b" : "#2471a3") +
         scalar_table(*part) + "</div>";
  }
  return s;
}

std::string deviation_html(const json& r) {
  const json* nd = find(r, "normal_deviation");
  if (!nd) return "";
  std::string s = "<div class=\"pair\">" +
                  histogram_svg(find(*nd, "histogram"), "Normal deviation, area fraction per bin (deg)", "#7d3c98", true) +
                  scalar_table(*nd) + "</div>";
  if (const json* by = find(*nd, "by_class"); by && by->is_object()) {
    s += "<table><tr><th>class</th><th>samples</th><th>mean</th><th>p95</th><th>max</th><th>&gt;5&deg;</th></tr>";
    for (auto it = by->begin(); it != by->end(); ++it) {
      const json& c = *it;
      s += "<tr><td>" + html_escape(it.key()) + "</td><td>" + text(c.value("samples", json())) + "</td><td>" +
           text(c.value("mean_deg", json())) + "</td><td>" + text(c.value("p95_deg", json())) + "</td><td>" +
           text(c.value("max_deg", json())) + "</td><td>" + text(c.value("area_fraction_over_5deg", json())) + "</td></tr>";
    }
    s += "</table>";
  }
  return s;
}

std::string triangle_html(const json& r) {
  const json* tq = find(r, "triangle_quality");
  if (!tq) return "";
  return "<div class=\"pair\">" + histogram_svg(find(*tq, "min_angle_histogram"), "Minimum angle per face (deg)", "#1e8449") +
         histogram_svg(find(*tq, "max_angle_histogram"), "Maximum angle per face (deg)", "#b9770e") + "</div>" +
         scalar_table(*tq);
}

std::string valence_html(const json& r) {
  const json* va = find(r, "valence");
  if (!va) return "";
  std::string s;
  const char* names[2] = {"interior_histogram", "boundary_histogram"};
  const char* titles[2] = {"Valence, interior vertices", "Valence, boundary vertices"};
  for (int k = 0; k < 2; ++k) {
    const json* h = find(*va, names[k]);
    if (!h || !h->is_object() || h->empty()) continue;
    std::vector<double> values;
    std::vector<std::string> labels;
    for (auto it = h->begin(); it != h->end(); ++it) {
      labels.push_back(it.key());
      values.push_back(it->is_number() ? it->get<double>() : 0.0);
    }
    s += svg_bars(values, labels, titles[k], "#566573");
  }
  return "<div class=\"pair\">" + s + "</div>" + scalar_table(*va);
}

// Any JSON value as a readable table: an object's members as rows (nested values as sub-tables),
// an array of objects as rows under the union of their keys (the first kMaxRows), other arrays
// as lists.
std::string value_html(const json& v, int depth = 0) {
  constexpr std::size_t kMaxRows = 50, kMaxList = 24;
  if (v.is_object()) {
    if (v.empty()) return "&mdash;";
    std::string s = "<table class=\"kv\">";
    for (auto it = v.begin(); it != v.end(); ++it) s += "<tr><th>" + html_escape(it.key()) + "</th><td>" + value_html(*it, depth + 1) + "</td></tr>";
    return s + "</table>";
  }
  if (!v.is_array()) return text(v);
  if (v.empty()) return "&mdash;";
  const bool rows = std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_object(); });
  if (!rows || depth > 3) {
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < kMaxList; ++i) s += (i ? ", " : "") + (v[i].is_structured() ? html_escape(json_text(v[i])) : text(v[i]));
    return v.size() > kMaxList ? s + ", &hellip; (" + std::to_string(v.size()) + " in all)" : s;
  }
  std::vector<std::string> keys;
  for (const json& e : v)
    for (auto it = e.begin(); it != e.end(); ++it)
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) keys.push_back(it.key());
  std::string s = "<table><tr>";
  for (const auto& k : keys) s += "<th>" + html_escape(k) + "</th>";
  s += "</tr>";
  for (std::size_t i = 0; i < v.size() && i < kMaxRows; ++i) {
    s += "<tr>";
    for (const auto& k : keys) s += "<td>" + (v[i].contains(k) ? value_html(v[i][k], depth + 1) : std::string()) + "</td>";
    s += "</tr>";
  }
  if (v.size() > kMaxRows) s += "<tr><td colspan=\"" + std::to_string(keys.size()) + "\">&hellip; " + std::to_string(v.size() - kMaxRows) + " more</td></tr>";
  return s + "</table>";
}

std::string stages_html(const json& r) {
  const json* stages = find(r, "stages");
  if (!stages || !stages->is_array() || stages->empty()) return "";
  std::string s = "<table><tr><th>#</th><th>type</th><th>time (s)</th><th>faces in</th><th>faces out</th><th>details</th></tr>";
  std::size_t i = 0;
  for (const json& st : *stages) {
    if (!st.is_object()) continue;
    std::string details;
    if (const json* d = find(st, "details"); d && d->is_object())
      details = "<details><summary>" + std::to_string(d->size()) + " values</summary>" + value_html(*d) + "</details>";
    s += "<tr><td>" + std::to_string(i++) + "</td><td>" + text(st.value("type", json())) + "</td><td>" +
         text(st.value("time_s", json())) + "</td><td>" + text(st.value("faces_in", json())) + "</td><td>" +
         text(st.value("faces_out", json())) + "</td><td class=\"details\">" + details + "</td></tr>";
  }
  return s + "</table>";
}

// The key figures of the input as loaded beside the output's.
std::string input_output_html(const json& r) {
  const json* in = find(r, "input_quality");
  if (!in || !in->is_object()) return "";
  const json empty = json::object();
  const json* topo = find(r, "topology");
  const json* tri = find(r, "triangle_quality");
  std::string s = "<table><tr><th></th><th>input</th><th>output</th></tr>";
  for (auto it = in->begin(); it != in->end(); ++it) {
    const json& section = tri && tri->contains(it.key()) ? *tri : (topo ? *topo : empty);
    const json out = section.contains(it.key()) ? section[it.key()] : json();
    const bool changed = out != *it;
    s += std::string("<tr") + (changed ? " class=\"changed\"" : "") + "><th>" + html_escape(it.key()) + "</th><td>" + text(*it) +
         "</td><td>" + text(out) + "</td></tr>";
  }
  return s + "</table>";
}

// Per region (CFD patch): faces and the quality figures, so one bad patch stands out.
std::string regions_html(const json& r) {
  const json* regions = find(r, "regions");
  if (!regions || !regions->is_array() || regions->empty()) return "";
  std::string s = "<table><tr><th>id</th><th>name</th><th>faces</th><th>min angle (&deg;)</th><th>normal deviation p95 (&deg;)</th>"
                  "<th>max (&deg;)</th><th>area &gt; 5&deg;</th></tr>";
  for (const json& g : *regions) {
    if (!g.is_object()) continue;
    s += "<tr><td>" + text(g.value("id", json())) + "</td><td>" + text(g.value("name", json())) + "</td><td>" +
         text(g.value("faces", json())) + "</td><td>" + text(g.value("min_angle_deg", json())) + "</td><td>" +
         text(g.value("normal_deviation_p95_deg", json())) + "</td><td>" + text(g.value("normal_deviation_max_deg", json())) +
         "</td><td>" + text(g.value("area_fraction_over_5deg", json())) + "</td></tr>";
  }
  return s + "</table>";
}

constexpr const char* kStyle =
    "body{font-family:system-ui,sans-serif;margin:2em;color:#222;max-width:1400px}"
    "h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}"
    "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ddd;padding:2px 8px;text-align:left;font-size:.9em}"
    "table.kv th{background:#f4f6f7;font-weight:normal}tr.fail td{background:#fadbd8}tr.changed td{font-weight:bold}tr.pass td{background:#d5f5e3}"
    ".summary{font-weight:bold;padding:.4em}.summary.fail{color:#922b21}.summary.pass{color:#1e8449}"
    ".pair{display:flex;flex-wrap:wrap;gap:1.5em;align-items:flex-start}figure{margin:0}"
    "figcaption{font-size:.85em;color:#555}.ax{font-size:10px;fill:#555}td.details{font-size:.85em}td.details table{margin:.2em 0}"
    "#view-canvas{width:960px;height:600px;max-width:100%;border:1px solid #ccc}.note{font-size:.85em;color:#555}"
    ".legend span{display:inline-block;vertical-align:middle;margin:0 .3em}.legend .ramp{width:160px;height:12px;"
    "background:linear-gradient(90deg,#0026ff,#ffffff,#ff2600)}.legend .ramp.inv{background:linear-gradient(90deg,#ff2600,#ffffff,#0026ff)}"
    ".legend .swatch{width:12px;height:12px}table.worst caption{text-align:left;font-weight:bold}";

}  // namespace

std::string render_report_html(const json& report, const std::string& view_html) {
  const json empty = json::object();
  const json& r = report.is_object() ? report : empty;
  std::string body = header_html(r);
  body += section("Quality gates", gates_html(r));
  body += section("The output mesh", view_html);
  body += section("Input and output", input_output_html(r));
  body += section("Regions", regions_html(r));
  if (const json* t = find(r, "topology")) body += section("Topology", scalar_table(*t));
  body += section("Normal jump", normal_jump_html(r));
  body += section("Normal deviation against the reference", deviation_html(r));
  if (const json* d = find(r, "distance")) body += section("Distance to the reference", scalar_table(*d));
  if (const json* e = find(r, "exact_deviation"))
    body += section("Normals and distance against the exact CSG surface", scalar_table(*e));
  body += section("Triangle quality", triangle_html(r));
  body += section("Valence", valence_html(r));
  body += section("Stages", stages_html(r));
  if (const json* t = find(r, "time_s")) body += "<p>quality report computed in " + text(*t) + " s</p>";
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>meshprep report</title><style>" +
         std::string(kStyle) + "</style></head><body>" + body + "</body></html>\n";
}

}  // namespace meshprep::report
