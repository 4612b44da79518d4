#include "service/report_command.h"

#include "io/atomic_file.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/version.h"
#include "pipeline/quality.h"
#include "report/json_text.h"
#include "report/job_report.h"
#include "report/report_html.h"
#include "report/report_view.h"
#include "report/report_json.h"
#include "service/job_runner.h"
#include "service/mesh_loading.h"

namespace meshprep::service {

nlohmann::json make_report(const ReportRequest& request, Context& ctx) {
  nlohmann::json report;
  report["schema"] = report::kReportSchema;
  report["tool"] = {{"name", "meshprep"}, {"version", MESHPREP_VERSION}};
  LoadedMesh input = load_mesh(request.mesh, ctx);
  report["input"] = input.info;
  std::shared_ptr<const ReferenceSurface> reference;
  if (!request.reference.empty()) {
    LoadedMesh ref = load_mesh(request.reference, ctx);
    reference = take_surface_as_read(ref);
    report["reference"] = ref.info;
  }
  QualityFaceFields fields;  // for the page's 3D view
  const QualityReport quality = compute_quality(input.mesh, QualityParams{}, reference.get(), ctx, request.html_out.empty() ? nullptr : &fields);
  report.update(report::quality_to_json(quality));
  report["regions"] = report::region_summary(input.mesh, quality.regions);
  // Render everything before writing anything, so a failure leaves no file behind.
  std::string html;
  if (!request.html_out.empty()) {
    std::string why;
    html = report::render_report_html(report, report::view_section_html(input.mesh, fields, why));
    if (!why.empty()) ctx.log().warn("html report without its 3D view: {}", why);
  }
  if (!request.json_out.empty()) io::write_file_atomic(request.json_out, report::json_text(report, 2) + "\n");
  if (!request.html_out.empty()) io::write_file_atomic(request.html_out, html);
  return report;
}

}  // namespace meshprep::service
