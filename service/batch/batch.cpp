// The batch loop: plan → for each job of this shard either reuse its recorded successful result
// (same resume key) or run it in a child process → record result.json atomically → summary,
// CSV and dashboard. One thread polls the children; crash-safety comes from result.json being
// written last and atomically: a job without one is simply run again.
#include "service/batch/batch.h"

#include "config/job_spec.h"
#include "io/atomic_file.h"
#include "pipeline/core/version.h"
#include "report/json_text.h"
#include "service/batch/plan.h"
#include "service/batch/summary.h"
#include "service/batch/worker.h"
#include "service/sha256.h"
#include "service/solid_input.h"

#include <chrono>
#include <csignal>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace batch;

namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_batch_signal = 0;
extern "C" void on_batch_signal(int sig) { g_batch_signal = sig; }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string read_tail(const fs::path& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  in.seekg(from);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json read_json_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return json();
  return json::parse(in, nullptr, false);
}

int aggregate_exit_code(const std::vector<SummaryRow>& rows) {
  int code = 0;
  for (const auto& r : rows) code = std::max(code, r.status == "skipped" ? 0 : r.exit_code);
  return code;
}

std::string format_duration(double s) {
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

// summary.jsonl of a finished batch becomes summary.prev.jsonl: the baseline of the dashboard.
// A batch that was killed (batch.json still "running") keeps the older baseline.
void rotate_previous_summary(const fs::path& root) {
  const fs::path summary = root / "summary.jsonl";
  std::error_code ec;
  if (!fs::exists(summary, ec)) return;
  const json state = read_json_file(root / "batch.json");
  if (state.is_object() && state.value("state", "") == "running") return;
  fs::rename(summary, root / "summary.prev.jsonl", ec);
  if (ec) throw Error(ExitCode::Processing, summary.string(), "cannot keep the previous summary: " + ec.message());
}

void write_outputs(const fs::path& root, std::vector<SummaryRow> rows, const fs::path& compare, const std::string& title) {
  std::sort(rows.begin(), rows.end(), [](const SummaryRow& a, const SummaryRow& b) { return a.name < b.name; });
  Comparison cmp;
  std::error_code ec;
  if (!compare.empty() && fs::exists(compare, ec)) {
    cmp = compare_summaries(read_summary(compare), rows);
    cmp.previous = compare.string();
  }
  io::write_file_atomic(root / "summary.jsonl", summary_jsonl(rows));
  io::write_file_atomic(root / "summary.csv", summary_csv(rows));
  io::write_file_atomic(root / "dashboard.html", render_dashboard(rows, cmp, title, root));
}

struct Prepared {
  bool run = false;
  SummaryRow row;
  fs::path report;                   // where the child's report will be
  std::optional<fs::path> html;      // and its HTML report, when the job writes one
};

// The job's log, when its child ran.
std::string log_of(const SummaryRow& row) {
  std::error_code ec;
  const fs::path log = fs::path(row.dir) / "log.txt";
  return fs::exists(log, ec) ? log.string() : "";
}

// What the job's report says, and where its reports are; the row is left as it was when the
// report is missing or unreadable.
void record_report(SummaryRow& row, const Prepared& p) {
  const json report = read_json_file(p.report);
  if (!report.is_object()) return;
  fill_metrics(row, report);
  row.report = p.report.string();
  std::error_code ec;
  if (p.html && fs::exists(*p.html, ec)) row.html = p.html->string();
}

class BatchRun {
 public:
  BatchRun(const BatchOptions& o, std::shared_ptr<spdlog::logger> log) : o_(o), log_(std::move(log)) {
    root_ = fs::absolute(o.output_dir).lexically_normal();
    limits_ = {o.memory_limit_mb, o.timeout_s, o.kill_grace_s};
    compare_ = !o.compare.empty() ? o.compare : root_ / "summary.prev.jsonl";
  }
  int run();

 private:
  Prepared prepare(const PlannedJob& job);
  void finish(std::size_t index, const ChildExit& exit);
  void record(std::size_t index, SummaryRow row, bool write_result);
  void progress(bool force);
  void write_state(const std::string& state);

  const BatchOptions& o_;
  std::shared_ptr<spdlog::logger> log_;
  fs::path root_, compare_;
  ChildLimits limits_;
  std::vector<PlannedJob> jobs_;
  std::vector<Prepared> prepared_;
  std::vector<std::optional<SummaryRow>> rows_;
  std::map<std::string, int> counts_;
  std::size_t done_ = 0, ran_ = 0, running_ = 0;
  Clock::time_point t0_ = Clock::now(), last_progress_{}, last_summary_{};
  std::string interrupted_by_;
};

Prepared BatchRun::prepare(const PlannedJob& job) {
  Prepared p;
  SummaryRow& row = p.row;
  const fs::path dir = root_ / "jobs" / job.name;
  row.name = job.name;
  row.input = job.source;
  row.dir = dir.string();
  row.shard = o_.shard_index;
  row.shard_count = o_.shard_count;
  row.started_at = row.finished_at = utc_now();
  auto fail = [&](ExitCode code, const std::string& msg) {
    row.status = "failed", row.exit_code = static_cast<int>(code), row.error = msg;
    return p;
  };
  if (!job.error.empty()) return fail(ExitCode::InvalidJob, job.error);
  const std::string text = report::json_text(job.spec, 2) + "\n";
  config::ParseOptions popts;
  popts.output_dir = dir;
  config::JobSpec spec;
  try {
    spec = config::parse_job(text, dir / "job.json", popts);
    row.input = spec.volume ? spec.volume->path.string() : spec.csg ? "csg" : spec.input.string();
    const std::string input_sha = input_sha256(spec);
    const std::string ref_sha = spec.reference ? sha256_file(*spec.reference) : "";
    row.key = resume_key(spec.canonical_json, input_sha, ref_sha);
  } catch (const Error& e) {
    return fail(e.code(), e.where() + ": " + e.reason());
  }
  p.report = spec.output.report;
  p.html = spec.output.html;
  for (const auto& g : spec.gates) row.gates.push_back({g.name, config::gate_comparison(g.kind), config::gate_limit(g), nullptr, {}});
  const json recorded = read_json_file(dir / "result.json");
  std::error_code ec;
  if (!o_.force && recorded.is_object() && recorded.value("status", "") == "succeeded" && recorded.value("key", "") == row.key &&
      fs::exists(spec.output.report, ec) && (spec.output.mesh.empty() || fs::exists(spec.output.mesh, ec))) {
    SummaryRow reused = row_from_json(recorded);
    reused.status = "skipped";
    reused.result_status = "succeeded";
    reused.shard = o_.shard_index, reused.shard_count = o_.shard_count;
    reused.dir = row.dir;  // the batch root may have been moved since
    reused.input = row.input;
    reused.gates = row.gates;
    // The recorded values, as the report has them (also for a result.json older than a field).
    reused.log = log_of(reused);
    reused.report.clear(), reused.html.clear();  // recorded where the root was then
    record_report(reused, p);
    p.row = std::move(reused);
    return p;
  }
  fs::remove_all(dir, ec);  // stale outputs, temp files of a killed child, an old failure
  fs::create_directories(dir, ec);
  if (ec) return fail(ExitCode::Processing, dir.string() + ": cannot create the job folder: " + ec.message());
  io::write_file_atomic(dir / "job.json", text);
  p.run = true;
  return p;
}

void BatchRun::record(std::size_t index, SummaryRow row, bool write_result) {
  if (write_result) {
    json j = to_json(row);
    j["source"] = jobs_[index].source;
    try {
      std::error_code ec;
      fs::create_directories(row.dir, ec);  // a job refused before it ran has no folder yet
      io::write_file_atomic(fs::path(row.dir) / "result.json", report::json_text(j, 2) + "\n");
    } catch (const Error& e) {
      log_->error("{}: {}", e.where(), e.reason());
    }
  }
  ++counts_[row.status];
  ++done_;
  if (row.status != "skipped") ++ran_;
  if (row.status != "succeeded" && row.status != "skipped")
    log_->warn("job {}: {} (exit {}){}{}", row.name, row.status, row.exit_code, row.error.empty() ? "" : ": ", row.error);
  rows_[index] = std::move(row);
  progress(true);
}

void BatchRun::finish(std::size_t index, const ChildExit& exit) {
  --running_;
  SummaryRow row = prepared_[index].row;
  const fs::path dir = row.dir;
  const std::string run_json = read_tail(dir / "run.json", 1 << 20);
  JobVerdict v = classify_exit(exit, limits_, run_json, read_tail(dir / "log.txt", 16 << 10));
  if (!interrupted_by_.empty() && exit.term_sent && !exit.deadline_hit && v.exit_code > 1)
    v = {"failed", 5, "interrupted: the batch received " + interrupted_by_};
  row.status = v.status;
  row.exit_code = v.exit_code;
  row.error = v.error;
  row.wall_s = exit.wall_s;
  row.max_rss_mb = exit.max_rss_mb;
  row.finished_at = utc_now();
  row.log = log_of(row);
  if (v.exit_code <= 1) {
    record_report(row, prepared_[index]);
    if (row.report.empty()) row.status = "failed", row.exit_code = 4, row.error = "the job's report is missing or unreadable";
  }
  record(index, std::move(row), true);
}

void BatchRun::progress(bool force) {
  const auto now = Clock::now();
  if (!force && now - last_progress_ < std::chrono::seconds(10)) return;
  last_progress_ = now;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  const std::size_t left = jobs_.size() - done_;
  const double rate = elapsed > 0 ? 60.0 * static_cast<double>(ran_) / elapsed : 0;  // jobs per minute
  const int failed = counts_["failed"] + counts_["crashed"] + counts_["oom"] + counts_["timeout"];
  std::string eta = rate > 0 ? format_duration(60.0 * static_cast<double>(left) / rate) : "?";
  log_->info("batch: {}/{} done ({} ok, {} gates failed, {} failed, {} skipped), {} running, {} queued, {:.1f} jobs/min, ETA {}",
             done_, jobs_.size(), counts_["succeeded"], counts_["gates_failed"], failed, counts_["skipped"], running_,
             left - running_, rate, left ? eta : "0m00s");
  if (now - last_summary_ > std::chrono::seconds(30)) {  // a long night shows its progress on disk too
    last_summary_ = now;
    std::vector<SummaryRow> rows;
    for (const auto& r : rows_)
      if (r) rows.push_back(*r);
    write_outputs(root_, rows, compare_, "meshprep batch " + root_.filename().string() + " (in progress)");
  }
}

void BatchRun::write_state(const std::string& state) {
  json j = {{"state", state},      {"version", MESHPREP_VERSION}, {"jobs", jobs_.size()},
            {"shard", std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count)},
            {"updated_at", utc_now()}};
  io::write_file_atomic(root_ / "batch.json", report::json_text(j, 2) + "\n");
}

int BatchRun::run() {
  std::vector<PlannedJob> all = plan_jobs({o_.jobs_dir, o_.manifest, o_.template_job, o_.inputs_glob});
  for (auto& j : all)
    if (shard_of(j.name, o_.shard_count) == o_.shard_index) jobs_.push_back(std::move(j));
  log_->info("batch: {} jobs, {} in shard {}/{}, {} parallel, output {}", all.size(), jobs_.size(), o_.shard_index,
             o_.shard_count, o_.jobs, root_.string());
  fs::create_directories(root_ / "jobs");
  rotate_previous_summary(root_);
  write_state("running");
  prepared_.resize(jobs_.size());
  rows_.resize(jobs_.size());

  ChildPool pool(limits_);
  std::size_t next = 0;
  bool interrupting = false;
  while (next < jobs_.size() || pool.running() > 0) {
    if (g_batch_signal && !interrupting) {
      interrupting = true;
      interrupted_by_ = g_batch_signal == SIGINT ? "SIGINT" : "SIGTERM";
      log_->warn("batch: {} received: stopping {} running jobs, {} not started", interrupted_by_, pool.running(), jobs_.size() - next);
      pool.terminate_all();
    }
    while (!interrupting && pool.running() < static_cast<std::size_t>(o_.jobs) && next < jobs_.size()) {
      const std::size_t i = next++;
      prepared_[i] = prepare(jobs_[i]);
      if (!prepared_[i].run) {
        record(i, prepared_[i].row, prepared_[i].row.status != "skipped");
        continue;
      }
      const fs::path dir = prepared_[i].row.dir;
      pool.start(static_cast<int>(i), {{o_.executable.string(), "run", (dir / "job.json").string(), "--output-dir", dir.string(),
                                        "--log-level", o_.log_level},
                                       dir / "run.json", dir / "log.txt"});
      ++running_;
    }
    for (const auto& [tag, exit] : pool.poll()) finish(static_cast<std::size_t>(tag), exit);
    if (interrupting && pool.running() == 0) break;
    progress(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<SummaryRow> rows;
  for (const auto& r : rows_)
    if (r) rows.push_back(*r);
  write_outputs(root_, rows, compare_, "meshprep batch " + root_.filename().string());
  write_state(interrupting ? "interrupted" : "complete");
  const int code = aggregate_exit_code(rows);
  return interrupting ? std::max(code, static_cast<int>(ExitCode::ResourceLimit)) : code;
}

int merge_batches(const BatchOptions& o, spdlog::logger& log) {
  const fs::path root = fs::absolute(o.output_dir).lexically_normal();
  std::map<std::string, SummaryRow> by_name;
  int duplicates = 0;
  for (const auto& src : o.merge) {
    std::error_code ec;
    const fs::path file = fs::is_directory(src, ec) ? src / "summary.jsonl" : src;
    const json state = read_json_file(file.parent_path() / "batch.json");
    if (state.is_object() && state.value("state", "") != "complete")
      log.warn("merge: {} is a batch in state '{}'", file.parent_path().string(), state.value("state", ""));
    for (auto& row : read_summary(file)) {
      auto [it, inserted] = by_name.emplace(row.name, row);
      if (!inserted) {
        ++duplicates;
        if (row.finished_at > it->second.finished_at) it->second = std::move(row);  // the later run wins
      }
    }
  }
  if (duplicates) log.warn("merge: {} jobs appeared in more than one summary; kept the later result of each", duplicates);
  std::vector<SummaryRow> rows;
  for (auto& [name, row] : by_name) rows.push_back(std::move(row));
  fs::create_directories(root);
  rotate_previous_summary(root);
  write_outputs(root, rows, !o.compare.empty() ? o.compare : root / "summary.prev.jsonl", "meshprep batch " + root.filename().string());
  io::write_file_atomic(root / "batch.json", report::json_text(json({{"state", "complete"}, {"version", MESHPREP_VERSION}, {"jobs", rows.size()},
                                                                     {"merged_from", o.merge.size()}, {"updated_at", utc_now()}}),
                                                                2) + "\n");
  log.info("merge: {} jobs from {} summaries into {}", rows.size(), o.merge.size(), (root / "summary.jsonl").string());
  return aggregate_exit_code(rows);
}

}  // namespace

int run_batch(const BatchOptions& o, const std::shared_ptr<spdlog::logger>& logger) {
  try {
    if (o.output_dir.empty()) throw Error(ExitCode::InvalidJob, "batch", "--output-dir is required");
    if (!o.merge.empty()) return merge_batches(o, *logger);
    if (o.jobs < 1) throw Error(ExitCode::InvalidJob, "--jobs", "must be at least 1");
    struct SignalGuard {  // SIGINT/SIGTERM stop the batch cleanly while it runs
      void (*old_int)(int) = std::signal(SIGINT, on_batch_signal);
      void (*old_term)(int) = std::signal(SIGTERM, on_batch_signal);
      ~SignalGuard() { std::signal(SIGINT, old_int), std::signal(SIGTERM, old_term); }
    } guard;
    g_batch_signal = 0;
    return BatchRun(o, logger).run();
  } catch (const Error& e) {
    logger->error("{}: {}", e.where(), e.reason());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    logger->error("batch: {}", e.what());
    return static_cast<int>(ExitCode::Processing);
  }
}

}  // namespace meshprep::service
