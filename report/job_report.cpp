#include "report/job_report.h"

#include <vector>

namespace meshprep::report {

using nlohmann::json;

json stage_entry(const std::string& type, double time_s, std::size_t faces_in, std::size_t faces_out, json details) {
  return {{"type", type}, {"time_s", time_s}, {"faces_in", faces_in}, {"faces_out", faces_out},
          {"details", std::move(details)}};
}

json region_summary(const Mesh& mesh) {
  const std::vector<std::string> names = region_names(mesh);
  std::vector<std::size_t> faces(names.size(), 0);
  for (auto f : mesh.faces()) {
    const int r = face_region(mesh, f);
    if (r < 0) continue;
    if (static_cast<std::size_t>(r) >= faces.size()) faces.resize(r + 1, 0);
    ++faces[r];
  }
  json out = json::array();
  for (std::size_t i = 0; i < faces.size(); ++i)
    out.push_back({{"id", i}, {"name", i < names.size() ? names[i] : "region" + std::to_string(i)}, {"faces", faces[i]}});
  return out;
}

}  // namespace meshprep::report
