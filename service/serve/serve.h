// `meshprep serve`: the HTTP job API (cpp-httplib) over a durable on-disk queue and an
// in-process worker pool. See docs/serve.md for the endpoints, security model and durability.
#pragma once

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>

namespace meshprep::service {

struct ServeOptions {
  std::string bind = "127.0.0.1";           // listen address; default loopback only
  int port = 8080;                          // TCP port; 0 = any free port (printed on stdout)
  std::filesystem::path data_root;          // JSON jobs read their inputs only below this folder (required)
  std::filesystem::path state_dir;          // queue database, job folders, uploads, artifacts (required)
  std::filesystem::path token_file;         // bearer token file; empty = $MESHPREP_TOKEN
  int workers = 2;                          // jobs run at once, >= 1
  std::size_t max_body_mb = 512;            // largest request body in MiB (413 above), >= 1
  int max_queue = 1000;                     // queued jobs at most (429 above), >= 1
  int max_attempts = 3;                     // starts of one job before a crash-looping job is failed, >= 1
  int http_threads = 16;                    // HTTP connection threads, >= 2
  double job_timeout_s = 0;                 // a running job past this is cancelled and fails with exit 5; 0 = none
  bool allow_root = false;                  // refuse to run as root unless set
};

// Runs until SIGINT/SIGTERM (graceful: running jobs are requeued) and returns the exit code:
// 0 after a clean stop, 2 for bad options, 4 when the server cannot start (port, state dir).
int run_serve(const ServeOptions& options, std::shared_ptr<spdlog::logger> logger);

}  // namespace meshprep::service
