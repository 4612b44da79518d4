// The one timer for stage results and logs: seconds on the steady clock since construction (or
// the last lap). Wall-clock timestamps (job start times, `updated_at`) are not durations and stay
// on std::chrono::system_clock where they are made.
#pragma once

#include <chrono>

namespace meshprep {

class Timer {
 public:
  Timer() : start_(Clock::now()), lap_(start_) {}
  // Seconds since construction.
  double elapsed_s() const { return seconds(Clock::now() - start_); }
  // Seconds since the previous lap_s() (or construction); starts the next lap.
  double lap_s() {
    const Clock::time_point now = Clock::now();
    const double s = seconds(now - lap_);
    lap_ = now;
    return s;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
  Clock::time_point start_, lap_;
};

}  // namespace meshprep
