#include "service/cli.h"

#include "config/job_spec.h"
#include "pipeline/core/version.h"
#include "report/json_text.h"
#include "report/report_json.h"
#include "service/batch/batch.h"
#include "service/job_runner.h"
#include "service/report_command.h"
#include "service/serve/serve.h"
#include "service/serve/submit.h"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

namespace meshprep::service {

namespace {

Context* g_running = nullptr;  // the context a SIGINT/SIGTERM cancels

extern "C" void on_signal(int) {
  if (g_running) g_running->request_cancel();
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>(spdlog::color_mode::automatic);
  auto logger = std::make_shared<spdlog::logger>("meshprep", sink);
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(spdlog::level::from_str(level));
  return logger;
}

void print_json(const nlohmann::json& j) { std::cout << report::json_text(j, 2) << std::endl; }

int fail(const JobError& e, spdlog::logger& log) {
  log.error("{}{}{}", e.where, e.where.empty() ? "" : ": ", e.message);
  nlohmann::json s = {{"status", "failed"}, {"exit_code", static_cast<int>(e.code)},
                      {"error", {{"code", static_cast<int>(e.code)}, {"where", e.where}, {"message", e.message}}}};
  print_json(s);
  return static_cast<int>(e.code);
}

nlohmann::json diagnostics_json(const config::Diagnostics& d) {
  nlohmann::json errors = nlohmann::json::array();
  for (const auto& item : d.items()) errors.push_back({{"pointer", item.pointer}, {"message", item.message}});
  return errors;
}

struct Options {
  std::string job, mesh, reference, json_out, html_out, output_dir, log_level = "info", schema = "job";
};

int cmd_validate(const Options& o, spdlog::logger& log) {
  try {
    const config::JobSpec spec = config::load_job(o.job);
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& s : spec.stages) stages.push_back(s.type);
    print_json({{"valid", true}, {"job", spec.name}, {"stages", stages}, {"errors", nlohmann::json::array()}});
    return 0;
  } catch (const config::JobSpecError& e) {
    for (const auto& d : e.diagnostics().items()) log.error("{}: {}: {}", e.where(), d.pointer.empty() ? "/" : d.pointer, d.message);
    print_json({{"valid", false}, {"errors", diagnostics_json(e.diagnostics())}});
    return static_cast<int>(ExitCode::InvalidJob);
  } catch (const std::exception& e) {
    return fail(to_job_error(e), log);
  }
}

int cmd_run(const Options& o, const std::shared_ptr<spdlog::logger>& logger) {
  config::ParseOptions popts;
  if (!o.output_dir.empty()) popts.output_dir = o.output_dir;
  config::JobSpec spec;
  try {
    spec = config::load_job(o.job, popts);
  } catch (const config::JobSpecError& e) {
    for (const auto& d : e.diagnostics().items()) logger->error("{}: {}: {}", e.where(), d.pointer.empty() ? "/" : d.pointer, d.message);
    print_json({{"status", "failed"}, {"exit_code", 2}, {"errors", diagnostics_json(e.diagnostics())}});
    return static_cast<int>(ExitCode::InvalidJob);
  } catch (const std::exception& e) {
    return fail(to_job_error(e), *logger);
  }
  Context ctx(logger);
  // Progress of long stages: one info line at most every 2 s, so short jobs stay quiet.
  ctx.set_progress_callback([logger, last = std::chrono::steady_clock::now()](std::string_view stage, double f) mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::seconds(2)) return;
    last = now;
    logger->info("{:.0f}% of the job ({})", 100 * f, stage);
  });
  g_running = &ctx;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  logger->info("job {} ({}): {} stages", spec.name, spec.job_file.string(), spec.stages.size());
  const JobOutcome outcome = run_job(spec, ctx);
  g_running = nullptr;
  if (outcome.error) return fail(*outcome.error, *logger);
  for (const auto& p : outcome.outputs) logger->info("wrote {}", p.string());
  print_json(outcome.summary());
  return static_cast<int>(outcome.code);
}

int cmd_report(const Options& o, const std::shared_ptr<spdlog::logger>& logger) {
  Context ctx(logger);
  try {
    ReportRequest req{o.mesh, o.reference, o.json_out, o.html_out};
    const nlohmann::json report = make_report(req, ctx);
    if (o.json_out.empty()) print_json(report);
    else print_json({{"status", "succeeded"}, {"report", o.json_out}, {"html", o.html_out}});
    return 0;
  } catch (const std::exception& e) {
    return fail(to_job_error(e), *logger);
  }
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"meshprep: feature-sensitive mesh preparation for CFD (clean, report; see README)"};
  app.set_version_flag("--version", std::string("meshprep ") + MESHPREP_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // global options (--log-level) may also follow the subcommand
  Options o;
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));

  auto* run = app.add_subcommand("run", "Run a job: read, stages, quality report, gates, outputs");
  run->add_option("job", o.job, "Job spec (JSON)")->required();
  run->add_option("--output-dir", o.output_dir, "Output root (default: the job file's folder)");

  auto* validate = app.add_subcommand("validate", "Check a job spec; every problem with its JSON Pointer");
  validate->add_option("job", o.job, "Job spec (JSON)")->required();

  auto* report = app.add_subcommand("report", "Quality report of a mesh (JSON on stdout, or --json/--html files)");
  report->add_option("mesh", o.mesh, "Mesh file (.stl .obj .ply .off, optional .gz)")->required();
  report->add_option("--reference", o.reference, "Reference surface for normal deviation and distance");
  report->add_option("--json", o.json_out, "Write the JSON report to this file instead of stdout");
  report->add_option("--html", o.html_out, "Also write a self-contained HTML report");

  auto* schema = app.add_subcommand("schema", "Print the JSON Schema of the job spec or of the report");
  schema->add_option("which", o.schema, "job or report")->check(CLI::IsMember({"job", "report"}));

  BatchOptions batch_options;
  auto* batch = add_batch_subcommand(app, batch_options);

  ServeOptions serve_o;
  auto* serve = app.add_subcommand("serve", "HTTP job API: durable queue, workers, artifacts (docs/serve.md)");
  serve->add_option("--port", serve_o.port, "TCP port (0 = any free port, printed on stdout)")->required();
  serve->add_option("--data-root", serve_o.data_root, "JSON jobs read inputs only below this folder")->required();
  serve->add_option("--state-dir", serve_o.state_dir, "Queue database, job folders and artifacts")->required();
  serve->add_option("--token-file", serve_o.token_file, "Bearer token file (default: $MESHPREP_TOKEN)");
  serve->add_option("--workers", serve_o.workers, "Jobs run at once")->capture_default_str();
  serve->add_option("--max-body-mb", serve_o.max_body_mb, "Largest request body in MiB (413 above)")->capture_default_str();
  serve->add_option("--max-queue", serve_o.max_queue, "Most queued jobs (429 above)")->capture_default_str();
  serve->add_option("--max-attempts", serve_o.max_attempts, "Starts of a job before a crash-looping one is failed")->capture_default_str();
  serve->add_option("--http-threads", serve_o.http_threads, "HTTP connection threads")->capture_default_str();
  serve->add_option("--job-timeout-s", serve_o.job_timeout_s,
                    "A running job past this many seconds is cancelled and fails with exit 5 (0 = none)")
      ->capture_default_str();
  serve->add_option("--bind", serve_o.bind, "Listen address")->capture_default_str();
  serve->add_flag("--allow-root", serve_o.allow_root, "Run even as root (not recommended)");

  SubmitOptions submit_o;
  std::string submit_out;
  auto* submit = app.add_subcommand("submit", "CI client: upload a job to `meshprep serve`, wait, download outputs");
  submit->add_option("job", submit_o.job, "Job spec (JSON)")->required();
  submit->add_option("--server", submit_o.server, "Server URL, e.g. http://127.0.0.1:8080")->required();
  submit->add_option("--token-file", submit_o.token_file, "Bearer token file (default: $MESHPREP_TOKEN)");
  submit->add_flag("--wait", submit_o.wait, "Wait for the job, download its outputs, exit with its exit code");
  submit->add_option("--output-dir", submit_out, "Where outputs go (default: the job file's folder)");
  submit->add_option("--idempotency-key", submit_o.idempotency_key, "Resubmitting with the same key returns the same job");
  submit->add_option("--timeout", submit_o.timeout_s, "Seconds to wait before cancelling the job")->capture_default_str();
  submit->add_option("--poll-interval", submit_o.poll_interval_s, "Seconds between status polls")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the usage error
    return code == 0 ? 0 : static_cast<int>(ExitCode::InvalidJob);
  }
  auto logger = make_logger(o.log_level);
  if (*run) return cmd_run(o, logger);
  if (*validate) return cmd_validate(o, *logger);
  if (*report) return cmd_report(o, logger);
  if (*serve) return run_serve(serve_o, logger);
  if (*submit) {
    if (!submit_out.empty()) submit_o.output_dir = submit_out;
    return run_submit(submit_o, *logger);
  }
  if (*batch) return batch_options.log_level = o.log_level, run_batch(batch_options, logger);
  if (*schema) {
    print_json(o.schema == "job" ? config::job_schema() : report::report_schema());
    return 0;
  }
  return static_cast<int>(ExitCode::InvalidJob);
}

}  // namespace meshprep::service
