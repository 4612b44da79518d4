#include "tests/support/jobs.h"

#include "tests/support/process.h"

namespace meshprep::test {

namespace {

JobRun run_with(const std::string& command, const std::filesystem::path& report, const std::filesystem::path& mesh) {
  JobRun run;
  const auto r = run_command(command);
  run.exit_code = r.exit_code;
  run.err = r.err;
  if (!r.out.empty()) run.summary = nlohmann::json::parse(r.out, nullptr, false);
  if (std::filesystem::exists(report)) run.report = nlohmann::json::parse(read_text(report));
  run.mesh = mesh;
  return run;
}

}  // namespace

JobRun run_job_file(const std::string& binary, const std::filesystem::path& job_file,
                    const std::filesystem::path& report, const std::filesystem::path& mesh) {
  return run_with(binary + " run " + job_file.string(), report, mesh);
}

JobRun run_job_in(const std::string& binary, const std::filesystem::path& dir, const std::string& name, nlohmann::json job) {
  job["version"] = 1;
  job["output"]["mesh"] = name + ".stl";  // other outputs the job names are kept
  job["output"]["report"] = name + ".report.json";
  write_text(dir / (name + ".json"), job.dump(2));
  return run_job_file(binary, dir / (name + ".json"), dir / (name + ".report.json"), dir / (name + ".stl"));
}

JobRun run_example(const std::string& binary, const std::filesystem::path& job_file, const std::filesystem::path& out_dir,
                   const std::string& stem) {
  return run_with(binary + " run --output-dir " + out_dir.string() + " " + job_file.string(),
                  out_dir / "out" / (stem + ".report.json"), out_dir / "out" / (stem + ".stl"));
}

}  // namespace meshprep::test
