#include "service/job_runner.h"

#include "io/atomic_file.h"
#include "io/feature_lines.h"
#include "io/mesh_io.h"
#include "io/vtp.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/version.h"
#include "pipeline/csg.h"
#include "pipeline/features.h"
#include "pipeline/quality.h"
#include "report/job_report.h"
#include "report/report_html.h"
#include "report/report_json.h"
#include "report/report_view.h"
#include "service/mesh_loading.h"
#include "service/sha256.h"
#include "service/solid_input.h"
#include "service/stage_runner.h"
#include "service/vtk_output.h"

#include "pipeline/core/timer.h"
#include "report/json_text.h"

#include <new>
#include <optional>

namespace meshprep::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Writes every output or none: a failure part-way removes what was already renamed into place.
class OutputSet {
 public:
  void mesh(const Mesh& m, const config::OutputSpec& out) {
    io::WriteOptions opts;
    fs::path path = out.mesh;
    opts.stl_ascii = out.format == "stl_ascii";
    guard(path, [&] { io::write_mesh(to_soup(m), path, opts); });
  }
  void vtp(const Mesh& m, const QualityFaceFields& fields, const fs::path& path) {
    guard(path, [&] { io::write_vtp(mesh_vtp(m, fields), path); });
  }
  void features(const Mesh& m, const fs::path& path) {
    guard(path, [&] { io::write_feature_lines(feature_lines(m), path); });
  }
  void text(const fs::path& path, const std::string& content) {
    guard(path, [&] { io::write_file_atomic(path, content); });
  }
  // The written files go, then the folders made for them (innermost first; a folder that
  // holds anything else stays).
  void rollback() {
    std::error_code ec;
    for (const auto& p : written_) fs::remove(p, ec);
    written_.clear();
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) fs::remove(*it, ec);
    made_.clear();
  }
  const std::vector<fs::path>& written() const { return written_; }

 private:
  template <class F>
  void guard(const fs::path& path, F&& write) {
    std::error_code ec;
    std::vector<fs::path> missing;  // the folders this output needs that do not exist yet, outermost last
    for (fs::path d = path.parent_path(); !d.empty() && !fs::exists(d, ec); d = d.parent_path()) {
      missing.push_back(d);
      if (d == d.parent_path()) break;
    }
    made_.insert(made_.end(), missing.rbegin(), missing.rend());
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw Error(ExitCode::Processing, path.parent_path().string(), "cannot create output folder: " + ec.message());
    write();
    written_.push_back(path);
  }
  std::vector<fs::path> written_;
  std::vector<fs::path> made_;  // folders made for the outputs, outermost first
};

// The key figures of the input as loaded, to compare the output's against (no reference).
json input_quality(const Mesh& mesh, const QualityParams& params, Context& ctx) {
  const ProgressScope before_the_stages(ctx, 0, 0, "input");  // the job's progress stays at 0 meanwhile
  const QualityReport q = compute_quality(mesh, params, nullptr, ctx);
  const json all = report::quality_to_json(q);
  json out;
  for (const char* k : {"faces", "vertices", "closed", "manifold", "boundary_edges", "nonmanifold_edges", "connected_parts",
                        "self_intersecting_pairs"})
    out[k] = all["topology"][k];
  for (const char* k : {"min_angle_deg", "max_angle_deg", "min_quality", "count_quality_below_0_1", "degenerate_faces"})
    out[k] = all["triangle_quality"][k];
  return out;
}

// The HTML report's 3D view, or why there is none.
std::string view_html(const Mesh& mesh, const QualityFaceFields& fields, Context& ctx) {
  std::string why;
  std::string html = report::view_section_html(mesh, fields, why);
  if (!why.empty()) ctx.log().warn("html report without its 3D view: {}", why);
  return html;
}

}  // namespace

std::string job_hash(const std::string& canonical_json, const std::string& input_sha256,
                     const std::string& reference_sha256) {
  Sha256 h;
  h.update(canonical_json);
  h.update("\n");
  h.update(input_sha256);
  h.update("\n" MESHPREP_VERSION);
  const std::string key = h.hex();
  return reference_sha256.empty() ? key : sha256_hex(key + "\n" + reference_sha256);
}

JobError to_job_error(const std::exception& e) {
  if (const auto* me = dynamic_cast<const Error*>(&e)) return {me->code(), me->where(), me->reason()};
  if (dynamic_cast<const std::bad_alloc*>(&e)) return {ExitCode::ResourceLimit, "", "out of memory"};
  return {ExitCode::Processing, "", e.what()};
}

std::vector<GateResult> evaluate_gates(const std::vector<config::Gate>& gates, const json& report) {
  std::vector<GateResult> out;
  for (const auto& g : gates) {
    GateResult r;
    r.name = g.name;
    r.pointer = g.pointer;
    r.limit = config::gate_limit(g);
    r.comparison = config::gate_comparison(g.kind);
    const json::json_pointer ptr(g.pointer);
    r.value = report.contains(ptr) ? report.at(ptr) : json();
    switch (g.kind) {
      case config::Gate::Kind::Max: r.passed = r.value.is_number() && r.value.get<double>() <= g.limit; break;
      case config::Gate::Kind::Min: r.passed = r.value.is_number() && r.value.get<double>() >= g.limit; break;
      case config::Gate::Kind::True: r.passed = r.value.is_boolean() && r.value.get<bool>(); break;
    }
    out.push_back(std::move(r));
  }
  return out;
}

json JobOutcome::summary() const {
  json s;
  s["status"] = error ? "failed" : (code == ExitCode::GatesFailed ? "gates_failed" : "succeeded");
  s["exit_code"] = static_cast<int>(code);
  json outs = json::array();
  for (const auto& p : outputs) outs.push_back(p.string());
  s["outputs"] = outs;
  json failed = json::array();
  for (const auto& g : gates)
    if (!g.passed)
      failed.push_back({{"name", g.name}, {"value", g.value}, {"comparison", g.comparison}, {"limit", g.limit}});
  s["gates_failed"] = failed;
  if (error) s["error"] = {{"code", static_cast<int>(error->code)}, {"where", error->where}, {"message", error->message}};
  return s;
}

JobOutcome run_job(const config::JobSpec& spec, Context& ctx) {
  JobOutcome outcome;
  OutputSet outputs;
  const Timer job_timer;
  try {
    json& report = outcome.report;
    report["schema"] = report::kReportSchema;
    report["tool"] = {{"name", "meshprep"}, {"version", MESHPREP_VERSION}};

    Mesh mesh;
    std::string input_sha256;
    std::optional<SolidInput> solid;
    std::shared_ptr<const ReferenceSurface> reference;
    if (has_solid_input(spec)) {
      solid = load_solid(spec, ctx);
      report["input"] = solid->info;
      input_sha256 = solid->sha256;
    } else {
      LoadedMesh input = load_mesh(spec.input, ctx);
      report["input"] = input.info;
      input_sha256 = input.info.value("sha256", "");
      mesh = std::move(input.mesh);
      report["input_quality"] = input_quality(mesh, spec.quality, ctx);
      // The default reference: the input as read (bit-identical vertices merged, nothing else),
      // so the report measures every stage, clean included.
      if (!spec.reference) {
        reference = take_surface_as_read(input);
        report["reference"] = {{"source", "input as read"}, {"faces", reference->face_count()}};
      }
    }

    std::string reference_sha256;
    if (spec.reference) {
      LoadedMesh ref = load_mesh(*spec.reference, ctx);
      reference = take_surface_as_read(ref);
      reference_sha256 = ref.info.value("sha256", "");
      report["reference"] = ref.info;
    }
    report["job"] = {{"name", spec.name}, {"file", spec.job_file.string()},
                     {"hash", job_hash(spec.canonical_json, input_sha256, reference_sha256)}};

    // A solid's default reference: the extracted surface, once the leading isosurface stages are done.
    const auto reference_from_mesh = [&] {
      reference = std::make_shared<ReferenceSurface>(mesh);
      report["reference"] = {{"source", "extracted surface"}, {"faces", mesh.n_faces()}};
    };
    // Progress: each stage and the quality report an equal share of the job, under its name.
    const double steps = static_cast<double>(spec.stages.size() + 1);
    json stages = json::array();
    for (std::size_t i = 0; i < spec.stages.size(); ++i) {
      const config::StageSpec& stage = spec.stages[i];
      const ProgressScope step(ctx, static_cast<double>(i) / steps, static_cast<double>(i + 1) / steps, stage.type);
      if (!reference && stage.type != "isosurface" && mesh.n_faces() > 0) reference_from_mesh();
      ctx.set_reference(reference);
      ctx.check_cancel();
      const Timer stage_timer;
      const std::size_t faces_in = mesh.n_faces();
      json details = run_stage(stage, mesh, ctx, solid ? &*solid : nullptr);
      const double dt = stage_timer.elapsed_s();
      ctx.log().info("stage {} ({}): {} -> {} faces in {:.3f} s", stage.type, stage.pointer, faces_in, mesh.n_faces(), dt);
      stages.push_back(report::stage_entry(stage.type, dt, faces_in, mesh.n_faces(), std::move(details)));
    }
    report["stages"] = stages;
    if (!reference) reference_from_mesh();
    ctx.set_reference(reference);

    const ProgressScope quality_step(ctx, static_cast<double>(spec.stages.size()) / steps, 1.0, "quality");
    const Timer quality_timer;
    QualityFaceFields face_fields;  // for the .vtp and the HTML report's 3D view
    const bool per_face = spec.output.vtp || spec.output.html;
    const QualityReport quality = compute_quality(mesh, spec.quality, reference.get(), ctx, per_face ? &face_fields : nullptr);
    report.update(report::quality_to_json(quality));
    report["regions"] = report::region_summary(mesh, quality.regions);
    if (solid && solid->csg) {  // against the exact analytic surface
      report["exact_deviation"] = report::exact_deviation_to_json(measure_against_csg(mesh, *solid->csg));
    }
    ctx.log().info("quality report in {:.3f} s", quality_timer.elapsed_s());

    outcome.gates = evaluate_gates(spec.gates, report);
    json gates = json::array();
    bool all_passed = true;
    for (const auto& g : outcome.gates) {
      gates.push_back({{"name", g.name}, {"pointer", g.pointer}, {"value", g.value}, {"comparison", g.comparison},
                       {"limit", g.limit}, {"passed", g.passed}});
      all_passed = all_passed && g.passed;
      if (!g.passed) ctx.log().warn("gate {} failed: {} {} {} is false", g.name, report::json_text(g.value), g.comparison,
                                 report::json_text(g.limit));
    }
    report["gates"] = gates;
    outcome.code = all_passed ? ExitCode::Ok : ExitCode::GatesFailed;
    report["status"] = all_passed ? "succeeded" : "gates_failed";
    report["exit_code"] = static_cast<int>(outcome.code);
    report["time_s"] = job_timer.elapsed_s();

    if (!spec.output.mesh.empty()) outputs.mesh(mesh, spec.output);
    outputs.text(spec.output.report, report::json_text(report, 2) + "\n");
    if (spec.output.html) outputs.text(*spec.output.html, report::render_report_html(report, view_html(mesh, face_fields, ctx)));
    if (spec.output.features) outputs.features(mesh, *spec.output.features);
    if (spec.output.vtp) outputs.vtp(mesh, face_fields, *spec.output.vtp);
    outcome.outputs = outputs.written();
  } catch (const std::exception& e) {
    outputs.rollback();
    outcome.error = to_job_error(e);
    outcome.code = outcome.error->code;
    outcome.outputs.clear();
  }
  return outcome;
}

}  // namespace meshprep::service
