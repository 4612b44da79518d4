#include "report/job_report.h"

#include <vector>

namespace meshprep::report {

using nlohmann::json;

json stage_entry(const std::string& type, double time_s, std::size_t faces_in, std::size_t faces_out, json details) {
  return {{"type", type}, {"time_s", time_s}, {"faces_in", faces_in}, {"faces_out", faces_out},
          {"details", std::move(details)}};
}

json region_summary(const Mesh& mesh, const std::vector<RegionQuality>& quality) {
  const std::vector<std::string> names = region_labels(mesh);
  std::vector<std::size_t> faces(names.size(), 0);
  for (auto f : mesh.faces())
    if (const int r = face_region(mesh, f); r >= 0) ++faces[static_cast<std::size_t>(r)];
  auto optional = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json out = json::array();
  for (std::size_t i = 0; i < faces.size(); ++i) {
    json e = {{"id", i}, {"name", names[i]}, {"faces", faces[i]}};
    if (i < quality.size()) {
      const RegionQuality& q = quality[i];
      e["min_angle_deg"] = faces[i] > 0 ? json(q.min_angle_deg) : json(nullptr);
      e["normal_deviation_p95_deg"] = optional(q.normal_deviation_p95_deg);
      e["normal_deviation_max_deg"] = optional(q.normal_deviation_max_deg);
      e["area_fraction_over_5deg"] = optional(q.area_fraction_over_5deg);
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace meshprep::report
