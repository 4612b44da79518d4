#include "service/serve/queue.h"

#include "pipeline/core/error.h"
#include "report/json_text.h"

#include <sqlite3.h>

#include <chrono>

namespace meshprep::service {

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT UNIQUE NOT NULL,
  idem_key TEXT UNIQUE,
  status TEXT NOT NULL,
  source TEXT NOT NULL,
  name TEXT NOT NULL,
  spec TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  exit_code INTEGER,
  error TEXT,
  result TEXT,
  created_at REAL NOT NULL,
  started_at REAL NOT NULL DEFAULT 0,
  finished_at REAL NOT NULL DEFAULT 0);
CREATE INDEX IF NOT EXISTS jobs_by_status ON jobs(status, seq);
)sql";

constexpr const char* kColumns =
    "id, status, source, name, spec, idem_key, attempts, cancel_requested, exit_code, error, result, "
    "created_at, started_at, finished_at";

// A prepared statement, finalized on scope exit; binds by 1-based position.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw Error(ExitCode::Processing, "job queue", std::string("SQL prepare failed: ") + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Stmt& bind_null(int i) {
    sqlite3_bind_null(s_, i);
    return *this;
  }
  // True while a row is available; throws on errors.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(ExitCode::Processing, "job queue", std::string("SQL step failed: ") + sqlite3_errmsg(db_));
  }
  int step_rc() { return sqlite3_step(s_); }
  std::string text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, col));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, col))) : std::string();
  }
  bool is_null(int col) const { return sqlite3_column_type(s_, col) == SQLITE_NULL; }
  std::int64_t integer(int col) const { return sqlite3_column_int64(s_, col); }
  double real(int col) const { return sqlite3_column_double(s_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

nlohmann::json json_column(const Stmt& s, int col) {
  if (s.is_null(col)) return nullptr;
  return nlohmann::json::parse(s.text(col), nullptr, false);
}

JobRecord read_record(const Stmt& s) {
  JobRecord r;
  r.id = s.text(0);
  r.status = s.text(1);
  r.source = s.text(2);
  r.name = s.text(3);
  r.spec = s.text(4);
  r.idempotency_key = s.text(5);
  r.attempts = static_cast<int>(s.integer(6));
  r.cancel_requested = s.integer(7) != 0;
  if (!s.is_null(8)) r.exit_code = static_cast<int>(s.integer(8));
  r.error = json_column(s, 9);
  r.result = json_column(s, 10);
  r.created_at = s.real(11);
  r.started_at = s.real(12);
  r.finished_at = s.real(13);
  return r;
}

std::string dump_or_empty(const nlohmann::json& j) { return j.is_null() ? std::string() : report::json_text(j); }

}  // namespace

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

bool is_terminal_state(const std::string& status) {
  return status == "succeeded" || status == "gates_failed" || status == "failed" || status == "cancelled";
}

JobQueue::JobQueue(const std::filesystem::path& db_path) {
  if (sqlite3_open_v2(db_path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw Error(ExitCode::Processing, db_path.string(), "cannot open the job queue: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");  // a commit is on disk before the 202 goes out
    exec("PRAGMA foreign_keys=ON");
    exec(kSchema);
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

JobQueue::~JobQueue() { sqlite3_close(db_); }

void JobQueue::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw Error(ExitCode::Processing, "job queue", "SQL failed: " + msg);
  }
}

RecoveryResult JobQueue::recover(int max_attempts) {
  std::lock_guard lock(mutex_);
  RecoveryResult out;
  exec("BEGIN IMMEDIATE");
  try {
    std::vector<JobRecord> running;
    {
      Stmt s(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE status = 'running'").c_str());
      while (s.step()) running.push_back(read_record(s));
    }
    const double now = unix_now();
    for (const auto& r : running) {
      out.reset_ids.push_back(r.id);
      if (r.cancel_requested) {
        Stmt u(db_, "UPDATE jobs SET status='cancelled', finished_at=?1 WHERE id=?2");
        u.bind(1, now).bind(2, r.id).step();
        ++out.cancelled;
      } else if (r.attempts < max_attempts) {
        Stmt u(db_, "UPDATE jobs SET status='queued', started_at=0 WHERE id=?1");
        u.bind(1, r.id).step();
        ++out.requeued;
      } else {
        const nlohmann::json error = {
            {"code", static_cast<int>(ExitCode::Processing)}, {"where", "server"},
            {"message", "the server stopped while running this job in each of its " + std::to_string(r.attempts) +
                            " attempts (crash, kill or power loss); not retried again"}};
        Stmt u(db_, "UPDATE jobs SET status='failed', exit_code=?1, error=?2, finished_at=?3 WHERE id=?4");
        u.bind(1, std::int64_t{static_cast<int>(ExitCode::Processing)}).bind(2, report::json_text(error)).bind(3, now).bind(4, r.id);
        u.step();
        ++out.failed;
      }
    }
    exec("COMMIT");
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
  return out;
}

InsertStatus JobQueue::insert_locked(const JobRecord& job, int max_queued, std::string& existing_id) {
  if (!job.idempotency_key.empty()) {
    Stmt s(db_, "SELECT id FROM jobs WHERE idem_key = ?1");
    s.bind(1, job.idempotency_key);
    if (s.step()) {
      existing_id = s.text(0);
      return InsertStatus::Duplicate;
    }
  }
  {
    Stmt s(db_, "SELECT COUNT(*) FROM jobs WHERE status = 'queued'");
    s.step();
    if (s.integer(0) >= max_queued) return InsertStatus::QueueFull;
  }
  Stmt s(db_, "INSERT INTO jobs(id, idem_key, status, source, name, spec, created_at) VALUES(?1, ?2, 'queued', ?3, ?4, ?5, ?6)");
  s.bind(1, job.id);
  if (job.idempotency_key.empty()) s.bind_null(2);
  else s.bind(2, job.idempotency_key);
  s.bind(3, job.source).bind(4, job.name).bind(5, job.spec).bind(6, job.created_at);
  s.step();
  return InsertStatus::Inserted;
}

std::optional<JobRecord> JobQueue::claim_next() {
  std::lock_guard lock(mutex_);
  Stmt s(db_, (std::string("UPDATE jobs SET status='running', attempts=attempts+1, started_at=?1 WHERE seq = "
                           "(SELECT seq FROM jobs WHERE status='queued' ORDER BY seq LIMIT 1) RETURNING ") +
               kColumns)
                  .c_str());
  s.bind(1, unix_now());
  if (!s.step()) return std::nullopt;
  JobRecord r = read_record(s);
  while (s.step()) {
  }
  return r;
}

void JobQueue::finish(const std::string& id, const std::string& status, std::optional<int> exit_code,
                      const nlohmann::json& error, const nlohmann::json& result) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, "UPDATE jobs SET status=?1, exit_code=?2, error=NULLIF(?3, ''), result=NULLIF(?4, ''), finished_at=?5 WHERE id=?6");
  s.bind(1, status);
  if (exit_code) s.bind(2, std::int64_t{*exit_code});
  else s.bind_null(2);
  s.bind(3, dump_or_empty(error)).bind(4, dump_or_empty(result)).bind(5, unix_now()).bind(6, id);
  s.step();
}

void JobQueue::requeue(const std::string& id) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, "UPDATE jobs SET status='queued', attempts=MAX(attempts-1, 0), started_at=0 WHERE id=?1 AND status='running'");
  s.bind(1, id).step();
}

std::optional<std::string> JobQueue::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  {
    Stmt s(db_, "UPDATE jobs SET status='cancelled', finished_at=?1 WHERE id=?2 AND status='queued'");
    s.bind(1, unix_now()).bind(2, id).step();
  }
  if (sqlite3_changes(db_) > 0) return std::string("cancelled");
  {
    Stmt s(db_, "UPDATE jobs SET cancel_requested=1 WHERE id=?1 AND status='running'");
    s.bind(1, id).step();
  }
  Stmt s(db_, "SELECT status FROM jobs WHERE id=?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::optional<JobRecord> JobQueue::get(const std::string& id) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id=?1").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_record(s);
}

std::optional<std::string> JobQueue::find_by_key(const std::string& idempotency_key) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, "SELECT id FROM jobs WHERE idem_key=?1");
  s.bind(1, idempotency_key);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::vector<std::pair<std::string, std::int64_t>> JobQueue::count_by_state() {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<std::string, std::int64_t>> out;
  for (const char* state : kJobStates) out.emplace_back(state, 0);
  Stmt s(db_, "SELECT status, COUNT(*) FROM jobs GROUP BY status");
  while (s.step())
    for (auto& [state, n] : out)
      if (state == s.text(0)) n = s.integer(1);
  return out;
}

std::int64_t JobQueue::queued_count() {
  std::lock_guard lock(mutex_);
  Stmt s(db_, "SELECT COUNT(*) FROM jobs WHERE status='queued'");
  s.step();
  return s.integer(0);
}

std::vector<std::string> JobQueue::all_ids() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  Stmt s(db_, "SELECT id FROM jobs");
  while (s.step()) out.push_back(s.text(0));
  return out;
}

}  // namespace meshprep::service
