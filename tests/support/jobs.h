// Running `meshprep run` from a test: exit code, the summary it prints, the report it wrote.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace meshprep::test {

struct JobRun {
  int exit_code = -1;
  nlohmann::json summary;  // stdout (null when it was not JSON)
  nlohmann::json report;   // the report file (null when none was written)
  std::filesystem::path mesh;
  std::string err;         // stderr (logs, diagnostics)
};

// Runs `binary run job_file`; `report` and `mesh` are where the job writes them.
JobRun run_job_file(const std::string& binary, const std::filesystem::path& job_file,
                    const std::filesystem::path& report, const std::filesystem::path& mesh);
// Writes `job` (version 1 added, output mesh and report set to <name>.stl and <name>.report.json,
// its other outputs kept) as
// dir/<name>.json and runs it.
JobRun run_job_in(const std::string& binary, const std::filesystem::path& dir, const std::string& name, nlohmann::json job);
// A bundled example (examples/<stem>.json writes out/<stem>.stl and out/<stem>.report.json) run
// with `--output-dir out_dir`, so the repository stays untouched.
JobRun run_example(const std::string& binary, const std::filesystem::path& job_file, const std::filesystem::path& out_dir,
                   const std::string& stem);

}  // namespace meshprep::test
