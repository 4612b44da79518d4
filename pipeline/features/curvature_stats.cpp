// The curvature stage's bookkeeping around the fit (curvature.cpp): face normals and areas as
// the fit's input, the summary statistics and histograms of a field, and the mesh properties
// that keep it.
#include "pipeline/curvature.h"

#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace meshprep {

void compute_face_geometry(const Mesh& mesh, std::vector<Vec3>& normals, std::vector<double>& areas) {
  const std::size_t nf = mesh.n_faces();
  normals.assign(nf, Vec3(0, 0, 0));
  areas.assign(nf, 0.0);
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    if (mesh.status(f).deleted()) return;
    const HalfedgeHandle h = mesh.halfedge_handle(f);
    const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    const Vec3 cr = OpenMesh::cross(b - a, c - a);
    const double len = cr.norm();
    if (len > 0 && std::isfinite(len)) {
      normals[i] = cr / len;
      areas[i] = 0.5 * len;
    }
  });
}

namespace {
// The element at rank round(q (n - 1)) of v[0, n), found by nth_element on v[from, n): ranks of
// increasing q in turn each search only above the previous one (nth_element leaves the larger
// elements there).
double percentile(double* v, std::size_t n, std::size_t& from, double q) {
  if (n == 0) return 0;
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n - 1) + 0.5));
  std::nth_element(v + std::min(from, k), v + k, v + n);
  from = k;
  return v[k];
}
void add_to_histogram(ValueHistogram& h, double x) {
  const double t = h.bin_width > 0 ? (x - h.lo) / h.bin_width : 0;
  const auto last = static_cast<double>(h.counts.size() - 1);
  ++h.counts[static_cast<std::size_t>(std::clamp(std::floor(t), 0.0, last))];
}
}  // namespace

// Counts first, then |κmax| and κmin/κmax in flat buffers of exactly that size: vectors grown by
// push_back and copied for the percentiles cost 60 ms on a 500k-vertex torus in a fresh process
// (their reallocations fault in fresh 4 KiB pages), more than the fit itself.
CurvatureStats curvature_stats(const CurvatureField& field, int bins) {
  CurvatureStats s;
  const std::size_t nbins = static_cast<std::size_t>(std::max(bins, 1));
  const std::size_t n = field.defined.size();
  bool first = true;
  std::size_t nonzero = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!field.defined[i]) continue;
    const double kx = field.kmax[i], kn = field.kmin[i];
    if (first) {
      s.kmax_min = s.kmax_max = kx;
      s.kmin_min = s.kmin_max = kn;
      first = false;
    }
    s.kmax_min = std::min(s.kmax_min, kx); s.kmax_max = std::max(s.kmax_max, kx);
    s.kmin_min = std::min(s.kmin_min, kn); s.kmin_max = std::max(s.kmin_max, kn);
    ++s.vertices;
    nonzero += kx != 0;
  }
  s.undefined_vertices = n - s.vertices;
  Buffer<double> abs_kmax = make_buffer<double>(s.vertices), ratio = make_buffer<double>(nonzero);
  for (std::size_t i = 0, a = 0, r = 0; i < n; ++i) {
    if (!field.defined[i]) continue;
    const double kx = field.kmax[i];
    abs_kmax[a++] = std::abs(kx);
    if (kx != 0) ratio[r++] = field.kmin[i] / kx;
  }
  std::size_t from = 0;
  s.abs_kmax_p50 = percentile(abs_kmax.get(), s.vertices, from, 0.50);
  s.abs_kmax_p95 = percentile(abs_kmax.get(), s.vertices, from, 0.95);
  s.abs_kmax_p99 = percentile(abs_kmax.get(), s.vertices, from, 0.99);
  from = 0;
  s.ratio_p50 = percentile(ratio.get(), nonzero, from, 0.50);
  const double K = s.abs_kmax_p99 > 0 ? s.abs_kmax_p99 : 1.0;
  s.kmax = {-K, 2 * K / static_cast<double>(nbins), std::vector<std::uint64_t>(nbins, 0)};
  s.ratio = {-1.0, 2.0 / static_cast<double>(nbins), std::vector<std::uint64_t>(nbins, 0)};
  for (std::size_t i = 0; i < n; ++i)
    if (field.defined[i]) add_to_histogram(s.kmax, field.kmax[i]);
  for (std::size_t i = 0; i < nonzero; ++i) add_to_histogram(s.ratio, ratio[i]);
  return s;
}

void store_curvature(Mesh& mesh, const CurvatureField& field) {
  OpenMesh::VPropHandleT<double> kmin, kmax;
  OpenMesh::VPropHandleT<Vec3> dmin, dmax;
  if (!mesh.get_property_handle(kmin, kVertexKmin)) mesh.add_property(kmin, kVertexKmin);
  if (!mesh.get_property_handle(kmax, kVertexKmax)) mesh.add_property(kmax, kVertexKmax);
  if (!mesh.get_property_handle(dmin, kVertexDmin)) mesh.add_property(dmin, kVertexDmin);
  if (!mesh.get_property_handle(dmax, kVertexDmax)) mesh.add_property(dmax, kVertexDmax);
  auto& kn = mesh.property(kmin).data_vector();
  auto& kx = mesh.property(kmax).data_vector();
  auto& dn = mesh.property(dmin).data_vector();
  auto& dx = mesh.property(dmax).data_vector();
  const std::size_t n = std::min(kn.size(), field.kmin.size());
  std::copy_n(field.kmin.begin(), n, kn.begin());
  std::copy_n(field.kmax.begin(), n, kx.begin());
  std::copy_n(field.dmin.begin(), n, dn.begin());
  std::copy_n(field.dmax.begin(), n, dx.begin());
}

}  // namespace meshprep
