// Batch summary rows: JSON Lines (the machine format, also the record merged across shards and
// compared across nights) and CSV (for spreadsheets), and the night-to-night comparison.
#include "service/batch/summary.h"

#include "pipeline/core/error.h"
#include "report/json_text.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace meshprep::service::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json();
}

template <class T>
std::optional<T> get_opt(const json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  if constexpr (std::is_same_v<T, bool>) {
    if (!j[key].is_boolean()) return std::nullopt;
  } else if (!j[key].is_number()) {
    return std::nullopt;
  }
  return j[key].get<T>();
}

template <class T>
std::optional<T> at_pointer(const json& report, const char* pointer) {
  const json::json_pointer p(pointer);
  if (!report.contains(p)) return std::nullopt;
  const json& v = report.at(p);
  if constexpr (std::is_same_v<T, bool>) {
    if (v.is_boolean()) return v.get<bool>();
  } else if (v.is_number()) {
    return v.get<T>();
  }
  return std::nullopt;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
    return buf;
  }
  return report::json_text(v);
}

int severity(const std::string& status) {
  if (status == "succeeded" || status == "skipped") return 0;
  if (status == "gates_failed") return 1;
  return 2;
}

json gate_json(const SummaryGate& g) {
  return {{"name", g.name}, {"comparison", g.comparison}, {"limit", g.limit}, {"value", g.value}, {"passed", opt(g.passed)}};
}

SummaryGate gate_from_json(const json& j) {
  SummaryGate g;
  g.name = j.value("name", "");
  g.comparison = j.value("comparison", "");
  g.limit = j.value("limit", json());
  g.value = j.value("value", json());
  g.passed = get_opt<bool>(j, "passed");
  return g;
}

std::vector<SummaryGate> gates_from_json(const json& j) {
  std::vector<SummaryGate> gates;
  if (j.is_array())
    for (const auto& g : j)
      if (g.is_object()) gates.push_back(gate_from_json(g));
  return gates;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

json to_json(const SummaryRow& r) {
  json gates = json::array();
  for (const auto& g : r.gates) gates.push_back(gate_json(g));
  return {{"name", r.name},
          {"status", r.status},
          {"result_status", r.result_status.empty() ? json() : json(r.result_status)},
          {"exit_code", r.exit_code},
          {"key", r.key},
          {"input", r.input},
          {"dir", r.dir},
          {"started_at", r.started_at},
          {"finished_at", r.finished_at},
          {"wall_s", r.wall_s},
          {"job_time_s", r.job_time_s},
          {"max_rss_mb", r.max_rss_mb},
          {"faces_in", opt(r.faces_in)},
          {"faces_out", opt(r.faces_out)},
          {"normal_deviation_p95_deg", opt(r.normal_deviation_p95_deg)},
          {"min_angle_deg", opt(r.min_angle_deg)},
          {"hausdorff_rel", opt(r.hausdorff_rel)},
          {"closed", opt(r.closed)},
          {"manifold", opt(r.manifold)},
          {"nonmanifold_edges", opt(r.nonmanifold_edges)},
          {"self_intersecting_pairs", opt(r.self_intersecting_pairs)},
          {"gates", gates},
          {"report", r.report},
          {"html", r.html},
          {"log", r.log},
          {"error", r.error},
          {"shard", r.shard},
          {"shard_count", r.shard_count}};
}

SummaryRow row_from_json(const json& j) {
  SummaryRow r;
  auto str = [&](const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string(); };
  auto num = [&](const char* key) { return get_opt<double>(j, key).value_or(0.0); };
  r.name = str("name");
  r.status = str("status");
  r.result_status = str("result_status");
  r.exit_code = static_cast<int>(num("exit_code"));
  r.key = str("key");
  r.input = str("input");
  r.dir = str("dir");
  r.started_at = str("started_at");
  r.finished_at = str("finished_at");
  r.wall_s = num("wall_s");
  r.job_time_s = num("job_time_s");
  r.max_rss_mb = num("max_rss_mb");
  r.faces_in = get_opt<long long>(j, "faces_in");
  r.faces_out = get_opt<long long>(j, "faces_out");
  r.normal_deviation_p95_deg = get_opt<double>(j, "normal_deviation_p95_deg");
  r.min_angle_deg = get_opt<double>(j, "min_angle_deg");
  r.hausdorff_rel = get_opt<double>(j, "hausdorff_rel");
  r.closed = get_opt<bool>(j, "closed");
  r.manifold = get_opt<bool>(j, "manifold");
  r.nonmanifold_edges = get_opt<long long>(j, "nonmanifold_edges");
  r.self_intersecting_pairs = get_opt<long long>(j, "self_intersecting_pairs");
  if (j.contains("gates")) r.gates = gates_from_json(j["gates"]);
  r.report = str("report");
  r.html = str("html");
  r.log = str("log");
  r.error = str("error");
  r.shard = static_cast<int>(num("shard"));
  r.shard_count = std::max(1, static_cast<int>(get_opt<double>(j, "shard_count").value_or(1)));
  return r;
}

void fill_metrics(SummaryRow& row, const json& report) {
  row.faces_in = at_pointer<long long>(report, "/input/triangles");
  row.faces_out = at_pointer<long long>(report, "/topology/faces");
  row.normal_deviation_p95_deg = at_pointer<double>(report, "/normal_deviation/p95_deg");
  row.min_angle_deg = at_pointer<double>(report, "/triangle_quality/min_angle_deg");
  row.hausdorff_rel = at_pointer<double>(report, "/distance/hausdorff_rel");
  row.closed = at_pointer<bool>(report, "/topology/closed");
  row.manifold = at_pointer<bool>(report, "/topology/manifold");
  row.nonmanifold_edges = at_pointer<long long>(report, "/topology/nonmanifold_edges");
  row.self_intersecting_pairs = at_pointer<long long>(report, "/topology/self_intersecting_pairs");
  if (report.contains("gates")) row.gates = gates_from_json(report["gates"]);
  row.job_time_s = at_pointer<double>(report, "/time_s").value_or(0.0);
}

std::vector<SummaryRow> read_summary(const fs::path& jsonl) {
  std::ifstream in(jsonl, std::ios::binary);
  if (!in) throw Error(ExitCode::InvalidInput, jsonl.string(), "cannot open summary");
  std::vector<SummaryRow> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("name"))
      throw Error(ExitCode::InvalidInput, jsonl.string() + ":" + std::to_string(number), "not a summary row");
    rows.push_back(row_from_json(j));
  }
  return rows;
}

std::string summary_jsonl(const std::vector<SummaryRow>& rows) {
  std::string out;
  for (const auto& r : rows) out += report::json_text(to_json(r)) + "\n";
  return out;
}

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> cols = {
      "name", "status", "result_status", "exit_code", "wall_s", "job_time_s", "max_rss_mb", "faces_in", "faces_out",
      "normal_deviation_p95_deg", "min_angle_deg", "hausdorff_rel", "closed", "error", "input", "dir",
      "started_at", "finished_at", "shard", "key",
      // added in issue 19, after the older columns so that spreadsheets reading by position still work
      "manifold", "nonmanifold_edges", "self_intersecting_pairs", "report", "html", "log"};
  return cols;
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  std::string out;
  for (std::size_t i = 0; i < csv_columns().size(); ++i) out += (i ? "," : "") + csv_columns()[i];
  out += "\r\n";
  for (const auto& r : rows) {
    const json j = to_json(r);
    for (std::size_t i = 0; i < csv_columns().size(); ++i) out += (i ? "," : "") + csv_value(j[csv_columns()[i]]);
    out += "\r\n";
  }
  return out;
}

Comparison compare_summaries(const std::vector<SummaryRow>& previous, const std::vector<SummaryRow>& current) {
  Comparison c;
  c.has_previous = true;
  std::map<std::string, const SummaryRow*> before;
  for (const auto& r : previous) before[r.name] = &r;
  for (const auto& now : current) {
    auto it = before.find(now.name);
    if (it == before.end()) {
      ++c.added;
      continue;
    }
    const SummaryRow& was = *it->second;
    before.erase(it);
    Regression reg{now.name, {}};
    bool better = false;
    const std::string was_status = was.status == "skipped" ? was.result_status : was.status;
    const std::string now_status = now.status == "skipped" ? now.result_status : now.status;
    if (severity(now_status) > severity(was_status)) reg.reasons.push_back(was_status + " → " + now_status);
    if (severity(now_status) < severity(was_status)) better = true;
    auto compare = [&](const std::optional<double>& a, const std::optional<double>& b, double eps, bool up_is_worse,
                       const char* what) {
      if (!a || !b) return;
      const double d = up_is_worse ? *b - *a : *a - *b;
      if (d > eps) reg.reasons.push_back(std::string(what) + " " + fmt(*a) + " → " + fmt(*b));
      else if (d < -eps) better = true;
    };
    compare(was.normal_deviation_p95_deg, now.normal_deviation_p95_deg, 1e-6, true, "p95 deg");
    compare(was.min_angle_deg, now.min_angle_deg, 1e-6, false, "min angle deg");
    compare(was.hausdorff_rel, now.hausdorff_rel, 1e-9, true, "hausdorff_rel");
    if (was.closed && now.closed && *was.closed && !*now.closed) reg.reasons.push_back("closed → open");
    if (was.closed && now.closed && !*was.closed && *now.closed) better = true;
    if (was.manifold && now.manifold && *was.manifold && !*now.manifold) reg.reasons.push_back("manifold → not manifold");
    if (was.manifold && now.manifold && !*was.manifold && *now.manifold) better = true;
    const auto count = [](const std::optional<long long>& v) { return v ? std::optional<double>(double(*v)) : std::nullopt; };
    compare(count(was.self_intersecting_pairs), count(now.self_intersecting_pairs), 0.5, true, "self-intersecting pairs");
    if (!reg.reasons.empty()) c.worse.push_back(std::move(reg));
    else if (better) ++c.improved;
    else ++c.unchanged;
  }
  c.removed = static_cast<int>(before.size());
  return c;
}

}  // namespace meshprep::service::batch
