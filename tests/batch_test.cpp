// `meshprep batch`: the pure parts (names, shards, resume key, the exit → status rule, CSV,
// night-to-night comparison) directly, and the contract through the real binary: a bad mesh
// fails alone, a job over its memory limit ends oom, a job past its deadline ends timeout, a
// batch killed half way loses nothing on rerun, shards partition the list and merge lists every
// job once, same input + spec give byte-identical outputs, the dashboard shows every job, links
// to its reports and flags the absurd one (in headless Chromium), an all-skipped rerun keeps the
// recorded values.
#include "io/mesh_io.h"
#include "pipeline/core/error.h"
#include "service/batch/histogram.h"
#include "service/batch/metrics.h"
#include "service/batch/plan.h"
#include "service/batch/summary.h"
#include "service/batch/worker.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <stdexcept>
#include <set>
#include <thread>

namespace fs = std::filesystem;
using meshprep::test::read_text;
using meshprep::test::run_command;
using meshprep::test::TempDir;
using meshprep::test::write_text;
using nlohmann::json;
namespace batch = meshprep::service::batch;

namespace {

const std::string kBin = MESHPREP_BINARY;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

meshprep::test::CommandResult meshprep_cmd(const std::string& args) { return run_command(kBin + " " + args); }

std::string job_json(const std::string& name, const std::string& input, const std::string& mesh_out = "out.stl",
                     const std::string& report_out = "report.json") {
  return json({{"version", 1}, {"name", name}, {"input", {{"path", input}}}, {"stages", json::array({{{"type", "clean"}}})},
               {"output", {{"mesh", mesh_out}, {"report", report_out}}}})
      .dump();
}

std::vector<json> read_jsonl(const fs::path& p) {
  std::vector<json> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(json::parse(line));
  return rows;
}

std::map<std::string, json> by_name(const std::vector<json>& rows) {
  std::map<std::string, json> m;
  for (const auto& r : rows) m[r["name"].get<std::string>()] = r;
  return m;
}

// RFC 4180 reader (quoted fields, doubled quotes, CRLF) to check the CSV really parses.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field), field.clear();
    } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      rows.back().push_back(field), field.clear(), rows.emplace_back(), ++i;
    } else {
      field += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

void write_mesh_to(const meshprep::TriangleSoup& soup, const fs::path& path) {
  fs::create_directories(path.parent_path());
  meshprep::io::write_mesh(soup, path);
}

// A folder of small good meshes (boxes of different sizes).
void write_boxes(const fs::path& dir, int count, const std::string& ext = ".stl") {
  for (int i = 0; i < count; ++i)
    write_mesh_to(meshprep::test::box({0, 0, 0}, {1.0 + i, 1, 1}, 4), dir / ("body" + std::to_string(i) + ext));
}

// A box whose faces point inward: every triangle's winding reversed.
meshprep::TriangleSoup inverted(meshprep::TriangleSoup soup) {
  for (std::size_t t = 0; t + 2 < soup.triangles.size(); t += 3) std::swap(soup.triangles[t + 1], soup.triangles[t + 2]);
  return soup;
}

batch::SummaryRow row_with_p95(const std::string& name, double p95) {
  batch::SummaryRow r;
  r.name = name;
  r.status = "succeeded";
  r.normal_deviation_p95_deg = p95;
  r.min_angle_deg = 30;
  r.closed = true;
  return r;
}

const batch::Metric& metric(const std::string& key) {
  for (const auto& m : batch::row_metrics())
    if (m.key == key) return m;
  throw std::runtime_error("no metric " + key);
}

std::vector<batch::Fence> fences_of(const std::vector<batch::SummaryRow>& rows) {
  std::vector<batch::Fence> fences;
  for (const auto& m : batch::row_metrics()) fences.push_back(batch::fence_of(rows, m));
  return fences;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Pure parts.

// The motorBike case of issue 19: a p95 normal deviation of 180° among ~5° is flagged, the
// ~5° jobs are not, whatever the absurd value does to a mean; the robust fence stays at the
// median ± 3.5 scaled MADs (floor 1°).
TEST(BatchFlags, AbsurdNormalDeviationIsFlaggedTheUsualSpreadIsNot) {
  std::vector<batch::SummaryRow> rows;
  const double p95[] = {4.6, 5.3, 4.9, 5.1, 5.8, 4.4, 180.0};
  for (int i = 0; i < 7; ++i) rows.push_back(row_with_p95("body" + std::to_string(i), p95[i]));
  const batch::Metric& m = metric("normal_deviation_p95_deg");
  const batch::Fence f = batch::fence_of(rows, m);
  EXPECT_TRUE(f.defined);
  EXPECT_DOUBLE_EQ(f.median, 5.1);
  EXPECT_NEAR(f.mad, 0.5, 1e-12);  // |x - 5.1|: 0.5 0.2 0.2 0 0.7 0.7 174.9
  EXPECT_NEAR(f.high(), 5.1 + 3.5 * 1.4826 * 0.5, 1e-12);
  const auto flags = batch::flag_rows(rows, fences_of(rows));
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(flags[i].empty()) << rows[i].name << ": " << flags[i].front().why;
  ASSERT_EQ(flags[6].size(), 1u);
  EXPECT_EQ(flags[6][0].metric, &m);
  EXPECT_NE(flags[6][0].why.find("p95 normal deviation 180 deg is above the batch's usual range"), std::string::npos)
      << flags[6][0].why;
  // Low values of a metric whose bad side is high are not news.
  rows[6].normal_deviation_p95_deg = 0.0;
  EXPECT_TRUE(batch::flag_rows(rows, fences_of(rows))[6].empty());
}

// Identical boxes have MAD 0: the floors keep float noise unflagged, a real change is flagged;
// yes/no values and counts follow the same rule; fewer than three values check nothing; a failed
// gate flags its row with the value and the threshold.
TEST(BatchFlags, FloorsYesNoGatesAndSmallBatches) {
  std::vector<batch::SummaryRow> rows;
  for (int i = 0; i < 4; ++i) rows.push_back(row_with_p95("box" + std::to_string(i), 0.0));
  rows[1].normal_deviation_p95_deg = 1e-9;
  rows[2].min_angle_deg = 20;  // 10° under the others' 30°
  rows[3].closed = false;
  rows[3].self_intersecting_pairs = 12;
  rows[0].self_intersecting_pairs = rows[1].self_intersecting_pairs = rows[2].self_intersecting_pairs = 0;
  auto flags = batch::flag_rows(rows, fences_of(rows));
  EXPECT_TRUE(flags[0].empty());
  EXPECT_TRUE(flags[1].empty());  // 1e-9° over a median of 0: under the 1° floor
  ASSERT_EQ(flags[2].size(), 1u);
  EXPECT_EQ(flags[2][0].metric, &metric("min_angle_deg"));
  ASSERT_EQ(flags[3].size(), 2u);
  EXPECT_EQ(flags[3][0].why, "open, while most of the batch is closed");
  EXPECT_EQ(flags[3][1].metric, &metric("self_intersecting_pairs"));

  batch::SummaryGate gate{"max_normal_deviation_p95_deg", "<=", 10.0, 12.5, false};
  rows[0].gates = {gate};
  rows[0].status = "gates_failed";
  flags = batch::flag_rows(rows, fences_of(rows));
  ASSERT_EQ(flags[0].size(), 1u);
  EXPECT_EQ(flags[0][0].metric, nullptr);
  EXPECT_EQ(flags[0][0].why, "gate max_normal_deviation_p95_deg failed: 12.5 is not <= 10");

  rows.resize(2);  // two jobs: no fence
  rows[1].normal_deviation_p95_deg = 180;
  EXPECT_FALSE(batch::fence_of(rows, metric("normal_deviation_p95_deg")).defined);
  EXPECT_TRUE(batch::flag_rows(rows, fences_of(rows))[1].empty());
}

// Round tick steps (1, 2, 5 × 10^k) and a chart that labels its axes with several ticks.
TEST(BatchHistogram, NiceStepsAndLabelledAxes) {
  EXPECT_DOUBLE_EQ(batch::nice_step(180, 5), 50);
  EXPECT_DOUBLE_EQ(batch::nice_step(9, 5), 2);
  EXPECT_DOUBLE_EQ(batch::nice_step(0.003, 5), 5e-4);
  EXPECT_DOUBLE_EQ(batch::nice_step(1, 5), 0.2);
  batch::HistogramSpec h{"p95 normal deviation", "deg", {4.6, 5.3, 4.9, 5.1, 180}, 6.2, true, ""};
  const std::string svg = batch::histogram_svg(h);
  EXPECT_GE(count_of(svg, "class=\"tick\""), 8);  // x: 0 50 100 150 200, y: counts
  for (const char* label : {">0<", ">50<", ">100<", ">150<", ">200<"}) EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_NE(svg.find("p95 normal deviation (deg)"), std::string::npos);  // the axis title with the unit
  EXPECT_NE(svg.find(">jobs<"), std::string::npos);
  EXPECT_NE(svg.find("class=\"bar out\""), std::string::npos);  // the 180 bar, beyond the fence
  EXPECT_NE(svg.find("class=\"fence\""), std::string::npos);
  EXPECT_NE(svg.find("(5 jobs)"), std::string::npos);
  EXPECT_NE(batch::histogram_svg({"wall time", "s", {}, std::nullopt, true, ""}).find("no values"), std::string::npos);
}

TEST(BatchPlan, NamesStemsAndShards) {
  EXPECT_EQ(batch::mesh_stem("bodies/car_01.stl.gz"), "car_01");
  EXPECT_EQ(batch::mesh_stem("a.b.obj"), "a.b");
  EXPECT_EQ(batch::sanitize_name("front wing/v2"), "front_wing_v2");
  EXPECT_EQ(batch::sanitize_name(".hidden"), "_hidden");
  EXPECT_EQ(batch::sanitize_name(""), "job");
  EXPECT_EQ(batch::parse_shard("1/3"), (std::pair<int, int>{1, 3}));
  for (const char* bad : {"3/3", "-1/2", "1/0", "1", "a/b", "1/2x"}) EXPECT_THROW(batch::parse_shard(bad), meshprep::Error) << bad;
  // Every name lands in exactly one shard, the same one every time; 1000 names spread over 4.
  std::array<int, 4> per_shard{};
  for (int i = 0; i < 1000; ++i) {
    const std::string name = "body" + std::to_string(i);
    const int s = batch::shard_of(name, 4);
    ASSERT_GE(s, 0);
    ASSERT_LT(s, 4);
    EXPECT_EQ(s, batch::shard_of(name, 4));
    ++per_shard[s];
  }
  for (int n : per_shard) EXPECT_GT(n, 180);  // binomial(1000, 1/4): 250 ± 14
  EXPECT_EQ(batch::shard_of("anything", 1), 0);
}

TEST(BatchPlan, ResumeKeyChangesWithSpecInputAndReference) {
  const std::string k = batch::resume_key("{\"a\":1}", "abc", "");
  EXPECT_EQ(k.size(), 64u);
  EXPECT_EQ(k, batch::resume_key("{\"a\":1}", "abc", ""));
  EXPECT_NE(k, batch::resume_key("{\"a\":2}", "abc", ""));
  EXPECT_NE(k, batch::resume_key("{\"a\":1}", "abd", ""));
  EXPECT_NE(k, batch::resume_key("{\"a\":1}", "abc", "ref"));
}

TEST(BatchPlan, ManifestAndTemplate) {
  TempDir dir("batch_plan");
  write_boxes(dir.path(), 3);
  write_text(dir / "m/list.jsonl", job_json("alpha", "../body0.stl") + "\n\n" + job_json("", "../body1.stl") + "\n{not json\n" +
                                       job_json("alpha", "../body2.stl") + "\n");
  const auto jobs = batch::plan_jobs({{}, dir / "m/list.jsonl", {}, {}});
  ASSERT_EQ(jobs.size(), 4u);
  std::map<std::string, batch::PlannedJob> m;
  for (const auto& j : jobs) m[j.name] = j;
  ASSERT_TRUE(m.count("alpha") && m.count("alpha-2") && m.count("body1") && m.count("line4"));
  EXPECT_EQ(m["alpha"].spec["input"]["path"], (dir / "body0.stl").lexically_normal().string());  // relative to the manifest
  EXPECT_NE(m["line4"].error.find("line 4"), std::string::npos);

  write_text(dir / "t.json", job_json("tmpl", "unused.stl", "{name}.stl", "reports/{name}.json"));
  const auto t = batch::plan_jobs({{}, {}, dir / "t.json", (dir / "body*.stl").string()});
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].name, "body1");
  EXPECT_EQ(t[1].spec["output"]["mesh"], "body1.stl");
  EXPECT_EQ(t[1].spec["output"]["report"], "reports/body1.json");
  EXPECT_EQ(t[1].spec["input"]["path"], fs::absolute(dir / "body1.stl").string());
  // Every output path gets the name, not only mesh and report ({name}.eMesh was written once).
  json with_features = json::parse(job_json("tmpl", "unused.stl", "{name}.stl", "{name}.json"));
  with_features["output"]["features"] = "lines/{name}.eMesh";
  with_features["output"]["html"] = "{name}/{name}.html";
  write_text(dir / "tf.json", with_features.dump());
  const auto tf = batch::plan_jobs({{}, {}, dir / "tf.json", (dir / "body*.stl").string()});
  ASSERT_EQ(tf.size(), 3u);
  EXPECT_EQ(tf[2].spec["output"]["features"], "lines/body2.eMesh");
  EXPECT_EQ(tf[2].spec["output"]["html"], "body2/body2.html");
  EXPECT_THROW(batch::plan_jobs({{}, {}, dir / "t.json", (dir / "nothing*.stl").string()}), meshprep::Error);
  EXPECT_THROW(batch::plan_jobs({{}, {}, {}, {}}), meshprep::Error);
}

TEST(BatchWorker, ExitToStatusRule) {
  batch::ChildLimits limited{512, 10, 1};
  batch::ChildExit e;
  e.exit_code = 0;
  EXPECT_EQ(batch::classify_exit(e, limited, "", "").status, "succeeded");
  e.exit_code = 1;
  EXPECT_EQ(batch::classify_exit(e, limited, R"({"gates_failed":[{"name":"closed"}]})", "").error, "gates failed: closed");
  e.exit_code = 5;
  auto v = batch::classify_exit(e, limited, R"({"status":"failed","error":{"code":5,"where":"","message":"out of memory"}})", "");
  EXPECT_EQ(v.status, "oom");
  EXPECT_EQ(v.exit_code, 5);
  e.exit_code = 4;  // Embree's own allocation failure under the limit
  const std::string embree = R"({"error":{"where":"reference surface","message":"Embree device creation failed: out of memory"}})";
  EXPECT_EQ(batch::classify_exit(e, limited, embree, "").status, "oom");
  EXPECT_EQ(batch::classify_exit(e, limited, embree, "").exit_code, 5);
  EXPECT_EQ(batch::classify_exit(e, batch::ChildLimits{}, embree, "").status, "failed");
  e.exit_code = 3;
  v = batch::classify_exit(e, limited, R"({"error":{"where":"x.stl","message":"truncated"}})", "");
  EXPECT_EQ(v.status, "failed");
  EXPECT_EQ(v.exit_code, 3);
  EXPECT_EQ(v.error, "x.stl: truncated");
  e = {};
  e.signal = SIGABRT;  // terminate() after a bad_alloc in a noexcept context
  EXPECT_EQ(batch::classify_exit(e, limited, "", "terminate called after throwing an instance of 'std::bad_alloc'").status, "oom");
  EXPECT_EQ(batch::classify_exit(e, batch::ChildLimits{}, "", "").status, "crashed");  // no limit: a plain crash
  EXPECT_EQ(batch::classify_exit(e, limited, "", "terminate called without an active exception").status, "oom");  // TBB
  EXPECT_EQ(batch::classify_exit(e, limited, "", "assertion failed").status, "crashed");
  e.signal = SIGSEGV;
  e.peak_vm_mb = 500;  // at the limit
  EXPECT_EQ(batch::classify_exit(e, limited, "", "").status, "oom");
  e.peak_vm_mb = 100;
  v = batch::classify_exit(e, limited, "", "");
  EXPECT_EQ(v.status, "crashed");
  EXPECT_EQ(v.exit_code, 4);
  EXPECT_EQ(v.error, "killed by SIGSEGV");
  e.signal = SIGKILL;  // not sent by us: the OOM killer
  EXPECT_EQ(batch::classify_exit(e, limited, "", "").status, "oom");
  e.kill_sent = e.term_sent = e.deadline_hit = true;
  v = batch::classify_exit(e, limited, "", "");
  EXPECT_EQ(v.status, "timeout");
  EXPECT_EQ(v.exit_code, 5);
}

TEST(BatchSummary, CsvQuotingAndComparison) {
  batch::SummaryRow a;
  a.name = "car,1";
  a.status = "failed";
  a.exit_code = 3;
  a.error = "bad \"header\"\nline 2";
  const auto csv = parse_csv(batch::summary_csv({a}));
  ASSERT_EQ(csv.size(), 2u);
  ASSERT_EQ(csv[0].size(), batch::csv_columns().size());
  ASSERT_EQ(csv[1].size(), batch::csv_columns().size());
  EXPECT_EQ(csv[1][0], "car,1");
  EXPECT_EQ(csv[1][13], "bad \"header\"\nline 2");
  EXPECT_EQ(batch::row_from_json(batch::to_json(a)).error, a.error);

  batch::SummaryRow was, now;
  was.name = now.name = "body";
  was.status = now.status = "succeeded";
  was.normal_deviation_p95_deg = 2.0, now.normal_deviation_p95_deg = 3.5;
  was.min_angle_deg = now.min_angle_deg = 20.0;
  was.closed = true, now.closed = false;
  batch::SummaryRow same = was;
  same.name = "other";
  batch::SummaryRow better = was;
  better.name = "third";
  batch::SummaryRow better_now = better;
  better_now.min_angle_deg = 25.0;
  const auto c = batch::compare_summaries({was, same, better}, {now, same, better_now});
  ASSERT_EQ(c.worse.size(), 1u);
  EXPECT_EQ(c.worse[0].name, "body");
  ASSERT_EQ(c.worse[0].reasons.size(), 2u);  // p95 up, closed → open
  EXPECT_EQ(c.worse[0].reasons[1], "closed → open");
  EXPECT_EQ(c.improved, 1);
  EXPECT_EQ(c.unchanged, 1);
}

// ---------------------------------------------------------------------------------------------
// Through the binary.

TEST(BatchRun, BadMeshFailsAloneResumeAndDeterminism) {
  TempDir dir("batch_run");
  write_boxes(dir / "meshes", 3);
  write_text(dir / "meshes/broken.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n");
  for (const char* n : {"body0", "body1", "body2", "broken"})
    write_text(dir / "jobs" / (std::string(n) + ".json"), job_json(n, std::string("../meshes/") + n + ".stl"));
  const fs::path out = dir / "out";
  auto r = meshprep_cmd("batch --jobs-dir " + q(dir / "jobs") + " --output-dir " + q(out) + " --jobs 2");
  EXPECT_EQ(r.exit_code, 3) << r.err;  // the largest job exit code: the bad input
  EXPECT_NE(r.err.find("4/4 done"), std::string::npos) << r.err;  // the progress line
  auto rows = by_name(read_jsonl(out / "summary.jsonl"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows["broken"]["status"], "failed");
  EXPECT_EQ(rows["broken"]["exit_code"], 3);
  EXPECT_FALSE(rows["broken"]["error"].get<std::string>().empty());
  for (const char* n : {"body0", "body1", "body2"}) {
    EXPECT_EQ(rows[n]["status"], "succeeded") << n;
    EXPECT_EQ(rows[n]["faces_in"], 6 * 4 * 4 * 2);
    EXPECT_EQ(rows[n]["closed"], true);
    // Box i is (1+i) x 1 x 1 split 4 x 4 per face: its thinnest triangles have atan(1/(1+i)).
    const double expected_min_angle = std::atan(1.0 / (1 + (n[4] - '0'))) * 180 / M_PI;
    EXPECT_NEAR(rows[n]["min_angle_deg"].get<double>(), expected_min_angle, 1e-6) << n;
    // The resume key is the runner's job hash (no reference here).
    const json report = json::parse(read_text(out / "jobs" / n / "report.json"));
    EXPECT_EQ(report["job"]["hash"], rows[n]["key"]);
  }
  EXPECT_FALSE(fs::exists(out / "jobs/broken/out.stl"));  // a failed job leaves no output
  const auto csv = parse_csv(read_text(out / "summary.csv"));
  ASSERT_EQ(csv.size(), 5u);
  for (const auto& line : csv) EXPECT_EQ(line.size(), batch::csv_columns().size());
  const std::string mesh_bytes = read_text(out / "jobs/body1/out.stl");

  // Rerun: the three good jobs are skipped, the broken one runs (and fails) again.
  r = meshprep_cmd("batch --jobs-dir " + q(dir / "jobs") + " --output-dir " + q(out) + " --jobs 2");
  EXPECT_EQ(r.exit_code, 3);
  rows = by_name(read_jsonl(out / "summary.jsonl"));
  for (const char* n : {"body0", "body1", "body2"}) {
    EXPECT_EQ(rows[n]["status"], "skipped");
    EXPECT_EQ(rows[n]["result_status"], "succeeded");
    EXPECT_EQ(rows[n]["faces_in"], 6 * 4 * 4 * 2);  // metrics carried over
  }
  EXPECT_EQ(rows["broken"]["status"], "failed");
  EXPECT_TRUE(fs::exists(out / "summary.prev.jsonl"));

  // A changed input is not skipped; --force reruns everything with byte-identical outputs.
  write_mesh_to(meshprep::test::box({0, 0, 0}, {9, 1, 1}, 4), dir / "meshes/body2.stl");
  r = meshprep_cmd("batch --jobs-dir " + q(dir / "jobs") + " --output-dir " + q(out) + " --force");
  rows = by_name(read_jsonl(out / "summary.jsonl"));
  EXPECT_EQ(rows["body0"]["status"], "succeeded");
  EXPECT_EQ(rows["body2"]["status"], "succeeded");
  EXPECT_EQ(read_text(out / "jobs/body1/out.stl"), mesh_bytes);
  // The comparison sees body2's box change shape: its min angle dropped (atan(1/3) → atan(1/9)).
  const std::string page = read_text(out / "dashboard.html");
  EXPECT_EQ(count_of(page, "<tr id=\"job-"), 4);
  EXPECT_NE(page.find("<tr class=\"worse\"><td>body2</td>"), std::string::npos);
}

// One job whose bytes are not UTF-8 (a Latin-1 solid name, a spec holding one, a job file named
// in Latin-1) does not stop the batch (issue 21: it left summary.jsonl empty and batch.json
// `running`): every row is recorded as valid JSON, the Latin-1 mesh succeeds, the bad spec fails
// alone with exit 2, and the batch ends complete.
TEST(BatchRun, BytesThatAreNotUtf8FailAloneOrSucceed) {
  TempDir dir("batch_utf8");
  write_boxes(dir / "meshes", 1);
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  write_text(dir / "meshes/latin.stl", "solid Geh\xe4use\n" + facet + "endsolid Geh\xe4use\n");
  write_text(dir / "jobs/good.json", job_json("good", "../meshes/body0.stl"));
  write_text(dir / "jobs/latin.json", job_json("latin", "../meshes/latin.stl"));
  std::string bad = job_json("bad", "../meshes/body0.stl");
  bad.insert(bad.find('{') + 1, "\"name\": \"Geh\xe4use\", ");
  write_text(dir / "jobs/badspec.json", bad);
  write_text(dir / "jobs/B\xfcro.json", job_json("b", "../meshes/body0.stl"));
  const fs::path out = dir / "out";
  const auto r = meshprep_cmd("batch --jobs-dir " + q(dir / "jobs") + " --output-dir " + q(out));
  EXPECT_EQ(r.exit_code, 2) << r.err;  // the largest job exit code: the bad spec
  const std::vector<json> rows = read_jsonl(out / "summary.jsonl");  // nlohmann refuses text that is not UTF-8
  ASSERT_EQ(rows.size(), 4u) << r.err;
  std::map<std::string, std::string> status;
  for (const json& row : rows) status[row["name"].get<std::string>()] = row["status"].get<std::string>();
  EXPECT_EQ(status["good"], "succeeded");
  EXPECT_EQ(status["latin"], "succeeded");
  EXPECT_EQ(status["badspec"], "failed");
  EXPECT_EQ(json::parse(read_text(out / "batch.json"))["state"], "complete");
  EXPECT_TRUE(fs::exists(out / "jobs/badspec/result.json"));
  const json latin = json::parse(read_text(out / "jobs/latin/report.json"));
  EXPECT_EQ(latin["input"]["region_names"], json::array({"Geh\xc3\xa4use"}));
}

TEST(BatchRun, TemplateGlobAndManifest) {
  TempDir dir("batch_tmpl");
  write_boxes(dir / "bodies", 2, ".stl");
  write_boxes(dir / "bodies/gz", 1, ".stl.gz");
  fs::rename(dir / "bodies/gz/body0.stl.gz", dir / "bodies/car.stl.gz");
  write_text(dir / "cfd.json", job_json("cfd", "placeholder.stl", "{name}_cfd.stl", "{name}.report.json"));
  const fs::path out = dir / "out";
  auto r = meshprep_cmd("batch --template " + q(dir / "cfd.json") + " --inputs " + q(dir / "bodies/*.stl*") + " --output-dir " +
                        q(out) + " -j 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = by_name(read_jsonl(out / "summary.jsonl"));
  ASSERT_EQ(rows.size(), 3u);
  for (const char* n : {"body0", "body1", "car"}) {
    EXPECT_EQ(rows.at(n)["status"], "succeeded");
    EXPECT_TRUE(fs::exists(out / "jobs" / n / (std::string(n) + "_cfd.stl"))) << n;
    EXPECT_TRUE(fs::exists(out / "jobs" / n / (std::string(n) + ".report.json"))) << n;
  }

  write_text(dir / "list/m.jsonl", job_json("a", "../bodies/body0.stl") + "\n" + job_json("b", "../bodies/missing.stl") + "\n");
  r = meshprep_cmd("batch --manifest " + q(dir / "list/m.jsonl") + " --output-dir " + q(dir / "out2"));
  EXPECT_EQ(r.exit_code, 3);
  const auto m = by_name(read_jsonl(dir / "out2/summary.jsonl"));
  EXPECT_EQ(m.at("a")["status"], "succeeded");
  EXPECT_EQ(m.at("b")["status"], "failed");
  EXPECT_EQ(m.at("b")["exit_code"], 3);
  // Usage errors: no source, two sources, a glob without matches.
  EXPECT_EQ(meshprep_cmd("batch --output-dir " + q(dir / "o3")).exit_code, 2);
  EXPECT_EQ(meshprep_cmd("batch --jobs-dir " + q(dir.path()) + " --manifest " + q(dir / "list/m.jsonl") + " --output-dir " + q(dir / "o3"))
                .exit_code,
            2);
  EXPECT_EQ(meshprep_cmd("batch --template " + q(dir / "cfd.json") + " --inputs " + q(dir / "none*.stl") + " --output-dir " +
                         q(dir / "o3"))
                .exit_code,
            2);
}

class BatchLimits : public ::testing::Test {
 protected:
  // One large open grid (~1M triangles, 49 MB of binary STL) shared by the limit tests.
  static void SetUpTestSuite() {
    dir_ = new TempDir("batch_limits");
    write_mesh_to(meshprep::test::grid(1, 1, 700, 700), dir_->path() / "bodies/huge.stl");
    write_mesh_to(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 2), dir_->path() / "bodies/small.stl");
    write_text(dir_->path() / "t.json", job_json("t", "x.stl"));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string batch_args(const std::string& out) {
    return "batch --template " + q(dir_->path() / "t.json") + " --inputs " + q(dir_->path() / "bodies/*.stl") + " --output-dir " +
           q(dir_->path() / out) + " --jobs 2";
  }
  static TempDir* dir_;
};
TempDir* BatchLimits::dir_ = nullptr;

TEST_F(BatchLimits, OutOfMemoryEndsOomOthersGoOn) {
  // The smallest limit (of a few) under which the small job runs: the binary's own footprint
  // (libraries, thread stacks, malloc arenas) plus a little. The huge mesh needs far more.
  int limit = 0;
  for (int mb : {256, 384, 512, 768, 1024}) {
    const auto r = meshprep_cmd(batch_args("probe" + std::to_string(mb)) + " --memory-limit-mb " + std::to_string(mb));
    const auto rows = by_name(read_jsonl(dir_->path() / ("probe" + std::to_string(mb)) / "summary.jsonl"));
    if (rows.at("small")["status"] == "succeeded") {
      limit = mb;
      EXPECT_EQ(rows.at("huge")["status"], "oom") << "limit " << mb << " MiB: " << rows.at("huge").dump();
      EXPECT_EQ(rows.at("huge")["exit_code"], 5);
      EXPECT_EQ(r.exit_code, 5);
      EXPECT_FALSE(fs::exists(dir_->path() / ("probe" + std::to_string(mb)) / "jobs/huge/out.stl"));
      break;
    }
  }
  ASSERT_GT(limit, 0) << "the small job never ran under a limit up to 1 GiB";
}

TEST_F(BatchLimits, DeadlineEndsTimeoutOthersGoOn) {
  const auto r = meshprep_cmd(batch_args("deadline") + " --timeout-s 0.5 --kill-grace-s 1");
  EXPECT_EQ(r.exit_code, 5) << r.err;
  const auto rows = by_name(read_jsonl(dir_->path() / "deadline/summary.jsonl"));
  EXPECT_EQ(rows.at("huge")["status"], "timeout");
  EXPECT_EQ(rows.at("huge")["exit_code"], 5);
  EXPECT_LT(rows.at("huge")["wall_s"].get<double>(), 0.5 + 1 + 5);  // SIGKILL after the grace at the latest
  EXPECT_EQ(rows.at("small")["status"], "succeeded");
}

TEST(BatchRun, KilledHalfWayThenRerunLosesNothing) {
  TempDir dir("batch_kill");
  for (int i = 0; i < 10; ++i)
    write_mesh_to(meshprep::test::sphere({0, 0, 0}, 1.0 + i, 4), dir / "bodies" / ("s" + std::to_string(i) + ".stl"));
  write_text(dir / "t.json", job_json("t", "x.stl"));
  const fs::path out = dir / "out";
  const std::string inputs = (dir / "bodies/*.stl").string(), tmpl = (dir / "t.json").string(), outs = out.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1), ::dup2(devnull, 2);
    ::execl(kBin.c_str(), kBin.c_str(), "batch", "--template", tmpl.c_str(), "--inputs", inputs.c_str(), "--output-dir",
            outs.c_str(), "--jobs", "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  auto results = [&] {
    int n = 0;
    std::error_code ec;
    for (int i = 0; i < 10; ++i) n += fs::exists(out / "jobs" / ("s" + std::to_string(i)) / "result.json", ec);
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (results() < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const int finished = results();
  ASSERT_GE(finished, 3);
  ASSERT_LT(finished, 10) << "the batch ended before it could be killed";

  const auto r = meshprep_cmd("batch --template " + q(tmpl) + " --inputs " + q(inputs) + " --output-dir " + q(out) + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_jsonl(out / "summary.jsonl");
  ASSERT_EQ(rows.size(), 10u);
  std::set<std::string> names;
  int skipped = 0;
  for (const auto& row : rows) {
    names.insert(row["name"].get<std::string>());
    skipped += row["status"] == "skipped";
    EXPECT_TRUE(row["status"] == "skipped" || row["status"] == "succeeded") << row.dump();
    EXPECT_EQ(row["faces_in"], 20 * 256);  // icosphere, 4 subdivisions
  }
  EXPECT_EQ(names.size(), 10u);
  EXPECT_EQ(skipped, finished);
  // The killed run's summary was incomplete ("running"): it did not become the baseline.
  EXPECT_FALSE(fs::exists(out / "summary.prev.jsonl"));
}

TEST(BatchRun, ShardsPartitionAndMergeListsEveryJobOnce) {
  TempDir dir("batch_shard");
  write_boxes(dir / "bodies", 8);
  write_text(dir / "t.json", job_json("t", "x.stl"));
  std::set<std::string> seen;
  std::size_t total = 0;
  std::string dirs;
  for (int s = 0; s < 2; ++s) {
    const fs::path out = dir / ("shard" + std::to_string(s));
    dirs += " " + q(out);
    const auto r = meshprep_cmd("batch --template " + q(dir / "t.json") + " --inputs " + q(dir / "bodies/*.stl") + " --output-dir " +
                                q(out) + " --shard " + std::to_string(s) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const auto& row : read_jsonl(out / "summary.jsonl")) {
      const std::string name = row["name"];
      EXPECT_EQ(batch::shard_of(name, 2), s) << name;
      EXPECT_EQ(row["shard"], s);
      seen.insert(name);
      ++total;
    }
  }
  EXPECT_EQ(total, 8u);  // disjoint ...
  EXPECT_EQ(seen.size(), 8u);  // ... and complete
  const auto r = meshprep_cmd("batch --merge" + dirs + " --output-dir " + q(dir / "merged"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto merged = read_jsonl(dir / "merged/summary.jsonl");
  ASSERT_EQ(merged.size(), 8u);
  std::set<std::string> merged_names;
  for (const auto& row : merged) merged_names.insert(row["name"].get<std::string>());
  EXPECT_EQ(merged_names, seen);
  EXPECT_EQ(count_of(read_text(dir / "merged/dashboard.html"), "<tr id=\"job-"), 8);
  // Merging a shard twice still lists each job once.
  const auto again = meshprep_cmd("batch --merge" + dirs + dirs + " --output-dir " + q(dir / "merged2"));
  EXPECT_EQ(read_jsonl(dir / "merged2/summary.jsonl").size(), 8u);
}

namespace {

// A job file of the dashboard tests: clean (orientation kept as read), the JSON and HTML
// reports, two gates.
std::string dashboard_job(const std::string& input, const std::string& reference = "") {
  json j = {{"version", 1},
            {"input", {{"path", input}}},
            {"stages", json::array({{{"type", "clean"}, {"orient", false}}})},
            {"output", {{"mesh", "out.stl"}, {"report", "report.json"}, {"html", "report.html"}}},
            {"gates", {{"max_normal_deviation_p95_deg", 10}, {"closed", true}}}};
  if (!reference.empty()) j["reference"] = {{"path", reference}};
  return j.dump();
}

std::string dump_dom(const fs::path& page, std::string* log) {
  TempDir profile("chromium_profile");
  const auto r = run_command("timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-background-networking"
                             " --disable-component-update --disable-sync --no-first-run --enable-logging=stderr --v=0"
                             " --user-data-dir=" + q(profile.path()) + " --dump-dom 'file://" + page.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  *log = r.err;
  return r.out;
}

// The <tr> of job `name` in a page.
std::string job_row_html(const std::string& page, const std::string& name) {
  const std::size_t start = page.find("<tr id=\"job-" + name + "\"");
  if (start == std::string::npos) return "";
  return page.substr(start, page.find("</tr>", start) - start);
}

}  // namespace

// A batch of four cubes (sizes 1 to 4: the same shape, p95 normal deviation 0), one absurd job
// (an inside-out cube measured against an outward one: p95 180°, its gate fails) and a file that
// is not a mesh, loaded in headless Chromium: every job is listed, each link of a row points at a
// file that exists (relative to the page), the absurd row is flagged with a tooltip naming the
// value and the normal rows are not, the gate thresholds are shown, the charts have labelled
// ticks, and the page logs no error.
TEST(BatchDashboard, LoadsInHeadlessChromiumLinksAndFlagsTheAbsurdJob) {
  if (!fs::exists("/usr/bin/chromium")) GTEST_SKIP() << "chromium not installed";
  TempDir dir("batch_dash");
  for (int i = 0; i < 4; ++i) {
    const double s = 1 + i;
    write_mesh_to(meshprep::test::box({0, 0, 0}, {s, s, s}, 4), dir / ("bodies/cube" + std::to_string(i) + ".stl"));
    write_text(dir / ("jobs/cube" + std::to_string(i) + ".json"), dashboard_job("../bodies/cube" + std::to_string(i) + ".stl"));
  }
  write_mesh_to(inverted(meshprep::test::box({0, 0, 0}, {1, 1, 1}, 4)), dir / "bodies/inside_out.stl");
  write_text(dir / "jobs/absurd.json", dashboard_job("../bodies/inside_out.stl", "../bodies/cube0.stl"));
  write_text(dir / "bodies/bad.stl", "not a mesh");
  write_text(dir / "jobs/bad.json", dashboard_job("../bodies/bad.stl"));
  const fs::path out = dir / "out";
  const auto run = meshprep_cmd("batch --jobs-dir " + q(dir / "jobs") + " --output-dir " + q(out));
  EXPECT_EQ(run.exit_code, 3) << run.err;  // the bad input; the absurd job's gate failure is exit 1
  const auto rows = by_name(read_jsonl(out / "summary.jsonl"));
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows.at("absurd")["status"], "gates_failed");
  EXPECT_NEAR(rows.at("absurd")["normal_deviation_p95_deg"].get<double>(), 180, 1e-6);
  EXPECT_EQ(rows.at("absurd")["manifold"], true);
  EXPECT_EQ(rows.at("absurd")["self_intersecting_pairs"], 0);

  // The folder is moved before it is opened: the links are relative to the page.
  const fs::path moved = dir / "moved";
  fs::rename(out, moved);
  std::string log;
  const std::string page = dump_dom(moved / "dashboard.html", &log);
  EXPECT_EQ(count_of(page, "<tr id=\"job-"), 6);
  EXPECT_NE(page.find("data-ready=\"1\""), std::string::npos) << "the page's script did not run to its end";
  EXPECT_NE(page.find("data-rows=\"6\""), std::string::npos);
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  EXPECT_EQ(log.find(":CONSOLE("), std::string::npos) << log;

  const std::regex href("href=\"([^\"#]+)\"");
  for (const char* name : {"cube0", "cube1", "cube2", "cube3", "absurd", "bad"}) {
    const std::string row = job_row_html(page, name);
    ASSERT_FALSE(row.empty()) << name;
    std::set<std::string> links;
    for (auto it = std::sregex_iterator(row.begin(), row.end(), href); it != std::sregex_iterator(); ++it) links.insert((*it)[1]);
    for (const auto& l : links) {
      EXPECT_FALSE(l.front() == '/' || l.find("://") != std::string::npos) << name << ": " << l << " is not relative";
      EXPECT_TRUE(fs::exists(moved / l)) << name << ": " << l;
    }
    const bool reported = std::string(name) != "bad";
    // The name opens the HTML report, "3D view" the same page, "JSON" the report; every job that ran has its log.
    EXPECT_EQ(links.count("jobs/" + std::string(name) + "/report.html"), reported ? 1u : 0u) << name;
    EXPECT_EQ(links.count("jobs/" + std::string(name) + "/report.json"), reported ? 1u : 0u) << name;
    EXPECT_EQ(links.count("jobs/" + std::string(name) + "/log.txt"), 1u) << name;
    EXPECT_EQ(row.find(">3D view</a>") != std::string::npos, reported) << name;
    const bool flagged = row.find(" flagged\"") != std::string::npos;
    EXPECT_EQ(flagged, std::string(name) == "absurd") << name << ": " << row;
  }
  const std::string absurd = job_row_html(page, "absurd");
  EXPECT_NE(absurd.find("p95 normal deviation 180 deg is above the batch's usual range"), std::string::npos) << absurd;
  EXPECT_NE(absurd.find("gate max_normal_deviation_p95_deg failed: 180"), std::string::npos) << absurd;
  EXPECT_NE(absurd.find("class=\"out\""), std::string::npos);   // the p95 cell itself
  EXPECT_NE(absurd.find("class=\"flag\""), std::string::npos);  // the visible marker
  // The gate thresholds, with how many jobs set and failed each.
  EXPECT_NE(page.find("<td>max_normal_deviation_p95_deg</td><td>≤ 10</td><td>6</td><td>1</td><td>1</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>closed</td><td>= true</td><td>6</td><td>0</td><td>1</td>"), std::string::npos);
  // The rule is stated; six charts, each with ticks on both axes and its unit.
  EXPECT_NE(page.find("modified z-score of Iglewicz &amp; Hoaglin"), std::string::npos);
  EXPECT_EQ(count_of(page, "<figure class=\"chart\">"), 6);
  EXPECT_GE(count_of(page, "class=\"tick\""), 6 * 6);
  EXPECT_NE(page.find("p95 normal deviation (deg)</text>"), std::string::npos);
}

// An all-skipped rerun (every job's resume key matched) shows the recorded values: the summary
// keeps each job's wall time, memory and report figures, and the time chart has them all.
TEST(BatchDashboard, AllSkippedRerunKeepsTheRecordedValues) {
  TempDir dir("batch_skipped");
  write_boxes(dir / "bodies", 3);
  write_text(dir / "t.json", job_json("t", "x.stl"));
  const fs::path out = dir / "out";
  const std::string args = "batch --template " + q(dir / "t.json") + " --inputs " + q(dir / "bodies/*.stl") + " --output-dir " + q(out);
  ASSERT_EQ(meshprep_cmd(args).exit_code, 0);
  const auto first = by_name(read_jsonl(out / "summary.jsonl"));
  ASSERT_EQ(meshprep_cmd(args).exit_code, 0);
  const auto again = by_name(read_jsonl(out / "summary.jsonl"));
  ASSERT_EQ(again.size(), 3u);
  for (const auto& [name, row] : again) {
    EXPECT_EQ(row["status"], "skipped") << name;
    EXPECT_GT(row["wall_s"].get<double>(), 0) << name;
    for (const char* key : {"wall_s", "max_rss_mb", "faces_out", "min_angle_deg", "closed", "manifold", "self_intersecting_pairs", "report"})
      EXPECT_EQ(row[key], first.at(name)[key]) << name << " " << key;
  }
  const std::string page = read_text(out / "dashboard.html");
  EXPECT_EQ(page.find("no values"), std::string::npos);
  const std::size_t chart = page.find("<figcaption>wall time <span class=\"n\">(3 jobs)</span>");
  ASSERT_NE(chart, std::string::npos);
  EXPECT_NE(page.find("as recorded by the run that made their result", chart), std::string::npos);
}
