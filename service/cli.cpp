#include "service/cli.h"

#include "config/job_spec.h"
#include "service/job_runner.h"
#include "service/report_command.h"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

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

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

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
  ctx.set_progress_callback([logger, last = -1](std::string_view stage, double f) mutable {
    const int pct = static_cast<int>(f * 10) * 10;  // log every 10%
    if (pct != last) logger->debug("{}: {}%", stage, pct), last = pct;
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
  if (*schema) {
    print_json(o.schema == "job" ? config::job_schema() : report_schema());
    return 0;
  }
  return static_cast<int>(ExitCode::InvalidJob);
}

}  // namespace meshprep::service
