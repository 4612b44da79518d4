// Normal-noise statistics (Kobbelt & Botsch, Feature Sensitive Mesh Processing, Fig. 2): the
// normal jump across each interior edge, split into feature and non-feature edges, whose
// spread measures fairness (a regularly sampled cylinder has exactly two jump values; alias
// smears them), and the area-weighted normal deviation against the reference, split by the
// reference's region class at the closest point.
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/quality/detail.h"

#include <cmath>

namespace meshprep::quality_detail {

NormalJumpReport normal_jump(const Mesh& mesh, const FlatMesh& flat, const QualityParams& params) {
  NormalJumpReport r;
  r.feature_angle_deg = params.feature_angle_deg;
  OpenMesh::EPropHandleT<bool> feature_prop;
  r.features_from_property = mesh.get_property_handle(feature_prop, kEdgeFeature);
  const std::size_t ne = mesh.n_edges();
  // Per edge: jump in degrees and its population (0 = skipped, 1 = non-feature, 2 = feature).
  std::vector<double> jump(ne, 0.0);
  std::vector<std::uint8_t> kind(ne, 0);
  parallel_for_each_index(ne, [&](std::size_t i) {
    const EdgeHandle e(static_cast<int>(i));
    if (mesh.status(e).deleted() || mesh.is_boundary(e)) return;
    const FaceHandle f0 = mesh.face_handle(mesh.halfedge_handle(e, 0));
    const FaceHandle f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
    const Vec3& n0 = flat.normals[flat.face_of_handle[f0.idx()]];
    const Vec3& n1 = flat.normals[flat.face_of_handle[f1.idx()]];
    const double deg = geom::rad_to_deg(geom::angle_between(n0, n1));
    const bool feature = r.features_from_property ? mesh.property(feature_prop, e) : deg > params.feature_angle_deg;
    jump[i] = deg;
    kind[i] = feature ? 2 : 1;
  });
  std::vector<double> non_feature, feature;
  std::size_t n_feature = 0;
  for (std::uint8_t k : kind) n_feature += k == 2;
  feature.reserve(n_feature);
  non_feature.reserve(ne - n_feature);
  for (std::size_t i = 0; i < ne; ++i) {
    if (kind[i] == 1) non_feature.push_back(jump[i]);
    if (kind[i] == 2) feature.push_back(jump[i]);
  }
  r.non_feature = angle_stats(non_feature, params.histogram_bin_deg);
  r.feature = angle_stats(feature, params.histogram_bin_deg);
  return r;
}

namespace {

// Sums and histogram of one population of samples; percentiles come afterwards by selection.
void accumulate(DeviationStats& s, const std::vector<WeightedAngle>& v, double bin_width) {
  s.histogram = make_histogram(0, 180, bin_width);
  s.histogram.area_fractions.assign(s.histogram.counts.size(), 0.0);
  double sum = 0, sum2 = 0, total = 0, over1 = 0, over5 = 0, over10 = 0, mx = 0;
  for (const WeightedAngle& x : v) {
    const double a = x.angle_deg, w = x.weight;
    sum += w * a;
    sum2 += w * a * a;
    total += w;
    over1 += a > 1 ? w : 0;
    over5 += a > 5 ? w : 0;
    over10 += a > 10 ? w : 0;
    mx = std::max(mx, a);
    const std::size_t b = histogram_bin(s.histogram, a);
    ++s.histogram.counts[b];
    s.histogram.area_fractions[b] += w;
  }
  s.samples = v.size();
  s.area = total;
  s.max_deg = mx;
  if (total > 0) {
    s.mean_deg = sum / total;
    s.rms_deg = std::sqrt(sum2 / total);
    s.area_fraction_over_1deg = over1 / total;
    s.area_fraction_over_5deg = over5 / total;
    s.area_fraction_over_10deg = over10 / total;
    for (double& f : s.histogram.area_fractions) f /= total;
  }
}

DeviationStats deviation_stats(std::vector<WeightedAngle>& v, double bin_width) {
  DeviationStats s;
  accumulate(s, v, bin_width);
  s.p50_deg = weighted_percentile(v, 0.50);
  s.p95_deg = weighted_percentile(v, 0.95);
  s.p99_deg = weighted_percentile(v, 0.99);
  return s;
}

}  // namespace

NormalDeviationReport normal_deviation(ForwardSamples& forward, const QualityParams& params) {
  NormalDeviationReport r;
  r.flat_angle_deg = params.flat_angle_deg;
  // Per-class copies first: the overall percentiles reorder forward.deviation.
  std::vector<WeightedAngle> part;
  DeviationStats* by_class[3] = {&r.flat, &r.blend, &r.feature};
  for (int c = 0; c < 3; ++c) {
    part.clear();
    for (std::size_t i = 0; i < forward.deviation.size(); ++i)
      if (forward.region[i] == c) part.push_back(forward.deviation[i]);
    *by_class[c] = deviation_stats(part, params.histogram_bin_deg);
  }
  r.all = deviation_stats(forward.deviation, params.histogram_bin_deg);
  // Stored angles are floats for the selection; the maximum is kept in double.
  r.all.max_deg = forward.max_deviation_deg;
  r.all.area = forward.weight;
  return r;
}

}  // namespace meshprep::quality_detail
