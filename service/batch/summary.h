// The batch summary: one row per job (status, exit code, timings, key report metrics), written
// as JSON Lines and CSV; the comparison with a previous batch (which bodies got worse); the
// self-contained HTML dashboard.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace meshprep::service::batch {

// A quality gate of a job: its threshold from the job spec, its value and verdict from the report.
struct SummaryGate {
  std::string name;            // the spec's key, e.g. "max_normal_deviation_p95_deg"
  std::string comparison;      // "<=", ">=", "== true"
  nlohmann::json limit;        // the number, or true
  nlohmann::json value;        // the report's value; null before the job ran or when the report has none
  std::optional<bool> passed;  // unset when the job has no report
};

struct SummaryRow {
  std::string name;
  std::string status;                   // succeeded | gates_failed | failed | oom | timeout | skipped
  std::string result_status;            // for skipped: the recorded status being reused
  int exit_code = 0;
  std::string key;                      // resume key (see resume_key)
  std::string input;                    // input mesh path
  std::string dir;                      // the job's folder
  std::string started_at, finished_at;  // UTC, ISO 8601
  double wall_s = 0;                    // child process start to end
  double job_time_s = 0;                // the report's time_s (0 without a report)
  double max_rss_mb = 0;                // peak resident memory of the child
  std::optional<long long> faces_in, faces_out;          // input triangles, output faces
  std::optional<double> normal_deviation_p95_deg;        // /normal_deviation/p95_deg
  std::optional<double> min_angle_deg;                   // /triangle_quality/min_angle_deg
  std::optional<double> hausdorff_rel;                   // /distance/hausdorff_rel
  std::optional<bool> closed;                            // /topology/closed
  std::optional<bool> manifold;                          // /topology/manifold
  std::optional<long long> nonmanifold_edges;            // /topology/nonmanifold_edges
  std::optional<long long> self_intersecting_pairs;      // /topology/self_intersecting_pairs (unset: not checked)
  std::vector<SummaryGate> gates;                        // the spec's gates; value and verdict from /gates
  // Absolute paths of what the job wrote for people to read; empty when it wrote none.
  std::string report;                                    // the JSON report
  std::string html;                                      // the HTML report (with its 3D view)
  std::string log;                                       // the child's stderr (log.txt)
  std::string error;
  int shard = 0, shard_count = 1;
};

nlohmann::json to_json(const SummaryRow& row);
SummaryRow row_from_json(const nlohmann::json& j);  // missing keys keep their defaults

// Copies the key metrics and the gates (with their values and verdicts) of a job report into the row.
void fill_metrics(SummaryRow& row, const nlohmann::json& report);

// Rows of a summary.jsonl; throws Error(InvalidInput) naming the line when one is not JSON.
std::vector<SummaryRow> read_summary(const std::filesystem::path& jsonl);
std::string summary_jsonl(const std::vector<SummaryRow>& rows);
std::string summary_csv(const std::vector<SummaryRow>& rows);  // RFC 4180, header line first
const std::vector<std::string>& csv_columns();

// A job that got worse against the previous batch.
struct Regression {
  std::string name;
  std::vector<std::string> reasons;  // "p95 2.1 → 3.4 deg", "closed → open", "succeeded → failed"
};

struct Comparison {
  bool has_previous = false;
  std::string previous;              // the previous summary's path
  std::vector<Regression> worse;
  int improved = 0, unchanged = 0, added = 0, removed = 0;
};

// Rules: p95 up by more than 1e-6 deg, min angle down by more than 1e-6 deg, Hausdorff up by
// more than 1e-9 (relative), closed → open, manifold → not, more self-intersecting pairs, a
// succeeded/skipped job now failing in any way.
Comparison compare_summaries(const std::vector<SummaryRow>& previous, const std::vector<SummaryRow>& current);

// A self-contained page (inline CSS, SVG, and a small script that sorts the table) that will be
// written into `page_dir`: its links to the jobs' reports and logs are relative to that folder,
// so the folder can be moved or served as it is.
std::string render_dashboard(const std::vector<SummaryRow>& rows, const Comparison& comparison, const std::string& title,
                             const std::filesystem::path& page_dir);

}  // namespace meshprep::service::batch
