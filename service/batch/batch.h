// `meshprep batch`: many jobs, unattended. Each job runs as a child process (`meshprep run`) with
// an address-space limit and a deadline, so one pathological file cannot take the batch down; a
// job whose spec, input bytes and tool version hash to an earlier successful result is skipped;
// `--shard i/N` splits the job list deterministically over machines and `--merge` joins the
// per-shard summaries. Layout of a batch root DIR:
//   DIR/jobs/<name>/job.json     the job as run (input paths absolute, outputs below this folder)
//   DIR/jobs/<name>/run.json     the child's stdout (its JSON summary line)
//   DIR/jobs/<name>/log.txt      the child's stderr
//   DIR/jobs/<name>/result.json  written atomically by the batch once the job has ended
//   DIR/summary.jsonl, DIR/summary.csv, DIR/dashboard.html, DIR/summary.prev.jsonl, DIR/batch.json
#pragma once

#include <spdlog/logger.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace meshprep::service {

struct BatchOptions {
  std::filesystem::path jobs_dir;        // every *.json directly in it is a job (not recursive)
  std::filesystem::path manifest;        // JSON Lines: one job spec per line, paths relative to its folder
  std::filesystem::path template_job;    // a job spec whose input is replaced by each --inputs match
  std::string inputs_glob;               // glob(3) pattern of meshes for --template, e.g. 'bodies/*.stl.gz'
  std::filesystem::path output_dir;      // the batch root (required)
  int jobs = 1;                          // parallel child processes, >= 1; default 1
  std::size_t memory_limit_mb = 0;       // RLIMIT_AS of each child in MiB (virtual memory); 0 = none
  double timeout_s = 0;                  // wall-clock deadline of each job in seconds; 0 = none
  double kill_grace_s = 10;              // SIGTERM → SIGKILL grace in seconds, >= 0; default 10
  bool force = false;                    // rerun jobs that already have a matching successful result
  int shard_index = 0;                   // this machine's shard i of --shard i/N, 0 <= i < N
  int shard_count = 1;                   // N of --shard i/N, >= 1; default 1 (everything)
  std::filesystem::path compare;         // previous summary.jsonl (default DIR/summary.prev.jsonl)
  std::vector<std::filesystem::path> merge;  // --merge DIR...: join these batch roots' summaries
  std::filesystem::path executable = "/proc/self/exe";  // the binary that runs `run` in each child
  std::string log_level = "info";        // passed on to each child's `run`
};

// Runs (or merges) a batch. Returns the largest exit code of the jobs listed in the summary
// (0 when all succeeded or were skipped as done), or 2 when the batch itself cannot start
// (no jobs, bad options, unreadable manifest), before any job runs.
int run_batch(const BatchOptions& options, const std::shared_ptr<spdlog::logger>& logger);

// Registers the `batch` subcommand and its options on `app`, filling `options`.
CLI::App* add_batch_subcommand(CLI::App& app, BatchOptions& options);

}  // namespace meshprep::service
