// The stages without a Context, for library use: each call makes a default Context (a null
// logger, no progress callback, no cancellation, no reference surface) and runs the full stage.
#include "pipeline/clean.h"
#include "pipeline/decimate.h"
#include "pipeline/features.h"
#include "pipeline/remesh.h"
#include "pipeline/resample_blends.h"
#include "pipeline/wrap.h"

namespace meshprep {

CleanResult clean(Mesh& mesh, const CleanParams& params) {
  Context ctx;
  return clean(mesh, params, ctx);
}

FeaturesResult detect_features(Mesh& mesh, const FeaturesParams& params) {
  Context ctx;
  return detect_features(mesh, params, ctx);
}

DecimateResult decimate(Mesh& mesh, const DecimateParams& params) {
  Context ctx;
  return decimate(mesh, params, ctx);
}

RemeshResult remesh(Mesh& mesh, const RemeshParams& params) {
  Context ctx;
  return remesh(mesh, params, ctx);
}

ResampleBlendsResult resample_blends(Mesh& mesh, const ResampleBlendsParams& params) {
  Context ctx;
  return resample_blends(mesh, params, ctx);
}

WrapResult wrap(Mesh& mesh, const WrapParams& params) {
  Context ctx;
  return wrap(mesh, params, ctx);
}

}  // namespace meshprep
