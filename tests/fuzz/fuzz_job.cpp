// libFuzzer target for the job-spec parser: any bytes must give a JobSpec or a JobSpecError /
// meshprep::Error, never a crash, a hang or a huge allocation; every diagnostic goes into JSON as it
// is (valid UTF-8: the strict dump throws otherwise).
#include "config/job_spec.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)meshprep::config::parse_job(text, "/fuzz/root/job.json");
  } catch (const meshprep::config::JobSpecError& e) {
    for (const auto& d : e.diagnostics().items()) (void)nlohmann::json{{"pointer", d.pointer}, {"message", d.message}}.dump();
    (void)nlohmann::json(e.what()).dump();
  } catch (const meshprep::Error& e) {
    (void)nlohmann::json{{"where", e.where()}, {"message", e.what()}}.dump();
  }
  return 0;
}
