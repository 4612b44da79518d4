// The job list of a batch: job files, manifest lines or template × glob turned into named,
// self-contained job specs (input paths absolute), sorted by name; the shard split; the resume
// key of a job.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace meshprep::service::batch {

struct PlannedJob {
  std::string name;            // unique within the batch, a safe folder name ([A-Za-z0-9._-])
  std::string source;          // where it came from: a job file, "manifest.jsonl:12", a mesh
  nlohmann::json spec;         // the job as it will be run (null when `error` is set)
  std::string error;           // the job cannot even be written (unparsable JSON line ...)
};

struct PlanInputs {
  std::filesystem::path jobs_dir, manifest, template_job;
  std::string inputs_glob;
};

// All jobs, sorted by name. Throws Error(InvalidJob) when the inputs themselves are unusable
// (no source given, unreadable folder/manifest/template, glob without matches, no jobs).
std::vector<PlannedJob> plan_jobs(const PlanInputs& in);

// The shard of a job name: first 8 bytes of SHA-256(name), big-endian, mod `count`. Depends on
// the name only, so a job keeps its shard when others are added or removed.
int shard_of(const std::string& name, int count);

// "i/N" → {i, N}; throws Error(InvalidJob) unless 0 <= i < N.
std::pair<int, int> parse_shard(const std::string& text);

// A path-safe job name: other characters become '_', empty → "job", a leading '.' → '_'.
std::string sanitize_name(const std::string& raw);

// The file name without its .gz and format extension ("car.stl.gz" → "car").
std::string mesh_stem(const std::filesystem::path& mesh);

// The resume key: SHA-256 of canonical spec, input bytes' SHA-256 and tool version — the job
// runner's report "job.hash" — plus the reference's SHA-256 when the job names one.
std::string resume_key(const std::string& canonical_json, const std::string& input_sha256,
                       const std::string& reference_sha256);

}  // namespace meshprep::service::batch
