// POST /v1/jobs: receives a job into a staging folder under <state>/incoming (uploads streamed
// to disk through AtomicFile, never held in memory), validates it, then moves the folder into
// <state>/jobs/<id> inside the same SQLite transaction that queues it: a crash at any point
// leaves either a queued job with all its files or nothing (startup sweeps the leftovers).
#include "service/serve/http_api.h"

#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <memory>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kMaxParts = 32;           // file parts of one upload
constexpr std::size_t kMaxIdempotencyKey = 200; // characters

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// A staging folder, removed unless committed (moved into place).
class Staging {
 public:
  explicit Staging(fs::path dir) : dir_(std::move(dir)) { fs::create_directories(dir_ / "inputs"); }
  ~Staging() {
    std::error_code ec;
    if (!committed_) fs::remove_all(dir_, ec);
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  const fs::path& dir() const { return dir_; }
  void commit_to(const fs::path& target) {
    fs::rename(dir_, target);  // same file system: atomic
    fsync_dir(target.parent_path());
    committed_ = true;
  }

 private:
  fs::path dir_;
  bool committed_ = false;
};

struct Received {
  std::string job_text;
  bool multipart = false;
  int status = 0;  // non-zero: refuse with this status and message
  std::string message;
};

// Counts body bytes across parts (chunked bodies carry no Content-Length to check up front).
struct BodyBudget {
  std::size_t used = 0, limit = 0;
  bool take(std::size_t n) { return (used += n) <= limit; }
};

Received receive_json(ApiState& api, const httplib::ContentReader& reader) {
  Received rx;
  BodyBudget budget{0, std::min(api.max_body_bytes(), config::kMaxJobBytes)};
  reader([&](const char* data, std::size_t n) {
    if (!budget.take(n)) return false;
    rx.job_text.append(data, n);
    return true;
  });
  if (budget.used > budget.limit) rx.status = 413, rx.message = "a job spec is at most 1 MiB";
  return rx;
}

Received receive_multipart(ApiState& api, const httplib::ContentReader& reader, const fs::path& inputs) {
  Received rx;
  rx.multipart = true;
  BodyBudget budget{0, api.max_body_bytes()};
  std::unique_ptr<io::AtomicFile> file;
  std::vector<std::string> names;
  bool in_job = false;
  const auto refuse = [&](int status, std::string message) {
    if (rx.status == 0) rx.status = status, rx.message = std::move(message);
    return false;
  };
  const auto close_file = [&] {
    if (file) file->commit(), file.reset();
  };
  try {
    reader(
        [&](const httplib::MultipartFormData& part) {
          close_file();
          in_job = part.name == "job";
          if (in_job) return true;
          const std::string name = part.filename.empty() ? part.name : part.filename;
          if (!is_safe_file_name(name))
            return refuse(400, "part '" + part.name + "': file name '" + name +
                                   "' is not a plain file name ([A-Za-z0-9._+-], not starting with '.')");
          if (std::find(names.begin(), names.end(), name) != names.end()) return refuse(400, "file '" + name + "' sent twice");
          if (names.size() >= kMaxParts) return refuse(400, "more than " + std::to_string(kMaxParts) + " file parts");
          names.push_back(name);
          file = std::make_unique<io::AtomicFile>(inputs / name);
          return true;
        },
        [&](const char* data, std::size_t n) {
          if (!budget.take(n)) return refuse(413, "request body exceeds the limit of " + std::to_string(api.options.max_body_mb) + " MiB");
          if (in_job) {
            if (rx.job_text.size() + n > config::kMaxJobBytes) return refuse(413, "the job part is at most 1 MiB");
            rx.job_text.append(data, n);
          } else if (file) {
            file->write(std::string_view(data, n));
          }
          return true;
        });
    if (rx.status == 0) close_file();
  } catch (const std::exception& e) {
    refuse(500, std::string("cannot store the upload: ") + e.what());
  }
  if (rx.status == 0 && rx.job_text.empty()) refuse(400, "multipart upload without a 'job' part");
  return rx;
}

json diagnostics_json(const config::Diagnostics& d) {
  json errors = json::array();
  for (const auto& item : d.items()) errors.push_back({{"pointer", item.pointer}, {"message", item.message}});
  return errors;
}

void reply_existing(ApiState& api, httplib::Response& res, const std::string& id) {
  const auto job = api.queue.get(id);
  if (!job) return send_error(res, 500, "idempotency key refers to a missing job");
  json body = job_status_json(*job, api.pool);
  body["idempotent_replay"] = true;
  res.set_header("Location", "/v1/jobs/" + id);
  send_json(res, 200, body);
}

}  // namespace

void handle_submit(ApiState& api, const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
  const std::string key = req.get_header_value("Idempotency-Key");
  if (key.size() > kMaxIdempotencyKey) return send_error(res, 400, "Idempotency-Key longer than 200 characters");
  // Without a key, a full queue is refused before the body is read; with one, a retry of an
  // accepted job must still get its id, so the key is looked up first.
  if (!key.empty()) {
    if (const auto id = api.queue.find_by_key(key)) return reply_existing(api, res, *id);
  }
  if (api.queue.queued_count() >= api.options.max_queue) {
    ++api.rejected_queue;
    res.set_header("Retry-After", "30");
    return send_error(res, 429, "the queue is full (" + std::to_string(api.options.max_queue) + " jobs waiting)");
  }

  const std::string id = new_job_id();
  Staging staging(api.layout.incoming() / id);
  const Received rx = req.is_multipart_form_data() ? receive_multipart(api, reader, staging.dir() / "inputs")
                                                  : receive_json(api, reader);
  if (rx.status == 413) ++api.rejected_size;
  if (rx.status != 0) return send_error(res, rx.status, rx.message);

  const std::string source = rx.multipart ? kSourceUpload : kSourceDataRoot;
  JobRecord rec;
  try {
    const config::JobSpec spec =
        resolve_served_job(rx.job_text, source, staging.dir() / "inputs", api.layout.outputs(id), api.data_root, true);
    rec.name = spec.name;
  } catch (const config::JobSpecError& e) {
    return send_error(res, 400, "invalid job", {{"errors", diagnostics_json(e.diagnostics())}});
  } catch (const std::exception& e) {
    return send_error(res, 400, std::string("invalid job: ") + e.what());
  }
  rec.id = id;
  rec.source = source;
  rec.spec = rx.job_text;
  rec.idempotency_key = key;
  rec.created_at = unix_now();

  std::string existing;
  const InsertStatus st = api.queue.insert(rec, api.options.max_queue, existing, [&] { staging.commit_to(api.layout.job(id)); });
  if (st == InsertStatus::Duplicate) return reply_existing(api, res, existing);  // a concurrent twin won
  if (st == InsertStatus::QueueFull) {
    ++api.rejected_queue;
    res.set_header("Retry-After", "30");
    return send_error(res, 429, "the queue is full (" + std::to_string(api.options.max_queue) + " jobs waiting)");
  }
  ++api.submitted;
  api.pool.notify();
  api.log->info("queued job {} ({}, {})", id, rec.name, source);
  res.set_header("Location", "/v1/jobs/" + id);
  send_json(res, 202, {{"id", id}, {"status", "queued"}});
}

}  // namespace meshprep::service
