// The `batch` subcommand's options (parsed apart from running, like the other subcommands).
#include "service/batch/batch.h"

#include "pipeline/core/error.h"
#include "service/batch/plan.h"

#include <CLI/CLI.hpp>

namespace meshprep::service {

CLI::App* add_batch_subcommand(CLI::App& app, BatchOptions& o) {
  auto* cmd = app.add_subcommand("batch", "Run many jobs in child processes with limits; resumable, shardable; "
                                          "summary.jsonl/.csv and dashboard.html in --output-dir");
  auto* sources = cmd->add_option_group("jobs", "Where the jobs come from (exactly one, or --merge)");
  sources->add_option("--jobs-dir", o.jobs_dir, "Folder whose *.json files are the jobs");
  sources->add_option("--manifest", o.manifest, "JSON Lines file, one job spec per line (paths relative to its folder)");
  sources->add_option("--template", o.template_job, "Job spec whose input is replaced by each --inputs mesh; "
                                                    "{name} in its output paths becomes the mesh's stem");
  sources->add_option("--merge", o.merge, "Merge these batch roots' (or summary.jsonl files') summaries into --output-dir")
      ->expected(1, -1);
  cmd->add_option("--inputs", o.inputs_glob, "Glob of meshes for --template, e.g. 'bodies/*.stl.gz' (quote it)");
  cmd->add_option("--output-dir", o.output_dir, "The batch root: jobs/<name>/, summary.jsonl, summary.csv, dashboard.html")
      ->required();
  cmd->add_option("--jobs,-j", o.jobs, "Jobs run in parallel, one child process each")->check(CLI::Range(1, 1024));
  cmd->add_option("--memory-limit-mb", o.memory_limit_mb, "Address-space limit (RLIMIT_AS) of each job in MiB; 0 = none");
  cmd->add_option("--timeout-s", o.timeout_s, "Wall-clock limit of each job in seconds (SIGTERM, then SIGKILL); 0 = none")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--kill-grace-s", o.kill_grace_s, "Seconds between SIGTERM and SIGKILL at the deadline")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--force", o.force, "Rerun jobs that already have a matching successful result");
  cmd->add_option_function<std::string>(
         "--shard",
         [&o](const std::string& s) {
           try {
             std::tie(o.shard_index, o.shard_count) = batch::parse_shard(s);
           } catch (const Error& e) {
             throw CLI::ValidationError("--shard", e.reason());
           }
         },
         "Run only shard i of N (i/N, 0 <= i < N): jobs whose name hashes to i")
      ->type_name("i/N");
  cmd->add_option("--compare", o.compare, "Previous summary.jsonl to compare with (default: DIR/summary.prev.jsonl)");
  return cmd;
}

}  // namespace meshprep::service
