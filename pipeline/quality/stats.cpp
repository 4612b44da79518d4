// Statistics helpers of the quality report: histograms, exact order statistics by selection
// (Hoare's quickselect through std::nth_element; weighted selection for area-weighted
// percentiles, expected O(n) instead of a full sort), and the face sampling rule.
#include "pipeline/quality/detail.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace meshprep::quality_detail {

Histogram make_histogram(double lo, double hi, double bin_width) {
  Histogram h;
  h.lo_deg = lo;
  h.bin_width_deg = bin_width;
  const auto bins = static_cast<std::size_t>(std::max(1.0, std::ceil((hi - lo) / bin_width - 1e-9)));
  h.counts.assign(bins, 0);
  return h;
}

std::size_t histogram_bin(const Histogram& h, double value) {
  const double x = (value - h.lo_deg) / h.bin_width_deg;
  if (!(x > 0)) return 0;  // also NaN
  return std::min(static_cast<std::size_t>(x), h.counts.size() - 1);
}

namespace {
// Nearest-rank percentile on an unsorted array (reorders it).
double select_rank(std::vector<double>& v, double q) {
  const auto n = v.size();
  auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
  k = std::clamp<std::size_t>(k, 1, n) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
}  // namespace

AngleStats angle_stats(std::vector<double>& values, double bin_width_deg) {
  AngleStats s;
  s.histogram = make_histogram(0, 180, bin_width_deg);
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0, mn = values[0], mx = values[0];
  for (double v : values) {
    sum += v;
    mn = std::min(mn, v);
    mx = std::max(mx, v);
    ++s.histogram.counts[histogram_bin(s.histogram, v)];
  }
  s.mean_deg = sum / static_cast<double>(values.size());
  double var = 0;
  for (double v : values) var += (v - s.mean_deg) * (v - s.mean_deg);
  s.std_deg = std::sqrt(var / static_cast<double>(values.size()));
  s.min_deg = mn;
  s.max_deg = mx;
  s.p25_deg = select_rank(values, 0.25);
  s.p50_deg = select_rank(values, 0.50);
  s.p75_deg = select_rank(values, 0.75);
  s.p95_deg = select_rank(values, 0.95);
  s.p99_deg = select_rank(values, 0.99);
  s.iqr_deg = s.p75_deg - s.p25_deg;
  return s;
}

double weighted_percentile(std::vector<WeightedAngle>& values, double q) {
  if (values.empty()) return 0;
  double total = 0;
  for (const auto& v : values) total += v.weight;
  if (!(total > 0)) {  // all weights zero (zero-area faces): fall back to counts
    for (auto& v : values) v.weight = 1;
    total = static_cast<double>(values.size());
  }
  double target = q * total;
  auto by_angle = [](const WeightedAngle& a, const WeightedAngle& b) { return a.angle_deg < b.angle_deg; };
  std::size_t lo = 0, hi = values.size();
  while (hi - lo > 32) {
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(values.begin() + static_cast<std::ptrdiff_t>(lo), values.begin() + static_cast<std::ptrdiff_t>(mid),
                     values.begin() + static_cast<std::ptrdiff_t>(hi), by_angle);
    double left = 0;
    for (std::size_t i = lo; i < mid; ++i) left += values[i].weight;
    if (target <= left) {
      hi = mid;
    } else if (target <= left + values[mid].weight) {
      return values[mid].angle_deg;
    } else {
      target -= left + values[mid].weight;
      lo = mid + 1;
    }
  }
  std::sort(values.begin() + static_cast<std::ptrdiff_t>(lo), values.begin() + static_cast<std::ptrdiff_t>(hi), by_angle);
  for (std::size_t i = lo; i < hi; ++i) {
    target -= values[i].weight;
    if (target <= 0) return values[i].angle_deg;
  }
  return values[hi > lo ? hi - 1 : lo].angle_deg;  // rounding left a sliver of weight: the largest value
}

std::vector<std::array<double, 3>> sample_barycentrics(int samples_per_face) {
  // Up to 7: the centroid, then three points towards the corners, then three towards the edge
  // midpoints (all strictly interior). Above 7: the centroids of a k x k sub-triangulation.
  static const std::array<std::array<double, 3>, 7> kSeven = {{{1.0 / 3, 1.0 / 3, 1.0 / 3},
                                                               {2.0 / 3, 1.0 / 6, 1.0 / 6},
                                                               {1.0 / 6, 2.0 / 3, 1.0 / 6},
                                                               {1.0 / 6, 1.0 / 6, 2.0 / 3},
                                                               {1.0 / 6, 5.0 / 12, 5.0 / 12},
                                                               {5.0 / 12, 1.0 / 6, 5.0 / 12},
                                                               {5.0 / 12, 5.0 / 12, 1.0 / 6}}};
  std::vector<std::array<double, 3>> out;
  if (samples_per_face <= 7) {
    out.assign(kSeven.begin(), kSeven.begin() + std::max(1, samples_per_face));
    return out;
  }
  const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(samples_per_face))));
  for (int i = 0; i < k; ++i)
    for (int j = 0; i + j < k; ++j) {
      // upward sub-triangle (i,j),(i+1,j),(i,j+1) and, if present, the downward one
      out.push_back({(3.0 * i + 1) / (3.0 * k), (3.0 * j + 1) / (3.0 * k), 0});
      if (i + j + 1 < k) out.push_back({(3.0 * i + 2) / (3.0 * k), (3.0 * j + 2) / (3.0 * k), 0});
    }
  for (auto& b : out) b[2] = 1.0 - b[0] - b[1];
  return out;
}

std::vector<std::uint32_t> vertex_owner_faces(const std::vector<std::uint32_t>& triangles, std::size_t vertex_count) {
  std::vector<std::uint32_t> owner(vertex_count, ~0u);
  for (std::size_t i = triangles.size(); i-- > 0;) owner[triangles[i]] = static_cast<std::uint32_t>(i / 3);
  return owner;
}

}  // namespace meshprep::quality_detail
