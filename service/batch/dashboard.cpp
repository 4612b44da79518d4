// The batch dashboard: one self-contained HTML page (inline CSS, inline SVG histograms, a few
// lines of inline script to sort the table) that an engineer opens in the morning: what failed,
// which bodies got worse than last night, and how the metrics spread across the dataset. The
// table is rendered in HTML, so the page shows every job even with scripts off.
#include "report/report_html.h"
#include "service/batch/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace meshprep::service::batch {

using report::html_escape;

namespace {

std::string num(double v, const char* f = "%.4g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

template <class T>
std::string cell(const std::optional<T>& v) {
  if (!v) return R"(<td data-v="">–</td>)";
  const std::string s = num(static_cast<double>(*v), "%.6g");
  return "<td data-v=\"" + s + "\">" + s + "</td>";
}

// Histogram of `values` as an inline SVG: 20 equal bins from min to max.
std::string histogram_svg(const std::string& title, const std::vector<double>& values) {
  constexpr int kBins = 20, kW = 320, kH = 120, kPad = 18;
  std::string svg = "<figure><figcaption>" + html_escape(title) + " (" + std::to_string(values.size()) + " jobs)</figcaption>";
  if (values.empty()) return svg + "<p class=\"none\">no values</p></figure>";
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it, hi = *hi_it, width = hi > lo ? (hi - lo) / kBins : 1.0;
  std::vector<int> counts(kBins, 0);
  for (double v : values) ++counts[std::min(kBins - 1, static_cast<int>((v - lo) / width))];
  const int peak = *std::max_element(counts.begin(), counts.end());
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(kW) + "\" height=\"" + std::to_string(kH + kPad) +
         "\" role=\"img\">";
  const double bar = static_cast<double>(kW) / kBins;
  for (int b = 0; b < kBins; ++b) {
    if (!counts[b]) continue;
    const double h = static_cast<double>(kH) * counts[b] / peak;
    svg += "<rect x=\"" + num(b * bar + 1, "%.1f") + "\" y=\"" + num(kH - h, "%.1f") + "\" width=\"" + num(bar - 2, "%.1f") +
           "\" height=\"" + num(h, "%.1f") + "\"><title>" + num(lo + b * width) + " – " + num(lo + (b + 1) * width) + ": " +
           std::to_string(counts[b]) + "</title></rect>";
  }
  svg += "<text x=\"0\" y=\"" + std::to_string(kH + 14) + "\">" + num(lo) + "</text>";
  svg += "<text x=\"" + std::to_string(kW) + "\" y=\"" + std::to_string(kH + 14) + "\" text-anchor=\"end\">" + num(hi) + "</text>";
  return svg + "</svg></figure>";
}

template <class F>
std::vector<double> collect(const std::vector<SummaryRow>& rows, F get) {
  std::vector<double> out;
  for (const auto& r : rows)
    if (auto v = get(r); v && std::isfinite(*v)) out.push_back(*v);
  return out;
}

std::string status_counts(const std::vector<SummaryRow>& rows) {
  std::map<std::string, int> n;
  for (const auto& r : rows) ++n[r.status];
  std::string out = "<p class=\"counts\">" + std::to_string(rows.size()) + " jobs:";
  for (const auto& [status, count] : n)
    out += " <span class=\"status-" + html_escape(status) + "\">" + std::to_string(count) + " " + html_escape(status) + "</span>";
  return out + "</p>";
}

std::string comparison_section(const Comparison& c) {
  if (!c.has_previous) return "<section id=\"changes\"><h2>Change against the previous batch</h2><p>No previous summary.</p></section>";
  std::string out = "<section id=\"changes\"><h2>Change against the previous batch</h2><p>Previous: " + html_escape(c.previous) +
                    ". " + std::to_string(c.worse.size()) + " worse, " + std::to_string(c.improved) + " better, " +
                    std::to_string(c.unchanged) + " unchanged, " + std::to_string(c.added) + " new, " +
                    std::to_string(c.removed) + " gone.</p>";
  if (c.worse.empty()) return out + "<p>No job got worse.</p></section>";
  out += "<table id=\"worse\"><thead><tr><th>job</th><th>what got worse</th></tr></thead><tbody>";
  for (const auto& w : c.worse) {
    std::string reasons;
    for (const auto& r : w.reasons) reasons += (reasons.empty() ? "" : "; ") + r;
    out += "<tr class=\"worse\"><td>" + html_escape(w.name) + "</td><td>" + html_escape(reasons) + "</td></tr>";
  }
  return out + "</tbody></table></section>";
}

std::string job_table(const std::vector<SummaryRow>& rows) {
  static const char* headers[][2] = {
      {"job", "str"}, {"status", "str"}, {"exit", "num"}, {"wall s", "num"}, {"RSS MiB", "num"}, {"faces in", "num"},
      {"faces out", "num"}, {"p95 normal dev deg", "num"}, {"min angle deg", "num"}, {"Hausdorff rel", "num"},
      {"closed", "str"}, {"error", "str"}};
  std::string out = "<section><h2>Jobs</h2><table id=\"jobs\"><thead><tr>";
  for (const auto& h : headers) out += std::string("<th data-type=\"") + h[1] + "\">" + h[0] + "</th>";
  out += "</tr></thead><tbody>";
  for (const auto& r : rows) {
    const std::string status = r.status == "skipped" && !r.result_status.empty() ? r.status + " (" + r.result_status + ")" : r.status;
    out += "<tr class=\"job status-" + html_escape(r.status) + "\"><td data-v=\"" + html_escape(r.name) + "\" title=\"" +
           html_escape(r.input) + "\">" + html_escape(r.name) + "</td><td data-v=\"" + html_escape(status) + "\">" +
           html_escape(status) + "</td>";
    out += cell(std::optional<double>(r.exit_code)) + cell(std::optional<double>(r.wall_s)) +
           cell(std::optional<double>(r.max_rss_mb)) + cell(r.faces_in) + cell(r.faces_out) +
           cell(r.normal_deviation_p95_deg) + cell(r.min_angle_deg) + cell(r.hausdorff_rel);
    const std::string closed = r.closed ? (*r.closed ? "closed" : "open") : "–";
    out += "<td data-v=\"" + closed + "\">" + closed + "</td><td data-v=\"" + html_escape(r.error) + "\">" + html_escape(r.error) +
           "</td></tr>";
  }
  return out + "</tbody></table></section>";
}

constexpr const char* kStyle = R"(<style>
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;margin:.5em 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}
td:first-child,td:nth-child(2),td:last-child,th{text-align:left}
th{background:#eee;cursor:pointer;user-select:none}
th.asc::after{content:" ▲"} th.desc::after{content:" ▼"}
tr.status-failed td,tr.status-crashed td,tr.status-oom td,tr.status-timeout td{background:#fde2e2}
tr.status-gates_failed td{background:#fff3cd}
tr.worse td{background:#fde2e2}
.histograms{display:flex;flex-wrap:wrap;gap:1.5em}
figure{margin:0} rect{fill:#4a7ab5} text{font-size:11px;fill:#555}
span[class^=status-]{margin-left:.6em}
</style>)";

// Sorts #jobs by the clicked column (numbers numerically, empty cells last); marks the page
// ready so a headless check can tell the script ran to its end.
constexpr const char* kScript = R"(<script>
(function () {
  var table = document.getElementById("jobs");
  var heads = table.tHead.rows[0].cells;
  function key(row, i, numeric) {
    var v = row.cells[i].getAttribute("data-v");
    if (!numeric) return v;
    return v === "" ? NaN : parseFloat(v);
  }
  function sortBy(i) {
    var th = heads[i], numeric = th.getAttribute("data-type") === "num";
    var asc = !th.classList.contains("asc");
    for (var k = 0; k < heads.length; k++) heads[k].classList.remove("asc", "desc");
    th.classList.add(asc ? "asc" : "desc");
    var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = key(a, i, numeric), y = key(b, i, numeric);
      if (numeric) {
        if (isNaN(x)) return isNaN(y) ? 0 : 1;
        if (isNaN(y)) return -1;
        return asc ? x - y : y - x;
      }
      return asc ? x.localeCompare(y) : y.localeCompare(x);
    });
    rows.forEach(function (r) { body.appendChild(r); });
  }
  for (var i = 0; i < heads.length; i++) heads[i].addEventListener("click", sortBy.bind(null, i));
  document.body.setAttribute("data-rows", String(table.tBodies[0].rows.length));
  document.body.setAttribute("data-ready", "1");
})();
</script>)";

}  // namespace

std::string render_dashboard(const std::vector<SummaryRow>& rows, const Comparison& comparison, const std::string& title) {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
                     "</title>" + kStyle + "</head><body><h1>" + html_escape(title) + "</h1>";
  page += status_counts(rows);
  page += comparison_section(comparison);
  page += "<section><h2>Across jobs</h2><div class=\"histograms\">";
  page += histogram_svg("p95 normal deviation (deg)", collect(rows, [](const SummaryRow& r) { return r.normal_deviation_p95_deg; }));
  page += histogram_svg("min angle (deg)", collect(rows, [](const SummaryRow& r) { return r.min_angle_deg; }));
  page += histogram_svg("Hausdorff (relative)", collect(rows, [](const SummaryRow& r) { return r.hausdorff_rel; }));
  page += histogram_svg("wall time (s)", collect(rows, [](const SummaryRow& r) {
                          return r.status == "skipped" ? std::nullopt : std::optional<double>(r.wall_s);
                        }));
  page += "</div></section>";
  page += job_table(rows);
  page += kScript;
  return page + "</body></html>\n";
}

}  // namespace meshprep::service::batch
