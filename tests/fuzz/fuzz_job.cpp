// libFuzzer target for the job-spec parser: any bytes must give a JobSpec or a JobSpecError /
// meshprep::Error, never a crash, a hang or a huge allocation.
#include "config/job_spec.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)meshprep::config::parse_job(text, "/fuzz/root/job.json");
  } catch (const meshprep::Error&) {
  }
  return 0;
}
