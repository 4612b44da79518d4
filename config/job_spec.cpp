#include "config/job_spec.h"

#include "config/csg_parse.h"
#include "pipeline/csg_tree.h"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <fstream>
#include <sstream>

namespace meshprep::config {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::pair<std::string, fs::path>> OutputSpec::files() const {
  std::vector<std::pair<std::string, fs::path>> out;
  if (!mesh.empty()) out.emplace_back("mesh", mesh);
  if (!report.empty()) out.emplace_back("report", report);
  if (html) out.emplace_back("html", *html);
  if (features) out.emplace_back("features", *features);
  if (vtp) out.emplace_back("vtp", *vtp);
  return out;
}

namespace {

// Nesting depth of the JSON text, found before parsing so a 100k-deep document costs one scan.
// Returns the byte offset where the limit is first exceeded, or npos.
std::size_t depth_violation(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string_view::npos;
}

std::string line_column(std::string_view text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') ++line, col = 1;
    else ++col;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

fs::path without_trailing_separator(fs::path p) {
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p;
}

// True when `path` lies strictly below `root` (both canonical).
bool is_within(const fs::path& root_in, const fs::path& path) {
  const fs::path root = without_trailing_separator(root_in), p = without_trailing_separator(path);
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (r->empty()) continue;  // a trailing separator
    if (q == p.end() || *r != *q) return false;
  }
  return q != p.end();
}

class JobParser {
 public:
  JobParser(const fs::path& job_file, const ParseOptions& options) : options_(options) {
    spec_.job_file = fs::absolute(job_file).lexically_normal();
    job_dir_ = spec_.job_file.parent_path();
    spec_.output_root = options.output_dir ? fs::absolute(*options.output_dir).lexically_normal() : job_dir_;
  }

  JobSpec parse(const json& doc) {
    if (!doc.is_object()) {
      diag_.error("", "a job spec must be a JSON object, not " + type_name(doc));
      return finish();
    }
    static const std::vector<std::string> keys = {"$schema", "version", "name", "input", "reference",
                                                  "stages", "quality", "output", "gates"};
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string& k = it.key();
      const std::string at = "/" + escape_pointer(k);
      if (k == "$schema") continue;
      if (k == "version") version(it.value(), at);
      else if (k == "name") string_value(it.value(), at, spec_.name);
      else if (k == "input") input(it.value(), at);
      else if (k == "reference") reference(it.value(), at);
      else if (k == "stages") stages(it.value(), at);
      else if (k == "quality") quality(it.value(), at);
      else if (k == "output") output(it.value(), at);
      else if (k == "gates") gates(it.value(), at);
      else diag_.unknown_key(at, k, keys);
    }
    for (const char* required : {"version", "input", "stages", "output"})
      if (!doc.contains(required)) diag_.error("", std::string("missing required key '") + required + "'");
    check_stage_outputs();
    check_solid_stages();
    if (spec_.name.empty()) spec_.name = spec_.job_file.stem().string();
    spec_.canonical_json = doc.dump();
    return finish();
  }

 private:
  JobSpec finish() {
    if (!diag_.ok()) throw JobSpecError(spec_.job_file.string(), diag_);
    return std::move(spec_);
  }

  void version(const json& v, const std::string& at) {
    if (!v.is_number_integer()) return diag_.error(at, "must be an integer, not " + type_name(v));
    if (v.get<long long>() != kJobVersion)
      return diag_.error(at, "unsupported version " + v.dump() + "; this meshprep reads version " +
                                 std::to_string(kJobVersion));
    spec_.version = kJobVersion;
  }

  bool string_value(const json& v, const std::string& at, std::string& out) {
    if (!v.is_string()) {
      diag_.error(at, "must be a string, not " + type_name(v));
      return false;
    }
    out = v.get<std::string>();
    return true;
  }

  // A non-empty path string, resolved against `base`.
  bool path_value(const json& v, const std::string& at, const fs::path& base, fs::path& out) {
    std::string s;
    if (!string_value(v, at, s)) return false;
    if (s.empty()) {
      diag_.error(at, "must not be empty");
      return false;
    }
    if (s.find('\0') != std::string::npos) {
      diag_.error(at, "must not contain NUL characters");
      return false;
    }
    const fs::path p(s);
    out = (p.is_absolute() ? p : base / p).lexically_normal();
    return true;
  }

  // `input`: a mesh path (string or {"path"}), a CSG solid ({"csg": node}) or a sampled volume
  // ({"volume": {...}}); exactly one of path / csg / volume.
  void input(const json& v, const std::string& at) {
    if (v.is_string()) {  // shorthand: "input": "part.stl"
      path_value(v, at, job_dir_, spec_.input);
      return;
    }
    if (!v.is_object()) return diag_.error(at, "must be a path or an object {\"path\" | \"csg\" | \"volume\": ...}, not " + type_name(v));
    static const std::vector<std::string> keys = {"path", "csg", "volume"};
    int sources = 0;
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string a = at + "/" + escape_pointer(it.key());
      if (it.key() == "path") ++sources, path_value(it.value(), a, job_dir_, spec_.input);
      else if (it.key() == "csg") ++sources, csg_input(it.value(), a);
      else if (it.key() == "volume") ++sources, volume_input(it.value(), a);
      else diag_.unknown_key(a, it.key(), keys);
    }
    if (sources == 0) diag_.error(at, "needs one of 'path' (a mesh), 'csg' (a solid) or 'volume' (a sampled volume)");
    if (sources > 1) diag_.error(at, "give only one of 'path', 'csg' and 'volume'");
  }

  void csg_input(const json& v, const std::string& at) {
    CsgTree tree = parse_csg(v, at, diag_);
    resolve_csg_paths(tree);
    spec_.csg = std::make_shared<const CsgTree>(std::move(tree));
  }

  // Relative mesh paths inside the CSG are relative to the job file's folder.
  void resolve_csg_paths(CsgTree& tree) {
    csg::for_each_mesh(tree.root, [&](csg::MeshSolid& m) {
      const fs::path p(m.path);
      if (!m.path.empty() && !p.is_absolute()) m.path = (job_dir_ / p).lexically_normal().string();
    });
  }

  bool number_triple(const json& v, const std::string& at, std::array<double, 3>& out, bool positive) {
    if (!read_number3(v, at, diag_, out)) return false;
    for (int i = 0; positive && i < 3; ++i)
      if (!(out[i] > 0)) {
        diag_.error(at + "/" + std::to_string(i), "must be > 0");
        return false;
      }
    return true;
  }

  bool choice(const json& v, const std::string& at, const std::vector<std::string>& known, std::string& out) {
    std::string s;
    if (!string_value(v, at, s)) return false;
    if (std::find(known.begin(), known.end(), s) == known.end()) {
      diag_.unknown_value(at, s, known);
      return false;
    }
    out = s;
    return true;
  }

  void volume_input(const json& v, const std::string& at) {
    if (!v.is_object()) return diag_.error(at, "must be an object {\"path\", \"iso\", ...}, not " + type_name(v));
    VolumeInputSpec vol;
    static const std::vector<std::string> keys = {"path", "format", "dims", "spacing", "origin",
                                                  "type", "endian", "iso", "inside"};
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string k = it.key(), a = at + "/" + escape_pointer(k);
      const json& x = it.value();
      if (k == "path") path_value(x, a, job_dir_, vol.path);
      else if (k == "format") choice(x, a, {"auto", "raw", "nrrd", "vtk"}, vol.format);
      else if (k == "type")
        choice(x, a, {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"}, vol.type);
      else if (k == "endian") choice(x, a, {"little", "big"}, vol.endian);
      else if (k == "spacing") number_triple(x, a, vol.spacing, true);
      else if (k == "origin") number_triple(x, a, vol.origin, false);
      else if (k == "dims") {
        std::array<double, 3> d{};
        if (!number_triple(x, a, d, true)) continue;
        for (int i = 0; i < 3; ++i) {
          if (d[i] != std::floor(d[i]) || d[i] < 2 || d[i] > 65536) {
            diag_.error(a + "/" + std::to_string(i), "must be an integer in [2, 65536]");
            break;
          }
          vol.dims[i] = static_cast<int>(d[i]);
        }
      } else if (k == "iso") {
        if (!x.is_number() || !std::isfinite(x.get<double>())) diag_.error(a, "must be a finite number, not " + type_name(x));
        else vol.iso = x.get<double>();
      } else if (k == "inside") {
        std::string side;
        if (choice(x, a, {"above", "below"}, side)) vol.inside_above = side == "above";
      } else diag_.unknown_key(a, k, keys);
    }
    for (const char* required : {"path", "iso"})
      if (!v.contains(required)) diag_.error(at, std::string("missing required key '") + required + "'");
    std::string ext = vol.path.extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (vol.format == "auto") vol.format = ext == ".nrrd" || ext == ".nhdr" ? "nrrd" : ext == ".vtk" ? "vtk" : "raw";
    if (vol.format == "raw" && !v.contains("dims")) diag_.error(at, "a raw volume needs 'dims' (samples per axis)");
    spec_.volume = vol;
  }

  void reference(const json& v, const std::string& at) {
    fs::path p;
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it)
        if (it.key() != "path") diag_.unknown_key(at + "/" + escape_pointer(it.key()), it.key(), {"path"});
      if (!v.contains("path")) return diag_.error(at, "missing required key 'path'");
      if (path_value(v["path"], at + "/path", job_dir_, p)) spec_.reference = p;
    } else if (path_value(v, at, job_dir_, p)) {
      spec_.reference = p;
    }
  }

  void stages(const json& v, const std::string& at) {
    if (!v.is_array()) return diag_.error(at, "must be an array of stage objects, not " + type_name(v));
    for (std::size_t i = 0; i < v.size(); ++i) {
      StageSpec stage;
      if (parse_stage(v[i], at + "/" + std::to_string(i), stage, diag_)) spec_.stages.push_back(std::move(stage));
    }
    // The first stage's type as written, even when its parameters are invalid (those errors are
    // reported already; the stage order is still judged by its type).
    if (!v.empty() && v[0].is_object() && v[0].contains("type") && v[0]["type"].is_string())
      first_stage_type_ = v[0]["type"].get<std::string>();
  }

  void quality(const json& v, const std::string& at) {
    if (!v.is_object()) return diag_.error(at, "must be an object, not " + type_name(v));
    parse_quality(v, at, spec_.quality, diag_);
  }

  // An output path: relative to the output root, and never outside it.
  bool output_path(const json& v, const std::string& at, fs::path& out) {
    fs::path p;
    if (!path_value(v, at, spec_.output_root, p)) return false;
    std::error_code ec;
    const fs::path root = fs::weakly_canonical(spec_.output_root, ec);
    const fs::path resolved = fs::weakly_canonical(p, ec);
    if (ec || !is_within(root, resolved)) {
      diag_.error(at, "'" + v.get<std::string>() + "' leaves the output root " + spec_.output_root.string());
      return false;
    }
    // What would make the write fail after all the work: the path is a folder, or a folder on
    // the way is a file or a symlink to nothing.
    if (fs::is_directory(resolved, ec)) {
      diag_.error(at, "'" + v.get<std::string>() + "' is a folder; an output is a file path");
      return false;
    }
    for (fs::path step = root; const auto& part : fs::relative(resolved.parent_path(), root, ec)) {
      if (part == ".") continue;
      step /= part;
      const fs::file_status link = fs::symlink_status(step, ec);
      if (!fs::exists(link)) break;  // the rest is made when the outputs are written
      if (fs::is_symlink(link) && !fs::exists(fs::status(step, ec))) {
        diag_.error(at, "'" + v.get<std::string>() + "' runs through the symlink '" + step.string() + "', whose target does not exist");
        return false;
      }
      if (!fs::is_directory(step, ec)) {
        diag_.error(at, "'" + v.get<std::string>() + "' runs through '" + step.string() + "', which is a file, not a folder");
        return false;
      }
    }
    out = resolved;
    return true;
  }

  void output(const json& v, const std::string& at) {
    if (!v.is_object()) return diag_.error(at, "must be an object, not " + type_name(v));
    static const std::vector<std::string> keys = {"mesh", "report", "html", "features", "vtp", "format"};
    static const std::vector<std::string> formats = {"auto", "stl", "stl_ascii", "obj", "ply", "off"};
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string k = it.key(), a = at + "/" + escape_pointer(k);
      if (k == "mesh") output_path(it.value(), a, spec_.output.mesh);
      else if (k == "report") output_path(it.value(), a, spec_.output.report);
      else if (k == "html") {
        fs::path p;
        if (output_path(it.value(), a, p)) spec_.output.html = p;
      } else if (k == "features") {
        fs::path p;
        if (output_path(it.value(), a, p)) spec_.output.features = p;
      } else if (k == "vtp") {
        fs::path p;
        if (output_path(it.value(), a, p)) spec_.output.vtp = p;
      } else if (k == "format") {
        choice(it.value(), a, formats, spec_.output.format);
      } else diag_.unknown_key(a, k, keys);
    }
    // A job that only measures writes just its report; a report left out goes next to the mesh.
    if (!v.contains("mesh") && !v.contains("report"))
      diag_.error(at, "needs 'mesh' or 'report' (a job that only measures writes just its report)");
    else if (!v.contains("report") && !spec_.output.mesh.empty())
      spec_.output.report = default_report_path(spec_.output.mesh);
    check_outputs(at);
  }

  // x.stl, x.stl.gz → x.report.json beside it.
  static fs::path default_report_path(const fs::path& mesh) {
    fs::path stem = mesh.filename();
    if (stem.extension() == ".gz") stem = stem.stem();
    return mesh.parent_path() / (stem.stem().string() + ".report.json");
  }

  // The mesh extension names a format we write; `format` agrees with it; no two outputs collide.
  void check_outputs(const std::string& at) {
    const OutputSpec& o = spec_.output;
    const auto files = o.files();
    for (std::size_t i = 0; i < files.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (files[i].second == files[j].second)
          diag_.error(at + "/" + files[i].first, "is the same file as /output/" + files[j].first);
    if (o.vtp && o.vtp->extension() != ".vtp") diag_.error(at + "/vtp", "must end in .vtp (VTK XML PolyData)");
    if (o.features) {
      const std::string fext = o.features->extension().string();
      if (fext != ".eMesh" && fext != ".obj" && fext != ".vtp")
        diag_.error(at + "/features", "unknown feature-line extension '" + fext + "'; use .eMesh (OpenFOAM), .obj or .vtp (ParaView)");
    }
    if (o.mesh.empty()) {
      if (o.format != "auto") diag_.error(at + "/format", "there is no /output/mesh to give a format to");
      return;
    }
    std::string ext = o.mesh.extension().string();
    if (ext == ".gz") ext = o.mesh.stem().extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    static const std::vector<std::string> exts = {".stl", ".obj", ".ply", ".off"};
    if (std::find(exts.begin(), exts.end(), ext) == exts.end()) {
      diag_.error(at + "/mesh", "unknown mesh extension '" + ext + "'; use .stl .obj .ply .off (optionally .gz)");
    } else if (o.format != "auto") {
      const std::string want = o.format == "stl_ascii" ? ".stl" : "." + o.format;
      if (want != ext) diag_.error(at + "/format", "'" + o.format + "' does not match the mesh extension '" + ext + "'");
    }
  }

  // Outputs that need a stage: feature lines exist only once a features stage has run.
  void check_stage_outputs() {
    if (!spec_.output.features) return;
    for (const auto& s : spec_.stages)
      if (s.type == "features") return;
    diag_.error("/output/features", "needs a 'features' stage in /stages");
  }

  // A solid input (CSG or volume) becomes a mesh in the `isosurface` stage, which must come first;
  // with a mesh input there is nothing to extract from.
  void check_solid_stages() {
    const bool solid = spec_.csg || spec_.volume;
    for (std::size_t i = 0; i < spec_.stages.size(); ++i) {
      const auto& s = spec_.stages[i];
      if (s.type != "isosurface") continue;
      if (!solid) diag_.error(s.pointer, "'isosurface' needs a CSG or volume input (input.csg / input.volume); use 'wrap' for a mesh");
      else if (i != 0) diag_.error(s.pointer, "'isosurface' must be the first stage");
    }
    if (solid && first_stage_type_ != "isosurface")
      diag_.error("/stages", "a CSG or volume input needs an 'isosurface' stage first");
  }

  void gates(const json& v, const std::string& at) {
    if (!v.is_object()) return diag_.error(at, "must be an object of gate: limit, not " + type_name(v));
    std::vector<std::string> names;
    for (const auto& g : gate_catalogue()) names.push_back(g.name);
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string a = at + "/" + escape_pointer(it.key());
      const Gate* known = nullptr;
      for (const auto& g : gate_catalogue())
        if (g.name == it.key()) known = &g;
      if (!known) {
        diag_.unknown_key(a, it.key(), names);
        continue;
      }
      Gate g = *known;
      if (g.kind == Gate::Kind::True) {
        if (!it.value().is_boolean()) {
          diag_.error(a, "must be true or false, not " + type_name(it.value()));
          continue;
        }
        g.required = it.value().get<bool>();
        if (!g.required) continue;  // "closed": false asks for nothing
      } else {
        if (!it.value().is_number()) {
          diag_.error(a, "must be a number, not " + type_name(it.value()));
          continue;
        }
        g.limit = it.value().get<double>();
        if (!std::isfinite(g.limit)) {
          diag_.error(a, "must be finite");
          continue;
        }
      }
      spec_.gates.push_back(g);
    }
  }

  ParseOptions options_;
  JobSpec spec_;
  fs::path job_dir_;
  Diagnostics diag_;
  std::string first_stage_type_;  // /stages/0/type as written
};

}  // namespace

JobSpec parse_job(std::string_view text, const fs::path& job_file, const ParseOptions& options) {
  const std::string file = job_file.string();
  Diagnostics diag;
  if (text.size() > kMaxJobBytes) {
    diag.error("", "job spec is " + std::to_string(text.size()) + " bytes; the limit is " +
                       std::to_string(kMaxJobBytes));
    throw JobSpecError(file, diag);
  }
  if (const std::size_t at = depth_violation(text, kMaxJobDepth); at != std::string_view::npos) {
    diag.error("", line_column(text, at) + ": nested deeper than " + std::to_string(kMaxJobDepth) + " levels");
    throw JobSpecError(file, diag);
  }
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    if (auto p = what.find("]: "); p != std::string::npos) what = what.substr(p + 3);
    diag.error("", line_column(text, e.byte ? e.byte - 1 : 0) + ": " + what);
    throw JobSpecError(file, diag);
  } catch (const json::exception& e) {  // e.g. out_of_range.406: a number literal overflows a double
    std::string what = e.what();
    if (auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    diag.error("", what);
    throw JobSpecError(file, diag);
  }
  return JobParser(job_file, options).parse(doc);
}

JobSpec load_job(const fs::path& job_file, const ParseOptions& options) {
  std::error_code ec;
  const auto size = fs::file_size(job_file, ec);
  if (ec) throw Error(ExitCode::InvalidJob, job_file.string(), "cannot read job file: " + ec.message());
  if (size > kMaxJobBytes)
    throw Error(ExitCode::InvalidJob, job_file.string(),
                "job spec is " + std::to_string(size) + " bytes; the limit is " + std::to_string(kMaxJobBytes));
  std::ifstream in(job_file, std::ios::binary);
  if (!in) throw Error(ExitCode::InvalidJob, job_file.string(), "cannot open job file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_job(ss.str(), job_file, options);
}

}  // namespace meshprep::config
