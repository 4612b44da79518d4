// The batch dashboard: one self-contained HTML page (inline CSS, inline SVG histograms, a few
// lines of inline script to sort the table) that an engineer opens in the morning: what failed,
// what looks wrong (values outside the batch's usual range, failed gates: metrics.h), which
// bodies got worse than last night, and how the metrics spread across the dataset. Each job
// links to its reports and log by paths relative to the page, so the folder can be moved or
// served as it is. The table is rendered in HTML, so the page shows every job with scripts off.
#include "report/report_html.h"
#include "service/batch/histogram.h"
#include "service/batch/metrics.h"
#include "service/batch/summary.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

namespace meshprep::service::batch {

namespace fs = std::filesystem;
using report::html_escape;

namespace {

std::string num(double v, const char* f = "%.10g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A file's address relative to the page, percent-encoded (RFC 3986: unreserved characters and
// '/' stay), so a link works from wherever the folder is opened or served.
std::string href(const std::string& file, const fs::path& page_dir) {
  const std::string rel = fs::path(file).lexically_relative(page_dir).generic_string();
  std::string out;
  for (unsigned char c : rel.empty() ? file : rel) {
    const bool keep = std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    char escaped[4];
    std::snprintf(escaped, sizeof escaped, "%%%02X", static_cast<unsigned>(c));
    out += keep ? std::string(1, static_cast<char>(c)) : std::string(escaped);
  }
  return html_escape(out);
}

std::string link(const std::string& file, const fs::path& page_dir, const std::string& label, const char* cls) {
  return "<a class=\"" + std::string(cls) + "\" href=\"" + href(file, page_dir) + "\">" + html_escape(label) + "</a>";
}

std::string marker(const std::string& why) { return "<span class=\"flag\" title=\"" + html_escape(why) + "\">⚠</span>"; }

std::string comparison_sign(const std::string& c) {
  if (c == "<=") return "≤";
  if (c == ">=") return "≥";
  return c == "== true" ? "=" : c;
}

std::string threshold(const SummaryGate& g) { return comparison_sign(g.comparison) + " " + gate_value_text(g.limit); }

std::string status_counts(const std::vector<SummaryRow>& rows, std::size_t flagged) {
  std::map<std::string, int> n;
  for (const auto& r : rows) ++n[r.status];
  std::string out = "<p class=\"counts\">" + std::to_string(rows.size()) + " jobs:";
  for (const auto& [status, count] : n)
    out += " <span class=\"status-" + html_escape(status) + "\">" + std::to_string(count) + " " + html_escape(status) + "</span>";
  return out + " <span class=\"flagged\">" + std::to_string(flagged) + " flagged</span></p>";
}

std::string flagged_section(const std::vector<SummaryRow>& rows, const std::vector<std::vector<RowFlag>>& flags,
                            const std::vector<Fence>& fences) {
  std::string out = "<section id=\"flagged\"><h2>Flagged</h2>";
  std::string list;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (flags[i].empty()) continue;
    list += "<li><a href=\"#job-" + html_escape(rows[i].name) + "\">" + html_escape(rows[i].name) + "</a>: ";
    for (std::size_t k = 0; k < flags[i].size(); ++k) list += (k ? "; " : "") + html_escape(flags[i][k].why);
    list += "</li>";
  }
  out += list.empty() ? "<p>No job is flagged.</p>" : "<ul class=\"flagged\">" + list + "</ul>";
  out += "<details><summary>The rule and this batch's usual ranges</summary><p class=\"rule\">" + html_escape(outlier_rule_text()) +
         "</p><table id=\"fences\"><thead><tr><th>metric</th><th>flagged when</th><th>floor</th><th>jobs</th><th>median</th>"
         "<th>MAD</th><th>flagged beyond</th></tr></thead><tbody>";
  const auto& metrics = row_metrics();
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const Metric& m = metrics[k];
    const Fence& f = fences[k];
    if (m.bad == Bad::None) continue;
    const bool high = m.bad == Bad::High;
    std::string floor = format_amount(m, m.floor);
    if (m.floor_of_median > 0) floor += " or " + num(100 * m.floor_of_median, "%.0f") + "% of the median";
    out += "<tr><td>" + html_escape(m.label) + "</td><td>" + (high ? "high" : "low") + "</td><td>" + html_escape(floor) +
           "</td><td>" + std::to_string(f.values) + "</td>";
    if (!f.defined) {
      out += "<td colspan=\"3\">fewer than " + std::to_string(kMinValues) + " values: not checked</td></tr>";
      continue;
    }
    out += "<td>" + html_escape(format_amount(m, f.median)) + "</td><td>" + html_escape(format_amount(m, f.mad)) + "</td><td>" +
           (high ? "above " : "below ") + html_escape(format_amount(m, high ? f.high() : f.low())) + "</td></tr>";
  }
  return out + "</tbody></table></details></section>";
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

// Every distinct threshold of the batch's job specs, with how many jobs set it and failed it.
std::string gates_section(const std::vector<SummaryRow>& rows) {
  struct Count {
    int jobs = 0, failed = 0, unknown = 0;
  };
  std::map<std::tuple<std::string, std::string, std::string>, Count> gates;
  for (const auto& r : rows)
    for (const auto& g : r.gates) {
      Count& c = gates[{g.name, comparison_sign(g.comparison), gate_value_text(g.limit)}];
      ++c.jobs;
      c.failed += g.passed && !*g.passed;
      c.unknown += !g.passed;
    }
  std::string out = "<section id=\"gates\"><h2>Gate thresholds</h2>";
  if (gates.empty()) return out + "<p>No job of this batch sets a quality gate.</p></section>";
  out += "<table id=\"gate-table\"><thead><tr><th>gate</th><th>threshold</th><th>jobs</th><th>failed</th><th>not measured</th>"
         "</tr></thead><tbody>";
  for (const auto& [key, c] : gates) {
    const auto& [name, sign, limit] = key;
    out += std::string("<tr") + (c.failed ? " class=\"gate-failed\"" : "") + "><td>" + html_escape(name) + "</td><td>" +
           html_escape(sign + " " + limit) + "</td><td>" + std::to_string(c.jobs) + "</td><td>" + std::to_string(c.failed) +
           "</td><td>" + std::to_string(c.unknown) + "</td></tr>";
  }
  return out + "</tbody></table><p class=\"note\">Not measured: the job ended before its report was written.</p></section>";
}

std::string charts_section(const std::vector<SummaryRow>& rows, const std::vector<Fence>& fences) {
  std::string out = "<section><h2>Across jobs</h2><div class=\"charts\">";
  const auto& metrics = row_metrics();
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const Metric& m = metrics[k];
    if (!m.chart) continue;
    HistogramSpec h{m.label, m.unit, {}, std::nullopt, m.bad != Bad::Low, ""};
    bool recorded = false;
    for (const auto& r : rows)
      if (const auto x = m.get(r); x && std::isfinite(*x)) {
        h.values.push_back(*x);
        recorded = recorded || r.status == "skipped";
      }
    if (fences[k].defined) h.flag_at = m.bad == Bad::High ? fences[k].high() : fences[k].low();
    if (recorded && (m.key == std::string("wall_s") || m.key == std::string("max_rss_mb")))
      h.note = "Skipped jobs: as recorded by the run that made their result.";
    out += histogram_svg(h);
  }
  return out + "</div></section>";
}

std::string gates_cell(const SummaryRow& r) {
  if (r.gates.empty()) return R"(<td data-v="">–</td>)";
  int failed = 0, unknown = 0;
  std::string detail;
  for (const auto& g : r.gates) {
    failed += g.passed && !*g.passed;
    unknown += !g.passed;
    detail += (detail.empty() ? "" : "\n") + g.name + " " + threshold(g) + ": " + gate_value_text(g.value) +
              (!g.passed ? " (not measured)" : *g.passed ? " passed" : " FAILED");
  }
  const std::string n = std::to_string(r.gates.size());
  const std::string shown = failed ? std::to_string(failed) + " of " + n + " failed"
                                   : unknown ? n + " not measured" : n + " passed";
  return "<td data-v=\"" + std::to_string(failed) + "\" class=\"gates" + (failed ? " out" : "") + "\" title=\"" +
         html_escape(detail) + "\">" + html_escape(shown) + (failed ? marker(detail) : "") + "</td>";
}

std::string links_cell(const SummaryRow& r, const fs::path& page_dir) {
  std::string links;
  if (!r.html.empty()) links += link(r.html, page_dir, "3D view", "view");
  if (!r.report.empty()) links += (links.empty() ? "" : " · ") + link(r.report, page_dir, "JSON", "json");
  if (!r.log.empty()) links += (links.empty() ? "" : " · ") + link(r.log, page_dir, "log", "log");
  return "<td class=\"links\">" + (links.empty() ? "–" : links) + "</td>";
}

std::string job_row(const SummaryRow& r, const std::vector<RowFlag>& flags, const fs::path& page_dir) {
  const std::string status = r.status == "skipped" && !r.result_status.empty() ? r.status + " (" + r.result_status + ")" : r.status;
  const std::string opens = !r.html.empty() ? r.html : r.report;  // the page people read, else the JSON
  std::string why;
  for (const auto& f : flags) why += (why.empty() ? "" : "\n") + f.why;
  std::string out = "<tr id=\"job-" + html_escape(r.name) + "\" class=\"job status-" + html_escape(r.status) +
                    (flags.empty() ? "" : " flagged") + "\"><td data-v=\"" + html_escape(r.name) + "\" title=\"" +
                    html_escape(r.input) + "\">" +
                    (opens.empty() ? html_escape(r.name) : link(opens, page_dir, r.name, "report")) +
                    (flags.empty() ? "" : marker(why)) + "</td>" + links_cell(r, page_dir) + "<td data-v=\"" +
                    html_escape(status) + "\">" + html_escape(status) + "</td>" + gates_cell(r) + "<td data-v=\"" +
                    std::to_string(r.exit_code) + "\">" + std::to_string(r.exit_code) + "</td>";
  for (const Metric& m : row_metrics()) {
    const auto x = m.get(r);
    if (!x) {
      out += R"(<td data-v="">–</td>)";
      continue;
    }
    const RowFlag* flag = nullptr;
    for (const auto& f : flags)
      if (f.metric == &m) flag = &f;
    // Measured values to 4 digits (the cell's data-v and the tooltips keep them all), counts whole.
    const std::string shown = m.yes ? format_value(m, *x) : num(*x, *m.unit ? "%.4g" : "%.10g");
    out += "<td data-v=\"" + num(*x) + "\"" + (flag ? " class=\"out\"" : "") + ">" + html_escape(shown) +
           (flag ? marker(flag->why) : "") + "</td>";
  }
  return out + "<td class=\"error\" data-v=\"" + html_escape(r.error) + "\">" + html_escape(r.error) + "</td></tr>";
}

std::string job_table(const std::vector<SummaryRow>& rows, const std::vector<std::vector<RowFlag>>& flags, const fs::path& page_dir) {
  std::string out = "<section><h2>Jobs</h2><p class=\"note\">The job's name opens its report; ⚠ marks a flagged value (hover "
                    "for why). Sort by a column by clicking its header.</p><table id=\"jobs\"><thead><tr>"
                    "<th data-type=\"str\">job</th><th data-type=\"str\">reports</th><th data-type=\"str\">status</th>"
                    "<th data-type=\"num\">gates</th><th data-type=\"num\">exit</th>";
  for (const Metric& m : row_metrics())
    out += "<th data-type=\"num\">" + html_escape(*m.unit ? std::string(m.label) + " (" + m.unit + ")" : std::string(m.label)) + "</th>";
  out += "<th data-type=\"str\">error</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < rows.size(); ++i) out += job_row(rows[i], flags[i], page_dir);
  return out + "</tbody></table></section>";
}

constexpr const char* kStyle = R"(<style>
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;margin:.5em 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}
td:first-child,td.links,td:nth-child(3),td.error,th{text-align:left}
td.error{min-width:12em;max-width:24em;overflow-wrap:anywhere;font-size:12px}
td.links{white-space:nowrap}
#jobs th{vertical-align:bottom;font-size:12px}
#jobs th{background:#eee;cursor:pointer;user-select:none}
#fences th,#gate-table th{background:#eee}
th.asc::after{content:" ▲"} th.desc::after{content:" ▼"}
tr.status-failed td,tr.status-crashed td,tr.status-oom td,tr.status-timeout td{background:#fde2e2}
tr.status-gates_failed td{background:#fff3cd}
tr.worse td{background:#fde2e2}
tr.flagged td:first-child{border-left:4px solid #c0392b;font-weight:600}
td.out{background:#f9d0cc;font-weight:600}
tr.gate-failed td{background:#fff3cd}
span.flag{color:#c0392b;cursor:help;margin-left:.3em}
span.flagged{margin-left:.6em;color:#c0392b}
.charts{display:grid;grid-template-columns:repeat(auto-fill,minmax(400px,1fr));gap:28px 36px;align-items:start}
figure.chart{margin:0} figcaption{font-weight:600;margin-bottom:4px} figcaption .n{font-weight:400;color:#666}
svg.hist rect.bar{fill:#4a7ab5} svg.hist rect.out{fill:#c0392b}
svg.hist text{font-size:11px;fill:#444} svg.hist text.count{font-size:10px;fill:#222} svg.hist text.title{font-size:12px;fill:#222}
svg.hist line.axis{stroke:#444} svg.hist line.grid{stroke:#e4e4e4}
svg.hist line.fence{stroke:#c0392b;stroke-width:1.5;stroke-dasharray:4 3}
p.note,p.none{color:#666;margin:.2em 0}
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
    if (v === null) v = row.cells[i].textContent;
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

std::string render_dashboard(const std::vector<SummaryRow>& rows, const Comparison& comparison, const std::string& title,
                             const fs::path& page_dir) {
  std::vector<Fence> fences;
  for (const Metric& m : row_metrics()) fences.push_back(fence_of(rows, m));
  const std::vector<std::vector<RowFlag>> flags = flag_rows(rows, fences);
  std::size_t flagged = 0;
  for (const auto& f : flags) flagged += !f.empty();

  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
                     "</title>" + kStyle + "</head><body><h1>" + html_escape(title) + "</h1>";
  page += status_counts(rows, flagged);
  page += flagged_section(rows, flags, fences);
  page += comparison_section(comparison);
  page += gates_section(rows);
  page += charts_section(rows, fences);
  page += job_table(rows, flags, page_dir);
  page += kScript;
  return page + "</body></html>\n";
}

}  // namespace meshprep::service::batch
