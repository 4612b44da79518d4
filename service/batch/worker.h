// Child processes of a batch: fork + exec with an address-space limit (RLIMIT_AS), stdout/stderr
// to files, a deadline (SIGTERM, then SIGKILL after a grace period), death with the parent
// (PR_SET_PDEATHSIG), and the rule that turns how a child ended into a job status.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace meshprep::service::batch {

struct ChildLimits {
  std::size_t memory_limit_mb = 0;  // RLIMIT_AS in MiB; 0 = none
  double timeout_s = 0;             // wall-clock deadline in seconds; 0 = none
  double kill_grace_s = 10;         // SIGTERM → SIGKILL grace in seconds
};

struct ChildSpec {
  std::vector<std::string> argv;    // argv[0] is the executable path
  std::filesystem::path stdout_path, stderr_path;
};

// How a child ended.
struct ChildExit {
  int exit_code = -1;             // exit status when it exited, else -1
  int signal = 0;                 // the terminating signal, else 0
  bool term_sent = false;         // the batch sent SIGTERM (deadline or interruption)
  bool kill_sent = false;         // the batch sent SIGKILL (grace period over)
  bool deadline_hit = false;      // the deadline passed while it ran
  double wall_s = 0;              // start to reap
  double max_rss_mb = 0;          // peak resident set (getrusage of the child)
  double peak_vm_mb = 0;          // largest VmPeak sampled from /proc while it ran (0 if never sampled)
};

// A set of running children, polled by one thread (the batch's loop).
class ChildPool {
 public:
  explicit ChildPool(ChildLimits limits) : limits_(limits) {}
  ~ChildPool();  // kills and reaps anything still running
  ChildPool(const ChildPool&) = delete;
  ChildPool& operator=(const ChildPool&) = delete;

  // Starts a child; `tag` comes back with its exit. Throws Error(Processing) if fork fails.
  void start(int tag, const ChildSpec& spec);
  // Enforces deadlines, samples memory, reaps; returns the children that ended since last call.
  std::vector<std::pair<int, ChildExit>> poll();
  // SIGTERM to every child now (the batch is being interrupted); poll() SIGKILLs after the grace.
  void terminate_all();
  std::size_t running() const { return children_.size(); }

 private:
  struct Child;
  void signal_child(Child& c, int sig);
  ChildLimits limits_;
  std::vector<Child*> children_;
};

// The batch's verdict on one child.
struct JobVerdict {
  std::string status;   // succeeded | gates_failed | failed | oom | timeout
  int exit_code = 4;
  std::string error;    // empty when succeeded / gates_failed
};

// The rule (documented in docs/running.md):
// - the deadline passed and the child did not finish with 0/1 → timeout, exit 5;
// - exit 5 with an out-of-memory message (the runner maps std::bad_alloc to 5) → oom;
// - exit 4 with an out-of-memory message (a library's own allocation failure, e.g. Embree's
//   device) while a memory limit is set → oom, exit 5;
// - killed by SIGKILL the batch did not send → oom (the kernel's or a cgroup's OOM killer);
// - killed by SIGABRT/SIGSEGV/SIGBUS, or exit 127 (the loader failed), with a memory limit set
//   and either an allocation failure in its log, a std::terminate (SIGABRT after "terminate
//   called": an allocation or thread creation failing where it cannot throw), or a sampled
//   VmPeak >= 90% of the limit → oom;
// - other signals → failed, exit 4 ("killed by SIGxxx"); other exits → their own code, with
//   the child's JSON error message when it printed one.
// `run_json` is the child's stdout, `log_tail` the end of its stderr.
JobVerdict classify_exit(const ChildExit& exit, const ChildLimits& limits, const std::string& run_json,
                         const std::string& log_tail);

}  // namespace meshprep::service::batch
