// The spine curve of a blend (spine.h).
#include "pipeline/resample_blends/spine.h"

#include <algorithm>
#include <cmath>

namespace meshprep::blends {

Spine::Spine(const Blend& b) : closed_(b.closed_spine && b.spine.size() >= 3) {
  for (const BlendProfile& p : b.spine) {
    c_.push_back(p.centre);
    t_.push_back(p.tangent.normalized());
    r_.push_back(p.radius);
  }
  if (c_.size() == 1) {  // one rib: a straight piece along its tangent
    c_.push_back(c_[0] + t_[0] * std::max(std::abs(r_[0]), 1e-12));
    t_.push_back(t_[0]);
    r_.push_back(r_[0]);
  }
  if (closed_) {
    c_.push_back(c_.front());
    t_.push_back(t_.front());
    r_.push_back(r_.front());
  }
  s_.assign(c_.size(), 0);
  for (std::size_t i = 1; i < c_.size(); ++i) s_[i] = s_[i - 1] + (c_[i] - c_[i - 1]).norm();
}

void Spine::at(double s, Vec3& centre, Vec3& tangent, double& radius) const {
  const std::size_t last = c_.size() - 1;
  if (closed_) {
    s = std::fmod(s, length());
    if (s < 0) s += length();
  } else if (s <= 0 || s >= s_[last]) {
    const std::size_t i = s <= 0 ? 0 : last;
    centre = c_[i] + (s - s_[i]) * t_[i];
    tangent = t_[i];
    radius = r_[i];
    return;
  }
  const std::size_t i = std::min<std::size_t>(
      last - 1, static_cast<std::size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1);
  const double span = s_[i + 1] - s_[i], w = span > 0 ? (s - s_[i]) / span : 0;
  centre = (1 - w) * c_[i] + w * c_[i + 1];
  tangent = ((1 - w) * t_[i] + w * t_[i + 1]);
  tangent = tangent.norm() > 0 ? tangent.normalized() : t_[i];
  radius = (1 - w) * r_[i] + w * r_[i + 1];
}

double Spine::param(const Vec3& p) const {
  const std::size_t segs = c_.size() - 1;
  double best = INFINITY, s_best = 0;
  for (std::size_t i = 0; i < segs; ++i) {
    const Vec3 d = c_[i + 1] - c_[i];
    const double len2 = d.sqrnorm();
    double u = len2 > 0 ? OpenMesh::dot(p - c_[i], d) / len2 : 0;
    if (closed_ || i > 0) u = std::max(u, 0.0);
    if (closed_ || i + 1 < segs) u = std::min(u, 1.0);
    const double dist = (c_[i] + u * d - p).sqrnorm();
    if (dist < best) best = dist, s_best = s_[i] + u * std::sqrt(len2);
  }
  return s_best;
}

double Spine::max_curvature(double window) const {
  // Over spans of at least `window` (and the whole spine when shorter): tangents of neighbouring
  // ribs are noisy on short CAD fillets, their turning over a span is not.
  double k = 0;
  const std::size_t n = c_.size();
  const double span = std::min(window, s_.back());
  for (std::size_t i = 0; i + 1 < n; ++i) {
    std::size_t j = i + 1;
    while (j + 1 < n && s_[j] - s_[i] < span) ++j;
    const double ds = s_[j] - s_[i];
    if (ds <= 0 || ds + 1e-12 < span) continue;
    const double a = std::acos(std::clamp(OpenMesh::dot(t_[i], t_[j]), -1.0, 1.0));
    k = std::max(k, a / ds);
  }
  return k;
}

}  // namespace meshprep::blends
