// `meshprep submit`: the CI client of `meshprep serve`. Uploads a job and the meshes it names
// (multipart, streamed from disk), optionally waits for it, downloads its artifacts to the same
// relative paths `meshprep run` would write, prints the summary JSON and returns the job's exit code.
#pragma once

#include <spdlog/spdlog.h>

#include <filesystem>
#include <optional>
#include <string>

namespace meshprep::service {

struct SubmitOptions {
  std::string server;                            // base URL, e.g. http://127.0.0.1:8080 (required)
  std::filesystem::path token_file;              // bearer token file; empty = $MESHPREP_TOKEN
  std::filesystem::path job;                     // job spec JSON (required)
  std::optional<std::filesystem::path> output_dir;  // where artifacts go (default: the job file's folder)
  bool wait = false;                             // wait for the job and download its artifacts
  std::string idempotency_key;                   // sent as Idempotency-Key when not empty
  double timeout_s = 3600;                       // give up waiting (and cancel the job) after this, > 0
  double poll_interval_s = 0.5;                  // status polling period in seconds, > 0
  double server_outage_s = 120;                  // tolerate the server being unreachable this long while waiting
};

// Exit code: the job's (0 ok, 1 gates failed, 2-5 as `meshprep run`) when waited for; without
// --wait, 0 once accepted. Client-side failures: 2 invalid job or refused request (400, 401),
// 4 server or network failure or a cancelled job, 5 size/queue limit (413, 429) or timeout.
int run_submit(const SubmitOptions& options, spdlog::logger& log);

}  // namespace meshprep::service
