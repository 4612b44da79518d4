#include "service/serve/workers.h"

#include "pipeline/core/timer.h"
#include "service/job_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

void DurationHistogram::observe(double seconds) {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) ++counts_[i];
  ++count_;
  sum_ += seconds;
}

std::string DurationHistogram::render(const std::string& name, const std::string& help) const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "# HELP " << name << " " << help << "\n# TYPE " << name << " histogram\n";
  for (std::size_t i = 0; i < kBuckets.size(); ++i) out << name << "_bucket{le=\"" << kBuckets[i] << "\"} " << counts_[i] << "\n";
  out << name << "_bucket{le=\"+Inf\"} " << count_ << "\n";
  char sum[64];
  std::snprintf(sum, sizeof sum, "%.6f", sum_);
  out << name << "_sum " << sum << "\n" << name << "_count " << count_ << "\n";
  return out.str();
}

// One running job: its Context (cancellation, progress) and who asked it to stop.
struct WorkerPool::Running {
  explicit Running(std::shared_ptr<spdlog::logger> log) : ctx(std::move(log)) {}
  Context ctx;
  std::atomic<bool> user_cancel{false};
  std::atomic<bool> timed_out{false};
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  mutable std::mutex mutex;          // guards the progress fields (read by the HTTP threads)
  std::string stage;
  double fraction = 0;

  // run_job reports the job's share done under the name of its stage (job_runner.cpp).
  void on_progress(std::string_view s, double f) {
    std::lock_guard lock(mutex);
    if (s != stage) stage = s;
    fraction = std::max(fraction, std::clamp(f, 0.0, 1.0));
  }
};

WorkerPool::WorkerPool(JobQueue& queue, StateLayout layout, fs::path data_root, int workers,
                       std::shared_ptr<spdlog::logger> logger, double job_timeout_s)
    : queue_(queue), layout_(std::move(layout)), data_root_(std::move(data_root)),
      worker_count_(static_cast<std::size_t>(std::max(1, workers))), logger_(std::move(logger)), job_timeout_s_(job_timeout_s) {}

WorkerPool::~WorkerPool() { stop(); }

void WorkerPool::start() {
  for (std::size_t i = 0; i < worker_count_; ++i) threads_.emplace_back([this] { loop(); });
  if (job_timeout_s_ > 0) watchdog_ = std::thread([this] { watch_deadlines(); });
}

// Four times a second: running jobs past --job-timeout-s are asked to stop.
void WorkerPool::watch_deadlines() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    const auto now = std::chrono::steady_clock::now();
    for (auto& [id, r] : running_)
      if (!r->timed_out && std::chrono::duration<double>(now - r->started).count() > job_timeout_s_) {
        r->timed_out = true;
        r->ctx.request_cancel();
        logger_->warn("job {}: past --job-timeout-s = {} s, cancelling", id, job_timeout_s_);
      }
    watchdog_wake_.wait_for(lock, std::chrono::milliseconds(250), [this] { return stopping_; });
  }
}

void WorkerPool::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    for (auto& [id, r] : running_) r->ctx.request_cancel();
  }
  wake_.notify_all();
  watchdog_wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
  if (watchdog_.joinable()) watchdog_.join();
}

void WorkerPool::notify() {
  {
    std::lock_guard lock(mutex_);
    ++wakeups_;
  }
  wake_.notify_one();
}

bool WorkerPool::cancel_running(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = running_.find(id);
  if (it == running_.end()) return false;
  it->second->user_cancel = true;
  it->second->ctx.request_cancel();
  return true;
}

std::optional<JobProgress> WorkerPool::progress(const std::string& id) const {
  std::shared_ptr<Running> r;
  {
    std::lock_guard lock(mutex_);
    const auto it = running_.find(id);
    if (it == running_.end()) return std::nullopt;
    r = it->second;
  }
  std::lock_guard lock(r->mutex);
  return JobProgress{r->fraction, r->stage};
}

void WorkerPool::loop() {
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    std::optional<JobRecord> job;
    try {
      job = queue_.claim_next();
    } catch (const std::exception& e) {
      logger_->error("job queue: {}", e.what());
    }
    if (job) {
      run_one(*job);
      continue;
    }
    std::unique_lock lock(mutex_);
    // The timeout is a safety net only: every submission notifies.
    wake_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_ || wakeups_ > 0; });
    if (wakeups_ > 0) --wakeups_;
  }
}

namespace {

json error_json(const JobError& e) {
  return {{"code", static_cast<int>(e.code)}, {"where", e.where}, {"message", e.message}};
}

JobError spec_error(const config::JobSpecError& e) {
  std::string message = "invalid job spec";
  for (const auto& d : e.diagnostics().items()) message += "; " + (d.pointer.empty() ? "/" : d.pointer) + ": " + d.message;
  return {ExitCode::InvalidJob, e.where(), message};
}

}  // namespace

void WorkerPool::run_one(const JobRecord& job) {
  const Timer timer;
  auto log = std::make_shared<spdlog::logger>("job " + job.id.substr(0, 8), logger_->sinks().begin(), logger_->sinks().end());
  log->set_level(logger_->level());
  const fs::path out_dir = layout_.outputs(job.id);
  std::error_code ec;
  fs::remove_all(out_dir, ec);  // a previous, interrupted attempt's files are never served

  JobOutcome outcome;
  std::shared_ptr<Running> running;
  fs::path report_path;
  try {
    const config::JobSpec spec = resolve_served_job(job.spec, job.source, layout_.inputs(job.id), out_dir, data_root_, false);
    report_path = spec.output.report;
    running = std::make_shared<Running>(log);
    {
      std::lock_guard lock(mutex_);
      running_[job.id] = running;
      if (stopping_) running->ctx.request_cancel();
    }
    // A DELETE between the claim and the registration above set only the database flag.
    const auto fresh = queue_.get(job.id);
    if (job.cancel_requested || (fresh && fresh->cancel_requested)) running->user_cancel = true, running->ctx.request_cancel();
    running->ctx.set_progress_callback([r = running.get()](std::string_view s, double f) { r->on_progress(s, f); });
    ++busy_;
    log->info("started (attempt {}): {}", job.attempts, job.name);
    outcome = run_job(spec, running->ctx);
    --busy_;
  } catch (const config::JobSpecError& e) {  // e.g. a symlink swapped since submission
    outcome.error = spec_error(e);
    outcome.code = ExitCode::InvalidJob;
  } catch (const std::exception& e) {
    outcome.error = to_job_error(e);
    outcome.code = outcome.error->code;
  }
  {
    std::lock_guard lock(mutex_);
    running_.erase(job.id);
  }
  const double seconds = timer.elapsed_s();
  const bool timed_out = running && running->timed_out && !running->user_cancel;
  const bool cancelled = outcome.error && running && running->ctx.cancel_requested() && !timed_out;
  if (outcome.error && timed_out) {
    char text[128];
    std::snprintf(text, sizeof text, "the job ran past --job-timeout-s = %g s and was cancelled", job_timeout_s_);
    outcome.error = JobError{ExitCode::ResourceLimit, "", text};
    outcome.code = ExitCode::ResourceLimit;
    fs::remove_all(out_dir, ec);
  }
  try {
    if (cancelled && !running->user_cancel) {  // server shutdown: run it again after the restart
      fs::remove_all(out_dir, ec);
      queue_.requeue(job.id);
      log->info("interrupted by shutdown; requeued");
      return;
    }
    if (cancelled) {
      fs::remove_all(out_dir, ec);
      queue_.finish(job.id, "cancelled", std::nullopt, nullptr, nullptr);
      log->info("cancelled after {:.2f} s", seconds);
      return;
    }
    const json summary = outcome.summary();
    json result = nullptr;
    if (!outcome.error) {
      result = {{"artifacts", artifact_list(outcome.outputs, out_dir)},
                {"report", report_path.filename().string()},
                {"gates_failed", summary["gates_failed"]}};
    }
    queue_.finish(job.id, summary["status"].get<std::string>(), static_cast<int>(outcome.code),
                  outcome.error ? error_json(*outcome.error) : json(nullptr), result);
    durations_.observe(seconds);
    log->info("{} (exit {}) in {:.2f} s", summary["status"].get<std::string>(), static_cast<int>(outcome.code), seconds);
  } catch (const std::exception& e) {
    logger_->error("job {}: cannot record the result: {}", job.id, e.what());
  }
}

}  // namespace meshprep::service
