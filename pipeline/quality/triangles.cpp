// Element quality for CFD: interior angles and the aspect ratio longest edge / (2·√3·inradius)
// (1 for an equilateral triangle; the normalisation of Shewchuk, "What is a good linear
// element?", 2002), with counts under the thresholds solvers' mesh checkers use; and vertex
// valence regularity (6 inside, 4 on a boundary), the remeshing literature's regularity measure.
// Also OpenFOAM's triangle quality (surfaceCheck's "equilateral=1, collapsed=0"): the area over
// that of the equilateral triangle inscribed in the same circumcircle, 3·sqrt(3)/4 · R².
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/quality/detail.h"

#include <cmath>
#include <limits>

namespace meshprep::quality_detail {

namespace {

struct TriAcc {
  double min_angle = std::numeric_limits<double>::infinity(), max_angle = 0, sum_min_angle = 0;
  double max_aspect = 0, sum_aspect = 0, min_quality = std::numeric_limits<double>::infinity();
  std::size_t faces = 0, finite_aspect = 0;
  TriangleQualityReport counts;  // only the count fields and histograms are used here
};

void add_counts(TriangleQualityReport& a, const TriangleQualityReport& b) {
  a.degenerate_faces += b.degenerate_faces;
  a.count_min_angle_below_1deg += b.count_min_angle_below_1deg;
  a.count_min_angle_below_5deg += b.count_min_angle_below_5deg;
  a.count_min_angle_below_10deg += b.count_min_angle_below_10deg;
  a.count_min_angle_below_20deg += b.count_min_angle_below_20deg;
  a.count_max_angle_above_160deg += b.count_max_angle_above_160deg;
  a.count_max_angle_above_170deg += b.count_max_angle_above_170deg;
  a.count_aspect_above_10 += b.count_aspect_above_10;
  a.count_aspect_above_100 += b.count_aspect_above_100;
  a.count_quality_below_0_1 += b.count_quality_below_0_1;
  for (std::size_t i = 0; i < a.min_angle_histogram.counts.size(); ++i)
    a.min_angle_histogram.counts[i] += b.min_angle_histogram.counts[i];
  for (std::size_t i = 0; i < a.max_angle_histogram.counts.size(); ++i)
    a.max_angle_histogram.counts[i] += b.max_angle_histogram.counts[i];
}

TriAcc empty_acc() {
  TriAcc a;
  a.counts.min_angle_histogram = make_histogram(0, 60, 5);
  a.counts.max_angle_histogram = make_histogram(60, 180, 5);
  return a;
}

void add_face(TriAcc& a, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const geom::TriangleAngles ang = geom::triangle_angles(p0, p1, p2);
  const double mn = geom::rad_to_deg(ang.min()), mx = geom::rad_to_deg(ang.max());
  const double longest = std::max({(p1 - p0).norm(), (p2 - p1).norm(), (p0 - p2).norm()});
  const double area = geom::triangle_area(p0, p1, p2);
  const bool degenerate = !(area > 1e-14 * longest * longest);
  const double aspect = degenerate ? std::numeric_limits<double>::infinity() : geom::aspect_ratio(p0, p1, p2);
  const double quality = geom::openfoam_quality(p0, p1, p2);
  a.min_quality = std::min(a.min_quality, quality);
  TriangleQualityReport& c = a.counts;
  c.count_quality_below_0_1 += quality < 0.1;
  ++a.faces;
  a.min_angle = std::min(a.min_angle, mn);
  a.max_angle = std::max(a.max_angle, mx);
  a.sum_min_angle += mn;
  if (std::isfinite(aspect)) {
    a.max_aspect = std::max(a.max_aspect, aspect);
    a.sum_aspect += aspect;
    ++a.finite_aspect;
  }
  c.degenerate_faces += degenerate;
  c.count_min_angle_below_1deg += mn < 1;
  c.count_min_angle_below_5deg += mn < 5;
  c.count_min_angle_below_10deg += mn < 10;
  c.count_min_angle_below_20deg += mn < 20;
  c.count_max_angle_above_160deg += mx > 160;
  c.count_max_angle_above_170deg += mx > 170;
  c.count_aspect_above_10 += aspect > 10;
  c.count_aspect_above_100 += aspect > 100;
  ++c.min_angle_histogram.counts[histogram_bin(c.min_angle_histogram, mn)];
  ++c.max_angle_histogram.counts[histogram_bin(c.max_angle_histogram, mx)];
}

}  // namespace

TriangleQualityReport triangle_quality(const FlatMesh& mesh) {
  const TriAcc acc = parallel_reduce_range(
      mesh.face_count(), empty_acc(),
      [&](std::size_t begin, std::size_t end) {
        TriAcc a = empty_acc();
        for (std::size_t f = begin; f < end; ++f) add_face(a, mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2));
        return a;
      },
      [](TriAcc x, const TriAcc& y) {
        x.min_angle = std::min(x.min_angle, y.min_angle);
        x.max_angle = std::max(x.max_angle, y.max_angle);
        x.sum_min_angle += y.sum_min_angle;
        x.max_aspect = std::max(x.max_aspect, y.max_aspect);
        x.min_quality = std::min(x.min_quality, y.min_quality);
        x.sum_aspect += y.sum_aspect;
        x.faces += y.faces;
        x.finite_aspect += y.finite_aspect;
        add_counts(x.counts, y.counts);
        return x;
      });
  TriangleQualityReport r = acc.counts;
  if (acc.faces > 0) {
    r.min_angle_deg = acc.min_angle;
    r.max_angle_deg = acc.max_angle;
    r.mean_min_angle_deg = acc.sum_min_angle / static_cast<double>(acc.faces);
    r.min_quality = acc.min_quality;
  }
  if (acc.finite_aspect > 0) {
    r.max_aspect_ratio = acc.max_aspect;
    r.mean_aspect_ratio = acc.sum_aspect / static_cast<double>(acc.finite_aspect);
  }
  return r;
}

ValenceReport valence(const Mesh& mesh) {
  struct Acc {
    std::vector<std::size_t> interior, boundary;
    std::size_t isolated = 0;
  };
  auto bump = [](std::vector<std::size_t>& h, std::size_t v) {
    if (h.size() <= v) h.resize(v + 1, 0);
    ++h[v];
  };
  auto join = [](Acc x, const Acc& y) {
    if (x.interior.size() < y.interior.size()) x.interior.resize(y.interior.size(), 0);
    if (x.boundary.size() < y.boundary.size()) x.boundary.resize(y.boundary.size(), 0);
    for (std::size_t i = 0; i < y.interior.size(); ++i) x.interior[i] += y.interior[i];
    for (std::size_t i = 0; i < y.boundary.size(); ++i) x.boundary[i] += y.boundary[i];
    x.isolated += y.isolated;
    return x;
  };
  const Acc acc = parallel_reduce_range(
      mesh.n_vertices(), Acc{},
      [&](std::size_t begin, std::size_t end) {
        Acc a;
        for (std::size_t i = begin; i < end; ++i) {
          const VertexHandle v(static_cast<int>(i));
          if (mesh.status(v).deleted()) continue;
          if (mesh.is_isolated(v)) {
            ++a.isolated;
            continue;
          }
          bump(mesh.is_boundary(v) ? a.boundary : a.interior, mesh.valence(v));
        }
        return a;
      },
      join);
  ValenceReport r;
  r.interior_histogram = acc.interior;
  r.boundary_histogram = acc.boundary;
  r.isolated_vertices = acc.isolated;
  for (std::size_t n : acc.interior) r.interior_vertices += n;
  for (std::size_t n : acc.boundary) r.boundary_vertices += n;
  if (r.interior_vertices > 0 && r.interior_histogram.size() > 6)
    r.valence6_share = static_cast<double>(r.interior_histogram[6]) / static_cast<double>(r.interior_vertices);
  return r;
}

}  // namespace meshprep::quality_detail
