// Child processes with limits. The child sets its own process group (deadline signals reach
// anything it spawns), RLIMIT_AS (allocation fails with ENOMEM → std::bad_alloc → exit 5 through
// the job runner) and PR_SET_PDEATHSIG (a killed batch leaves no orphan writing into a job
// folder that the rerun is about to clear). Only async-signal-safe calls run between fork and exec.
#include "service/batch/worker.h"

#include "pipeline/core/error.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace meshprep::service::batch {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kArenaMax = 4;  // MALLOC_ARENA_MAX of children under a memory limit

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// VmPeak of a running process in MiB, 0 when unreadable.
double vm_peak_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmPeak:", 0) == 0) return std::strtod(line.c_str() + 7, nullptr) / 1024.0;
  return 0;
}

[[noreturn]] void child_fail(const char* what) {
  // write(2) only: we are between fork and exec.
  const char* err = std::strerror(errno);
  ssize_t ignored = ::write(2, "meshprep batch: ", 16);
  ignored = ::write(2, what, std::strlen(what));
  ignored = ::write(2, ": ", 2);
  ignored = ::write(2, err, std::strlen(err));
  ignored = ::write(2, "\n", 1);
  (void)ignored;
  ::_exit(127);
}

}  // namespace

struct ChildPool::Child {
  int tag = 0;
  pid_t pid = -1;
  Clock::time_point started, term_at;
  ChildExit exit;
};

ChildPool::~ChildPool() {
  for (Child* c : children_) {
    ::kill(-c->pid, SIGKILL);
    ::kill(c->pid, SIGKILL);
    int status = 0;
    ::waitpid(c->pid, &status, 0);
    delete c;
  }
}

void ChildPool::start(int tag, const ChildSpec& spec) {
  std::vector<char*> argv;
  for (const auto& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // Under an address-space limit, glibc's per-thread malloc arenas (64 MiB of reserved address
  // space each, up to 8 per core) would count against the limit without holding data: cap them
  // unless the caller chose a value.
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  if (limits_.memory_limit_mb > 0 && !std::getenv("MALLOC_ARENA_MAX")) env_store.emplace_back("MALLOC_ARENA_MAX=" + std::to_string(kArenaMax));
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string out = spec.stdout_path.string(), err = spec.stderr_path.string();
  const pid_t parent = ::getpid();
  rlimit as{};
  as.rlim_cur = as.rlim_max = static_cast<rlim_t>(limits_.memory_limit_mb) << 20;

  const pid_t pid = ::fork();
  if (pid < 0) throw Error(ExitCode::Processing, "batch", std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0) child_fail("prctl");
    if (::getppid() != parent) ::_exit(127);  // the batch died before prctl took effect
    const int in_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (in_fd < 0 || out_fd < 0 || err_fd < 0) child_fail("cannot open the job's stdout/stderr files");
    if (::dup2(in_fd, 0) < 0 || ::dup2(out_fd, 1) < 0 || ::dup2(err_fd, 2) < 0) child_fail("dup2");
    if (limits_.memory_limit_mb > 0 && ::setrlimit(RLIMIT_AS, &as) != 0) child_fail("setrlimit(RLIMIT_AS)");
    ::execve(argv[0], argv.data(), envp.data());
    child_fail(argv[0]);
  }
  ::setpgid(pid, pid);  // also here, so a signal sent right after start reaches the group
  auto* c = new Child;
  c->tag = tag;
  c->pid = pid;
  c->started = Clock::now();
  children_.push_back(c);
}

void ChildPool::signal_child(Child& c, int sig) {
  ::kill(-c.pid, sig);  // the group: the job and anything it started
  ::kill(c.pid, sig);   // the job itself, should setpgid not have happened yet
  if (sig == SIGTERM && !c.exit.term_sent) c.exit.term_sent = true, c.term_at = Clock::now();
  if (sig == SIGKILL) c.exit.kill_sent = true;
}

void ChildPool::terminate_all() {
  for (Child* c : children_)
    if (!c->exit.term_sent) signal_child(*c, SIGTERM);
}

std::vector<std::pair<int, ChildExit>> ChildPool::poll() {
  std::vector<std::pair<int, ChildExit>> ended;
  const auto now = Clock::now();
  for (auto it = children_.begin(); it != children_.end();) {
    Child& c = **it;
    int status = 0;
    rusage usage{};
    const pid_t r = ::wait4(c.pid, &status, WNOHANG, &usage);
    if (r == c.pid) {
      c.exit.wall_s = seconds(Clock::now() - c.started);
      c.exit.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
      if (WIFEXITED(status)) c.exit.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) c.exit.signal = WTERMSIG(status);
      ::kill(-c.pid, SIGKILL);  // nothing of the job outlives it
      ended.emplace_back(c.tag, c.exit);
      delete *it;
      it = children_.erase(it);
      continue;
    }
    if (limits_.memory_limit_mb > 0) c.exit.peak_vm_mb = std::max(c.exit.peak_vm_mb, vm_peak_mb(c.pid));
    if (limits_.timeout_s > 0 && !c.exit.deadline_hit && seconds(now - c.started) > limits_.timeout_s) {
      c.exit.deadline_hit = true;
      signal_child(c, SIGTERM);
    }
    if (c.exit.term_sent && !c.exit.kill_sent && seconds(now - c.term_at) > limits_.kill_grace_s) signal_child(c, SIGKILL);
    ++it;
  }
  return ended;
}

namespace {

std::string child_message(const std::string& run_json) {
  const auto j = nlohmann::json::parse(run_json, nullptr, false);
  if (!j.is_object()) return "";
  if (j.contains("error") && j["error"].is_object()) {
    const std::string where = j["error"].value("where", ""), msg = j["error"].value("message", "");
    return where.empty() ? msg : where + ": " + msg;
  }
  if (j.contains("errors") && j["errors"].is_array() && !j["errors"].empty()) {
    std::string out;
    for (const auto& e : j["errors"]) {
      if (!out.empty()) out += "; ";
      out += e.value("pointer", "") + ": " + e.value("message", "");
    }
    return out;
  }
  if (j.contains("gates_failed") && j["gates_failed"].is_array() && !j["gates_failed"].empty()) {
    std::string out = "gates failed:";
    for (const auto& g : j["gates_failed"]) out += " " + g.value("name", "");
    return out;
  }
  return "";
}

bool mentions_allocation_failure(const std::string& text) {
  for (const char* marker : {"bad_alloc", "out of memory", "Cannot allocate memory", "cannot allocate memory"})
    if (text.find(marker) != std::string::npos) return true;
  return false;
}

std::string signal_name(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

}  // namespace

JobVerdict classify_exit(const ChildExit& e, const ChildLimits& limits, const std::string& run_json,
                         const std::string& log_tail) {
  const std::string msg = child_message(run_json);
  if (e.exit_code == 0) return {"succeeded", 0, ""};
  if (e.exit_code == 1) return {"gates_failed", 1, msg};
  if (e.deadline_hit) {
    char text[160];
    std::snprintf(text, sizeof text, "deadline of %g s passed: SIGTERM%s", limits.timeout_s,
                  e.kill_sent ? ", then SIGKILL after the grace period" : "");
    return {"timeout", 5, text};
  }
  const bool alloc_failed = mentions_allocation_failure(msg) || mentions_allocation_failure(log_tail);
  if (e.exit_code == 5) return {alloc_failed ? "oom" : "failed", 5, msg.empty() ? "resource limit exceeded" : msg};
  // A library that reports its own allocation failure (Embree: RTC_ERROR_OUT_OF_MEMORY) ends
  // as a processing error; under a memory limit that is the limit at work.
  if (e.exit_code == 4 && limits.memory_limit_mb > 0 && mentions_allocation_failure(msg)) return {"oom", 5, msg};
  if (e.signal == SIGKILL && !e.kill_sent)
    return {"oom", 5, "killed by SIGKILL not sent by the batch (the kernel's or a cgroup's OOM killer)"};
  const bool crash = e.signal == SIGABRT || e.signal == SIGSEGV || e.signal == SIGBUS || e.exit_code == 127;
  // std::terminate under the limit: a failed allocation or thread creation (TBB terminates when
  // it cannot start a worker) in a place that cannot throw.
  const bool terminated = e.signal == SIGABRT && log_tail.find("terminate called") != std::string::npos;
  if (crash && limits.memory_limit_mb > 0 &&
      (alloc_failed || terminated || e.peak_vm_mb >= 0.9 * static_cast<double>(limits.memory_limit_mb)))
    return {"oom", 5, (e.signal ? "killed by " + signal_name(e.signal) : std::string("could not start")) +
                          " at the memory limit of " + std::to_string(limits.memory_limit_mb) + " MiB"};
  if (e.signal) return {"crashed", 4, "killed by " + signal_name(e.signal)};
  if (e.exit_code >= 2 && e.exit_code <= 4) return {"failed", e.exit_code, msg};
  std::string tail = log_tail.size() > 300 ? log_tail.substr(log_tail.size() - 300) : log_tail;
  return {"failed", 4, "exited with status " + std::to_string(e.exit_code) + (tail.empty() ? "" : ": " + tail)};
}

}  // namespace meshprep::service::batch
