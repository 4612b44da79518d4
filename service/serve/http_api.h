// The HTTP layer of `meshprep serve` (cpp-httplib): authentication and size checks before any
// body byte is read, the job routes, /healthz and /metrics.
#pragma once

#include "service/serve/queue.h"
#include "service/serve/serve.h"
#include "service/serve/jobs.h"
#include "service/serve/workers.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdint>
#include <string>

namespace meshprep::service {

struct ApiState {
  ServeOptions options;
  StateLayout layout;
  std::filesystem::path data_root;  // canonical
  std::string token;
  JobQueue& queue;
  WorkerPool& pool;
  std::shared_ptr<spdlog::logger> log;
  std::atomic<std::uint64_t> submitted{0};         // jobs accepted (202)
  std::atomic<std::uint64_t> rejected_auth{0};     // 401
  std::atomic<std::uint64_t> rejected_size{0};     // 413
  std::atomic<std::uint64_t> rejected_queue{0};    // 429
  std::size_t max_body_bytes() const { return options.max_body_mb << 20; }
};

// Registers the pre-routing auth/size check, the Expect: 100-continue check and every route.
void install_routes(httplib::Server& server, ApiState& api);

// POST /v1/jobs (http_submit.cpp): a JSON job or a multipart upload, streamed to disk.
void handle_submit(ApiState& api, const httplib::Request& req, httplib::Response& res,
                   const httplib::ContentReader& reader);

// The job's public status document (GET /v1/jobs/{id}).
nlohmann::json job_status_json(const JobRecord& job, const WorkerPool& pool);

// {"error": {"status", "message", ...details}} with the given HTTP status.
void send_error(httplib::Response& res, int status, const std::string& message, nlohmann::json details = nullptr);
void send_json(httplib::Response& res, int status, const nlohmann::json& body);

}  // namespace meshprep::service
