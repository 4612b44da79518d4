#include "tests/support/jobs.h"

#include "tests/support/process.h"

namespace meshprep::test {

JobRun run_job_file(const std::string& binary, const std::filesystem::path& job_file,
                    const std::filesystem::path& report, const std::filesystem::path& mesh) {
  JobRun run;
  const auto r = run_command(binary + " run " + job_file.string());
  run.exit_code = r.exit_code;
  run.err = r.err;
  if (!r.out.empty()) run.summary = nlohmann::json::parse(r.out, nullptr, false);
  if (std::filesystem::exists(report)) run.report = nlohmann::json::parse(read_text(report));
  run.mesh = mesh;
  return run;
}

}  // namespace meshprep::test
