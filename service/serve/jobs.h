// Job folders of `meshprep serve` and the path rules a served job obeys: a JSON job reads only
// below --data-root, an uploaded job only its own uploads, and every job writes only into its
// own output folder (`..`, absolute paths and symlinks out are all refused with a JSON Pointer).
#pragma once

#include "config/job_spec.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace meshprep::service {

// Where everything of the service lives under --state-dir.
struct StateLayout {
  std::filesystem::path root;  // --state-dir (absolute)
  std::filesystem::path db() const { return root / "queue.sqlite"; }
  std::filesystem::path lock() const { return root / "serve.lock"; }
  std::filesystem::path jobs() const { return root / "jobs"; }
  std::filesystem::path incoming() const { return root / "incoming"; }  // uploads being received
  std::filesystem::path job(const std::string& id) const { return jobs() / id; }
  std::filesystem::path inputs(const std::string& id) const { return job(id) / "inputs"; }
  std::filesystem::path outputs(const std::string& id) const { return job(id) / "out"; }
};

inline constexpr const char* kSourceDataRoot = "data_root";  // JSON body: inputs under --data-root
inline constexpr const char* kSourceUpload = "upload";       // multipart: inputs uploaded with the job

// Parses a stored job spec the way the service runs it: relative paths resolve against the data
// root (JSON jobs) or `inputs_dir` (uploads), outputs go to `outputs_dir`. Throws
// config::JobSpecError (exit 2) for an invalid spec or an input outside the allowed root, and
// when `require_inputs` is set, for an input that is not an existing regular file.
config::JobSpec resolve_served_job(std::string_view spec_text, const std::string& source,
                                   const std::filesystem::path& inputs_dir, const std::filesystem::path& outputs_dir,
                                   const std::filesystem::path& data_root, bool require_inputs);

// True when `p` (symlinks resolved) lies strictly inside `root` (symlinks resolved).
bool path_within(const std::filesystem::path& root, const std::filesystem::path& p);

// An uploaded file name: 1-200 characters of [A-Za-z0-9._+-], not starting with '.'.
bool is_safe_file_name(std::string_view name);

// 128 random bits as 32 lowercase hex characters; is_job_id checks that form.
std::string new_job_id();
bool is_job_id(std::string_view s);

// The artifacts of a finished job: [{name, path (relative to the output folder), bytes}].
nlohmann::json artifact_list(const std::vector<std::filesystem::path>& outputs, const std::filesystem::path& out_dir);

// ISO 8601 UTC ("2024-05-01T12:00:00.123Z"), or null for 0.
nlohmann::json iso_time(double unix_seconds);

}  // namespace meshprep::service
