// Principal curvatures by a least-squares osculating paraboloid per vertex (Hamann 1993; the
// second fundamental form as in Taubin 1995): in the tangent frame (t1, t2, n) of the vertex,
// fit h = a x² + b xy + c y² to the neighbours' heights above the tangent plane; the shape
// operator is [[2a, b], [b, 2c]]. The neighbourhood is a k-ring that never crosses a feature:
// feature vertices are samples but are not expanded, and a feature vertex is fitted once per
// smooth sector between consecutive feature edges (the sector of largest |κmax| is kept, so a
// line vertex at the rim of a blend carries the blend's curvature, not the crease's).
// Hot loop: the one-rings are flattened once into CSR arrays (spoke = far vertex with a
// stop-edge and a feature-vertex bit, plus the spoke's face), so the k-ring walk reads
// contiguous arrays instead of halfedge circulators, and dedups by a per-thread stamp array
// (no set to clear). Neighbourhoods are queued eight at a time and fitted side by side, one per
// SIMD lane (one AVX-512 pass or two 4-lane passes): the normal equations from the 12 distinct
// moments, solved by an unpivoted fixed-size LDLᵀ (the ridge keeps them SPD), all in lanes.
// Per-thread scratch, CSR arrays and outputs on huge pages, no allocation per vertex. Summary
// and properties: curvature_stats.cpp.
#include "pipeline/curvature.h"

#include "pipeline/core/error.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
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
static_assert(kFeatureBit == 1u << 30, "the ring walk reads the feature bit as bit 30");

// One-rings in CSR form, spokes of vertex v in [offset[v], offset[v + 1]) in OpenMesh's
// circulation order from halfedge_handle(v), at most kMaxSpokes per vertex.
struct Rings {
  // Uninitialised, first touched by the parallel passes that fill them (no serial zero-fill).
  Buffer<std::uint32_t> offset;  // n_vertices + 1
  Buffer<std::uint32_t> spoke;   // far vertex | kStopBit | kFeatureBit
  Buffer<std::int32_t> face;     // face left of the outgoing halfedge, -1 on a boundary gap
  Buffer<std::uint8_t> feature_vertex;  // 1: some spoke of the vertex has kStopBit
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
  r.feature_vertex = make_buffer<std::uint8_t>(nv);
  std::uint8_t* const feature_vertex = r.feature_vertex.get();
  // Circulation by h -> opposite(prev(h)): the edge of spoke k is a boundary edge when spoke k's
  // face or spoke k-1's face is missing (the opposite of spoke k is prev of spoke k-1, in spoke
  // k-1's face), so one face lookup per spoke decides it; spoke 0 looks at its opposite itself
  // (also right for a fan cut at kMaxSpokes).
  const std::uint8_t* const feature_edge = edge_feature.data();
  parallel_for_each_index(nv, [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (mesh.status(v).deleted() || mesh.is_isolated(v)) {
      r.offset[i + 1] = 0;
      feature_vertex[i] = 0;
      return;
    }
    const HalfedgeHandle h0 = mesh.halfedge_handle(v);
    HalfedgeHandle h = h0;
    std::uint32_t n = 0;
    bool feature = !mesh.face_handle(mesh.opposite_halfedge_handle(h0)).is_valid();
    do {
      feature |= feature_edge[static_cast<std::size_t>(h.idx()) >> 1] != 0 || !mesh.face_handle(h).is_valid();
      ++n;
      h = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
    } while (h != h0 && n < kMaxSpokes);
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
    int prev_face = mesh.face_handle(mesh.opposite_halfedge_handle(h0)).idx();
    do {
      const auto u = static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx());
      const int f = mesh.face_handle(h).idx();
      const bool stop = feature_edge[static_cast<std::size_t>(h.idx()) >> 1] != 0 || f < 0 || prev_face < 0;
      r.spoke[s] = u | (stop ? kStopBit : 0u) | (feature_vertex[u] ? kFeatureBit : 0u);
      r.face[s] = f;
      prev_face = f;
      ++s;
      h = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
    } while (h != h0 && s < e);
  });
  return r;
}

// The fit runs neighbourhoods side by side, one per SIMD lane (GCC/Clang vector extension): the
// per-fit part (frame, scaling, the 5×5 solve and the eigenvectors: a chain of divisions and
// square roots) and the moment sums then cost one instruction per vector of fits. kLanes = 8
// neighbourhoods are queued per call: one 8-lane pass where AVX-512 is present (checked once at
// run time), else two 4-lane passes (built twice: AVX2 and baseline, picked at load time). Lanes
// never mix and no build contracts into FMA (this file is compiled with -ffp-contract=off), so
// every path gives the same bits, and a fit's result does not depend on its partners.
// Vectors are passed by reference only (by value they would change the ABI between the builds).
constexpr int kLanes = 8;
using Lanes4 = double __attribute__((vector_size(32)));
using Lanes8 = double __attribute__((vector_size(64)));
template <class V>
using MaskOf = decltype(V{} > V{});
template <class V>
constexpr int kWidth = int(sizeof(V) / sizeof(double));

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MESHPREP_LANE_CLONES __attribute__((target_clones("avx2", "default")))
#define MESHPREP_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl")))
#define MESHPREP_HAS_AVX512_PATH 1
#else
#define MESHPREP_LANE_CLONES
#define MESHPREP_HAS_AVX512_PATH 0
#endif

template <class V>
[[gnu::always_inline]] inline void lane_sqrt(V& r, const V& v) {
  for (int k = 0; k < kWidth<V>; ++k) r[k] = std::sqrt(v[k]);
}

// One neighbourhood to fit: the unit normal, the sample count and the largest squared distance
// of the first three samples (the coordinates are in the lane's column of FitScratch).
struct FitJob {
  Vec3 n{0, 0, 1};
  std::size_t count = 0;
  double far2 = 0;
};

struct Principal {
  double kmax = 0, kmin = 0;
  Vec3 dmax{0, 0, 0}, dmin{0, 0, 0};
};

// Sample offsets q - p, lane = fit (kMaxList: every sample list); the fit turns them into tangent
// coordinates and heights in place. Rows past a lane's count are zero.
struct FitScratch {
  alignas(64) double d[kMaxList][3][kLanes];
};

template <class V>
[[gnu::always_inline]] inline void load_lanes(V& v, const double* row) {
  std::memcpy(&v, row, sizeof v);
}
template <class V>
[[gnu::always_inline]] inline void store_lanes(double* row, const V& v) {
  std::memcpy(row, &v, sizeof v);
}

// Solves m x = r per lane for a symmetric positive definite 5×5 m (upper triangle read) by an
// unpivoted LDLᵀ; a non-positive or non-finite pivot drops its direction (x component 0).
// Fully unrolled (constant trip counts): the loops' bookkeeping cost as much as the arithmetic.
template <class V>
[[gnu::always_inline]] inline void solve_spd(const V (&m)[5][5], const V (&r)[5], V (&x)[5]) {
  const V zero = {};
  V l[5][5] = {}, d[5] = {}, dinv[5] = {}, z[5] = {};
#pragma GCC unroll 5
  for (int j = 0; j < 5; ++j) {
    V dj = m[j][j];
#pragma GCC unroll 5
    for (int k = 0; k < j; ++k) dj -= l[j][k] * l[j][k] * d[k];
    d[j] = dj;
    const V inv = 1 / dj;
    dinv[j] = (dj > 0) & (dj <= std::numeric_limits<double>::max()) ? inv : zero;
#pragma GCC unroll 5
    for (int i = j + 1; i < 5; ++i) {
      V v = m[j][i];
#pragma GCC unroll 5
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k] * d[k];
      l[i][j] = v * dinv[j];
    }
  }
#pragma GCC unroll 5
  for (int i = 0; i < 5; ++i) {
    V v = r[i];
#pragma GCC unroll 5
    for (int k = 0; k < i; ++k) v -= l[i][k] * z[k];
    z[i] = v;
  }
#pragma GCC unroll 5
  for (int i = 0; i < 5; ++i) z[i] *= dinv[i];
#pragma GCC unroll 5
  for (int i = 4; i >= 0; --i) {
    V v = z[i];
#pragma GCC unroll 5
    for (int k = i + 1; k < 5; ++k) v -= l[k][i] * x[k];
    x[i] = v;
  }
}

// Least-squares fit of h = a x² + b xy + c y² (+ d x + e y with five or more samples: the linear
// terms absorb a tilt of the estimated normal, which would otherwise bias a, b, c) over each
// job's samples in its tangent frame, coordinates scaled by the RMS sample distance for
// conditioning. The curvature is read from the Hessian [[2a, b], [b, 2c]].
// V [base, base + width of V) of the queued jobs.
template <class V>
[[gnu::always_inline]] inline void fit_block(const FitJob* job, FitScratch& fs, int base, Principal* out) {
  constexpr int W = kWidth<V>;
  const V zero = {}, one = zero + 1;
  const double huge = std::numeric_limits<double>::max();
  // Tangent frame (t1, t2, n) per lane: t1 = n × (the coordinate axis least aligned with n),
  // normalised; t2 = n × t1.
  V far2, nx, ny, nz, ux, uy, uz, n_samples;
  std::size_t count = 0;
  for (int k = 0; k < W; ++k) {
    const FitJob& j = job[k];
    const double a0 = std::abs(j.n[0]), a1 = std::abs(j.n[1]), a2 = std::abs(j.n[2]);
    const int axis = a0 < a1 ? (a0 < a2 ? 0 : 2) : (a1 < a2 ? 1 : 2);
    nx[k] = j.n[0], ny[k] = j.n[1], nz[k] = j.n[2];
    ux[k] = axis == 0 ? 0 : axis == 1 ? -j.n[2] : j.n[1];
    uy[k] = axis == 0 ? j.n[2] : axis == 1 ? 0 : -j.n[0];
    uz[k] = axis == 0 ? -j.n[1] : axis == 1 ? j.n[0] : 0;
    far2[k] = j.far2;
    n_samples[k] = static_cast<double>(j.count);
    count = std::max(count, j.count);
  }
  V ulen;
  lane_sqrt(ulen, ux * ux + uy * uy + uz * uz);
  const V t1x = ux / ulen, t1y = uy / ulen, t1z = uz / ulen;
  const V t2x = ny * t1z - nz * t1y, t2y = nz * t1x - nx * t1z, t2z = nx * t1y - ny * t1x;
  V ax = t1x, ay = t1y, az = t1z, bx = t2x, by = t2y, bz = t2z, cx = -nx, cy = -ny, cz = -nz;
  // Coordinates pre-scaled by the largest of the first three sample distances (any scale of the
  // right order avoids overflow and underflow of the fourth moments), folded into the frame; the
  // moments are rescaled to RMS-distance units afterwards, which gives the RMS-scaled system.
  V far;
  lane_sqrt(far, far2);
  const V inv_far = one / far;
  const V inv0 = (far > 0) & (far <= huge) ? inv_far : one;
  ax *= inv0, ay *= inv0, az *= inv0, bx *= inv0, by *= inv0, bz *= inv0, cx *= inv0, cy *= inv0, cz *= inv0;
  // Tangent coordinates and heights, in place of the offsets (zero rows stay zero: every moment
  // below has degree >= 1, so they add nothing).
  for (std::size_t i = 0; i < count; ++i) {
    V d0, d1, d2;
    load_lanes(d0, &fs.d[i][0][base]), load_lanes(d1, &fs.d[i][1][base]), load_lanes(d2, &fs.d[i][2][base]);
    store_lanes(&fs.d[i][0][base], d0 * ax + d1 * ay + d2 * az);
    store_lanes(&fs.d[i][1][base], d0 * bx + d1 * by + d2 * bz);
    store_lanes(&fs.d[i][2][base], d0 * cx + d1 * cy + d2 * cz);
  }
  // The 12 moments xᵃyᵇ (2 <= a + b <= 4), 5 right-hand sides and Σh², in two passes of at most
  // ten running sums each (all eighteen at once do not fit the register file).
  V s20 = zero, s11 = zero, s02 = zero, s30 = zero, s21 = zero, s12 = zero, s03 = zero, r10 = zero,
        r01 = zero, shh = zero;
  for (std::size_t i = 0; i < count; ++i) {
    V x, y, h;
    load_lanes(x, &fs.d[i][0][base]), load_lanes(y, &fs.d[i][1][base]), load_lanes(h, &fs.d[i][2][base]);
    const V xx = x * x, xy = x * y, yy = y * y;
    s20 += xx, s11 += xy, s02 += yy;
    s30 += xx * x, s21 += xx * y, s12 += x * yy, s03 += yy * y;
    r10 += h * x, r01 += h * y, shh += h * h;
  }
  V s40 = zero, s31 = zero, s22 = zero, s13 = zero, s04 = zero, r20 = zero, r11 = zero, r02 = zero;
  for (std::size_t i = 0; i < count; ++i) {
    V x, y, h;
    load_lanes(x, &fs.d[i][0][base]), load_lanes(y, &fs.d[i][1][base]), load_lanes(h, &fs.d[i][2][base]);
    const V xx = x * x, xy = x * y, yy = y * y;
    s40 += xx * xx, s31 += xx * xy, s22 += xx * yy, s13 += xy * yy, s04 += yy * yy;
    r20 += h * xx, r11 += h * xy, r02 += h * yy;
  }
  const V ss = s20 + s02 + shh;  // Σ |d|² in pre-scaled units
  const MaskOf<V> valid = (n_samples > 0) & (ss > 0) & (ss <= huge);
  const V mean_ss = ss / n_samples;
  V rms;
  lane_sqrt(rms, valid ? mean_ss : one);
  const V f = one / rms, f2 = f * f, f3 = f2 * f, f4 = f2 * f2;
  const V inv = inv0 * f;  // 1 / RMS sample distance
  // Four or fewer samples: 3 unknowns (rows and columns of d, e replaced by the identity with a
  // zero right-hand side, which leaves the leading 3×3 solve exactly as on its own).
  const MaskOf<V> five = n_samples >= 5;
  const V m30 = s30 * f3, m21 = s21 * f3, m12 = s12 * f3, m03 = s03 * f3;
  const V m20 = s20 * f2, m11 = s11 * f2, m02 = s02 * f2, q10 = r10 * f2, q01 = r01 * f2;
  V m[5][5] = {{s40 * f4, s31 * f4, s22 * f4, five ? m30 : zero, five ? m21 : zero},
                   {zero, s22 * f4, s13 * f4, five ? m21 : zero, five ? m12 : zero},
                   {zero, zero, s04 * f4, five ? m12 : zero, five ? m03 : zero},
                   {zero, zero, zero, five ? m20 : one, five ? m11 : zero},
                   {zero, zero, zero, zero, five ? m02 : one}};
  const V r[5] = {r20 * f3, r11 * f3, r02 * f3, five ? q10 : zero, five ? q01 : zero};
  // Ridge per unknown: a rank-deficient neighbourhood (one sector triangle, collinear samples)
  // gets the small-norm solution instead of garbage; 1e-9 does not bias full-rank fits.
  for (int k = 0; k < 5; ++k) m[k][k] = m[k][k] * (1 + 1e-9) + 1e-12;
  V x[5] = {};
  solve_spd(m, r, x);
  const V a = x[0] * inv, b = x[1] * inv, c = x[2] * inv;  // back to input units (h/ρ² scales by inv)
  V disc;
  lane_sqrt(disc, (a - c) * (a - c) + b * b);
  const V mean = a + c, k1 = mean + disc, k2 = mean - disc;  // eigenvalues of [[2a, b], [b, 2c]]
  // Eigenvector of k1 without trigonometry: (b, k1 - 2a) or (k1 - 2c, b), whichever is longer.
  const V gx = b, gy = k1 - 2 * a, fx = k1 - 2 * c, fy = b;
  const MaskOf<V> second = fx * fx + fy * fy > gx * gx + gy * gy;
  const V ex = second ? fx : gx, ey = second ? fy : gy;
  V elen;
  lane_sqrt(elen, ex * ex + ey * ey);
  const MaskOf<V> has_dir = elen > 0;  // else umbilic: any tangent direction
  const V exn = ex / elen, eyn = ey / elen;
  const V cu = has_dir ? exn : one, cv = has_dir ? eyn : zero;
  // Directions in 3D: e1 = cu t1 + cv t2, e2 = n × e1.
  const V e1x = cu * t1x + cv * t2x, e1y = cu * t1y + cv * t2y, e1z = cu * t1z + cv * t2z;
  const V e2x = ny * e1z - nz * e1y, e2y = nz * e1x - nx * e1z, e2z = nx * e1y - ny * e1x;
  for (int k = 0; k < W; ++k) {
    Principal& o = out[k];
    if (!valid[k] || !std::isfinite(k1[k]) || !std::isfinite(k2[k])) {
      o = {};
      continue;
    }
    const Vec3 e1(e1x[k], e1y[k], e1z[k]), e2(e2x[k], e2y[k], e2z[k]);
    if (std::abs(k1[k]) >= std::abs(k2[k])) o = {k1[k], k2[k], e1, e2};
    else o = {k2[k], k1[k], e2, e1};
  }
}

// The kLanes queued fits.
MESHPREP_LANE_CLONES
void fit_paraboloids_4x2(const FitJob (&job)[kLanes], FitScratch& fs, Principal (&out)[kLanes]) {
  fit_block<Lanes4>(job, fs, 0, out);
  fit_block<Lanes4>(job + 4, fs, 4, out + 4);
}
#if MESHPREP_HAS_AVX512_PATH
MESHPREP_AVX512
void fit_paraboloids_8(const FitJob (&job)[kLanes], FitScratch& fs, Principal (&out)[kLanes]) {
  fit_block<Lanes8>(job, fs, 0, out);
}
#endif
void fit_paraboloids(const FitJob (&job)[kLanes], FitScratch& fs, Principal (&out)[kLanes]) {
#if MESHPREP_HAS_AVX512_PATH
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                             __builtin_cpu_supports("avx512vl");
  if (avx512) return fit_paraboloids_8(job, fs, out);
#endif
  fit_paraboloids_4x2(job, fs, out);
}

struct Inputs {
  const Rings& rings;
  const Vec3* points;
  const std::vector<Vec3>& normals;
  const std::vector<double>& areas;
  int ring_count;
  std::size_t vertex_count;
};

// The ring walk's visit marks of one thread: `stamp[u] == token` marks u as already in the current
// neighbourhood, one load and compare per candidate and nothing to clear (a new token per
// neighbourhood). O(V), kept per thread across calls and zero-filled only when it grows or the
// token wraps: a fresh array per call cost each thread a zero-fill and its first-touch page faults
// (2-ring call on a 500k-vertex torus, best of 10, alternating runs: 58-71 ms before, 49-54 ms
// after). Holds 4 bytes per vertex of the largest mesh a thread has seen. A walk never yields to
// other tasks, so calls sharing a thread only share the token sequence.
struct StampArray {
  Buffer<std::uint32_t> stamp;
  std::size_t size = 0;
  std::uint32_t token = 0;

  std::uint32_t* reserve(std::size_t nv) {
    if (size < nv) {
      stamp = make_buffer<std::uint32_t>(nv);
      std::fill_n(stamp.get(), nv, 0u);
      size = nv;
      token = 0;
    }
    return stamp.get();
  }
  std::uint32_t next_token() {
    if (token == 0xffffffffu) {
      std::fill_n(stamp.get(), size, 0u);
      token = 0;
    }
    return ++token;
  }
};
thread_local StampArray t_stamps;

// Per-thread scratch for one compute_curvature call: two neighbourhood slots (the two lanes of
// the next fit), the vertex each belongs to, and the ring walk's frontiers. Plain arrays of
// capacity kMaxList, never exceeded by the walks below.
struct Workspace {
  std::uint32_t samples[kMaxList];
  std::uint32_t frontier[2][kMaxList];
  FitJob job[kLanes];
  std::uint32_t vertex[kLanes] = {};
  FitScratch fit;
  int pending = 0;
};

// Appends to `samples` (holding `count`, the first ring) the neighbours of smooth samples, ring
// by ring, up to `ring_count` rings around v; `front` holds the `front_count` smooth first-ring
// samples on entry. Returns the new count. Branch-free inner loop (the "already seen?" test is
// data-dependent: as a branch it mispredicts often): every candidate is stored, the counts move
// only for new ones.
std::size_t expand_rings(const Inputs& in, std::uint32_t v, std::uint32_t* samples, std::size_t count,
                         std::size_t front_count, Workspace& ws) {
  std::uint32_t* const stamp = t_stamps.reserve(in.vertex_count);
  const std::uint32_t token = t_stamps.next_token();
  const std::uint32_t* const offset = in.rings.offset.get();
  const std::uint32_t* const spoke = in.rings.spoke.get();
  stamp[v] = token;
  for (std::size_t i = 0; i < count; ++i) stamp[samples[i]] = token;
  std::uint32_t* front = ws.frontier[0];
  std::uint32_t* next = ws.frontier[1];
  // Marks u as seen and appends it to the samples; 1 when it was new.
  auto take = [&](std::uint32_t u) -> std::size_t {
    const std::size_t fresh = stamp[u] != token;
    stamp[u] = token;
    samples[count] = u;
    count += fresh;
    return fresh;
  };
  for (int ring = 1; ring < in.ring_count && front_count > 0; ++ring) {
    // The last ring needs no next frontier; a fan that fits below kMaxSamples needs no per-spoke
    // cap test.
    const bool last = ring + 1 == in.ring_count;
    std::size_t next_count = 0;
    for (std::size_t j = 0; j < front_count; ++j) {
      const std::uint32_t w = front[j], begin = offset[w], end = offset[w + 1];
      if (count + (end - begin) > kMaxSamples) {
        for (std::uint32_t k = begin; k < end; ++k) {
          if (count >= kMaxSamples) return count;
          const std::uint32_t s = spoke[k], u = s & kIndexMask;
          next[next_count] = u;
          next_count += take(u) & ~(s >> 30) & 1u;  // new and not a feature vertex (kFeatureBit)
        }
        continue;
      }
      if (last) {
        for (std::uint32_t k = begin; k < end; ++k) take(spoke[k] & kIndexMask);
        continue;
      }
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t s = spoke[k], u = s & kIndexMask;
        next[next_count] = u;
        next_count += take(u) & ~(s >> 30) & 1u;  // new and not a feature vertex (kFeatureBit)
      }
    }
    std::swap(front, next);
    front_count = next_count;
  }
  return count;
}

// Keeps the fit of v's sector when it is v's first or bends more than the one kept.
void deliver(CurvatureField& field, std::uint32_t v, const Principal& p) {
  if (field.defined[v] && !(std::abs(p.kmax) > std::abs(field.kmax[v]))) return;
  field.kmax[v] = p.kmax;
  field.kmin[v] = p.kmin;
  field.dmax[v] = p.dmax;
  field.dmin[v] = p.dmin;
  field.defined[v] = 1;
}

// Fits the pending neighbourhoods (free lanes get no samples: undefined, not delivered).
void flush(Workspace& ws, CurvatureField& field) {
  if (ws.pending == 0) return;
  std::size_t count = 0;
  for (int k = 0; k < ws.pending; ++k) count = std::max(count, ws.job[k].count);
  for (int k = ws.pending; k < kLanes; ++k) ws.job[k] = {};
  for (int k = 0; k < kLanes; ++k)
    for (std::size_t i = ws.job[k].count; i < count; ++i) ws.fit.d[i][0][k] = ws.fit.d[i][1][k] = ws.fit.d[i][2][k] = 0;
  Principal out[kLanes];
  fit_paraboloids(ws.job, ws.fit, out);
  for (int k = 0; k < ws.pending; ++k) deliver(field, ws.vertex[k], out[k]);
  ws.pending = 0;
}

// Queues the sector of `faces` faces starting at spoke `first` of v's S spokes (faces == S: the
// whole ring). Skips a sector with a boundary gap or no usable normal.
void queue_sector(const Inputs& in, std::uint32_t v, std::size_t first, std::size_t faces, Workspace& ws,
                  CurvatureField& field) {
  const std::uint32_t base = in.rings.offset[v];
  const std::size_t S = in.rings.offset[v + 1] - base;
  const std::uint32_t* const spoke = in.rings.spoke.get() + base;
  const std::int32_t* const face = in.rings.face.get() + base;
  const double* const normals = in.normals.data()->data();
  const double* const areas = in.areas.data();
  std::uint32_t* const samples = ws.samples;
  std::uint32_t* const front = ws.frontier[0];
  std::size_t count = 0, front_count = 0;
  auto add = [&](std::size_t k) {
    const std::uint32_t s = spoke[k], u = s & kIndexMask;
    samples[count++] = u;
    front[front_count] = u;
    front_count += !(s & kFeatureBit);
  };
  double nx = 0, ny = 0, nz = 0;
  for (std::size_t j = 0, k = first; j < faces; ++j, k = k + 1 == S ? 0 : k + 1) {
    const std::int32_t f = face[k];
    if (f < 0) return;
    const double w = areas[f];
    const double* fn = normals + 3 * static_cast<std::size_t>(f);
    nx += w * fn[0], ny += w * fn[1], nz += w * fn[2];
    add(k);
  }
  if (faces < S) add((first + faces) % S);
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0)) return;
  if (in.ring_count > 1) count = expand_rings(in, v, samples, count, front_count, ws);
  // The offsets into this lane's column.
  const int lane = ws.pending;
  const Vec3& p = in.points[v];
  const double px = p[0], py = p[1], pz = p[2];
  double* col = &ws.fit.d[0][0][lane];
  for (std::size_t i = 0; i < count; ++i, col += 3 * kLanes) {
    const double* q = in.points[samples[i]].data();
    col[0] = q[0] - px, col[kLanes] = q[1] - py, col[2 * kLanes] = q[2] - pz;
  }
  double far2 = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(count, 3); ++i) {
    const double* d = &ws.fit.d[i][0][lane];
    far2 = std::max(far2, d[0] * d[0] + d[kLanes] * d[kLanes] + d[2 * kLanes] * d[2 * kLanes]);
  }
  ws.job[lane] = {Vec3(nx / len, ny / len, nz / len), count, far2};
  ws.vertex[lane] = v;
  if (++ws.pending == kLanes) flush(ws, field);
}

// Queues v's whole ring, or its sectors between consecutive feature spokes.
void queue_vertex(const Inputs& in, std::uint32_t v, Workspace& ws, CurvatureField& field) {
  const Rings& rg = in.rings;
  const std::uint32_t base = rg.offset[v];
  const std::size_t S = rg.offset[v + 1] - base;
  if (S == 0) return;  // deleted or isolated
  if (!rg.feature_vertex[v]) return queue_sector(in, v, 0, S, ws, field);
  auto stop = [&](std::size_t k) { return (rg.spoke[base + k] & kStopBit) != 0; };
  std::size_t first_feature = 0;
  while (first_feature < S && !stop(first_feature)) ++first_feature;
  if (first_feature == S) return queue_sector(in, v, 0, S, ws, field);
  // Sectors between consecutive feature spokes, starting at the first one.
  std::size_t start = first_feature;
  for (std::size_t step = 1; step <= S; ++step) {
    const std::size_t k = (first_feature + step) % S;
    if (!stop(k) && step < S) continue;
    queue_sector(in, v, start, (k + S - start) % S == 0 ? S : (k + S - start) % S, ws, field);
    start = k;
  }
}

}  // namespace

CurvatureField compute_curvature(const Mesh& mesh, const std::vector<Vec3>& face_normals,
                                 const std::vector<double>& face_areas,
                                 const std::vector<std::uint8_t>& edge_feature, int rings) {
  const std::size_t nv = mesh.n_vertices();
  CurvatureField field;
  if (nv == 0) return field;
  if (face_normals.size() < mesh.n_faces() || face_areas.size() < mesh.n_faces())
    throw Error(ExitCode::Processing, "curvature", "face normal/area arrays smaller than the face count");
  // 65 bytes per vertex of fresh memory: on 4 KiB pages its first-touch faults cost more than
  // the whole fit on virtual machines, so the capacity is reserved and marked for huge pages
  // before anything touches it. The directions (48 of the 65 bytes) are not zero-filled here:
  // Vec3's default constructor leaves them untouched, and the parallel pass writes every entry
  // (zero first, then the kept fit), so their first touch is spread over the threads.
  auto reserve = [nv](auto& vec) {
    vec.reserve(nv);
    hint_huge_pages(vec.data(), nv * sizeof(vec[0]));
  };
  reserve(field.kmin), field.kmin.assign(nv, 0.0);
  reserve(field.kmax), field.kmax.assign(nv, 0.0);
  reserve(field.defined), field.defined.assign(nv, 0);
  reserve(field.dmin), field.dmin.resize(nv);
  reserve(field.dmax), field.dmax.resize(nv);
  const Rings rg = build_rings(mesh, edge_feature);
  const Inputs in{rg, &mesh.point(VertexHandle(0)), face_normals, face_areas, std::clamp(rings, 1, 4), nv};
  // Scratch per worker thread, reused across chunks (constructing it per chunk cost as much as a
  // hundred vertex fits).
  PerThread<Workspace> scratch;
  parallel_for_range(nv, [&](std::size_t b, std::size_t e) {
    Workspace& ws = scratch.local();
    for (std::size_t i = b; i < e; ++i) {
      field.dmin[i] = field.dmax[i] = Vec3(0, 0, 0);  // before any fit of i is delivered
      queue_vertex(in, static_cast<std::uint32_t>(i), ws, field);
    }
    flush(ws, field);  // the chunk's vertices are written by this thread only
  }, 512);
  return field;
}

}  // namespace meshprep
