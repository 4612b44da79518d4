// Triangle mesh -> tri-dexels (mesh_dexel.h): projection of every triangle onto the grid lines it
// covers, a winding-number inside rule per line, a three-axis vote per grid vertex on bitsets,
// and the rebuild of every line to one crossing per voted sign-change edge.
#include "pipeline/core/error.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/timer.h"
#include "pipeline/extract/mesh_dexel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>

namespace meshprep {
namespace {

struct Hit {
  double s = 0;
  std::uint32_t tri = 0;
  std::int32_t dir = 0;  // +1 entering (normal[a] < 0), -1 leaving
};

// Raw hits of one axis, grouped by line (CSR).
struct RawAxis {
  std::vector<std::uint32_t> offset;  // line_count + 1
  Buffer<Hit> hits;                   // offset[line_count] entries
  std::size_t size = 0;
};

// Edge function of the directed 2D edge p -> q at x, evaluated in a canonical order of (p, q)
// so the two triangles of an edge get exactly opposite values. Exact zeros are broken by one
// global symbolic perturbation of every grid vertex, (-e, -e^2, -e^3) in (x, y, z): along its
// own line a vertex then lies just below a crossing at the same s (the lower_bound rule of
// TriDexel::inside), and across lines a line through an edge or a vertex of a consistent fan is
// counted by exactly one triangle. In the (b, c) plane of axis a the perturbation is
// (-e^2, -e^3) for a = 0, (-e^3, -e) for a = 1, (-e, -e^2) for a = 2: `b_major` says whether the
// b component is the larger one.
struct EdgeValue {
  double v;  // the edge function (0 on the edge)
  bool pos;  // its sign under the perturbation (never 0)
};
inline EdgeValue edge_fn(double px, double py, double qx, double qy, double x, double y, bool b_major) {
  const bool swap = qx < px || (qx == px && qy < py);
  if (swap) std::swap(px, qx), std::swap(py, qy);
  const double v = (qx - px) * (y - py) - (qy - py) * (x - px);
  double sv = v;
  if (v == 0) {
    // The perturbation's term of (qx - px) (y - py) - (qy - py) (x - px), moved by (dx, dy) < 0.
    const double dx = qx - px, dy = qy - py;
    if (b_major) sv = dy != 0 ? dy : -dx;
    else sv = dx != 0 ? -dx : dy;
  }
  return swap ? EdgeValue{-v, sv < 0} : EdgeValue{v, sv > 0};
}

// Visits every (line, s, dir) hit of triangle t along axis a.
template <class Fn>
void triangle_hits(const double* gp, const std::uint32_t* tv, int a, const std::array<int, 3>& n, Fn&& fn) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const bool b_major = a != 1;
  const double* p0 = &gp[3 * std::size_t(tv[0])];
  const double* p1 = &gp[3 * std::size_t(tv[1])];
  const double* p2 = &gp[3 * std::size_t(tv[2])];
  const double area = (p1[b] - p0[b]) * (p2[c] - p0[c]) - (p1[c] - p0[c]) * (p2[b] - p0[b]);
  if (area == 0 || !std::isfinite(area)) return;
  const int b0 = std::max(0, static_cast<int>(std::ceil(std::min({p0[b], p1[b], p2[b]}))));
  const int b1 = std::min(n[b] - 1, static_cast<int>(std::floor(std::max({p0[b], p1[b], p2[b]}))));
  const int c0 = std::max(0, static_cast<int>(std::ceil(std::min({p0[c], p1[c], p2[c]}))));
  const int c1 = std::min(n[c] - 1, static_cast<int>(std::floor(std::max({p0[c], p1[c], p2[c]}))));
  for (int ic = c0; ic <= c1; ++ic)
    for (int ib = b0; ib <= b1; ++ib) {
      const double x = ib, y = ic;
      const EdgeValue f0 = edge_fn(p1[b], p1[c], p2[b], p2[c], x, y, b_major);  // opposite vertex 0
      const EdgeValue f1 = edge_fn(p2[b], p2[c], p0[b], p0[c], x, y, b_major);
      const EdgeValue f2 = edge_fn(p0[b], p0[c], p1[b], p1[c], x, y, b_major);
      const bool pos = f0.pos && f1.pos && f2.pos, neg = !f0.pos && !f1.pos && !f2.pos;
      if (!pos && !neg) continue;
      const double e1 = f1.v, e2 = f2.v;
      const double sum = f0.v + e1 + e2;
      if (sum == 0) continue;
      // Exact when the triangle is normal to the axis (all p[a] equal).
      const double s = p0[a] + (e1 * (p1[a] - p0[a]) + e2 * (p2[a] - p0[a])) / sum;
      // pos: the projected triangle is counter-clockwise in (b, c), so normal[a] > 0: leaving.
      fn(std::size_t(ib) + std::size_t(n[b]) * std::size_t(ic), s, pos ? -1 : 1);
    }
}

// Unnormalised normal of triangle tv (world coordinates).
inline Vec3 face_normal(const TriangleSoup& soup, const std::uint32_t* tv) {
  const Vec3 p0(&soup.positions[3 * std::size_t(tv[0])]), p1(&soup.positions[3 * std::size_t(tv[1])]),
      p2(&soup.positions[3 * std::size_t(tv[2])]);
  return (p1 - p0) % (p2 - p0);
}

// Per-vertex bits, rows (j, k) of `words` 64-bit words along x.
struct Bits {
  int nx = 0, ny = 0, nz = 0, words = 0;
  std::size_t size = 0;
  Buffer<std::uint64_t> w;  // huge pages, zeroed in parallel
  explicit Bits(const std::array<int, 3>& n)
      : nx(n[0]), ny(n[1]), nz(n[2]), words((n[0] + 63) / 64), size(std::size_t(words) * ny * nz),
        w(make_buffer<std::uint64_t>(size)) {
    parallel_for_range(size, [&](std::size_t b, std::size_t e) { std::fill(w.get() + b, w.get() + e, 0); }, 1 << 16);
  }
  std::uint64_t* row(int j, int k) { return w.get() + (std::size_t(j) + std::size_t(ny) * k) * words; }
  const std::uint64_t* row(int j, int k) const { return w.get() + (std::size_t(j) + std::size_t(ny) * k) * words; }
  void flip(int i, int j, int k) { row(j, k)[i >> 6] ^= std::uint64_t(1) << (i & 63); }
  bool get(int i, int j, int k) const { return (row(j, k)[i >> 6] >> (i & 63)) & 1; }
};

// Calls fn(t) for the vertex index t after every hit of the line at which the nonzero-winding
// inside state changes.
template <class Fn>
void transitions(const Hit* h, const Hit* end, Fn&& fn) {
  int w = 0;
  for (; h != end; ++h) {
    const int before = w;
    w += h->dir;
    if ((before != 0) != (w != 0)) fn(*h);
  }
}

// Index check and degenerate flags (no unit normal) per triangle; `good` counts the others. The
// normals themselves are recomputed from the positions where a hit needs one (the same doubles,
// no per-face array).
std::vector<std::uint8_t> flag_degenerate_triangles(const TriangleSoup& soup, std::size_t& good) {
  const std::size_t nv = soup.vertex_count(), nt = soup.triangle_count();
  std::vector<std::uint8_t> degenerate(nt);
  std::atomic<bool> bad_index{false};
  good = parallel_reduce_range(nt, std::size_t(0), [&](std::size_t f0, std::size_t f1) {
    std::size_t c = 0;
    for (std::size_t t = f0; t < f1; ++t) {
      const std::uint32_t* tv = &soup.triangles[3 * t];
      if (tv[0] >= nv || tv[1] >= nv || tv[2] >= nv) {
        bad_index.store(true, std::memory_order_relaxed);
        degenerate[t] = 1;
        continue;
      }
      const double len = face_normal(soup, tv).norm();
      degenerate[t] = !(len > 0 && std::isfinite(len));
      c += !degenerate[t];
    }
    return c;
  }, [](std::size_t x, std::size_t y) { return x + y; });
  if (bad_index) throw Error(ExitCode::InvalidInput, "wrap", "a triangle index is out of range");
  return degenerate;
}

// Grid coordinates of the vertices, once (the same doubles for every triangle of a vertex).
Buffer<double> grid_coordinates(const TriangleSoup& soup, const Grid& grid) {
  const std::size_t nv = soup.vertex_count();
  Buffer<double> gp_buf = make_buffer<double>(3 * nv);
  double* gp = gp_buf.get();
  parallel_for_each_index(nv, [&](std::size_t v) {
    for (int a = 0; a < 3; ++a) gp[3 * v + a] = (soup.positions[3 * v + a] - grid.origin[a]) / grid.h;
  });
  return gp_buf;
}

// Hits per line of the three axes, counted in one pass over the triangles.
struct HitCounts {
  std::array<std::unique_ptr<std::atomic<std::uint32_t>[]>, 3> cnt;  // line + 1 -> hits
  std::array<std::size_t, 3> lines{};
  // Bit a of axes[t]: triangle t has hits along axis a (most small triangles have none on some
  // axes, and the fill pass skips those).
  std::vector<std::uint8_t> axes;
};

HitCounts count_hits(const TriangleSoup& soup, const std::array<int, 3>& n, const double* gp,
                     const std::vector<std::uint8_t>& degenerate) {
  const std::size_t nt = soup.triangle_count();
  HitCounts hc;
  for (int a = 0; a < 3; ++a) {
    hc.lines[a] = std::size_t(n[TriDexel::axis_b(a)]) * std::size_t(n[TriDexel::axis_c(a)]);
    hc.cnt[a].reset(new std::atomic<std::uint32_t>[hc.lines[a] + 1]);
    std::atomic<std::uint32_t>* c = hc.cnt[a].get();
    parallel_for_each_index(hc.lines[a] + 1, [&](std::size_t l) { c[l].store(0, std::memory_order_relaxed); }, 1 << 14);
  }
  hc.axes.assign(nt, 0);
  parallel_for_each_index(nt, [&](std::size_t t) {
    if (degenerate[t]) return;
    std::uint8_t mask = 0;
    for (int a = 0; a < 3; ++a) {
      std::atomic<std::uint32_t>* c = hc.cnt[a].get();
      triangle_hits(gp, &soup.triangles[3 * t], a, n, [&](std::size_t line, double, int) {
        c[line + 1].fetch_add(1, std::memory_order_relaxed);
        mask |= std::uint8_t(1u << a);
      });
    }
    hc.axes[t] = mask;
  }, 256);
  return hc;
}

// Raw hits of the three axes: the counts' prefix sums, then one pass filling (the counters
// become fill cursors and are freed after).
std::array<RawAxis, 3> fill_hits(const TriangleSoup& soup, const std::array<int, 3>& n, const double* gp, HitCounts& hc) {
  std::array<RawAxis, 3> raw;
  std::array<Hit*, 3> hits{};
  for (int a = 0; a < 3; ++a) {
    std::atomic<std::uint32_t>* c = hc.cnt[a].get();
    auto& off = raw[a].offset;
    off.resize(hc.lines[a] + 1);
    off[0] = 0;
    std::uint64_t total = 0;
    for (std::size_t l = 0; l < hc.lines[a]; ++l) {
      total += c[l + 1].load(std::memory_order_relaxed);
      if (total > 0xffffffffull) throw Error(ExitCode::ResourceLimit, "wrap", "the mesh crosses the grid lines over 4e9 times");
      off[l + 1] = static_cast<std::uint32_t>(total);
    }
    parallel_for_each_index(hc.lines[a], [&](std::size_t l) { c[l].store(off[l], std::memory_order_relaxed); }, 1 << 14);
    raw[a].hits = make_buffer<Hit>(total);
    raw[a].size = total;
    hits[a] = raw[a].hits.get();
  }
  parallel_for_each_index(soup.triangle_count(), [&](std::size_t t) {
    for (int a = 0; a < 3; ++a) {
      if (!(hc.axes[t] >> a & 1)) continue;
      std::atomic<std::uint32_t>* c = hc.cnt[a].get();
      Hit* hh = hits[a];
      triangle_hits(gp, &soup.triangles[3 * t], a, n, [&](std::size_t line, double s, int dir) {
        hh[c[line].fetch_add(1, std::memory_order_relaxed)] = {s, static_cast<std::uint32_t>(t), dir};
      });
    }
  }, 256);
  for (auto& c : hc.cnt) c.reset();
  return raw;
}

// Each line's hits by s (then triangle, so the order does not depend on the fill's threads).
void sort_hits(std::array<RawAxis, 3>& raw) {
  for (int a = 0; a < 3; ++a) {
    const auto& off = raw[a].offset;
    Hit* hh = raw[a].hits.get();
    parallel_for_each_index(off.size() - 1, [&](std::size_t l) {
      if (off[l + 1] - off[l] > 1)
        std::sort(hh + off[l], hh + off[l + 1], [](const Hit& x, const Hit& y) { return x.s != y.s ? x.s < y.s : x.tri < y.tri; });
    }, 4096);
  }
}

// Inside bits of one axis: toggles after each transition, then a prefix xor along the axis.
int toggle_index(double s) { return static_cast<int>(std::floor(s)) + 1; }

// Axis 0: line (j, k) is row (j, k); the prefix xor runs along the row's words.
void inside_along_x(const RawAxis& R, const std::array<int, 3>& n, Bits& S) {
  parallel_for_each_task(n[2], [&](int k) {
    for (int j = 0; j < n[1]; ++j) {
      const std::size_t l = std::size_t(j) + std::size_t(n[1]) * k;
      const Hit* h = R.hits.get();
      transitions(h + R.offset[l], h + R.offset[l + 1], [&](const Hit& x) {
        const int t = toggle_index(x.s);
        if (t >= 0 && t < n[0]) S.flip(t, j, k);
      });
      std::uint64_t* r = S.row(j, k);
      std::uint64_t carry = 0;
      for (int q = 0; q < S.words; ++q) {
        std::uint64_t x = r[q];
        x ^= x << 1, x ^= x << 2, x ^= x << 4, x ^= x << 8, x ^= x << 16, x ^= x << 32;
        x ^= carry;
        r[q] = x;
        carry = (x >> 63) ? ~std::uint64_t(0) : 0;
      }
    }
  });
}

// Axis 1 (b = z, c = x): line (k, i) toggles bit i of row (t, k); prefix over j.
void inside_along_y(const RawAxis& R, const std::array<int, 3>& n, Bits& S) {
  parallel_for_each_task(n[2], [&](int k) {
    for (int i = 0; i < n[0]; ++i) {
      const std::size_t l = std::size_t(k) + std::size_t(n[2]) * i;
      const Hit* h = R.hits.get();
      transitions(h + R.offset[l], h + R.offset[l + 1], [&](const Hit& x) {
        const int t = toggle_index(x.s);
        if (t >= 0 && t < n[1]) S.flip(i, t, k);
      });
    }
    for (int j = 1; j < n[1]; ++j) {
      std::uint64_t* r = S.row(j, k);
      const std::uint64_t* p = S.row(j - 1, k);
      for (int q = 0; q < S.words; ++q) r[q] ^= p[q];
    }
  });
}

// Axis 2 (b = x, c = y): line (i, j) toggles bit i of row (j, t); prefix over k.
void inside_along_z(const RawAxis& R, const std::array<int, 3>& n, Bits& S) {
  parallel_for_each_task(n[1], [&](int j) {
    for (int i = 0; i < n[0]; ++i) {
      const std::size_t l = std::size_t(i) + std::size_t(n[0]) * j;
      const Hit* h = R.hits.get();
      transitions(h + R.offset[l], h + R.offset[l + 1], [&](const Hit& x) {
        const int t = toggle_index(x.s);
        if (t >= 0 && t < n[2]) S.flip(i, j, t);
      });
    }
    for (int k = 1; k < n[2]; ++k) {
      std::uint64_t* r = S.row(j, k);
      const std::uint64_t* p = S.row(j, k - 1);
      for (int q = 0; q < S.words; ++q) r[q] ^= p[q];
    }
  });
}

// The vote, grid boundary outside, padding bits clear.
Bits vote(const std::array<Bits, 3>& S, const std::array<int, 3>& n) {
  Bits M(n);
  const int W = M.words;
  std::vector<std::uint64_t> valid(W, ~std::uint64_t(0));
  if (n[0] % 64) valid[W - 1] = (std::uint64_t(1) << (n[0] % 64)) - 1;
  valid[0] &= ~std::uint64_t(1);
  valid[(n[0] - 1) >> 6] &= ~(std::uint64_t(1) << ((n[0] - 1) & 63));
  parallel_for_each_task(n[2], [&](int k) {
    for (int j = 0; j < n[1]; ++j) {
      std::uint64_t* m = M.row(j, k);
      if (j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1) continue;
      const std::uint64_t *x = S[0].row(j, k), *y = S[1].row(j, k), *z = S[2].row(j, k);
      for (int q = 0; q < W; ++q) m[q] = ((x[q] & y[q]) | (x[q] & z[q]) | (y[q] & z[q])) & valid[q];
    }
  });
  return M;
}

// Lines whose own axis' inside bits disagree with the vote somewhere: axis 0 per row; axes 1
// and 2 as column masks over j (per k) and k (per j).
struct Disagreement {
  std::vector<std::uint8_t> bad0;   // per line (j, k) of axis 0
  std::vector<std::uint64_t> col1;  // per k, W words: bit i set when line (k, i) of axis 1 disagrees
  std::vector<std::uint64_t> col2;  // per j, W words: bit i set when line (i, j) of axis 2 disagrees
  std::size_t vertices = 0;         // disagreeing (axis, vertex) pairs

  bool flagged(int a, std::size_t l, const std::array<int, 3>& v, int W) const {
    return a == 0 ? bad0[l] != 0
                  : a == 1 ? ((col1[std::size_t(v[2]) * W + (v[0] >> 6)] >> (v[0] & 63)) & 1) != 0
                           : ((col2[std::size_t(v[1]) * W + (v[0] >> 6)] >> (v[0] & 63)) & 1) != 0;
  }
};

Disagreement find_disagreement(const std::array<Bits, 3>& S, const Bits& M, const std::array<int, 3>& n) {
  const int W = M.words;
  Disagreement dis;
  dis.bad0.assign(std::size_t(n[1]) * n[2], 0);
  dis.col1.assign(std::size_t(n[2]) * W, 0);
  dis.col2.assign(std::size_t(n[1]) * W, 0);
  for (int a = 0; a < 3; ++a) {
    dis.vertices += parallel_reduce_range(std::size_t(n[2]), std::size_t(0), [&](std::size_t k0, std::size_t k1) {
      std::size_t cntd = 0;
      for (int k = int(k0); k < int(k1); ++k)
        for (int j = 0; j < n[1]; ++j) {
          const std::uint64_t *s = S[a].row(j, k), *m = M.row(j, k);
          std::uint64_t any = 0;
          for (int q = 0; q < W; ++q) {
            const std::uint64_t d = (s[q] ^ m[q]) & (q == W - 1 && n[0] % 64 ? (std::uint64_t(1) << (n[0] % 64)) - 1 : ~std::uint64_t(0));
            cntd += static_cast<std::size_t>(__builtin_popcountll(d));
            any |= d;
            if (a == 1) dis.col1[std::size_t(k) * W + q] |= d;
          }
          if (a == 0 && any) dis.bad0[std::size_t(j) + std::size_t(n[1]) * k] = 1;
        }
      return cntd;
    }, [](std::size_t x, std::size_t y) { return x + y; }, 1);
  }
  parallel_for_each_task(n[1], [&](int j) {
    for (int k = 0; k < n[2]; ++k) {
      const std::uint64_t *s = S[2].row(j, k), *m = M.row(j, k);
      for (int q = 0; q < W; ++q) dis.col2[std::size_t(j) * W + q] |= s[q] ^ m[q];
    }
  });
  return dis;
}

// The crossing of hit x on axis a, its normal oriented by `entering`.
void emit_crossing(const TriangleSoup& soup, int a, const Hit& x, bool entering, std::vector<Crossing>& cr) {
  const Vec3 fn = face_normal(soup, &soup.triangles[3 * std::size_t(x.tri)]);
  Vec3 nn = fn / fn.norm();
  if ((entering && nn[a] > 0) || (!entering && nn[a] < 0)) nn = -nn;
  cr.push_back({x.s, nn, soup.region(x.tri)});
}

// Clean line: every hit is a transition and no edge holds two of them.
bool clean_line(const Hit* h, const Hit* end) {
  bool clean = true;
  int w = 0, last_edge = -1;
  for (const Hit* x = h; x != end && clean; ++x) {
    const int before = w;
    w += x->dir;
    const int edge = static_cast<int>(std::floor(x->s));
    clean = ((before != 0) != (w != 0)) && edge != last_edge;
    last_edge = edge;
  }
  return clean;
}

struct RebuildCounts {
  std::atomic<std::size_t> rebuilt{0}, synthesized{0}, dropped{0};
};

// Line v (v[a] free) rebuilt to one crossing per edge where the vote changes: the hit of that
// edge that is a transition of the right direction, else one of the right direction, else any
// (entering: the first of each kind; leaving: the last), else a synthesized crossing mid-edge.
void rebuild_voted_line(const TriangleSoup& soup, const std::array<int, 3>& n, const Bits& M, int a,
                        std::array<int, 3> v, const Hit* h, const Hit* end, std::vector<Crossing>& cr,
                        RebuildCounts& counts) {
  counts.rebuilt.fetch_add(1, std::memory_order_relaxed);
  // Winding state before each hit, to tell the hits that are transitions on this line.
  int w = 0;
  const Hit* x = h;
  v[a] = 0;
  bool m0 = M.get(v[0], v[1], v[2]);
  std::size_t kept = 0;
  for (int t = 0; t + 1 < n[a]; ++t) {
    v[a] = t + 1;
    const bool m1 = M.get(v[0], v[1], v[2]);
    const Hit *eff = nullptr, *oriented = nullptr, *any = nullptr;
    const bool entering = m1 && !m0;
    for (; x != end && x->s < t + 1.0; ++x) {
      const int before = w;
      w += x->dir;
      if (m0 == m1) continue;
      const bool is_eff = (before != 0) != (w != 0) && (x->dir > 0) == entering;
      const bool is_or = (x->dir > 0) == entering;
      if (is_eff && (!eff || !entering)) eff = x;
      if (is_or && (!oriented || !entering)) oriented = x;
      if (!any || !entering) any = x;
    }
    if (m0 != m1) {
      const Hit* pick = eff ? eff : oriented ? oriented : any;
      if (pick) {
        emit_crossing(soup, a, *pick, entering, cr);
        ++kept;
      } else {
        Vec3 nn(0, 0, 0);
        nn[a] = entering ? -1 : 1;
        cr.push_back({t + 0.5, nn, -1});
        counts.synthesized.fetch_add(1, std::memory_order_relaxed);
      }
    }
    m0 = m1;
  }
  counts.dropped.fetch_add(static_cast<std::size_t>(end - h) - kept, std::memory_order_relaxed);
}

// Every line rebuilt: a clean line that agrees with the vote keeps its hits, the others follow
// the vote. Each axis' raw hits are freed once its lines are built.
TriDexel rebuild_lines(const TriangleSoup& soup, const Grid& grid, std::array<RawAxis, 3>& raw, const Bits& M,
                       const Disagreement& dis, MeshDexelStats& st, const TriDexel::Progress& progress) {
  const auto& n = grid.n;
  TriDexel out(grid);
  RebuildCounts counts;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    const RawAxis& R = raw[a];
    out.build_axis(a, [&](int ib, int ic, std::vector<Crossing>& cr) {
      const std::size_t l = std::size_t(ib) + std::size_t(n[b]) * std::size_t(ic);
      const Hit* h = R.hits.get() + R.offset[l];
      const Hit* end = R.hits.get() + R.offset[l + 1];
      std::array<int, 3> v{};
      v[b] = ib, v[c] = ic;
      if (!dis.flagged(a, l, v, M.words) && clean_line(h, end)) {
        bool entering = true;
        for (const Hit* x = h; x != end; ++x, entering = !entering) emit_crossing(soup, a, *x, entering, cr);
        return;
      }
      rebuild_voted_line(soup, n, M, a, v, h, end, cr, counts);
    }, progress);
    raw[a].hits.reset();
  }
  st.lines_rebuilt = counts.rebuilt.load();
  st.synthesized = counts.synthesized.load();
  st.dropped = counts.dropped.load();
  return out;
}

}  // namespace

TriDexel mesh_dexels(const TriangleSoup& soup, const Grid& grid, MeshDexelStats* stats_out, const TriDexel::Progress& progress) {
  const auto report = [&](double f) {
    if (progress) progress(f);
  };
  const Timer timer;
  MeshDexelStats st;
  const std::size_t nv = soup.vertex_count(), nt = soup.triangle_count();
  const std::vector<std::uint8_t> degenerate = flag_degenerate_triangles(soup, st.triangles);
  const auto& n = grid.n;
  const Buffer<double> gp = grid_coordinates(soup, grid);

  // Raw hits of the three axes: one pass over the triangles counting per line, prefix, one pass
  // filling, then each line sorted.
  HitCounts counts = count_hits(soup, n, gp.get(), degenerate);
  std::array<RawAxis, 3> raw = fill_hits(soup, n, gp.get(), counts);
  for (const RawAxis& R : raw) st.raw_hits += R.size;
  sort_hits(raw);
  report(0.4);

  std::array<Bits, 3> S{Bits(n), Bits(n), Bits(n)};
  inside_along_x(raw[0], n, S[0]);
  inside_along_y(raw[1], n, S[1]);
  inside_along_z(raw[2], n, S[2]);
  const Bits M = vote(S, n);
  const Disagreement dis = find_disagreement(S, M, n);
  st.disagreeing_vertices = dis.vertices;
  for (auto& s : S) s.w.reset();
  report(0.5);

  // The rebuild: the second half.
  const TriDexel::Progress rebuild = [&](double f) { report(0.5 + 0.5 * f); };
  TriDexel out = rebuild_lines(soup, grid, raw, M, dis, st, progress ? rebuild : TriDexel::Progress());
  st.crossings = out.crossing_count();
  st.memory_peak_bytes = out.memory_bytes() + st.raw_hits * sizeof(Hit) + 4 * M.size * 8 + nv * 24 + nt;
  st.time_s = timer.elapsed_s();
  if (stats_out) *stats_out = st;
  return out;
}

}  // namespace meshprep
