// A blend's spine as a curve: the detected ribs' centres joined into a polyline parametrised by
// arc length, with the profile (tangent, signed radius) interpolated between ribs and carried on
// linearly past the ends of an open spine. Private to the resample_blends stage.
#pragma once

#include "pipeline/resample_blends/detect.h"

#include <vector>

namespace meshprep::blends {

class Spine {
 public:
  // From the blend's ribs (at least one; a single rib gives a straight spine along its tangent).
  explicit Spine(const Blend& b);

  bool closed() const { return closed_; }
  double length() const { return s_.back(); }
  // Centre, unit tangent and signed radius at arc length s (wrapped when closed, extrapolated
  // along the end tangents when open).
  void at(double s, Vec3& centre, Vec3& tangent, double& radius) const;
  // Arc length of the point of the spine (extended past the ends when open) nearest to p.
  double param(const Vec3& p) const;
  // Largest turning of the tangent per unit length (1/length) over spans of at least `window`
  // along the spine (the whole spine when it is shorter).
  double max_curvature(double window) const;

 private:
  std::vector<Vec3> c_, t_;
  std::vector<double> r_, s_;  // s_[i]: arc length at c_[i]; closed: c_.back() == c_.front()
  bool closed_ = false;
};

}  // namespace meshprep::blends
