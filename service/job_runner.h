// The job boundary: runs a parsed JobSpec (read → stages → quality → gates → outputs) and turns
// every failure into a structured job error with one of the documented exit codes. No exception
// escapes run_job; a failed job leaves no output file behind.
#pragma once

#include "config/job_spec.h"
#include "pipeline/core/context.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace meshprep::service {

struct GateResult {
  std::string name;
  std::string pointer;      // into the report
  nlohmann::json value;     // the report value (null when the report has none)
  std::string comparison;   // "<=", ">=", "== true"
  nlohmann::json limit;     // the number, or true
  bool passed = false;
};

struct JobError {
  ExitCode code = ExitCode::Processing;
  std::string where;
  std::string message;
};

struct JobOutcome {
  ExitCode code = ExitCode::Ok;
  nlohmann::json report;                        // the full report (also when gates failed)
  std::vector<GateResult> gates;
  std::optional<JobError> error;                // set when the job failed (no outputs)
  std::vector<std::filesystem::path> outputs;   // files written
  nlohmann::json summary() const;               // the machine-readable line for stdout
};

JobOutcome run_job(const config::JobSpec& spec, Context& ctx);

// The job hash of the report ("job.hash") and of batch resumption: SHA-256 over the canonical
// spec, the input's SHA-256 and the tool version, extended by the reference's SHA-256 when the
// job names a reference file. Same hash, same result.
std::string job_hash(const std::string& canonical_json, const std::string& input_sha256,
                     const std::string& reference_sha256 = "");

// Evaluate gates against a report.
std::vector<GateResult> evaluate_gates(const std::vector<config::Gate>& gates, const nlohmann::json& report);

// Map any exception to a JobError (meshprep::Error keeps its code; bad_alloc → ResourceLimit).
JobError to_job_error(const std::exception& e);

}  // namespace meshprep::service
