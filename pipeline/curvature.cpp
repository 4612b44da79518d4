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

#include <tbb/enumerable_thread_specific.h>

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

// Per-thread scratch for one compute_curvature call. `stamp[u] == token` marks u as already in
// the current neighbourhood: one load and compare per candidate, no set to clear (a new token per
// neighbourhood); O(V) per thread, allocated and zeroed once per call on first use.
struct Workspace {
  IndexList samples, frontier, next;
  Buffer<std::uint32_t> stamp;
  std::size_t stamp_size = 0;
  std::uint32_t token = 0;

  // A fresh token for a new neighbourhood over `nv` vertices.
  std::uint32_t next_token(std::size_t nv) {
    if (!stamp || stamp_size != nv || token == 0xffffffffu) {
      if (!stamp || stamp_size != nv) stamp = make_buffer<std::uint32_t>(nv), stamp_size = nv;
      std::fill_n(stamp.get(), nv, 0u);
      token = 0;
    }
    return ++token;
  }
};

struct Inputs {
  const Rings& rings;
  const Vec3* points;
  const std::vector<Vec3>& normals;
  const std::vector<double>& areas;
  int ring_count;
  std::size_t vertex_count;
};

struct Principal {
  double kmax = 0, kmin = 0;
  Vec3 dmax{0, 0, 0}, dmin{0, 0, 0};
};

// Solves m x = r for the leading N unknowns of a symmetric positive definite m (upper triangle
// read) by an unpivoted LDLᵀ; a non-positive pivot drops its direction (x component 0).
template <int N>
void solve_spd(const double (&m)[5][5], const double (&r)[5], double (&x)[5]) {
  // Fully unrolled (constant trip counts): the loops' bookkeeping cost as much as the arithmetic.
  double l[N][N] = {}, d[N] = {}, dinv[N] = {}, z[N] = {};
#pragma GCC unroll 5
  for (int j = 0; j < N; ++j) {
    double dj = m[j][j];
#pragma GCC unroll 5
    for (int k = 0; k < j; ++k) dj -= l[j][k] * l[j][k] * d[k];
    d[j] = dj;
    dinv[j] = dj > 0 && std::isfinite(dj) ? 1 / dj : 0;
#pragma GCC unroll 5
    for (int i = j + 1; i < N; ++i) {
      double v = m[j][i];
#pragma GCC unroll 5
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k] * d[k];
      l[i][j] = v * dinv[j];
    }
  }
#pragma GCC unroll 5
  for (int i = 0; i < N; ++i) {
    double v = r[i];
#pragma GCC unroll 5
    for (int k = 0; k < i; ++k) v -= l[i][k] * z[k];
    z[i] = v;
  }
#pragma GCC unroll 5
  for (int i = 0; i < N; ++i) z[i] *= dinv[i];
#pragma GCC unroll 5
  for (int i = N - 1; i >= 0; --i) {
    double v = z[i];
#pragma GCC unroll 5
    for (int k = i + 1; k < N; ++k) v -= l[k][i] * x[k];
    x[i] = v;
  }
}

// Least-squares fit of h = a x² + b xy + c y² (+ d x + e y with five or more samples: the linear
// terms absorb a tilt of the estimated normal, which would otherwise bias a, b, c) over
// `samples` around p with normal n, coordinates scaled by the RMS sample distance for
// conditioning. The curvature is read from the Hessian [[2a, b], [b, 2c]].
// Samples go two per SIMD register (lane = sample), so each of the 18 moment sums costs one
// multiply and one add per two samples; an odd count is padded with p itself (all moments are of
// degree >= 1, so the pad adds nothing).
Principal fit_paraboloid(const Vec3* points, const Vec3& p, const Vec3& n, const std::uint32_t* ids,
                         std::size_t count) {
  const int axis = std::abs(n[0]) < std::abs(n[1]) ? (std::abs(n[0]) < std::abs(n[2]) ? 0 : 2)
                                                    : (std::abs(n[1]) < std::abs(n[2]) ? 1 : 2);
  Vec3 e(0, 0, 0);
  e[axis] = 1;
  const Vec3 t1 = OpenMesh::cross(n, e).normalized();
  const Vec3 t2 = OpenMesh::cross(n, t1);
  // Coordinates pre-scaled by the largest of the first three sample distances (any scale of the
  // right order avoids overflow and underflow of the fourth moments), folded into the frame; the
  // moments are rescaled to RMS-distance units afterwards, which gives the RMS-scaled system.
  double far = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(count, 3); ++i) far = std::max(far, (points[ids[i]] - p).sqrnorm());
  far = std::sqrt(far);
  const double inv0 = far > 0 && std::isfinite(far) ? 1 / far : 1;
  const double ax = t1[0] * inv0, ay = t1[1] * inv0, az = t1[2] * inv0;
  const double bx = t2[0] * inv0, by = t2[1] * inv0, bz = t2[2] * inv0;
  const double cx = -n[0] * inv0, cy = -n[1] * inv0, cz = -n[2] * inv0;
  const double px = p[0], py = p[1], pz = p[2];
  const Pair zero = {0, 0};
  Pair s20 = zero, s11 = zero, s02 = zero, s30 = zero, s21 = zero, s12 = zero, s03 = zero, s40 = zero,
       s31 = zero, s22 = zero, s13 = zero, s04 = zero, r20 = zero, r11 = zero, r02 = zero, r10 = zero,
       r01 = zero, shh = zero;
  for (std::size_t i = 0; i < count; i += 2) {
    const Vec3& q0 = points[ids[i]];
    const Vec3& q1 = i + 1 < count ? points[ids[i + 1]] : p;
    const Pair d0 = Pair{q0[0], q1[0]} - px, d1 = Pair{q0[1], q1[1]} - py, d2 = Pair{q0[2], q1[2]} - pz;
    const Pair x = d0 * ax + d1 * ay + d2 * az;
    const Pair y = d0 * bx + d1 * by + d2 * bz;
    const Pair h = d0 * cx + d1 * cy + d2 * cz;
    const Pair xx = x * x, xy = x * y, yy = y * y;
    s20 += xx;
    s11 += xy;
    s02 += yy;
    s30 += xx * x;
    s21 += xx * y;
    s12 += x * yy;
    s03 += yy * y;
    s40 += xx * xx;
    s31 += xx * xy;
    s22 += xx * yy;
    s13 += xy * yy;
    s04 += yy * yy;
    r20 += h * xx;
    r11 += h * xy;
    r02 += h * yy;
    r10 += h * x;
    r01 += h * y;
    shh += h * h;
  }
  auto sum = [](Pair v) { return v[0] + v[1]; };
  const double ss = sum(s20) + sum(s02) + sum(shh);  // Σ |d|² in pre-scaled units
  if (count == 0 || !(ss > 0) || !std::isfinite(ss)) return {};
  const double f = 1 / std::sqrt(ss / static_cast<double>(count)), f2 = f * f, f3 = f2 * f, f4 = f2 * f2;
  const double inv = inv0 * f;  // 1 / RMS sample distance
  const double m40 = sum(s40) * f4, m31 = sum(s31) * f4, m22 = sum(s22) * f4, m13 = sum(s13) * f4, m04 = sum(s04) * f4;
  const double m30 = sum(s30) * f3, m21 = sum(s21) * f3, m12 = sum(s12) * f3, m03 = sum(s03) * f3;
  const double m20 = sum(s20) * f2, m11 = sum(s11) * f2, m02 = sum(s02) * f2;
  const double r0 = sum(r20) * f3, r1 = sum(r11) * f3, r2 = sum(r02) * f3, r3 = sum(r10) * f2, r4 = sum(r01) * f2;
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
  const std::uint32_t token = ws.next_token(in.vertex_count);
  std::uint32_t* stamp = ws.stamp.get();
  stamp[v] = token;
  for (std::uint32_t s : ws.samples) stamp[s] = token;
  for (int ring = 1; ring < in.ring_count && !ws.frontier.empty(); ++ring) {
    ws.next.clear();
    for (std::uint32_t w : ws.frontier) {
      const std::uint32_t* sp = rg.spoke.get();
      for (std::uint32_t k = rg.offset[w], end = rg.offset[w + 1]; k < end; ++k) {
        if (ws.samples.size() >= kMaxSamples) return;
        const std::uint32_t u = sp[k] & kIndexMask;
        if (stamp[u] == token) continue;
        stamp[u] = token;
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
  double nx = 0, ny = 0, nz = 0;
  const double* normals = in.normals.data()->data();
  const double* areas = in.areas.data();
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
    const double w = areas[f];
    const double* fn = normals + 3 * static_cast<std::size_t>(f);
    nx += w * fn[0], ny += w * fn[1], nz += w * fn[2];
    add(k);
  }
  if (faces < S) add((first + faces) % S);
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0)) return false;
  const Vec3 n(nx / len, ny / len, nz / len);
  if (in.ring_count > 1) expand_rings(in, v, ws);
  out = fit_paraboloid(in.points, in.points[v], n, ws.samples.begin(), ws.samples.size());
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
  // 65 bytes per vertex of fresh memory: on 4 KiB pages its first-touch faults cost more than
  // the whole fit on virtual machines, so the capacity is reserved and marked for huge pages
  // before the zero-fill touches it.
  auto prepare = [nv](auto& vec, auto value) {
    vec.reserve(nv);
    hint_huge_pages(vec.data(), nv * sizeof(value));
    vec.assign(nv, value);
  };
  prepare(field.kmin, 0.0);
  prepare(field.kmax, 0.0);
  prepare(field.dmin, Vec3(0, 0, 0));
  prepare(field.dmax, Vec3(0, 0, 0));
  prepare(field.defined, std::uint8_t{0});
  if (nv == 0) return field;
  if (face_normals.size() < mesh.n_faces() || face_areas.size() < mesh.n_faces())
    throw Error(ExitCode::Processing, "curvature", "face normal/area arrays smaller than the face count");
  const Rings rg = build_rings(mesh, edge_feature);
  const Inputs in{rg, &mesh.point(VertexHandle(0)), face_normals, face_areas, std::clamp(rings, 1, 4), nv};
  // Scratch per worker thread, reused across chunks (constructing it per chunk cost as much as a
  // hundred vertex fits).
  tbb::enumerable_thread_specific<Workspace> scratch;
  parallel_for_range(nv, [&](std::size_t b, std::size_t e) {
    Workspace& ws = scratch.local();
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
