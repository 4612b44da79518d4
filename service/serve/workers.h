// The worker pool of `meshprep serve`: N threads claim queued jobs from the durable queue and run
// them in-process with run_job. In-process threads rather than child processes: kill -9 of the
// server takes its jobs down with it (nothing keeps writing into a job folder the restarted
// server requeues), progress and cancellation go straight through the job's Context, and a job
// that crashes the process is retried a bounded number of times after the restart and then
// failed, so a poison mesh cannot loop forever. Per-job memory/time limits in child processes are
// what `meshprep batch` offers; run the service under a supervisor (systemd, Docker restart).
#pragma once

#include "service/serve/queue.h"
#include "service/serve/jobs.h"

#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace meshprep::service {

// Prometheus histogram of job run times (seconds), since server start.
class DurationHistogram {
 public:
  static constexpr std::array<double, 12> kBuckets = {0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300, 900, 3600};
  void observe(double seconds);
  std::string render(const std::string& name, const std::string& help) const;

 private:
  mutable std::mutex mutex_;
  std::array<std::uint64_t, kBuckets.size()> counts_{};
  std::uint64_t count_ = 0;
  double sum_ = 0;
};

struct JobProgress {
  double fraction = 0;  // estimated share of the job done, [0, 1]: each stage and the quality report an equal share
  std::string stage;    // the job's stage running ("quality" for the report; "" before the first report)
};

class WorkerPool {
 public:
  // job_timeout_s > 0: a running job past it is cancelled (its stages and the quality report's
  // searches stop at their next check) and ends `failed` with exit 5.
  WorkerPool(JobQueue& queue, StateLayout layout, std::filesystem::path data_root, int workers,
             std::shared_ptr<spdlog::logger> logger, double job_timeout_s = 0);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start();
  // Graceful stop: running jobs are cancelled and put back in the queue (attempt not counted).
  void stop();
  // A job was queued: wake one idle worker.
  void notify();
  // DELETE of a running job: ctx.request_cancel(); the job ends `cancelled`. False if not running here.
  bool cancel_running(const std::string& id);
  std::optional<JobProgress> progress(const std::string& id) const;

  int workers() const { return static_cast<int>(worker_count_); }
  int busy() const { return busy_.load(); }
  const DurationHistogram& durations() const { return durations_; }

 private:
  struct Running;
  void loop();
  void watch_deadlines();
  void run_one(const JobRecord& job);

  JobQueue& queue_;
  StateLayout layout_;
  std::filesystem::path data_root_;
  std::size_t worker_count_;
  std::shared_ptr<spdlog::logger> logger_;
  double job_timeout_s_;
  std::vector<std::thread> threads_;
  std::thread watchdog_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable watchdog_wake_;  // the watchdog's own, so a notify() always reaches a worker
  int wakeups_ = 0;
  bool stopping_ = false;
  std::map<std::string, std::shared_ptr<Running>> running_;
  std::atomic<int> busy_{0};
  DurationHistogram durations_;
};

}  // namespace meshprep::service
