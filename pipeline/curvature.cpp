// Principal curvatures by a least-squares osculating paraboloid per vertex (Hamann 1993; the
// second fundamental form as in Taubin 1995): in the tangent frame (t1, t2, n) of the vertex,
// fit h = a x² + b xy + c y² to the neighbours' heights above the tangent plane; the shape
// operator is [[2a, b], [b, 2c]]. The neighbourhood is a k-ring that never crosses a feature:
// feature vertices are samples but are not expanded, and a feature vertex is fitted once per
// smooth sector between consecutive feature edges (the sector of largest |κmax| is kept, so a
// line vertex at the rim of a blend carries the blend's curvature, not the crease's).
// Hot loop: one pass over vertices in parallel, OpenMesh connectivity arrays read directly,
// per-chunk scratch buffers (no allocation per vertex).
#include "pipeline/curvature.h"

#include "pipeline/core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace meshprep {

namespace {

constexpr std::size_t kMaxSpokes = 1024;   // valence cap (fans beyond this are truncated)
constexpr std::size_t kMaxSamples = 256;   // neighbourhood cap for rings >= 2

// Open-addressing set of vertex indices, cleared by undoing its own inserts.
class VisitedSet {
 public:
  VisitedSet() : keys_(kSize, kEmpty) { used_.reserve(kMaxSamples + 8); }
  bool insert(std::uint32_t key) {
    std::uint32_t i = (key * 2654435761u) >> (32 - kBits);
    while (true) {
      if (keys_[i] == key) return false;
      if (keys_[i] == kEmpty) {
        keys_[i] = key;
        used_.push_back(i);
        return true;
      }
      i = (i + 1) & (kSize - 1);
    }
  }
  void clear() {
    for (std::uint32_t i : used_) keys_[i] = kEmpty;
    used_.clear();
  }

 private:
  static constexpr int kBits = 10;
  static constexpr std::uint32_t kSize = 1u << kBits;  // > 2 * kMaxSamples + a fan: never full
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  std::vector<std::uint32_t> keys_;
  std::vector<std::uint32_t> used_;
};

struct Workspace {
  std::vector<HalfedgeHandle> spokes;
  std::vector<std::uint32_t> samples, frontier, next;
  VisitedSet visited;
  Workspace() {
    spokes.reserve(64);
    samples.reserve(kMaxSamples);
    frontier.reserve(kMaxSamples);
    next.reserve(kMaxSamples);
  }
};

struct Inputs {
  const Mesh& mesh;
  const std::vector<Vec3>& normals;
  const std::vector<double>& areas;
  const std::vector<std::uint8_t>& edge_feature;
  const std::vector<std::uint8_t>& vertex_feature;
  int rings;
};

// Feature or boundary: neighbourhoods stop here.
inline bool stop_edge(const Inputs& in, HalfedgeHandle h) {
  return in.edge_feature[static_cast<std::size_t>(h.idx()) >> 1] || in.mesh.is_boundary(in.mesh.edge_handle(h));
}

struct Principal {
  double kmax = 0, kmin = 0;
  Vec3 dmax{0, 0, 0}, dmin{0, 0, 0};
};

// Least-squares fit of h = a x² + b xy + c y² (+ d x + e y with five or more samples: the linear
// terms absorb a tilt of the estimated normal, which would otherwise bias a, b, c) over
// `samples` around p with normal n, coordinates scaled by the mean sample distance for
// conditioning. The curvature is read from the Hessian [[2a, b], [b, 2c]].
Principal fit_paraboloid(const Mesh& mesh, const Vec3& p, const Vec3& n,
                         const std::vector<std::uint32_t>& samples) {
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  const int axis = std::abs(n[0]) < std::abs(n[1]) ? (std::abs(n[0]) < std::abs(n[2]) ? 0 : 2)
                                                    : (std::abs(n[1]) < std::abs(n[2]) ? 1 : 2);
  Vec3 e(0, 0, 0);
  e[axis] = 1;
  const Vec3 t1 = OpenMesh::cross(n, e).normalized();
  const Vec3 t2 = OpenMesh::cross(n, t1);
  double scale = 0;
  for (std::uint32_t s : samples) scale += (mesh.point(VertexHandle(static_cast<int>(s))) - p).norm();
  if (samples.empty() || !(scale > 0)) return {};
  const double inv = static_cast<double>(samples.size()) / scale;
  const int unknowns = samples.size() >= 5 ? 5 : 3;
  // Normal equations, upper triangle only (15 of 25 products per sample).
  double acc[15] = {}, rhs[5] = {};
  for (std::uint32_t s : samples) {
    const Vec3 d = (mesh.point(VertexHandle(static_cast<int>(s))) - p) * inv;
    const double x = OpenMesh::dot(d, t1), y = OpenMesh::dot(d, t2), h = -OpenMesh::dot(d, n);
    const double u[5] = {x * x, x * y, y * y, x, y};
    int k = 0;
    for (int i = 0; i < 5; ++i) {
      rhs[i] += u[i] * h;
      for (int j = i; j < 5; ++j) acc[k++] += u[i] * u[j];
    }
  }
  Mat5 m;
  Vec5 r;
  for (int i = 0, k = 0; i < 5; ++i) {
    r[i] = rhs[i];
    for (int j = i; j < 5; ++j, ++k) m(i, j) = m(j, i) = acc[k];
  }
  // Ridge per unknown: a rank-deficient neighbourhood (one sector triangle, collinear samples)
  // gets the small-norm solution instead of garbage; 1e-9 does not bias full-rank fits.
  for (int k = 0; k < 5; ++k) m(k, k) = m(k, k) * (1 + 1e-9) + 1e-12;
  Vec5 x = Vec5::Zero();
  if (unknowns == 5) x = m.ldlt().solve(r);
  else x.head<3>() = m.topLeftCorner<3, 3>().ldlt().solve(r.head<3>());
  const double a = x[0] * inv, b = x[1] * inv, c = x[2] * inv;  // back to input units (h/ρ² scales by inv)
  const double mean = a + c, disc = std::sqrt((a - c) * (a - c) + b * b);
  const double k1 = mean + disc, k2 = mean - disc;  // eigenvalues of [[2a, b], [b, 2c]]
  // Eigenvector of k1 without trigonometry: (b, k1 - 2a) or (k1 - 2c, b), whichever is longer.
  double ex = b, ey = k1 - 2 * a;
  const double fx = k1 - 2 * c, fy = b;
  if (fx * fx + fy * fy > ex * ex + ey * ey) ex = fx, ey = fy;
  const double elen = std::sqrt(ex * ex + ey * ey);
  if (elen > 0) ex /= elen, ey /= elen;
  else ex = 1, ey = 0;  // umbilic: any tangent direction
  const Vec3 e1 = ex * t1 + ey * t2;
  const Vec3 e2 = OpenMesh::cross(n, e1);
  Principal out;
  if (std::abs(k1) >= std::abs(k2)) out = {k1, k2, e1, e2};
  else out = {k2, k1, e2, e1};
  if (!std::isfinite(out.kmax) || !std::isfinite(out.kmin)) out = {};
  return out;
}

// Adds the neighbours of smooth samples, ring by ring, up to `rings` rings around v.
void expand_rings(const Inputs& in, VertexHandle v, Workspace& ws) {
  const Mesh& mesh = in.mesh;
  ws.visited.clear();
  ws.visited.insert(static_cast<std::uint32_t>(v.idx()));
  ws.frontier.clear();
  for (std::uint32_t s : ws.samples) {
    ws.visited.insert(s);
    if (!in.vertex_feature[s]) ws.frontier.push_back(s);
  }
  for (int ring = 1; ring < in.rings && !ws.frontier.empty(); ++ring) {
    ws.next.clear();
    for (std::uint32_t w : ws.frontier) {
      for (auto h : mesh.voh_range(VertexHandle(static_cast<int>(w)))) {
        if (ws.samples.size() >= kMaxSamples) return;
        const auto u = static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx());
        if (!ws.visited.insert(u)) continue;
        ws.samples.push_back(u);
        if (!in.vertex_feature[u]) ws.next.push_back(u);
      }
    }
    std::swap(ws.frontier, ws.next);
  }
}

// Sector [first, last] of the spoke ring (indices mod S; last == first: the whole ring).
// Returns false when the sector has a boundary gap or no usable normal.
bool fit_sector(const Inputs& in, VertexHandle v, std::size_t first, std::size_t faces,
                Workspace& ws, Principal& out) {
  const Mesh& mesh = in.mesh;
  const std::size_t S = ws.spokes.size();
  Vec3 n(0, 0, 0);
  ws.samples.clear();
  for (std::size_t k = 0; k < faces; ++k) {
    const HalfedgeHandle h = ws.spokes[(first + k) % S];
    const FaceHandle f = mesh.face_handle(h);
    if (!f.is_valid()) return false;
    n += in.areas[f.idx()] * in.normals[f.idx()];
    ws.samples.push_back(static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx()));
  }
  if (faces < S) ws.samples.push_back(static_cast<std::uint32_t>(mesh.to_vertex_handle(ws.spokes[(first + faces) % S]).idx()));
  const double len = n.norm();
  if (!(len > 0)) return false;
  n /= len;
  if (in.rings > 1) expand_rings(in, v, ws);
  out = fit_paraboloid(mesh, mesh.point(v), n, ws.samples);
  return true;
}

bool fit_vertex(const Inputs& in, VertexHandle v, Workspace& ws, Principal& best) {
  const Mesh& mesh = in.mesh;
  if (mesh.status(v).deleted() || mesh.is_isolated(v)) return false;
  ws.spokes.clear();
  const HalfedgeHandle h0 = mesh.halfedge_handle(v);
  HalfedgeHandle h = h0;
  do {
    ws.spokes.push_back(h);
    h = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
  } while (h != h0 && ws.spokes.size() < kMaxSpokes);
  const std::size_t S = ws.spokes.size();
  bool any = false;
  auto consider = [&](std::size_t first, std::size_t faces) {
    Principal p;
    if (!fit_sector(in, v, first, faces, ws, p)) return;
    if (!any || std::abs(p.kmax) > std::abs(best.kmax)) best = p;
    any = true;
  };
  std::size_t first_feature = S;
  for (std::size_t k = 0; k < S; ++k)
    if (stop_edge(in, ws.spokes[k])) { first_feature = k; break; }
  if (first_feature == S) {
    consider(0, S);
    return any;
  }
  // Sectors between consecutive feature spokes, starting at the first one.
  std::size_t start = first_feature;
  for (std::size_t step = 1; step <= S; ++step) {
    const std::size_t k = (first_feature + step) % S;
    if (!stop_edge(in, ws.spokes[k]) && step < S) continue;
    consider(start, (k + S - start) % S == 0 ? S : (k + S - start) % S);
    start = k;
  }
  return any;
}

}  // namespace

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

CurvatureField compute_curvature(const Mesh& mesh, const std::vector<Vec3>& face_normals,
                                 const std::vector<double>& face_areas,
                                 const std::vector<std::uint8_t>& edge_feature, int rings) {
  const std::size_t nv = mesh.n_vertices();
  CurvatureField field;
  field.kmin.assign(nv, 0.0);
  field.kmax.assign(nv, 0.0);
  field.dmin.assign(nv, Vec3(0, 0, 0));
  field.dmax.assign(nv, Vec3(0, 0, 0));
  field.defined.assign(nv, 0);
  std::vector<std::uint8_t> vertex_feature(nv, 0);
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (mesh.status(v).deleted()) return;
    for (auto h : mesh.voh_range(v))
      if (edge_feature[static_cast<std::size_t>(h.idx()) >> 1] || mesh.is_boundary(mesh.edge_handle(h))) {
        vertex_feature[i] = 1;
        return;
      }
  });
  const Inputs in{mesh, face_normals, face_areas, edge_feature, vertex_feature, std::clamp(rings, 1, 4)};
  parallel_for_range(nv, [&](std::size_t b, std::size_t e) {
    Workspace ws;
    for (std::size_t i = b; i < e; ++i) {
      Principal p;
      if (!fit_vertex(in, VertexHandle(static_cast<int>(i)), ws, p)) continue;
      field.kmax[i] = p.kmax;
      field.kmin[i] = p.kmin;
      field.dmax[i] = p.dmax;
      field.dmin[i] = p.dmin;
      field.defined[i] = 1;
    }
  }, 512);
  return field;
}

namespace {
double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
void add_to_histogram(ValueHistogram& h, double x) {
  const double t = h.bin_width > 0 ? (x - h.lo) / h.bin_width : 0;
  const auto last = static_cast<double>(h.counts.size() - 1);
  ++h.counts[static_cast<std::size_t>(std::clamp(std::floor(t), 0.0, last))];
}
}  // namespace

CurvatureStats curvature_stats(const CurvatureField& field, int bins) {
  CurvatureStats s;
  const std::size_t nbins = static_cast<std::size_t>(std::max(bins, 1));
  std::vector<double> abs_kmax, ratio;
  bool first = true;
  for (std::size_t i = 0; i < field.defined.size(); ++i) {
    if (!field.defined[i]) continue;
    const double kx = field.kmax[i], kn = field.kmin[i];
    if (first) {
      s.kmax_min = s.kmax_max = kx;
      s.kmin_min = s.kmin_max = kn;
      first = false;
    }
    s.kmax_min = std::min(s.kmax_min, kx); s.kmax_max = std::max(s.kmax_max, kx);
    s.kmin_min = std::min(s.kmin_min, kn); s.kmin_max = std::max(s.kmin_max, kn);
    abs_kmax.push_back(std::abs(kx));
    if (kx != 0) ratio.push_back(kn / kx);
  }
  s.vertices = abs_kmax.size();
  for (std::size_t i = 0; i < field.defined.size(); ++i) s.undefined_vertices += !field.defined[i];
  std::vector<double> ratio_copy = ratio, abs_copy = abs_kmax;
  s.abs_kmax_p50 = percentile(abs_copy, 0.50);
  s.abs_kmax_p95 = percentile(abs_copy, 0.95);
  s.abs_kmax_p99 = percentile(abs_copy, 0.99);
  s.ratio_p50 = percentile(ratio_copy, 0.50);
  const double K = s.abs_kmax_p99 > 0 ? s.abs_kmax_p99 : 1.0;
  s.kmax = {-K, 2 * K / static_cast<double>(nbins), std::vector<std::uint64_t>(nbins, 0)};
  s.ratio = {-1.0, 2.0 / static_cast<double>(nbins), std::vector<std::uint64_t>(nbins, 0)};
  for (std::size_t i = 0; i < field.defined.size(); ++i)
    if (field.defined[i]) add_to_histogram(s.kmax, field.kmax[i]);
  for (double r : ratio) add_to_histogram(s.ratio, r);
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
