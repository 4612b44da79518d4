// Principal curvatures by a least-squares osculating paraboloid per vertex (Hamann 1993; the
// second fundamental form as in Taubin 1995): in the tangent frame (t1, t2, n) of the vertex,
// fit h = a x² + b xy + c y² to the neighbours' heights above the tangent plane; the shape
// operator is [[2a, b], [b, 2c]]. The neighbourhood is a k-ring that never crosses a feature:
// feature vertices are samples but are not expanded, and a feature vertex is fitted once per
// smooth sector between consecutive feature edges (the sector of largest |κmax| is kept, so a
// line vertex at the rim of a blend carries the blend's curvature, not the crease's).
// Hot loop: the one-rings are flattened once into CSR arrays (spoke = far vertex with a
// stop-edge and a feature-vertex bit, plus the spoke's face), so the k-ring walk reads
// contiguous arrays instead of halfedge circulators; the normal equations are built from the
// 12 distinct moments and solved by an unpivoted fixed-size LDLᵀ (the ridge keeps them SPD);
// per-thread scratch reused across chunks, CSR arrays on huge pages, no allocation per vertex.
#include "pipeline/curvature.h"

#include "pipeline/core/error.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

namespace meshprep {

namespace {

constexpr std::size_t kMaxSpokes = 1024;   // valence cap (fans beyond this are truncated)
constexpr std::size_t kMaxSamples = 256;   // neighbourhood cap for rings >= 2
constexpr std::uint32_t kStopBit = 1u << 31;     // spoke edge is a feature or boundary edge
constexpr std::uint32_t kFeatureBit = 1u << 30;  // spoke's far vertex has a stop edge: not expanded
constexpr std::uint32_t kIndexMask = kFeatureBit - 1;

constexpr std::size_t kMaxList = kMaxSamples + kMaxSpokes + 8;  // bound of every scratch list

// Fixed-capacity index list (capacity kMaxList, never exceeded by the walks below): a push is
// one store, no capacity check on the hot path.
class IndexList {
 public:
  IndexList() : buf_(kMaxList) {}
  void push(std::uint32_t u) { buf_[n_++] = u; }
  void clear() { n_ = 0; }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const std::uint32_t* begin() const { return buf_.data(); }
  const std::uint32_t* end() const { return buf_.data() + n_; }
  void swap(IndexList& o) noexcept { buf_.swap(o.buf_), std::swap(n_, o.n_); }

 private:
  std::vector<std::uint32_t> buf_;
  std::size_t n_ = 0;
};

// Open-addressing set of vertex indices, cleared by undoing its own inserts.
class VisitedSet {
 public:
  VisitedSet() : keys_(kSize, kEmpty) {}
  bool insert(std::uint32_t key) {
    std::uint32_t i = (key * 2654435761u) >> (32 - kBits);
    while (true) {
      if (keys_[i] == key) return false;
      if (keys_[i] == kEmpty) {
        keys_[i] = key;
        used_.push(i);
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
  static constexpr int kBits = 12;
  static constexpr std::uint32_t kSize = 1u << kBits;  // > 2 · (kMaxSpokes + kMaxSamples): never full
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  std::vector<std::uint32_t> keys_;
  IndexList used_;
};

// One-rings in CSR form, spokes of vertex v in [offset[v], offset[v + 1]) in OpenMesh's
// circulation order from halfedge_handle(v), at most kMaxSpokes per vertex.
struct Rings {
  // Uninitialised, first touched by the parallel passes that fill them (no serial zero-fill).
  Buffer<std::uint32_t> offset;  // n_vertices + 1
  Buffer<std::uint32_t> spoke;   // far vertex | kStopBit | kFeatureBit
  Buffer<std::int32_t> face;     // face left of the outgoing halfedge, -1 on a boundary gap
};

Rings build_rings(const Mesh& mesh, const std::vector<std::uint8_t>& edge_feature) {
  const std::size_t nv = mesh.n_vertices();
  if (nv >= kFeatureBit)
    throw Error(ExitCode::ResourceLimit, "curvature", "more than 2^30 vertices (" + std::to_string(nv) + ")");
  if (edge_feature.size() < mesh.n_edges())
    throw Error(ExitCode::Processing, "curvature", "edge feature array smaller than the edge count");
  Rings r;
  r.offset = make_buffer<std::uint32_t>(nv + 1);
  r.offset[0] = 0;
  const Buffer<std::uint8_t> feature_vertex = make_buffer<std::uint8_t>(nv);
  auto stop = [&](HalfedgeHandle h) {
    return edge_feature[static_cast<std::size_t>(h.idx()) >> 1] || mesh.is_boundary(mesh.edge_handle(h));
  };
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (mesh.status(v).deleted() || mesh.is_isolated(v)) {
      r.offset[i + 1] = 0;
      feature_vertex[i] = 0;
      return;
    }
    std::uint32_t n = 0;
    std::uint8_t feature = 0;
    for (auto h : mesh.voh_range(v)) {
      n += n < kMaxSpokes;
      feature |= static_cast<std::uint8_t>(stop(h));
    }
    r.offset[i + 1] = n;
    feature_vertex[i] = feature;
  });
  for (std::size_t i = 0; i < nv; ++i) r.offset[i + 1] += r.offset[i];
  r.spoke = make_buffer<std::uint32_t>(r.offset[nv]);
  r.face = make_buffer<std::int32_t>(r.offset[nv]);
  parallel_for_each_index(nv, [&](std::size_t i) {
    std::uint32_t s = r.offset[i];
    const std::uint32_t e = r.offset[i + 1];
    if (s == e) return;
    const HalfedgeHandle h0 = mesh.halfedge_handle(VertexHandle(static_cast<int>(i)));
    HalfedgeHandle h = h0;
    do {
      const auto u = static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx());
      r.spoke[s] = u | (stop(h) ? kStopBit : 0u) | (feature_vertex[u] ? kFeatureBit : 0u);
      r.face[s] = mesh.face_handle(h).idx();
      ++s;
      h = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
    } while (h != h0 && s < e);
  });
  return r;
}

// Two doubles in one SIMD register (SSE2 / NEON; GCC and Clang vector extension): the moment
// loop packs pairs of moments per lane.
using Pair = double __attribute__((vector_size(16)));

struct Workspace {
  IndexList samples, frontier, next;
  VisitedSet visited;
};

struct Inputs {
  const Rings& rings;
  const Vec3* points;
  const std::vector<Vec3>& normals;
  const std::vector<double>& areas;
  int ring_count;
};

struct Principal {
  double kmax = 0, kmin = 0;
  Vec3 dmax{0, 0, 0}, dmin{0, 0, 0};
};

// Solves m x = r for the leading N unknowns of a symmetric positive definite m (upper triangle
// read) by an unpivoted LDLᵀ; a non-positive pivot drops its direction (x component 0).
template <int N>
void solve_spd(const double (&m)[5][5], const double (&r)[5], double (&x)[5]) {
  double l[N][N] = {}, d[N] = {}, dinv[N] = {}, z[N] = {};
  for (int j = 0; j < N; ++j) {
    double dj = m[j][j];
    for (int k = 0; k < j; ++k) dj -= l[j][k] * l[j][k] * d[k];
    d[j] = dj;
    dinv[j] = dj > 0 && std::isfinite(dj) ? 1 / dj : 0;
    for (int i = j + 1; i < N; ++i) {
      double v = m[j][i];
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k] * d[k];
      l[i][j] = v * dinv[j];
    }
  }
  for (int i = 0; i < N; ++i) {
    double v = r[i];
    for (int k = 0; k < i; ++k) v -= l[i][k] * z[k];
    z[i] = v;
  }
  for (int i = 0; i < N; ++i) z[i] *= dinv[i];
  for (int i = N - 1; i >= 0; --i) {
    double v = z[i];
    for (int k = i + 1; k < N; ++k) v -= l[k][i] * x[k];
    x[i] = v;
  }
}

// Least-squares fit of h = a x² + b xy + c y² (+ d x + e y with five or more samples: the linear
// terms absorb a tilt of the estimated normal, which would otherwise bias a, b, c) over
// `samples` around p with normal n, coordinates scaled by the RMS sample distance for
// conditioning. The curvature is read from the Hessian [[2a, b], [b, 2c]].
Principal fit_paraboloid(const Vec3* points, const Vec3& p, const Vec3& n,
                         const IndexList& samples) {
  const int axis = std::abs(n[0]) < std::abs(n[1]) ? (std::abs(n[0]) < std::abs(n[2]) ? 0 : 2)
                                                    : (std::abs(n[1]) < std::abs(n[2]) ? 1 : 2);
  Vec3 e(0, 0, 0);
  e[axis] = 1;
  const Vec3 t1 = OpenMesh::cross(n, e).normalized();
  const Vec3 t2 = OpenMesh::cross(n, t1);
  const std::size_t count = samples.size();
  const std::uint32_t* ids = samples.begin();
  // One pass in coordinates pre-scaled by the largest of the first three sample distances (any
  // scale of the right order avoids overflow and underflow of the fourth moments); the moments
  // are rescaled to RMS-distance units afterwards, which gives the RMS-scaled system exactly.
  double far = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(count, 3); ++i) far = std::max(far, (points[ids[i]] - p).norm());
  const double inv0 = far > 0 && std::isfinite(far) ? 1 / far : 1;
  // Tangent-frame coordinates v = (x, y) and height h per sample; the normal-equation entries are
  // the 12 moments xᵃyᵇ (2 <= a + b <= 4) and 5 right-hand sides, accumulated in pairs:
  // s2a = (x², xy), s2b = (xy, y²), s3a = (x³, x²y), s3b = (xy², y³), s4a = (x⁴, x³y),
  // s4b = (xy³, y⁴), s4m = (x²y², xy³), ra = h (x², xy), rb = h (xy, y²), rv = h (x, y).
  const Pair T0 = {t1[0], t2[0]}, T1 = {t1[1], t2[1]}, T2 = {t1[2], t2[2]};
  Pair s2a = {0, 0}, s2b = s2a, s3a = s2a, s3b = s2a, s4a = s2a, s4b = s2a, s4m = s2a, ra = s2a, rb = s2a,
       rv = s2a;
  double hh = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3& q = points[ids[i]];
    const double d0 = q[0] - p[0], d1 = q[1] - p[1], d2 = q[2] - p[2];
    const Pair v = (d0 * T0 + d1 * T1 + d2 * T2) * inv0;
    const double h = -(d0 * n[0] + d1 * n[1] + d2 * n[2]) * inv0;
    const double x = v[0], y = v[1];
    const Pair c2a = x * v, c2b = y * v, c3a = x * c2a, c3b = y * c2b;
    hh += h * h;
    s2a += c2a;
    s2b += c2b;
    s3a += c3a;
    s3b += c3b;
    s4a += x * c3a;
    s4b += y * c3b;
    s4m += x * c3b;
    ra += h * c2a;
    rb += h * c2b;
    rv += h * v;
  }
  const double ss = s2a[0] + s2b[1] + hh;  // Σ |d|² in pre-scaled units
  if (count == 0 || !(ss > 0) || !std::isfinite(ss)) return {};
  const double f = 1 / std::sqrt(ss / static_cast<double>(count)), f2 = f * f, f3 = f2 * f, f4 = f2 * f2;
  const double inv = inv0 * f;  // 1 / RMS sample distance
  const double m40 = s4a[0] * f4, m31 = s4a[1] * f4, m22 = s4m[0] * f4, m13 = s4b[0] * f4, m04 = s4b[1] * f4;
  const double m30 = s3a[0] * f3, m21 = s3a[1] * f3, m12 = s3b[0] * f3, m03 = s3b[1] * f3;
  const double m20 = s2a[0] * f2, m11 = s2a[1] * f2, m02 = s2b[1] * f2;
  const double r0 = ra[0] * f3, r1 = ra[1] * f3, r2 = rb[1] * f3, r3 = rv[0] * f2, r4 = rv[1] * f2;
  double m[5][5] = {{m40, m31, m22, m30, m21},
                    {0, m22, m13, m21, m12},
                    {0, 0, m04, m12, m03},
                    {0, 0, 0, m20, m11},
                    {0, 0, 0, 0, m02}};
  const double r[5] = {r0, r1, r2, r3, r4};
  // Ridge per unknown: a rank-deficient neighbourhood (one sector triangle, collinear samples)
  // gets the small-norm solution instead of garbage; 1e-9 does not bias full-rank fits.
  for (int k = 0; k < 5; ++k) m[k][k] = m[k][k] * (1 + 1e-9) + 1e-12;
  double x[5] = {};
  if (count >= 5) solve_spd<5>(m, r, x);
  else solve_spd<3>(m, r, x);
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

// Adds the neighbours of smooth samples, ring by ring, up to `ring_count` rings around v.
// `ws.frontier` holds the smooth first-ring samples on entry.
void expand_rings(const Inputs& in, std::uint32_t v, Workspace& ws) {
  const Rings& rg = in.rings;
  ws.visited.clear();
  ws.visited.insert(v);
  for (std::uint32_t s : ws.samples) ws.visited.insert(s);
  for (int ring = 1; ring < in.ring_count && !ws.frontier.empty(); ++ring) {
    ws.next.clear();
    for (std::uint32_t w : ws.frontier) {
      const std::uint32_t* sp = rg.spoke.get();
      for (std::uint32_t k = rg.offset[w], end = rg.offset[w + 1]; k < end; ++k) {
        if (ws.samples.size() >= kMaxSamples) return;
        const std::uint32_t u = sp[k] & kIndexMask;
        if (!ws.visited.insert(u)) continue;
        ws.samples.push(u);
        if (!(sp[k] & kFeatureBit)) ws.next.push(u);
      }
    }
    ws.frontier.swap(ws.next);
  }
}

// Sector of `faces` faces starting at spoke `first` of v's S spokes (faces == S: the whole ring).
// Returns false when the sector has a boundary gap or no usable normal.
bool fit_sector(const Inputs& in, std::uint32_t v, std::size_t first, std::size_t faces, Workspace& ws,
                Principal& out) {
  const Rings& rg = in.rings;
  const std::uint32_t base = rg.offset[v];
  const std::size_t S = rg.offset[v + 1] - base;
  Vec3 n(0, 0, 0);
  ws.samples.clear();
  ws.frontier.clear();
  auto add = [&](std::size_t k) {
    const std::uint32_t s = rg.spoke[base + k];
    ws.samples.push(s & kIndexMask);
    if (!(s & kFeatureBit)) ws.frontier.push(s & kIndexMask);
  };
  for (std::size_t j = 0, k = first; j < faces; ++j, k = k + 1 == S ? 0 : k + 1) {
    const std::int32_t f = rg.face[base + k];
    if (f < 0) return false;
    n += in.areas[static_cast<std::size_t>(f)] * in.normals[static_cast<std::size_t>(f)];
    add(k);
  }
  if (faces < S) add((first + faces) % S);
  const double len = n.norm();
  if (!(len > 0)) return false;
  n /= len;
  if (in.ring_count > 1) expand_rings(in, v, ws);
  out = fit_paraboloid(in.points, in.points[v], n, ws.samples);
  return true;
}

bool fit_vertex(const Inputs& in, std::uint32_t v, Workspace& ws, Principal& best) {
  const Rings& rg = in.rings;
  const std::uint32_t base = rg.offset[v];
  const std::size_t S = rg.offset[v + 1] - base;
  if (S == 0) return false;  // deleted or isolated
  bool any = false;
  auto consider = [&](std::size_t first, std::size_t faces) {
    Principal p;
    if (!fit_sector(in, v, first, faces, ws, p)) return;
    if (!any || std::abs(p.kmax) > std::abs(best.kmax)) best = p;
    any = true;
  };
  auto stop = [&](std::size_t k) { return (rg.spoke[base + k] & kStopBit) != 0; };
  std::size_t first_feature = S;
  for (std::size_t k = 0; k < S; ++k)
    if (stop(k)) { first_feature = k; break; }
  if (first_feature == S) {
    consider(0, S);
    return any;
  }
  // Sectors between consecutive feature spokes, starting at the first one.
  std::size_t start = first_feature;
  for (std::size_t step = 1; step <= S; ++step) {
    const std::size_t k = (first_feature + step) % S;
    if (!stop(k) && step < S) continue;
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
  if (nv == 0) return field;
  if (face_normals.size() < mesh.n_faces() || face_areas.size() < mesh.n_faces())
    throw Error(ExitCode::Processing, "curvature", "face normal/area arrays smaller than the face count");
  const Rings rg = build_rings(mesh, edge_feature);
  const Inputs in{rg, &mesh.point(VertexHandle(0)), face_normals, face_areas, std::clamp(rings, 1, 4)};
  parallel_for_range(nv, [&](std::size_t b, std::size_t e) {
    // Scratch per worker thread, reused across chunks and calls (about 70 KB: constructing it
    // per chunk cost as much as a hundred vertex fits).
    thread_local Workspace ws;
    for (std::size_t i = b; i < e; ++i) {
      Principal p;
      if (!fit_vertex(in, static_cast<std::uint32_t>(i), ws, p)) continue;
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
