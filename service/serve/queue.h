// The durable job queue of `meshprep serve`: one SQLite database in the state dir, WAL journal
// with synchronous=FULL, so a job the server acknowledged (202) survives kill -9 and power loss,
// and every state change (claim, finish, cancel) is one transaction. SQLite over a rename spool:
// the idempotency key is a UNIQUE index, "claim the oldest queued job" and "cancel unless already
// running" are single statements instead of rename races, and /metrics counts come from one query.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace meshprep::service {

// Job states as the API spells them. Terminal: succeeded, gates_failed, failed, cancelled.
inline constexpr const char* kJobStates[] = {"queued", "running", "succeeded", "gates_failed", "failed", "cancelled"};
bool is_terminal_state(const std::string& status);

struct JobRecord {
  std::string id;                  // 32 lowercase hex characters
  std::string status = "queued";   // one of kJobStates
  std::string source;              // "data_root" (JSON body) or "upload" (multipart)
  std::string name;                // the job's name
  std::string spec;                // the job spec JSON text as submitted
  std::string idempotency_key;     // empty when none was given
  int attempts = 0;                // times a worker started it (a restart after kill -9 counts)
  bool cancel_requested = false;   // DELETE arrived while it was running
  std::optional<int> exit_code;    // set when terminal (null for a job cancelled while queued)
  nlohmann::json error;            // null or {code, where, message}
  nlohmann::json result;           // null or {artifacts: [...], gates_failed: [...], report: "rel/path"}
  double created_at = 0, started_at = 0, finished_at = 0;  // Unix seconds; 0 = not yet
};

struct RecoveryResult {
  int requeued = 0;   // running at the crash, retried
  int failed = 0;     // running at the crash, out of attempts
  int cancelled = 0;  // running at the crash with a cancel request
  std::vector<std::string> reset_ids;  // every job whose attempt was interrupted (its outputs are stale)
};

enum class InsertStatus { Inserted, Duplicate, QueueFull };

class JobQueue {
 public:
  // Opens (creating) `db_path`. Throws Error(Processing) when SQLite cannot open or set it up.
  explicit JobQueue(const std::filesystem::path& db_path);
  ~JobQueue();
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  // At startup: jobs left `running` by a dead server are requeued while attempts < max_attempts,
  // failed with a reason otherwise, or cancelled when a cancel was pending.
  RecoveryResult recover(int max_attempts);

  // Inserts a queued job unless its idempotency key exists (Duplicate: `existing_id` is set) or
  // `max_queued` jobs are already queued. `before_commit` runs inside the transaction (it moves
  // the staged job folder into place); if it throws, nothing is inserted.
  template <class F>
  InsertStatus insert(const JobRecord& job, int max_queued, std::string& existing_id, F&& before_commit);

  // The oldest queued job, now `running` with attempts+1; nullopt when none is queued.
  std::optional<JobRecord> claim_next();
  // Records the end of an attempt.
  void finish(const std::string& id, const std::string& status, std::optional<int> exit_code,
              const nlohmann::json& error, const nlohmann::json& result);
  // A running job goes back to the queue without counting the attempt (graceful shutdown).
  void requeue(const std::string& id);
  // DELETE: a queued job becomes cancelled at once ("cancelled"); a running one gets its flag set
  // ("running"); a terminal job is left alone (its status is returned). nullopt: no such job.
  std::optional<std::string> cancel(const std::string& id);

  std::optional<JobRecord> get(const std::string& id);
  std::optional<std::string> find_by_key(const std::string& idempotency_key);
  std::vector<std::pair<std::string, std::int64_t>> count_by_state();
  std::int64_t queued_count();
  std::vector<std::string> all_ids();

 private:
  void exec(const char* sql);
  InsertStatus insert_locked(const JobRecord& job, int max_queued, std::string& existing_id);
  std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

template <class F>
InsertStatus JobQueue::insert(const JobRecord& job, int max_queued, std::string& existing_id, F&& before_commit) {
  std::lock_guard lock(mutex_);
  exec("BEGIN IMMEDIATE");
  try {
    const InsertStatus s = insert_locked(job, max_queued, existing_id);
    if (s != InsertStatus::Inserted) {
      exec("ROLLBACK");
      return s;
    }
    before_commit();
    exec("COMMIT");
    return s;
  } catch (...) {
    try {
      exec("ROLLBACK");
    } catch (...) {
    }
    throw;
  }
}

double unix_now();

}  // namespace meshprep::service
