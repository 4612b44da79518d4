#include "service/serve/jobs.h"

#include "pipeline/csg_tree.h"

#include <ctime>
#include <random>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The pointer of a path key in its two accepted forms: "input": "a.stl" or "input": {"path": ...}.
std::string path_pointer(const json& doc, const std::string& key) {
  return doc.contains(key) && doc[key].is_object() ? "/" + key + "/path" : "/" + key;
}

std::string path_text(const json& doc, const std::string& key) {
  const json& v = doc[key].is_object() ? doc[key]["path"] : doc[key];
  return v.is_string() ? v.get<std::string>() : std::string();
}

void check_output_names(const config::JobSpec& spec, config::Diagnostics& diag) {
  // Artifacts are fetched by file name, so two outputs must not share one.
  std::vector<std::pair<std::string, std::string>> names;
  for (const auto& [key, path] : spec.output.files()) names.emplace_back(path.filename().string(), "/output/" + key);
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i].first == names[j].first)
        diag.error(names[i].second, "file name '" + names[i].first + "' is also used by " + names[j].second +
                                        "; the service serves artifacts by file name, so they must differ");
}

}  // namespace

bool path_within(const fs::path& root, const fs::path& p) {
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(root, ec);
  if (ec) return false;
  const fs::path q = fs::weakly_canonical(p, ec);
  if (ec) return false;
  auto a = r.begin(), b = q.begin();
  for (; a != r.end(); ++a, ++b) {
    if (a->empty()) continue;  // trailing separator
    if (b == q.end() || *a != *b) return false;
  }
  return b != q.end();
}

config::JobSpec resolve_served_job(std::string_view spec_text, const std::string& source, const fs::path& inputs_dir,
                                   const fs::path& outputs_dir, const fs::path& data_root, bool require_inputs) {
  const bool upload = source == kSourceUpload;
  const fs::path base = upload ? inputs_dir : data_root;
  const fs::path job_file = base / "job.json";  // only its folder matters: relative paths resolve there
  config::ParseOptions options;
  options.output_dir = outputs_dir;
  config::JobSpec spec = config::parse_job(spec_text, job_file, options);

  const json doc = json::parse(spec_text);  // parse_job accepted it, so this cannot fail
  config::Diagnostics diag;
  const auto check_at = [&](const std::string& ptr, const std::string& raw, const fs::path& p) {
    if (!path_within(base, p)) {
      diag.error(ptr, "'" + raw + "' leaves " + (upload ? "the job's uploaded files" : "the server's data root") +
                          " (paths must stay below it; '..', absolute paths and symlinks out are refused)");
    } else if (require_inputs && !fs::is_regular_file(p)) {
      diag.error(ptr, "'" + raw + "' " +
                          (upload ? "was not uploaded with the job (send it as a multipart file part)"
                                  : "is not a file below the server's data root"));
    }
  };
  const auto check = [&](const std::string& key, const fs::path& p) { check_at(path_pointer(doc, key), path_text(doc, key), p); };
  if (spec.volume) {
    check_at("/input/volume/path", spec.volume->path.filename().string(), spec.volume->path);
  } else if (spec.csg) {
    csg::for_each_mesh(spec.csg->root, [&](const csg::MeshSolid& m) { check_at("/input/csg", m.path, m.path); });
  } else {
    check("input", spec.input);
  }
  if (spec.reference) check("reference", *spec.reference);
  check_output_names(spec, diag);
  if (!diag.ok()) throw config::JobSpecError(upload ? "uploaded job" : "job", diag);
  return spec;
}

bool is_safe_file_name(std::string_view name) {
  if (name.empty() || name.size() > 200 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-' || c == '+';
    if (!ok) return false;
  }
  return true;
}

std::string new_job_id() {
  static thread_local std::random_device rd;  // /dev/urandom on Linux
  static const char* hex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t v = rd();
    for (int k = 0; k < 8; ++k) id.push_back(hex[(v >> (4 * k)) & 0xf]);
  }
  return id;
}

bool is_job_id(std::string_view s) {
  if (s.size() != 32) return false;
  for (const char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

json artifact_list(const std::vector<fs::path>& outputs, const fs::path& out_dir) {
  json list = json::array();
  for (const auto& p : outputs) {
    std::error_code ec;
    const auto bytes = fs::file_size(p, ec);
    list.push_back({{"name", p.filename().string()},
                    {"path", fs::relative(p, fs::weakly_canonical(out_dir), ec).generic_string()},
                    {"bytes", ec ? 0 : bytes}});
  }
  return list;
}

json iso_time(double t) {
  if (t <= 0) return nullptr;
  const std::time_t secs = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  const int ms = static_cast<int>((t - static_cast<double>(secs)) * 1000);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, ms);
  return std::string(out);
}

}  // namespace meshprep::service
