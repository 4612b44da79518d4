#include "service/serve/http_api.h"

#include "report/json_text.h"
#include "service/serve/http_auth.h"

#include <fstream>
#include <optional>
#include <sstream>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(report::json_text(body, 2) + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message, json details) {
  json e = {{"status", status}, {"message", message}};
  if (details.is_object()) e.update(details);
  send_json(res, status, {{"error", e}});
}

json job_status_json(const JobRecord& job, const WorkerPool& pool) {
  json s = {{"id", job.id}, {"name", job.name}, {"status", job.status}, {"attempts", job.attempts},
            {"created_at", iso_time(job.created_at)}, {"started_at", iso_time(job.started_at)},
            {"finished_at", iso_time(job.finished_at)}, {"error", job.error}};
  s["exit_code"] = job.exit_code ? json(*job.exit_code) : json(nullptr);
  // progress: 0 queued, an estimate while running, 1 when it produced outputs, null otherwise.
  if (job.status == "queued") s["progress"] = 0.0;
  else if (job.status == "succeeded" || job.status == "gates_failed") s["progress"] = 1.0;
  else s["progress"] = nullptr;
  if (job.status == "running") {
    s["cancel_requested"] = job.cancel_requested;
    if (const auto p = pool.progress(job.id)) s["progress"] = p->fraction, s["stage"] = p->stage;
    else s["progress"] = 0.0;
  }
  const json& r = job.result;
  s["artifacts"] = r.is_object() && r.contains("artifacts") ? r["artifacts"] : json::array();
  s["gates_failed"] = r.is_object() && r.contains("gates_failed") ? r["gates_failed"] : json::array();
  return s;
}

namespace {

bool is_public(const std::string& path) { return path == "/healthz" || path == "/metrics"; }

// The checks every request passes before its body is read: 401 without the token, 413 when the
// declared body is too large. Returns the refusal status, or nullopt to go on.
std::optional<int> refuse(ApiState& api, const httplib::Request& req, httplib::Response& res) {
  if (is_public(req.path)) return std::nullopt;
  if (!bearer_matches(req.get_header_value("Authorization"), api.token)) {
    ++api.rejected_auth;
    res.set_header("WWW-Authenticate", "Bearer realm=\"meshprep\"");
    send_error(res, 401, "missing or wrong bearer token (Authorization: Bearer <token>)");
    return 401;
  }
  if (req.has_header("Content-Length")) {
    const std::string v = req.get_header_value("Content-Length");
    std::uint64_t len = 0;
    bool ok = !v.empty() && v.size() <= 19;  // 19 digits cannot overflow 64 bits
    for (const char c : v) {
      if (c < '0' || c > '9') ok = false;
      else len = len * 10 + std::uint64_t(c - '0');
    }
    if (!ok || len > api.max_body_bytes()) {
      ++api.rejected_size;
      send_error(res, 413, "request body of " + v + " bytes exceeds the limit of " + std::to_string(api.options.max_body_mb) + " MiB");
      return 413;
    }
  }
  return std::nullopt;
}

std::optional<JobRecord> find_job(ApiState& api, const httplib::Request& req, httplib::Response& res) {
  auto job = api.queue.get(req.matches[1]);
  if (!job) send_error(res, 404, "no job " + std::string(req.matches[1]));
  return job;
}

std::string content_type_of(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".json") return "application/json";
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".obj" || ext == ".off") return "text/plain";
  return "application/octet-stream";
}

// Streams a file (meshes may be large) without holding it in memory.
void send_file(httplib::Response& res, const fs::path& path) {
  auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (!*in || ec) return send_error(res, 404, "artifact file is missing");
  res.status = 200;
  res.set_header("Content-Disposition", "attachment; filename=\"" + path.filename().string() + "\"");
  res.set_content_provider(static_cast<std::size_t>(size), content_type_of(path),
                           [in](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             std::vector<char> buf(std::min<std::size_t>(length, 1 << 20));
                             in->seekg(static_cast<std::streamoff>(offset));
                             in->read(buf.data(), static_cast<std::streamsize>(buf.size()));
                             const auto n = static_cast<std::size_t>(in->gcount());
                             return n > 0 && sink.write(buf.data(), n);
                           });
}

// The artifact `name` of a finished job: only a file listed in its result, inside its folder.
std::optional<fs::path> artifact_path(ApiState& api, const JobRecord& job, const std::string& name) {
  if (!job.result.is_object() || !job.result.contains("artifacts")) return std::nullopt;
  for (const auto& a : job.result["artifacts"]) {
    if (a.value("name", "") != name) continue;
    const fs::path p = api.layout.outputs(job.id) / a.value("path", "");
    if (path_within(api.layout.outputs(job.id), p)) return p;
  }
  return std::nullopt;
}

void handle_delete(ApiState& api, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  const auto state = api.queue.cancel(id);
  if (!state) return send_error(res, 404, "no job " + id);
  if (*state == "running") api.pool.cancel_running(id);
  const auto job = api.queue.get(id);
  if (!job) return send_error(res, 404, "no job " + id);
  json body = job_status_json(*job, api.pool);
  if (*state == "cancelled" || *state == "running") return send_json(res, *state == "running" ? 202 : 200, body);
  send_error(res, 409, "job already finished (" + *state + "); nothing to cancel", {{"job", body}});
}

std::string metrics_text(ApiState& api) {
  std::ostringstream m;
  m << "# HELP meshprep_jobs Jobs in the durable queue by state.\n# TYPE meshprep_jobs gauge\n";
  std::int64_t queued = 0;
  for (const auto& [state, n] : api.queue.count_by_state()) {
    m << "meshprep_jobs{state=\"" << state << "\"} " << n << "\n";
    if (state == "queued") queued = n;
  }
  m << "# HELP meshprep_queue_length Jobs waiting for a worker.\n# TYPE meshprep_queue_length gauge\n"
    << "meshprep_queue_length " << queued << "\n";
  m << "# HELP meshprep_workers Worker threads.\n# TYPE meshprep_workers gauge\nmeshprep_workers " << api.pool.workers() << "\n";
  m << "# HELP meshprep_workers_busy Workers running a job.\n# TYPE meshprep_workers_busy gauge\nmeshprep_workers_busy "
    << api.pool.busy() << "\n";
  m << api.pool.durations().render("meshprep_job_duration_seconds", "Run time of finished jobs (since server start).");
  m << "# HELP meshprep_jobs_submitted_total Jobs accepted (202) since server start.\n"
       "# TYPE meshprep_jobs_submitted_total counter\nmeshprep_jobs_submitted_total " << api.submitted << "\n";
  m << "# HELP meshprep_http_rejected_total Requests refused since server start, by reason.\n"
       "# TYPE meshprep_http_rejected_total counter\n"
    << "meshprep_http_rejected_total{reason=\"unauthorized\"} " << api.rejected_auth << "\n"
    << "meshprep_http_rejected_total{reason=\"too_large\"} " << api.rejected_size << "\n"
    << "meshprep_http_rejected_total{reason=\"queue_full\"} " << api.rejected_queue << "\n";
  return m.str();
}

}  // namespace

void install_routes(httplib::Server& server, ApiState& api) {
  server.set_pre_routing_handler([&api](const httplib::Request& req, httplib::Response& res) {
    return refuse(api, req, res) ? httplib::Server::HandlerResponse::Handled : httplib::Server::HandlerResponse::Unhandled;
  });
  // curl and others wait for "100 Continue" before a large body: refuse before it is sent.
  server.set_expect_100_continue_handler([&api](const httplib::Request& req, httplib::Response& res) {
    const auto status = refuse(api, req, res);
    return status ? *status : 100;
  });
  server.set_exception_handler([&api](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    api.log->error("{} {}: {}", req.method, req.path, what);
    send_error(res, 500, "internal error: " + what);
  });

  server.Get("/healthz", [&api](const httplib::Request&, httplib::Response& res) {
    try {
      send_json(res, 200, {{"status", "ok"}, {"queue_length", api.queue.queued_count()}, {"workers", api.pool.workers()}});
    } catch (const std::exception& e) {
      send_error(res, 503, std::string("job queue unavailable: ") + e.what());
    }
  });
  server.Get("/metrics", [&api](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_text(api), "text/plain; version=0.0.4");
  });
  server.Post("/v1/jobs", [&api](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    handle_submit(api, req, res, reader);
  });
  server.Get(R"(/v1/jobs/([0-9a-f]{32}))", [&api](const httplib::Request& req, httplib::Response& res) {
    if (const auto job = find_job(api, req, res)) send_json(res, 200, job_status_json(*job, api.pool));
  });
  server.Get(R"(/v1/jobs/([0-9a-f]{32})/report)", [&api](const httplib::Request& req, httplib::Response& res) {
    const auto job = find_job(api, req, res);
    if (!job) return;
    if (!is_terminal_state(job->status)) return send_error(res, 409, "job is " + job->status + "; no report yet");
    const auto path = job->result.is_object() ? artifact_path(api, *job, job->result.value("report", "")) : std::nullopt;
    if (!path) return send_error(res, 404, "job " + job->status + " without a report", {{"job_error", job->error}});
    send_file(res, *path);
  });
  server.Get(R"(/v1/jobs/([0-9a-f]{32})/artifacts/([^/]+))", [&api](const httplib::Request& req, httplib::Response& res) {
    const auto job = find_job(api, req, res);
    if (!job) return;
    const auto path = artifact_path(api, *job, req.matches[2]);
    if (!path) return send_error(res, 404, "job " + job->id + " has no artifact '" + std::string(req.matches[2]) + "'");
    send_file(res, *path);
  });
  server.Delete(R"(/v1/jobs/([0-9a-f]{32}))", [&api](const httplib::Request& req, httplib::Response& res) {
    handle_delete(api, req, res);
  });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) send_error(res, res.status, res.status == 404 ? "no such endpoint" : "request failed");
  });
}

}  // namespace meshprep::service
