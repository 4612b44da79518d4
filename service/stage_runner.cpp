#include "service/stage_runner.h"

#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/isosurface.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "pipeline/wrap.h"
#include "report/result_json.h"
#include "report/report_json.h"

namespace meshprep::service {

using nlohmann::json;

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// A stage's own parameter check names "<type>.<field>", and the grid of isosurface and wrap
// (extract/dexel.cpp) "grid.<field>" or "grid"; the job's error names the JSON Pointer instead
// (the stage's when no field is named), with the same exit code.
[[noreturn]] void rethrow_with_pointer(const Error& e, const config::StageSpec& stage) {
  const bool job_or_limit = e.code() == ExitCode::InvalidJob || e.code() == ExitCode::ResourceLimit;
  for (const std::string& prefix : {stage.type + ".", std::string("grid.")})
    if (job_or_limit && e.where().rfind(prefix, 0) == 0)
      throw Error(e.code(), stage.pointer + "/" + e.where().substr(prefix.size()), e.reason());
  if (job_or_limit && e.where() == "grid") throw Error(e.code(), stage.pointer, e.reason());
  throw;
}

json run_stage_of(const config::StageSpec& stage, Mesh& mesh, Context& ctx, const SolidInput* solid) {
  return std::visit(Overloaded{[&](const CleanParams& p) { return report::result_json(clean(mesh, p, ctx)); },
                               [&](const FeaturesParams& p) { return report::result_json(detect_features(mesh, p, ctx)); },
                               [&](const DecimateParams& p) { return report::result_json(decimate(mesh, p, ctx)); },
                               [&](const ResampleBlendsParams& p) { return report::result_json(resample_blends(mesh, p, ctx)); },
                               [&](const RemeshParams& p) { return report::result_json(remesh(mesh, p, ctx)); },
                               [&](const WrapParams& p) { return report::result_json(wrap(mesh, p, ctx)); },
                               [&](const IsosurfaceStageParams& p) {
                                 if (!solid) throw Error(ExitCode::InvalidJob, stage.pointer, "'isosurface' needs a CSG or volume input");
                                 return report::result_json(isosurface(mesh, p, *solid, ctx));
                               }},
                    stage.params);
}

}  // namespace

json run_stage(const config::StageSpec& stage, Mesh& mesh, Context& ctx, const SolidInput* solid) {
  try {
    return run_stage_of(stage, mesh, ctx, solid);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    rethrow_with_pointer(e, stage);
  }
}

}  // namespace meshprep::service
