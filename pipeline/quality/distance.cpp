// Two-sided sampled distance between output and reference (Hausdorff as in Cignoni, Rocchini & Scopigno's
// Metro, 1998): forward = output samples and vertices → reference (from the forward pass),
// backward = reference samples and vertices → output, through an Embree scene of the output.
// Mean and RMS are area-weighted over the samples of both directions together.
#include "pipeline/core/parallel.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/quality/detail.h"

#include <cmath>
#include <limits>

namespace meshprep::quality_detail {

namespace {

struct DistanceAcc {
  double sum_wd = 0, sum_wd2 = 0, weight = 0, max_d = 0;
  std::size_t samples = 0;
};

// Samples every face of `from` (and each vertex once) against `to`.
DistanceAcc sample_surface(const ReferenceSurface& from, const ReferenceSurface& to, int samples_per_face) {
  const auto bary = sample_barycentrics(samples_per_face);
  const std::size_t ns = bary.size(), nf = from.face_count();
  const auto& tris = from.triangles();
  const std::vector<std::uint32_t> owner = vertex_owner_faces(tris, from.vertex_count());
  auto join = [](DistanceAcc x, const DistanceAcc& y) {
    x.sum_wd += y.sum_wd;
    x.sum_wd2 += y.sum_wd2;
    x.weight += y.weight;
    x.max_d = std::max(x.max_d, y.max_d);
    x.samples += y.samples;
    return x;
  };
  return parallel_reduce_range(
      nf, DistanceAcc{},
      [&](std::size_t begin, std::size_t end) {
        DistanceAcc a;
        ReferenceSurface::QueryOptions opt;  // hint carried from face to face (spatial coherence)
        for (std::size_t f = begin; f < end; ++f) {
          const Vec3 p0 = from.vertex(tris[3 * f]), p1 = from.vertex(tris[3 * f + 1]), p2 = from.vertex(tris[3 * f + 2]);
          const double w = 0.5 * OpenMesh::cross(p1 - p0, p2 - p0).norm() / static_cast<double>(ns);
          for (std::size_t s = 0; s < ns; ++s) {
            const ClosestPoint cp = to.closest_point(bary[s][0] * p0 + bary[s][1] * p1 + bary[s][2] * p2, opt);
            if (!cp.found) continue;
            opt.hint_face = cp.face;
            a.sum_wd += w * cp.distance;
            a.sum_wd2 += w * cp.distance * cp.distance;
            a.weight += w;
            a.max_d = std::max(a.max_d, cp.distance);
            ++a.samples;
          }
          for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = tris[3 * f + c];
            if (owner[v] != f) continue;
            const ClosestPoint cp = to.closest_point(from.vertex(v), opt);
            if (cp.found) a.max_d = std::max(a.max_d, cp.distance);
          }
        }
        return a;
      },
      join, 64);
}

double ratio(double x, double d) { return d > 0 ? x / d : std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

DistanceReport distance(const FlatMesh& mesh, const ReferenceSurface& reference, const ForwardSamples& forward,
                        const QualityParams& params) {
  DistanceReport r;
  r.reference_bbox_diagonal = reference.bbox_diagonal();
  r.forward_samples = forward.samples;
  r.forward_max = forward.max_distance;
  if (forward.weight > 0) {
    r.forward_mean = forward.sum_wd / forward.weight;
    r.forward_rms = std::sqrt(forward.sum_wd2 / forward.weight);
  }
  DistanceAcc back;
  if (mesh.face_count() > 0) {
    const ReferenceSurface output(mesh.positions, mesh.triangles);
    back = sample_surface(reference, output, params.samples_per_face);
  }
  r.backward_samples = back.samples;
  r.backward_max = back.max_d;
  if (back.weight > 0) {
    r.backward_mean = back.sum_wd / back.weight;
    r.backward_rms = std::sqrt(back.sum_wd2 / back.weight);
  }
  r.hausdorff = std::max(r.forward_max, r.backward_max);
  const double w = forward.weight + back.weight;
  if (w > 0) {
    r.mean = (forward.sum_wd + back.sum_wd) / w;
    r.rms = std::sqrt((forward.sum_wd2 + back.sum_wd2) / w);
  }
  // An empty side makes the distance undefined rather than zero.
  if (mesh.face_count() == 0 || reference.face_count() == 0) {
    r.hausdorff = r.mean = r.rms = std::numeric_limits<double>::infinity();
  }
  r.hausdorff_rel = ratio(r.hausdorff, r.reference_bbox_diagonal);
  r.rms_rel = ratio(r.rms, r.reference_bbox_diagonal);
  r.mean_rel = ratio(r.mean, r.reference_bbox_diagonal);
  return r;
}

}  // namespace meshprep::quality_detail
