#include "service/serve/serve.h"

#include "report/json_text.h"
#include "service/serve/http_api.h"
#include "service/serve/http_auth.h"
#include "service/job_runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <set>
#include <thread>

namespace meshprep::service {

namespace fs = std::filesystem;

namespace {

// One server per state dir: an exclusive flock held for the process's life (released by the
// kernel on kill -9, so a restart never finds a stale lock).
int lock_state_dir(const fs::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) throw Error(ExitCode::Processing, lock_file.string(), "cannot create the lock file");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw Error(ExitCode::Processing, lock_file.string(), "another `meshprep serve` uses this state dir");
  }
  return fd;
}

void check_options(const ServeOptions& o) {
  const auto bad = [](const std::string& what) { throw Error(ExitCode::InvalidJob, "serve", what); };
  if (o.port < 0 || o.port > 65535) bad("--port must be in [0, 65535]");
  if (o.workers < 1) bad("--workers must be >= 1");
  if (o.max_body_mb < 1 || o.max_body_mb > (std::size_t{1} << 20)) bad("--max-body-mb must be in [1, 1048576]");
  if (o.max_queue < 1) bad("--max-queue must be >= 1");
  if (o.max_attempts < 1) bad("--max-attempts must be >= 1");
  if (o.http_threads < 2) bad("--http-threads must be >= 2");
  if (!(o.job_timeout_s >= 0)) bad("--job-timeout-s must be >= 0");
  if (o.data_root.empty() || !fs::is_directory(o.data_root)) bad("--data-root must be an existing folder");
  if (o.state_dir.empty()) bad("--state-dir is required");
  if (::geteuid() == 0 && !o.allow_root)
    bad("refusing to run as root: jobs parse untrusted meshes; run as a service user (or pass --allow-root)");
}

void warn_token_file_mode(const fs::path& token_file, spdlog::logger& log) {
  struct stat st {};
  if (!token_file.empty() && ::stat(token_file.c_str(), &st) == 0 && (st.st_mode & 0077) != 0)
    log.warn("token file {} is readable by group/others (chmod 600 it)", token_file.string());
}

// Startup sweep: unfinished uploads, job folders without a queue row (a crash between the folder
// move and the commit) and the outputs of attempts the crash interrupted.
void sweep_state(const StateLayout& layout, JobQueue& queue, const RecoveryResult& recovered, spdlog::logger& log) {
  std::error_code ec;
  fs::remove_all(layout.incoming(), ec);
  fs::create_directories(layout.incoming());
  fs::create_directories(layout.jobs());
  const auto ids = queue.all_ids();
  const std::set<std::string> known(ids.begin(), ids.end());
  for (const auto& e : fs::directory_iterator(layout.jobs())) {
    if (known.count(e.path().filename().string())) continue;
    log.warn("removing orphan job folder {}", e.path().string());
    fs::remove_all(e.path(), ec);
  }
  for (const auto& id : recovered.reset_ids) fs::remove_all(layout.outputs(id), ec);
}

// SIGINT/SIGTERM are blocked in every thread and taken here: the first stops the server
// gracefully, a second one exits at once (the queue recovers the running jobs on restart).
std::thread signal_thread(httplib::Server& server, spdlog::logger& log) {
  return std::thread([&server, &log] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    int sig = 0;
    sigwait(&set, &sig);
    if (sig == 0) return;
    log.info("signal {}: stopping (running jobs are requeued); send it again to exit at once", sig);
    server.stop();
    sigwait(&set, &sig);
    std::_Exit(4);
  });
}

}  // namespace

int run_serve(const ServeOptions& options, std::shared_ptr<spdlog::logger> logger) {
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] [%n] %v");
  int lock_fd = -1;
  try {
    check_options(options);
    const std::string token = load_token(options.token_file);
    warn_token_file_mode(options.token_file, *logger);
    fs::create_directories(options.state_dir);
    StateLayout layout{fs::canonical(options.state_dir)};
    lock_fd = lock_state_dir(layout.lock());
    JobQueue queue(layout.db());
    const RecoveryResult rec = queue.recover(options.max_attempts);
    if (!rec.reset_ids.empty())
      logger->warn("recovered {} interrupted job(s): {} requeued, {} failed (out of attempts), {} cancelled",
                   rec.reset_ids.size(), rec.requeued, rec.failed, rec.cancelled);
    sweep_state(layout, queue, rec, *logger);

    // Block the stop signals before any thread starts, so only the signal thread sees them.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    WorkerPool pool(queue, layout, fs::canonical(options.data_root), options.workers, logger, options.job_timeout_s);
    ApiState api{options, layout, fs::canonical(options.data_root), token, queue, pool, logger};
    httplib::Server server;
    const int threads = options.http_threads;
    server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
    server.set_payload_max_length(api.max_body_bytes());
    server.set_read_timeout(30);
    server.set_write_timeout(60);
    install_routes(server, api);
    const int port = options.port == 0 ? server.bind_to_any_port(options.bind) : options.port;
    if (port < 0 || (options.port != 0 && !server.bind_to_port(options.bind, port)))
      throw Error(ExitCode::Processing, options.bind + ":" + std::to_string(options.port), "cannot listen");
    pool.start();
    std::cout << report::json_text(nlohmann::json{{"listening", "http://" + options.bind + ":" + std::to_string(port)}, {"pid", ::getpid()}})
              << std::endl;
    logger->info("listening on http://{}:{} ({} workers, state {}, data root {})", options.bind, port, options.workers,
                 layout.root.string(), api.data_root.string());
    std::thread signals = signal_thread(server, *logger);
    signals.detach();  // it blocks in sigwait; the process exit ends it
    server.listen_after_bind();
    pool.stop();
    logger->info("stopped");
    ::close(lock_fd);
    return 0;
  } catch (const std::exception& e) {
    const JobError err = to_job_error(e);
    logger->error("{}{}{}", err.where, err.where.empty() ? "" : ": ", err.message);
    if (lock_fd >= 0) ::close(lock_fd);
    return static_cast<int>(err.code);
  }
}

}  // namespace meshprep::service
