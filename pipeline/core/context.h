// One Context per job: logger, progress reporting, cancellation and the reference surface.
// Stages take it by reference; it owns nothing a stage must free.
#pragma once

#include "pipeline/core/error.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string_view>

namespace meshprep {

class ReferenceSurface;

class Context {
 public:
  Context();
  explicit Context(std::shared_ptr<spdlog::logger> logger);

  spdlog::logger& log() const { return *logger_; }

  // Progress of the running stage in [0, 1]; throttled by the callback owner, cheap to call.
  using ProgressFn = std::function<void(std::string_view stage, double fraction)>;
  void set_progress_callback(ProgressFn fn) { progress_ = std::move(fn); }
  void progress(std::string_view stage, double fraction) const {
    if (progress_) progress_(stage, fraction);
  }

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
  std::shared_ptr<spdlog::logger> logger_;
  ProgressFn progress_;
  std::atomic<bool> cancelled_{false};
  std::shared_ptr<const ReferenceSurface> reference_;
};

}  // namespace meshprep
