// Batch planning: every job source becomes a self-contained spec (input and reference paths made
// absolute against the folder the spec came from, so the spec can be written anywhere), named
// stably, sorted by name. Shards hash the name, so adding a body never moves the others.
#include "service/batch/plan.h"

#include "service/job_runner.h"

#include "pipeline/core/error.h"
#include "pipeline/core/text.h"
#include "service/sha256.h"

#include <glob.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace meshprep::service::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kMaxManifestBytes = std::size_t(256) << 20;  // a manifest over 256 MiB is refused

std::string read_file(const fs::path& path, std::size_t max_bytes, const char* what) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw Error(ExitCode::InvalidJob, path.string(), std::string("cannot read ") + what + ": " + ec.message());
  if (size > max_bytes)
    throw Error(ExitCode::InvalidJob, path.string(), std::string(what) + " is larger than " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ExitCode::InvalidJob, path.string(), std::string("cannot open ") + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// {"path": p} or "p" → the same with p absolute against `base`.
void absolutize_path_entry(json& entry, const fs::path& base) {
  auto fix = [&](json& p) {
    if (p.is_string() && !p.get<std::string>().empty() && fs::path(p.get<std::string>()).is_relative())
      p = (base / p.get<std::string>()).lexically_normal().string();
  };
  if (entry.is_string()) fix(entry);
  else if (entry.is_object() && entry.contains("path")) fix(entry["path"]);
}

void absolutize_inputs(json& spec, const fs::path& base) {
  if (!spec.is_object()) return;
  if (spec.contains("input")) absolutize_path_entry(spec["input"], base);
  if (spec.contains("reference")) absolutize_path_entry(spec["reference"], base);
}

std::string input_path_of(const json& spec) {
  if (!spec.is_object() || !spec.contains("input")) return "";
  const json& in = spec["input"];
  if (in.is_string()) return in.get<std::string>();
  if (in.is_object() && in.contains("path") && in["path"].is_string()) return in["path"].get<std::string>();
  return "";
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
}

// Unique names in source order: a repeated name gets "-2", "-3", ... (stable as long as the
// sources keep their order).
void make_unique(std::vector<PlannedJob>& jobs) {
  std::set<std::string> used;
  for (auto& job : jobs) {
    const std::string base = sanitize_name(job.name);
    std::string name = base;
    for (int n = 2; used.count(name); ++n) name = base + "-" + std::to_string(n);
    used.insert(name);
    job.name = name;
  }
}

std::vector<PlannedJob> from_jobs_dir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(ExitCode::InvalidJob, dir.string(), "--jobs-dir is not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  if (ec) throw Error(ExitCode::InvalidJob, dir.string(), "cannot list --jobs-dir: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<PlannedJob> jobs;
  for (const auto& f : files) {
    PlannedJob job;
    job.name = f.stem().string();
    job.source = escape_invalid_utf8(fs::absolute(f).lexically_normal().string());
    try {
      job.spec = json::parse(read_file(f, std::size_t(1) << 20, "job file"));
      absolutize_inputs(job.spec, fs::absolute(f).parent_path());
    } catch (const std::exception& e) {
      job.error = escape_invalid_utf8(e.what());  // a parse error quotes the bytes it read
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

std::vector<PlannedJob> from_manifest(const fs::path& manifest) {
  const std::string text = read_file(manifest, kMaxManifestBytes, "manifest");
  const fs::path base = fs::absolute(manifest).parent_path();
  std::vector<PlannedJob> jobs;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    PlannedJob job;
    job.source = escape_invalid_utf8(manifest.string()) + ":" + std::to_string(number);
    job.name = "line" + std::to_string(number);
    try {
      job.spec = json::parse(line);
      absolutize_inputs(job.spec, base);
      if (job.spec.is_object() && job.spec.contains("name") && job.spec["name"].is_string() &&
          !job.spec["name"].get<std::string>().empty())
        job.name = job.spec["name"].get<std::string>();
      else if (const std::string in = input_path_of(job.spec); !in.empty())
        job.name = mesh_stem(in);
    } catch (const std::exception& e) {
      job.error = std::string("line ") + std::to_string(number) + ": " + escape_invalid_utf8(e.what());
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

std::vector<fs::path> glob_files(const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), GLOB_BRACE | GLOB_TILDE, nullptr, &g);
  std::vector<fs::path> out;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) {
      std::error_code ec;
      if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
    }
  globfree(&g);
  if (rc != 0 && rc != GLOB_NOMATCH) throw Error(ExitCode::InvalidJob, pattern, "--inputs: glob failed");
  if (out.empty()) throw Error(ExitCode::InvalidJob, pattern, "--inputs matched no files");
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<PlannedJob> from_template(const fs::path& template_job, const std::string& pattern) {
  json tmpl;
  try {
    tmpl = json::parse(read_file(template_job, std::size_t(1) << 20, "template job"));
  } catch (const json::exception& e) {
    throw Error(ExitCode::InvalidJob, template_job.string(), std::string("template is not JSON: ") + e.what());
  }
  if (!tmpl.is_object()) throw Error(ExitCode::InvalidJob, template_job.string(), "template is not a JSON object");
  absolutize_inputs(tmpl, fs::absolute(template_job).parent_path());
  std::vector<PlannedJob> jobs;
  for (const auto& mesh : glob_files(pattern)) {
    PlannedJob job;
    job.name = mesh_stem(mesh);
    job.source = fs::absolute(mesh).lexically_normal().string();
    jobs.push_back(std::move(job));
  }
  make_unique(jobs);  // names first: they are substituted into the outputs
  for (auto& job : jobs) {
    job.spec = tmpl;
    job.spec["input"] = {{"path", job.source}};
    job.spec["name"] = job.name;
    const auto output = job.spec.find("output");
    if (output == job.spec.end() || !output->is_object()) continue;  // the parser reports it, per job
    // Every output path, whatever its key (output.features wrote "{name}.eMesh" for every job
    // when the keys were listed here).
    for (auto it = output->begin(); it != output->end(); ++it) {
      if (!it->is_string()) continue;
      std::string s = it->get<std::string>();
      replace_all(s, "{name}", job.name);
      *it = s;
    }
  }
  return jobs;
}

}  // namespace

std::string sanitize_name(const std::string& raw) {
  std::string out;
  for (char c : raw) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  if (out.size() > 120) out.resize(120);
  if (out.empty()) out = "job";
  if (out[0] == '.') out[0] = '_';
  return out;
}

std::string mesh_stem(const fs::path& mesh) {
  fs::path p = mesh.filename();
  if (p.extension() == ".gz") p = p.stem();
  return p.stem().string();
}

std::vector<PlannedJob> plan_jobs(const PlanInputs& in) {
  const int sources = !in.jobs_dir.empty() + !in.manifest.empty() + !in.template_job.empty();
  if (sources != 1) throw Error(ExitCode::InvalidJob, "batch", "give exactly one of --jobs-dir, --manifest, --template");
  if (!in.template_job.empty() && in.inputs_glob.empty()) throw Error(ExitCode::InvalidJob, "batch", "--template needs --inputs");
  if (in.template_job.empty() && !in.inputs_glob.empty()) throw Error(ExitCode::InvalidJob, "batch", "--inputs needs --template");
  std::vector<PlannedJob> jobs = !in.jobs_dir.empty()   ? from_jobs_dir(in.jobs_dir)
                                 : !in.manifest.empty() ? from_manifest(in.manifest)
                                                        : from_template(in.template_job, in.inputs_glob);
  if (jobs.empty()) throw Error(ExitCode::InvalidJob, "batch", "the batch has no jobs");
  make_unique(jobs);
  std::sort(jobs.begin(), jobs.end(), [](const PlannedJob& a, const PlannedJob& b) { return a.name < b.name; });
  return jobs;
}

int shard_of(const std::string& name, int count) {
  if (count <= 1) return 0;
  const std::string hex = sha256_hex(name);
  const std::uint64_t v = std::stoull(hex.substr(0, 16), nullptr, 16);
  return static_cast<int>(v % static_cast<std::uint64_t>(count));
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t a = 0, b = 0;
      const int i = std::stoi(text.substr(0, slash), &a);
      const int n = std::stoi(text.substr(slash + 1), &b);
      if (a == slash && b == text.size() - slash - 1 && n >= 1 && i >= 0 && i < n) return {i, n};
    }
  } catch (const std::exception&) {
  }
  throw Error(ExitCode::InvalidJob, "--shard", "'" + text + "' is not i/N with 0 <= i < N");
}

std::string resume_key(const std::string& canonical_json, const std::string& input_sha256,
                       const std::string& reference_sha256) {
  return job_hash(canonical_json, input_sha256, reference_sha256);
}

}  // namespace meshprep::service::batch
