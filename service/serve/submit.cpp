#include "service/serve/submit.h"

#include "pipeline/csg_tree.h"

#include "config/job_spec.h"
#include "io/atomic_file.h"
#include "report/json_text.h"
#include "service/serve/http_auth.h"
#include "service/job_runner.h"
#include "service/serve/queue.h"

#include <httplib.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct UploadFile {
  fs::path local;
  std::string name;  // the part's file name; the job sent to the server names it
};

// The job as the server gets it: inputs renamed to their uploaded file names, outputs made
// relative to the output root (the server puts them in the job's folder).
json upload_document(const fs::path& job_file, const config::JobSpec& spec, std::vector<UploadFile>& files) {
  std::ifstream in(job_file, std::ios::binary);
  json doc = json::parse(in);
  const auto rename_path = [&](const std::string& key, const fs::path& local, std::string name) {
    for (const auto& f : files)
      if (f.name == name) name = key + "-" + name;  // two inputs with one file name
    files.push_back({local, name});
    if (doc[key].is_object()) doc[key]["path"] = name;
    else doc[key] = name;
  };
  if (spec.volume) {
    std::string name = spec.volume->path.filename().string();
    files.push_back({spec.volume->path, name});
    doc["input"]["volume"]["path"] = name;
  } else if (spec.csg) {
    csg::for_each_mesh(spec.csg->root, [](const csg::MeshSolid&) {
      throw Error(ExitCode::InvalidJob, "/input/csg",
                  "submit cannot upload the mesh files of a CSG input yet; run it with `meshprep run` or `batch`");
    });
  } else {
    rename_path("input", spec.input, spec.input.filename().string());
  }
  if (spec.reference) rename_path("reference", *spec.reference, spec.reference->filename().string());
  for (const auto& [key, path] : spec.output.files())
    doc["output"][key] = fs::relative(path, fs::weakly_canonical(spec.output_root)).generic_string();
  return doc;
}

int exit_for_http(int status) {
  if (status == 400 || status == 401 || status == 404) return static_cast<int>(ExitCode::InvalidJob);
  if (status == 413 || status == 429) return static_cast<int>(ExitCode::ResourceLimit);
  return static_cast<int>(ExitCode::Processing);
}

int client_failure(const std::string& what, int code, const json& details = nullptr) {
  json out = {{"status", "failed"}, {"exit_code", code}, {"error", {{"where", "submit"}, {"message", what}}}};
  if (!details.is_null()) out["error"]["server"] = details;
  std::cout << report::json_text(out, 2) << std::endl;
  return code;
}

json body_json(const httplib::Result& r) {
  if (!r) return nullptr;
  return json::parse(r->body, nullptr, false);
}

httplib::Result post_job(httplib::Client& client, const SubmitOptions& o, const json& doc, const std::vector<UploadFile>& files) {
  httplib::Headers headers;
  if (!o.idempotency_key.empty()) headers.emplace("Idempotency-Key", o.idempotency_key);
  httplib::MultipartFormDataItems items = {{"job", report::json_text(doc), "", "application/json"}};
  httplib::MultipartFormDataProviderItems providers;
  for (const auto& f : files) {
    auto in = std::make_shared<std::ifstream>(f.local, std::ios::binary);
    if (!*in) throw Error(ExitCode::InvalidInput, f.local.string(), "cannot read the input mesh");
    providers.push_back({f.name,
                         [in](std::size_t, httplib::DataSink& sink) {
                           char buf[1 << 16];
                           in->read(buf, sizeof buf);
                           const auto n = static_cast<std::size_t>(in->gcount());
                           if (n > 0 && !sink.write(buf, n)) return false;
                           if (!*in) sink.done();
                           return true;
                         },
                         f.name, "application/octet-stream"});
  }
  return client.Post("/v1/jobs", headers, items, providers);
}

// Polls until the job is terminal; tolerates a server restart for up to server_outage_s.
std::optional<json> wait_for(httplib::Client& client, const SubmitOptions& o, const std::string& id, spdlog::logger& log,
                             std::string& failure) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(o.timeout_s);
  auto last_ok = clock::now();
  std::string last_status;
  while (clock::now() < deadline) {
    const auto r = client.Get("/v1/jobs/" + id);
    if (r && r->status == 200) {
      last_ok = clock::now();
      json s = body_json(r);
      const std::string status = s.value("status", "");
      if (status != last_status) log.info("job {}: {}", id, status), last_status = status;
      if (is_terminal_state(status)) return s;
    } else if (r && r->status != 503) {
      failure = "status request answered " + std::to_string(r->status) + ": " + r->body;
      return std::nullopt;
    } else if (clock::now() - last_ok > std::chrono::duration<double>(o.server_outage_s)) {
      failure = "server unreachable for " + std::to_string(static_cast<int>(o.server_outage_s)) + " s";
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_interval_s));
  }
  failure = "timeout after " + std::to_string(o.timeout_s) + " s; job cancelled";
  client.Delete("/v1/jobs/" + id);
  return std::nullopt;
}

// Downloads every artifact to output_root/<its relative path>, atomically.
std::vector<std::string> download(httplib::Client& client, const json& status, const fs::path& output_root) {
  std::vector<std::string> written;
  for (const auto& a : status.value("artifacts", json::array())) {
    const fs::path rel = fs::path(a.value("path", "")).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..")
      throw Error(ExitCode::Processing, "submit", "server sent an artifact path outside the output folder: " + rel.string());
    const fs::path dest = output_root / rel;
    fs::create_directories(dest.parent_path());
    io::AtomicFile file(dest);
    const auto r = client.Get("/v1/jobs/" + status["id"].get<std::string>() + "/artifacts/" + a.value("name", ""),
                              [&](const char* data, std::size_t n) {
                                file.write(std::string_view(data, n));
                                return true;
                              });
    if (!r || r->status != 200)
      throw Error(ExitCode::Processing, dest.filename().string(), "download failed (" + (r ? std::to_string(r->status) : httplib::to_string(r.error())) + ")");
    file.commit();
    written.push_back(dest.string());
  }
  return written;
}

}  // namespace

int run_submit(const SubmitOptions& o, spdlog::logger& log) {
  config::JobSpec spec;
  json doc;
  std::vector<UploadFile> files;
  std::string token;
  try {
    token = load_token(o.token_file);
    config::ParseOptions popts;
    popts.output_dir = o.output_dir;
    spec = config::load_job(o.job, popts);
    doc = upload_document(o.job, spec, files);
  } catch (const config::JobSpecError& e) {
    json errors = json::array();
    for (const auto& d : e.diagnostics().items()) errors.push_back({{"pointer", d.pointer}, {"message", d.message}});
    std::cout << report::json_text(json{{"status", "failed"}, {"exit_code", 2}, {"errors", errors}}, 2) << std::endl;
    return static_cast<int>(ExitCode::InvalidJob);
  } catch (const std::exception& e) {
    const JobError err = to_job_error(e);
    return client_failure(err.where.empty() ? err.message : err.where + ": " + err.message, static_cast<int>(err.code));
  }

  httplib::Client client(o.server);
  if (!client.is_valid()) return client_failure("bad --server URL '" + o.server + "'", static_cast<int>(ExitCode::InvalidJob));
  client.set_bearer_token_auth(token);
  client.set_connection_timeout(10);
  client.set_read_timeout(300);
  client.set_write_timeout(300);
  std::signal(SIGPIPE, SIG_IGN);  // a server that refuses mid-upload closes the socket: an error, not a kill
  try {
    // Check the token with a cheap request before streaming meshes that a 401 would cut off.
    const auto probe = client.Get("/v1/jobs/00000000000000000000000000000000");
    if (!probe) return client_failure("cannot reach " + o.server + ": " + httplib::to_string(probe.error()), static_cast<int>(ExitCode::Processing));
    if (probe->status == 401)
      return client_failure("the server refused the token (HTTP 401)", static_cast<int>(ExitCode::InvalidJob), body_json(probe));
    const auto r = post_job(client, o, doc, files);
    if (!r) return client_failure("cannot reach " + o.server + ": " + httplib::to_string(r.error()), static_cast<int>(ExitCode::Processing));
    if (r->status != 202 && r->status != 200)
      return client_failure("server refused the job (HTTP " + std::to_string(r->status) + ")", exit_for_http(r->status), body_json(r));
    const std::string id = body_json(r).value("id", "");
    log.info("submitted job {} to {}", id, o.server);
    if (!o.wait) {
      std::cout << report::json_text(json{{"id", id}, {"status", body_json(r).value("status", "queued")}}, 2) << std::endl;
      return 0;
    }
    std::string failure;
    const auto status = wait_for(client, o, id, log, failure);
    if (!status)
      return client_failure("job " + id + ": " + failure, failure.rfind("timeout", 0) == 0 ? 5 : 4);
    json summary = {{"id", id}, {"status", (*status)["status"]}, {"exit_code", (*status)["exit_code"]},
                    {"gates_failed", (*status)["gates_failed"]}, {"error", (*status)["error"]}};
    summary["outputs"] = download(client, *status, spec.output_root);
    std::cout << report::json_text(summary, 2) << std::endl;
    const json& code = (*status)["exit_code"];
    return code.is_number_integer() ? code.get<int>() : static_cast<int>(ExitCode::Processing);
  } catch (const std::exception& e) {
    const JobError err = to_job_error(e);
    return client_failure(err.where.empty() ? err.message : err.where + ": " + err.message, static_cast<int>(err.code));
  }
}

}  // namespace meshprep::service
