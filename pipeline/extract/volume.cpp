// Tri-dexel data of an iso-solid of a sampled volume (Kobbelt et al. 2001, §3 "directed
// distances" from volume data). Along a grid line the trilinear interpolant is linear between
// consecutive lattice planes, so the line is walked once over the merged sequence of grid
// vertices and lattice planes and each sign change is the exact root of one linear piece. Grid
// vertices take their value from one canonical trilinear evaluation, and a crossing that would
// land exactly on a grid vertex is placed so TriDexel's "odd count of crossings before s" test
// reproduces that vertex's sign on every axis.
#include "pipeline/extract/volume_dexel.h"

#include "pipeline/core/error.h"
#include "pipeline/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace meshprep {

void check_volume(const Volume& v) {
  for (int a = 0; a < 3; ++a) {
    if (v.dims[a] < 2)
      throw Error(ExitCode::InvalidInput, "volume",
                  "needs at least 2 samples along every axis (axis " + std::to_string(a) + " has " +
                      std::to_string(v.dims[a]) + ")");
    if (!(v.spacing[a] > 0) || !std::isfinite(v.spacing[a]))
      throw Error(ExitCode::InvalidInput, "volume", "spacing must be finite and > 0");
    if (!std::isfinite(v.origin[a])) throw Error(ExitCode::InvalidInput, "volume", "origin must be finite");
  }
  if (v.values.size() != v.voxel_count())
    throw Error(ExitCode::InvalidInput, "volume",
                "holds " + std::to_string(v.values.size()) + " values, dims need " + std::to_string(v.voxel_count()));
  // The first non-finite sample (or values.size() when there is none).
  const std::size_t none = v.values.size();
  const std::size_t bad = parallel_reduce_range(
      v.values.size(), none,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          if (!std::isfinite(v.values[i])) return i;
        return none;
      },
      [](std::size_t x, std::size_t y) { return std::min(x, y); }, 1 << 16);
  if (bad != none) throw Error(ExitCode::InvalidInput, "volume", "sample " + std::to_string(bad) + " is not finite");
}

std::pair<Vec3, Vec3> volume_bounds(const Volume& v) {
  Vec3 hi = v.origin;
  for (int a = 0; a < 3; ++a) hi[a] += std::max(0, v.dims[a] - 1) * v.spacing[a];
  return {v.origin, hi};
}

GridParams volume_grid_params(const Volume& v) {
  GridParams p;
  p.voxel_size = std::min({v.spacing[0], v.spacing[1], v.spacing[2]});
  p.padding_cells = 2;
  return p;
}

namespace {

// Where grid index k of one axis falls in the volume: continuous sample coordinate u (snapped
// to the lattice when within rounding of it), the cell [i0, i0 + 1] and the fraction in it.
struct AxisSample {
  double u = 0;
  int i0 = 0;
  double f = 0;
  bool in = false;  // 0 <= u <= dims - 1
};

struct Point {
  double s;     // grid units along the line
  double d;     // signed value: > 0 inside
  bool vertex;  // a grid vertex (its sign must be reproduced exactly)
};

// Exact at t = 0 and 1 and never outside [min(a, b), max(a, b)] (rounding could leave it), so
// the trilinear value stays within its 8 samples: what lets a line be skipped from sample bounds.
double lerp(double a, double b, double t) { return std::clamp((1 - t) * a + t * b, std::min(a, b), std::max(a, b)); }

class VolumeDexels {
 public:
  VolumeDexels(const Volume& v, double iso, const Grid& g, bool inside_above)
      : v_(v), g_(g), iso_(iso), sign_(inside_above ? 1.0 : -1.0) {
    for (int a = 0; a < 3; ++a) {
      const int n = v.dims[a];
      auto& t = tab_[a];
      t.resize(static_cast<std::size_t>(g.n[a]));
      for (int k = 0; k < g.n[a]; ++k) {
        const double x = g.origin[a] + k * g.h;
        double u = (x - v.origin[a]) / v.spacing[a];
        const double r = std::round(u);
        if (std::abs(u - r) <= 1e-9 * std::max(1.0, std::abs(u))) u = r;
        AxisSample& s = t[k];
        s.u = u;
        s.in = u >= 0 && u <= n - 1;
        s.i0 = s.in ? std::min(static_cast<int>(u), n - 2) : 0;
        s.f = s.in ? u - s.i0 : 0;
      }
      // u grows with k: vertices [0, klo) lie before the volume, (khi, n) after it. With no
      // vertex inside, klo is the first vertex after the volume (the walk's "next vertex").
      klo_[a] = 0;
      while (klo_[a] < g.n[a] && t[klo_[a]].u < 0) ++klo_[a];
      khi_[a] = klo_[a] - 1;
      while (khi_[a] + 1 < g.n[a] && t[khi_[a] + 1].in) ++khi_[a];
    }
    compute_line_extremes();
  }

  // Per axis a and lattice line (jb + dims[b]·jc): the largest sample along it (smallest when
  // the solid is below iso).
  void compute_line_extremes() {
    const int nx = v_.dims[0], ny = v_.dims[1], nz = v_.dims[2];
    const bool above = sign_ > 0;
    auto better = [above](float x, float y) { return above ? std::max(x, y) : std::min(x, y); };
    const float start = above ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
    line_extreme_[0].assign(std::size_t(ny) * nz, start);  // x lines: j + ny·k
    line_extreme_[1].assign(std::size_t(nz) * nx, start);  // y lines: k + nz·i
    line_extreme_[2].assign(std::size_t(nx) * ny, start);  // z lines: i + nx·j
    parallel_for_each_task(nz, [&](int k) {
      for (int j = 0; j < ny; ++j) {
        const float* row = v_.values.data() + v_.index(0, j, k);
        float& ex = line_extreme_[0][std::size_t(j) + std::size_t(ny) * k];
        for (int i = 0; i < nx; ++i) {
          ex = better(ex, row[i]);
          float& ey = line_extreme_[1][std::size_t(k) + std::size_t(nz) * i];
          ey = better(ey, row[i]);
        }
      }
    });
    parallel_for_each_task(ny, [&](int j) {
      for (int k = 0; k < nz; ++k) {
        const float* row = v_.values.data() + v_.index(0, j, k);
        for (int i = 0; i < nx; ++i) {
          float& ez = line_extreme_[2][std::size_t(i) + std::size_t(nx) * j];
          ez = better(ez, row[i]);
        }
      }
    });
  }

  void fill(int a, int ib, int ic, std::vector<Crossing>& out) const {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    const AxisSample& tb = tab_[b][ib];
    const AxisSample& tc = tab_[c][ic];
    if (!tb.in || !tc.in) return;
    // The line interpolates the 4 lattice lines around it: none inside -> no crossing.
    const auto& ext = line_extreme_[a];
    const std::size_t nb = std::size_t(v_.dims[b]);
    const std::size_t e00 = std::size_t(tb.i0) + nb * std::size_t(tc.i0);
    if (!(sign_ * (double(ext[e00]) - iso_) > 0 || sign_ * (double(ext[e00 + 1]) - iso_) > 0 ||
          sign_ * (double(ext[e00 + nb]) - iso_) > 0 || sign_ * (double(ext[e00 + nb + 1]) - iso_) > 0))
      return;
    std::array<int, 3> idx{};
    std::array<double, 3> fr{};
    idx[b] = tb.i0, fr[b] = tb.f;
    idx[c] = tc.i0, fr[c] = tc.f;
    std::array<double, 3> u{};
    u[b] = tb.u;
    u[c] = tc.u;

    const int na = v_.dims[a], ng = g_.n[a];
    const auto& ta = tab_[a];
    bool have_prev = false;
    Point prev{0, 0, false};
    double last_s = -std::numeric_limits<double>::infinity();
    auto push = [&](double s, const Vec3& n) {
      s = std::max(s, last_s);
      last_s = s;
      out.push_back({s, n, -1});
    };
    auto emit = [&](const Point& p) {
      if (!have_prev) {
        // The volume box starts here: entering when the first value is inside.
        if (p.d > 0) push(p.vertex ? std::nextafter(p.s, -std::numeric_limits<double>::infinity()) : p.s, -unit(a));
      } else if ((prev.d > 0) != (p.d > 0)) {
        double s = prev.s + prev.d / (prev.d - p.d) * (p.s - prev.s);
        s = std::clamp(s, prev.s, p.s);
        if (p.vertex && s >= p.s) s = std::nextafter(p.s, -std::numeric_limits<double>::infinity());
        u[a] = (g_.origin[a] + s * g_.h - v_.origin[a]) / v_.spacing[a];
        const double mid_u = 0.5 * (u_of(a, prev.s) + u_of(a, p.s));
        push(s, normal(a, u, std::clamp(static_cast<int>(std::floor(mid_u)), 0, na - 2), p.d > 0));
      }
      prev = p;
      have_prev = true;
    };

    int k = klo_[a], i = 0;
    while (k <= khi_[a] || i < na) {
      if (k <= khi_[a] && (i >= na || ta[k].u <= i)) {
        if (ta[k].u == i) ++i;  // the vertex is this lattice plane
        emit({static_cast<double>(k), signed_value(vertex_params(a, k, ib, ic)), true});
        ++k;
      } else {
        idx[a] = std::min(i, na - 2), fr[a] = i - idx[a];
        double s = (v_.origin[a] + i * v_.spacing[a] - g_.origin[a]) / g_.h;
        // Keep the lattice plane between its neighbouring grid vertices (rounding).
        if (k > 0) s = std::max(s, static_cast<double>(k - 1));
        if (k < ng) s = std::min(s, static_cast<double>(k));
        emit({s, signed_value(idx, fr), false});
        ++i;
      }
    }
    if (have_prev && prev.d > 0) {
      // The volume box ends inside; the next grid vertex (outside the box) must stay outside.
      double s = prev.s;
      if (!prev.vertex && k < ng && s >= k) s = std::nextafter(static_cast<double>(k), -std::numeric_limits<double>::infinity());
      push(s, unit(a));
    }
  }

 private:
  static Vec3 unit(int a) {
    Vec3 e(0, 0, 0);
    e[a] = 1;
    return e;
  }
  double u_of(int a, double s) const { return (g_.origin[a] + s * g_.h - v_.origin[a]) / v_.spacing[a]; }

  // The canonical parameters of grid vertex (.., k along a, ib, ic): always built from the same
  // per-axis tables in x, y, z order, so all three lines through a vertex see the same value.
  struct Params {
    std::array<int, 3> idx;
    std::array<double, 3> fr;
  };
  Params vertex_params(int a, int k, int ib, int ic) const {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    Params p{};
    const AxisSample* s[3];
    s[a] = &tab_[a][k];
    s[b] = &tab_[b][ib];
    s[c] = &tab_[c][ic];
    for (int x = 0; x < 3; ++x) p.idx[x] = s[x]->i0, p.fr[x] = s[x]->f;
    return p;
  }
  double signed_value(const Params& p) const { return signed_value(p.idx, p.fr); }
  double signed_value(const std::array<int, 3>& idx, const std::array<double, 3>& fr) const {
    return sign_ * (trilinear(idx, fr) - iso_);
  }

  double trilinear(const std::array<int, 3>& i, const std::array<double, 3>& f) const {
    const std::size_t sx = 1, sy = std::size_t(v_.dims[0]), sz = sy * std::size_t(v_.dims[1]);
    const float* p = v_.values.data() + v_.index(i[0], i[1], i[2]);
    const double c00 = lerp(p[0], p[sx], f[0]), c10 = lerp(p[sy], p[sy + sx], f[0]);
    const double c01 = lerp(p[sz], p[sz + sx], f[0]), c11 = lerp(p[sz + sy], p[sz + sy + sx], f[0]);
    return lerp(lerp(c00, c10, f[1]), lerp(c01, c11, f[1]), f[2]);
  }

  // Central-difference gradient of the samples at lattice point (i, j, k), one-sided on the box.
  Vec3 sample_gradient(int i, int j, int k) const {
    const std::array<int, 3> p{i, j, k};
    Vec3 g;
    for (int a = 0; a < 3; ++a) {
      std::array<int, 3> lo = p, hi = p;
      lo[a] = std::max(0, p[a] - 1);
      hi[a] = std::min(v_.dims[a] - 1, p[a] + 1);
      g[a] = (double(v_.at(hi[0], hi[1], hi[2])) - double(v_.at(lo[0], lo[1], lo[2]))) /
             ((hi[a] - lo[a]) * v_.spacing[a]);
    }
    return g;
  }

  // Outward unit normal at sample coordinate u; `cell_a` is the cell of the linear piece along a
  // (for the exact-gradient fallback); `entering` picks the line direction as the last resort.
  Vec3 normal(int a, const std::array<double, 3>& u, int cell_a, bool entering) const {
    std::array<int, 3> i0{};
    std::array<double, 3> f{};
    for (int x = 0; x < 3; ++x) {
      i0[x] = std::clamp(static_cast<int>(std::floor(u[x])), 0, v_.dims[x] - 2);
      f[x] = std::clamp(u[x] - i0[x], 0.0, 1.0);
    }
    Vec3 g(0, 0, 0);
    for (int corner = 0; corner < 8; ++corner) {
      const int dx = corner & 1, dy = (corner >> 1) & 1, dz = (corner >> 2) & 1;
      const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
      if (w != 0) g += w * sample_gradient(i0[0] + dx, i0[1] + dy, i0[2] + dz);
    }
    double len = g.norm();
    if (!(len > 0) || !std::isfinite(len)) {
      // Exact gradient of the trilinear interpolant in the piece's cell.
      i0[a] = cell_a;
      f[a] = std::clamp(u[a] - cell_a, 0.0, 1.0);
      for (int x = 0; x < 3; ++x) {
        std::array<double, 3> f0 = f, f1 = f;
        f0[x] = 0;
        f1[x] = 1;
        g[x] = (trilinear(i0, f1) - trilinear(i0, f0)) / v_.spacing[x];
      }
      len = g.norm();
    }
    if (!(len > 0) || !std::isfinite(len)) return entering ? -unit(a) : unit(a);
    return g * (-sign_ / len);
  }

  const Volume& v_;
  const Grid& g_;
  double iso_, sign_;
  std::array<std::vector<AxisSample>, 3> tab_;
  std::array<std::vector<float>, 3> line_extreme_;
  std::array<int, 3> klo_{}, khi_{};
};

}  // namespace

TriDexel volume_dexels(const Volume& volume, double iso, const Grid& grid, bool inside_above, const TriDexel::Progress& progress) {
  check_volume(volume);
  if (!std::isfinite(iso)) throw Error(ExitCode::InvalidJob, "iso", "iso value must be finite");
  if (!(grid.h > 0) || !std::isfinite(grid.h) || grid.n[0] < 1 || grid.n[1] < 1 || grid.n[2] < 1)
    throw Error(ExitCode::InvalidJob, "grid", "grid needs a finite cell size > 0 and at least one vertex per axis");
  const VolumeDexels vd(volume, iso, grid, inside_above);
  TriDexel dexels(grid);
  for (int a = 0; a < 3; ++a)
    dexels.build_axis(a, [&](int ib, int ic, std::vector<Crossing>& out) { vd.fill(a, ib, ic, out); }, progress);
  return dexels;
}

}  // namespace meshprep
