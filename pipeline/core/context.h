// One Context per job: logger, progress reporting, cancellation and the reference surface.
// Stages take it by reference; it owns nothing a stage must free.
#pragma once

#include "pipeline/core/error.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace meshprep {

class ReferenceSurface;

class Context {
 public:
  Context();
  explicit Context(std::shared_ptr<spdlog::logger> logger);

  spdlog::logger& log() const { return *logger_; }

  // Progress: a stage reports the share of its own work done, in [0, 1], from the thread that
  // runs it (a parallel loop reports through parallel_for_each_task's calling thread,
  // parallel.h). A ProgressScope maps what is reported while it lives into a part of the
  // enclosing range and names it: the job runner opens one per stage, so the callback gets the
  // job's share done under the name of the job's stage, also while a stage runs another inside
  // (remesh's feature detection is reported as "remesh"). A report that moves the callback's
  // value by less than kProgressStep under the same name is dropped, so a loop may report at
  // every step for the cost of a comparison.
  using ProgressFn = std::function<void(std::string_view stage, double fraction)>;
  static constexpr double kProgressStep = 1e-3;
  void set_progress_callback(ProgressFn fn) { progress_ = std::move(fn); }
  void progress(std::string_view stage, double fraction) const;

  // Cancellation: another thread (a signal handler, a server) calls request_cancel(); stages
  // call check_cancel() between passes, which throws Cancelled.
  void request_cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancel_requested() const { return cancelled_.load(std::memory_order_relaxed); }
  // The flag itself, for long loops in code that takes no Context (core searches): they stop
  // early when it is set, and the caller's check_cancel() then throws.
  const std::atomic<bool>* cancel_flag() const { return &cancelled_; }
  void check_cancel() const {
    if (cancel_requested()) throw Cancelled();
  }

  // The reference surface the report measures against (the input as read unless the job names
  // one); stages follow it only when asked (project_onto). Null until set.
  void set_reference(std::shared_ptr<const ReferenceSurface> ref) { reference_ = std::move(ref); }
  const ReferenceSurface* reference() const { return reference_.get(); }
  std::shared_ptr<const ReferenceSurface> reference_ptr() const { return reference_; }

 private:
  friend class ProgressScope;
  struct ProgressRange {
    double lo = 0, hi = 1;  // what a stage's 0 and 1 become for the callback
    std::string_view name;  // the outermost scope's name; empty: the reporting stage's own
  };

  std::shared_ptr<spdlog::logger> logger_;
  ProgressFn progress_;
  ProgressRange range_;
  mutable double last_fraction_ = -1;  // what the callback got last, and under which name
  mutable std::string last_stage_;
  std::atomic<bool> cancelled_{false};
  std::shared_ptr<const ReferenceSurface> reference_;
};

// While it lives, progress reported through `ctx` fills [lo, hi] (shares of the enclosing
// range) and carries `name` unless an enclosing scope named it already; `name` must outlive the
// scope. A named scope reports its start, so the callback learns of a stage before the stage's
// own first report.
class ProgressScope {
 public:
  ProgressScope(Context& ctx, double lo, double hi, std::string_view name = {});
  ~ProgressScope() { ctx_.range_ = saved_; }
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  Context& ctx_;
  Context::ProgressRange saved_;
};

// The share [lo, hi] of a stage's progress that attempt k (0, 1, ...) of a retry loop fills:
// the first attempt 70%, each further one half of what is left, so that any number of
// attempts keeps moving forward.
inline std::pair<double, double> attempt_share(int attempt) {
  return {attempt == 0 ? 0.0 : 1 - std::ldexp(0.3, 1 - attempt), 1 - std::ldexp(0.3, -attempt)};
}

}  // namespace meshprep
