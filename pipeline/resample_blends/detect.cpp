// Blend detection (Botsch & Kobbelt 2001a; Kobbelt & Botsch 2003 §4, made automatic): anisotropic
// vertices → strips of faces connected across non-feature edges where radius and κmin line agree
// → a spine walked along κmin from a seed, each rib a slab of the strip's vertices normal to the
// spine with its circle fitted from points and normals (fit.h) → boundary loops split into rims
// and ends by the spine's direction.
#include "pipeline/resample_blends/detect.h"

#include "pipeline/core/error.h"
#include "pipeline/core/parallel.h"
#include "pipeline/features.h"
#include "pipeline/resample_blends/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <unordered_set>
#include <utility>

namespace meshprep::blends {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// Everything the walk reads, by vertex index, plus scratch reused from blend to blend.
struct Field {
  const Mesh& mesh;
  std::vector<Vec3> pos, nrm, dmin;
  std::vector<double> kmax;
  std::vector<int> interior_of;  // blend whose interior the vertex is in (all faces in it, smooth), -1
};

class SpineWalker {
 public:
  explicit SpineWalker(const Field& f) : f_(f) {}

  // A listed blend's ribs: one per step along its line, in the planes normal to it (no walk
  // along κmin, which is unreliable where detection failed); ribs without a fit are left out.
  void walk_along(int blend_id, Blend& b, const ManualSpine& m) {
    build(blend_id, b, m.radius);
    b.spine.clear();
    if (grid_.empty()) return;
    const auto& P = m.points;
    std::vector<double> at(P.size(), 0);
    for (std::size_t i = 1; i < P.size(); ++i) at[i] = at[i - 1] + (P[i] - P[i - 1]).norm();
    const double L = at.back();
    const bool closed = (P.front() - P.back()).norm() <= 1e-9 * L;
    const std::size_t n = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(L / step_)));
    std::size_t seg = 0;
    for (std::size_t k = 0; k < (closed ? n : n + 1); ++k) {
      const double s = L * static_cast<double>(k) / static_cast<double>(n);
      while (seg + 2 < P.size() && at[seg + 1] < s) ++seg;
      const Vec3 t = (P[seg + 1] - P[seg]).normalized();
      const Vec3 c = P[seg] + (s - at[seg]) * t;
      BlendProfile rib_k;
      if (rib(c, t, rib_k, false)) b.spine.push_back(rib_k);
    }
    b.closed_spine = closed && b.spine.size() >= 3;
  }

  void walk(int blend_id, Blend& b) {
    build(blend_id, b);
    if (seed_ < 0) return;
    const Vec3 p = f_.pos[static_cast<std::size_t>(seed_)];
    const double k = f_.kmax[static_cast<std::size_t>(seed_)];
    const Vec3 c0 = p - f_.nrm[static_cast<std::size_t>(seed_)] / k;
    Vec3 t0 = f_.dmin[static_cast<std::size_t>(seed_)];
    if (!(t0.norm() > 0)) return;
    t0.normalize();
    BlendProfile first;
    if (!rib(c0, t0, first)) return;
    std::vector<BlendProfile> fwd{first}, bwd;
    b.closed_spine = run(fwd, first, step_);
    if (!b.closed_spine) {
      BlendProfile back = first;
      back.tangent = -first.tangent;
      bwd.push_back(back);
      run(bwd, back, step_);
      bwd.erase(bwd.begin());
    }
    b.spine.clear();
    for (auto it = bwd.rbegin(); it != bwd.rend(); ++it) {
      b.spine.push_back(*it);
      b.spine.back().tangent = -it->tangent;
    }
    b.spine.insert(b.spine.end(), fwd.begin(), fwd.end());
  }

 private:
  // Ribs one step apart until the strip ends, a fit fails, or the spine meets its first rib.
  bool run(std::vector<BlendProfile>& ribs, const BlendProfile& first, double s) {
    const std::size_t guard = vertices_ + 16;
    while (ribs.size() < guard) {
      const BlendProfile& last = ribs.back();
      const Vec3 d = first.centre - last.centre;
      const double along = OpenMesh::dot(d, last.tangent);
      if (ribs.size() >= 3 && along > 0 && along <= 1.5 * s && (d - along * last.tangent).norm() < 0.5 * s) return true;
      BlendProfile next;
      if (!rib(last.centre + s * last.tangent, last.tangent, next)) return false;
      if (OpenMesh::dot(next.centre - last.centre, last.tangent) < 0.25 * s) return false;  // stalled
      ribs.push_back(next);
    }
    return false;
  }

  // The rib through c with spine direction t: gather, fit, re-aim t along the mean κmin
  // direction, and fit again in the corrected plane (aim = false: t stays).
  bool rib(Vec3 c, Vec3 t, BlendProfile& out, bool aim = true) {
    CircleFit fit;
    for (int iter = 0; iter < (aim ? 3 : 1); ++iter) {
      gather_adaptive(c, t);
      if (in_.size() < 3 || (half_width_ > step_ && !ahead(c, t))) return false;
      fit = fit_rib_circle(f_.pos, f_.nrm, in_.data(), in_.size(), c, t);
      if (!fit.ok || std::abs(fit.radius) > 4 * r_est_ || (fit.centre - c).norm() > 2 * r_est_ + half_width_) return false;
      c = fit.centre;
      if (iter == 2 || !aim) break;
      Vec3 sum(0, 0, 0);
      for (int v : in_) {
        const Vec3& d = f_.dmin[static_cast<std::size_t>(v)];
        sum += OpenMesh::dot(d, t) >= 0 ? d : -d;
      }
      if (sum.norm() > 0) t = sum.normalized();
    }
    out.centre = fit.centre;
    out.tangent = t;
    out.radius = fit.radius;
    out.fit_rms = fit.rms;
    out.points = in_.size();
    out.opening_angle = opening(fit.centre, t);
    return true;
  }

  // The profile's angular extent: 2π minus the largest gap between the slab's points seen from
  // the centre; a gap under 45° means the cross-section closes.
  double opening(const Vec3& c, const Vec3& t) {
    Vec3 u, v;
    plane_basis(t, u, v);
    angles_.clear();
    for (int i : all_) {
      const Vec3 d = f_.pos[static_cast<std::size_t>(i)] - c;
      angles_.push_back(std::atan2(OpenMesh::dot(d, v), OpenMesh::dot(d, u)));
    }
    if (angles_.size() < 2) return 0;
    std::sort(angles_.begin(), angles_.end());
    double gap = angles_.front() + kTwoPi - angles_.back();
    for (std::size_t i = 1; i < angles_.size(); ++i) gap = std::max(gap, angles_[i] - angles_[i - 1]);
    return gap < std::numbers::pi / 4 ? kTwoPi : kTwoPi - gap;
  }

  // A widened slab past the strip's end still reaches back to its last ring: the walk is over
  // when no point of the slab lies ahead of (or level with) c.
  bool ahead(const Vec3& c, const Vec3& t) const {
    for (int v : in_)
      if (OpenMesh::dot(f_.pos[static_cast<std::size_t>(v)] - c, t) >= -0.5 * step_) return true;
    return false;
  }

  // The slab from step_ wide, doubled until it holds kMinRibPoints interior points (once widened:
  // some of them ahead) or reaches half the longest edge.
  void gather_adaptive(const Vec3& c, const Vec3& t) {
    for (half_width_ = step_;; half_width_ = std::min(2 * half_width_, max_half_width_)) {
      gather(c, t);
      if ((in_.size() >= kMinRibPoints && (half_width_ == step_ || ahead(c, t))) || half_width_ >= max_half_width_) break;
    }
    if (half_width_ == step_ || in_.empty()) return;
    // Widened: a spine direction off by δ shifts a point at distance s along it by s·δ in the rib
    // plane, so only the nearest ring (within one step of the closest point) is fitted.
    double nearest = INFINITY;
    for (int v : in_) nearest = std::min(nearest, std::abs(OpenMesh::dot(f_.pos[static_cast<std::size_t>(v)] - c, t)));
    std::size_t kept = 0;
    for (int v : in_)
      if (std::abs(OpenMesh::dot(f_.pos[static_cast<std::size_t>(v)] - c, t)) <= nearest + step_) in_[kept++] = v;
    in_.resize(kept);
  }

  // The blend's vertices within the slab |(p - c)·t| <= half_width_ near c (within `reach`),
  // in grid order. They are taken from a pool gathered from the grid for a wider slab, which
  // serves every later slab it contains: a rib's re-aimed planes and often the next rib's.
  void gather(const Vec3& c, const Vec3& t) {
    all_.clear();
    in_.clear();
    const double reach = 2 * r_est_ + 2 * half_width_;
    // A point within reach of c and half_width_ of the slab is within reach + |c - c0| of the
    // pool's centre c0 and within half_width_ + reach·|t - t0| + |c - c0| of its plane.
    const double dc = (c - pool_c_).norm(), tilt = (t - pool_t_).norm();
    if (!(pool_valid_ && reach + dc <= pool_reach_ && half_width_ + reach * tilt + dc <= pool_half_width_)) {
      pool_c_ = c;
      pool_t_ = t;
      pool_half_width_ = half_width_ + kPoolMargin * step_;
      pool_reach_ = reach + kPoolMargin * step_;
      fill_pool();
      pool_valid_ = true;
    }
    for (int v : pool_) {
      const Vec3 d = f_.pos[static_cast<std::size_t>(v)] - c;
      if (std::abs(OpenMesh::dot(d, t)) > half_width_ || d.norm() > reach) continue;
      all_.push_back(v);
      if (f_.interior_of[static_cast<std::size_t>(v)] == blend_) in_.push_back(v);
    }
  }

  // pool_: the vertices within pool_half_width_ of the plane (pool_c_, pool_t_) and pool_reach_
  // of pool_c_, in grid order.
  void fill_pool() {
    pool_.clear();
    const Vec3& c = pool_c_;
    const Vec3& t = pool_t_;
    const double reach = pool_reach_, half_width = pool_half_width_;
    std::int64_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = cell(c[k] - reach);
      hi[k] = cell(c[k] + reach);
    }
    auto test = [&](int v) {
      const Vec3 d = f_.pos[static_cast<std::size_t>(v)] - c;
      if (std::abs(OpenMesh::dot(d, t)) <= half_width && d.norm() <= reach) pool_.push_back(v);
    };
    const double cells = static_cast<double>(hi[0] - lo[0] + 1) * static_cast<double>(hi[1] - lo[1] + 1) *
                         static_cast<double>(hi[2] - lo[2] + 1);
    if (cells > static_cast<double>(grid_.size())) {  // a widened slab: scanning beats probing cells
      for (const auto& g : grid_) test(g.second);
      return;
    }
    // Only the cells the slab crosses: a cell whose centre is farther from the plane than half
    // its diagonal plus the half width holds no point of the slab. In a row of cells along z
    // those form one run of consecutive keys: one search per row, then a scan.
    const double cell_reach = half_width + 0.8661 * cell_;
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        // (centre - c)·t = a + z_centre·t[2] along the row.
        const double a = ((static_cast<double>(x) + 0.5) * cell_ - c[0]) * t[0] + ((static_cast<double>(y) + 0.5) * cell_ - c[1]) * t[1] -
                         c[2] * t[2];
        std::int64_t z0 = lo[2], z1 = hi[2];
        if (std::abs(t[2]) > 1e-12) {
          double e0 = (-cell_reach - a) / t[2], e1 = (cell_reach - a) / t[2];
          if (e0 > e1) std::swap(e0, e1);
          z0 = std::max(z0, static_cast<std::int64_t>(std::ceil(e0 / cell_ - 0.5)));
          z1 = std::min(z1, static_cast<std::int64_t>(std::floor(e1 / cell_ - 0.5)));
        } else if (std::abs(a) > cell_reach) {
          continue;
        }
        if (z0 > z1) continue;
        const std::uint64_t last = pack(x, y, z1);
        auto it = std::lower_bound(grid_.begin(), grid_.end(), std::pair<std::uint64_t, int>(pack(x, y, z0), -1));
        for (; it != grid_.end() && it->first <= last; ++it) test(it->second);
      }
  }

  // radius > 0: the radius is known (a listed blend), no seed is sought.
  void build(int blend_id, const Blend& b, double radius = 0) {
    blend_ = blend_id;
    vertices_ = b.vertices.size();
    grid_.clear();
    pool_valid_ = false;
    seed_ = -1;
    if (radius > 0) {
      r_est_ = radius;
    } else {
      radii_.clear();
      for (int v : b.vertices)
        if (f_.interior_of[static_cast<std::size_t>(v)] == blend_id) radii_.push_back(1 / std::abs(f_.kmax[static_cast<std::size_t>(v)]));
      if (radii_.empty()) return;
      auto mid = radii_.begin() + static_cast<std::ptrdiff_t>(radii_.size() / 2);
      std::nth_element(radii_.begin(), mid, radii_.end());
      r_est_ = *mid;
      for (int v : b.vertices)
        if (f_.interior_of[static_cast<std::size_t>(v)] == blend_id && 1 / std::abs(f_.kmax[static_cast<std::size_t>(v)]) == r_est_) {
          seed_ = v;
          break;
        }
    }
    if (b.faces.empty()) return;
    // CAD tessellations mix 50r slivers with short edges: a slab half as wide as the longest edge
    // swallows whole fillets, so there ribs start at half the median edge (at least r/4) and widen
    // only where a slab holds too few points (gather_adaptive). Regular meshes keep the
    // longest-edge slab, which always holds a full ring.
    lengths_.clear();
    for (int fi : b.faces)
      for (auto h : f_.mesh.fh_range(FaceHandle(fi))) lengths_.push_back(f_.mesh.calc_edge_length(h));
    auto med = lengths_.begin() + static_cast<std::ptrdiff_t>(lengths_.size() / 2);
    std::nth_element(lengths_.begin(), med, lengths_.end());
    max_half_width_ = 0.5 * *std::max_element(lengths_.begin(), lengths_.end());
    const double short_half = std::max(0.5 * *med, 0.25 * r_est_);
    step_ = max_half_width_ <= 4 * short_half ? max_half_width_ : short_half;
    // Cells of a quarter radius (not under the step): a slab one step thick crosses few of them.
    cell_ = std::max(0.25 * r_est_, step_);
    for (int v : b.vertices) {
      const Vec3& p = f_.pos[static_cast<std::size_t>(v)];
      grid_.emplace_back(pack(cell(p[0]), cell(p[1]), cell(p[2])), v);
    }
    std::sort(grid_.begin(), grid_.end());
  }

  std::int64_t cell(double x) const { return static_cast<std::int64_t>(std::floor(x / cell_)); }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::int64_t off = std::int64_t{1} << 20, mask = (std::int64_t{1} << 21) - 1;
    return (static_cast<std::uint64_t>((x + off) & mask) << 42) | (static_cast<std::uint64_t>((y + off) & mask) << 21) |
           static_cast<std::uint64_t>((z + off) & mask);
  }

  const Field& f_;
  int blend_ = -1, seed_ = -1;
  std::size_t vertices_ = 0;
  static constexpr std::size_t kMinRibPoints = 3;
  double r_est_ = 0, half_width_ = 0, max_half_width_ = 0, step_ = 0, cell_ = 1;
  std::vector<std::pair<std::uint64_t, int>> grid_;
  std::vector<int> all_, in_, pool_;
  // The pool's slab is wider than the one asked for by this many steps.
  static constexpr double kPoolMargin = 1.5;
  bool pool_valid_ = false;
  Vec3 pool_c_{0, 0, 0}, pool_t_{0, 0, 0};
  double pool_half_width_ = 0, pool_reach_ = 0;
  std::vector<double> angles_, radii_, lengths_;
};

// The tangent of the rib nearest to p, or zero without a spine. Near a blend's end (a fillet
// running into a sphere corner) dmin turns with the corner; the fitted spine does not.
Vec3 spine_direction(const Blend& b, const Vec3& p) {
  double best = INFINITY;
  Vec3 t(0, 0, 0);
  for (const BlendProfile& rib : b.spine) {
    const double d = (p - rib.centre).sqrnorm();
    if (d < best) best = d, t = rib.tangent;
  }
  return t;
}

// A run of across edges that does not span the profile (its chord under half the profile's
// chord 2|r| sin(opening/2) at the nearest rib) is a jog in a rim where the strip's rows step,
// not an end: it joins the rims on either side.
void bridge_jogs(const Field& f, const Blend& b, const std::vector<int>& loop, std::vector<std::uint8_t>& along) {
  const std::size_t n = loop.size();
  if (b.spine.empty() || n == 0) return;
  std::size_t start = 0;
  while (start < n && !along[start]) ++start;
  if (start == n) return;
  for (std::size_t k = 1; k <= n; ++k) {
    const std::size_t i = (start + k) % n;
    if (along[i]) continue;
    std::size_t len = 0;
    while (len < n && !along[(i + len) % n]) ++len;
    const Vec3& p = f.pos[static_cast<std::size_t>(loop[i])];
    const Vec3& q = f.pos[static_cast<std::size_t>(loop[(i + len) % n])];
    double best = INFINITY, chord = 0;
    for (const BlendProfile& rib : b.spine) {
      const double d = (0.5 * (p + q) - rib.centre).sqrnorm();
      if (d < best) best = d, chord = 2 * std::abs(rib.radius) * std::sin(0.5 * std::min(rib.opening_angle, std::numbers::pi));
    }
    if ((q - p).norm() < 0.5 * chord)
      for (std::size_t j = 0; j < len; ++j) along[(i + j) % n] = 1;
    k += len;
  }
}

// Boundary loops of the strip (halfedges of its faces whose opposite face is elsewhere), then
// runs of loop edges along the spine (κmin without one) are rims, the rest ends.
void boundary(const Mesh& mesh, const Field& f, const std::vector<int>& face_blend, int id, Blend& b) {
  b.boundary_loops = boundary_loops(mesh, b.faces, [&](FaceHandle o) { return face_blend[static_cast<std::size_t>(o.idx())] == id; });
  for (const auto& loop : b.boundary_loops) {
    const std::size_t n = loop.size();
    std::vector<std::uint8_t> along(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto a = static_cast<std::size_t>(loop[i]), c = static_cast<std::size_t>(loop[(i + 1) % n]);
      const Vec3 e = (f.pos[c] - f.pos[a]).normalized();
      Vec3 d = spine_direction(b, 0.5 * (f.pos[a] + f.pos[c]));
      if (!(d.norm() > 0)) d = f.dmin[a] + (OpenMesh::dot(f.dmin[a], f.dmin[c]) >= 0 ? f.dmin[c] : -f.dmin[c]);
      along[i] = d.norm() > 0 && std::abs(OpenMesh::dot(e, d.normalized())) > std::sqrt(0.5);
    }
    bridge_jogs(f, b, loop, along);
    for (std::size_t i = 0; i < n; ++i) b.end_edges += !along[i];
    std::size_t start = 0;
    while (start < n && along[start]) ++start;
    if (start == n) {  // all along: the loop is one rim
      b.rims.push_back(loop);
      continue;
    }
    std::vector<int> run;
    for (std::size_t k = 1; k <= n; ++k) {
      const std::size_t i = (start + k) % n;
      if (along[i]) {
        if (run.empty()) run.push_back(loop[i]);
        run.push_back(loop[(i + 1) % n]);
      } else if (!run.empty()) {
        b.rims.push_back(std::move(run));
        run.clear();
      }
    }
    if (!run.empty()) b.rims.push_back(std::move(run));
  }
}

// Interior vertices: smooth, every face in the blend (their normals are the strip's own).
void mark_interior(const Mesh& mesh, const std::vector<std::uint8_t>& cls, const std::vector<int>& face_blend, int id,
                   Field& f, const Blend& b) {
  for (int v : b.vertices) {
    const VertexHandle vh(v);
    if (cls[static_cast<std::size_t>(v)] != static_cast<std::uint8_t>(VertexClass::Smooth) || mesh.is_boundary(vh)) continue;
    bool all = true;
    for (auto fh : mesh.vf_range(vh)) all = all && face_blend[static_cast<std::size_t>(fh.idx())] == id;
    if (all) f.interior_of[static_cast<std::size_t>(v)] = id;
  }
}

void summarise(Blend& b) {
  b.radius = b.radius_min = b.radius_max = b.fit_rms_max = 0;
  b.closed_profile = false;
  if (b.spine.empty()) return;
  std::vector<double> r;
  std::size_t closed = 0;
  for (const auto& p : b.spine) {
    r.push_back(std::abs(p.radius));
    closed += p.opening_angle == kTwoPi;
    b.fit_rms_max = std::max(b.fit_rms_max, p.fit_rms);
  }
  std::sort(r.begin(), r.end());
  b.radius = r[r.size() / 2];
  b.radius_min = r.front();
  b.radius_max = r.back();
  b.closed_profile = 2 * closed > b.spine.size();
}

// Tangent rims: the curvature fit smears κ over the rim's 2-ring, so the strip found from
// anisotropic vertices stops a ring short of where the fillet meets its plane. Faces next to the
// strip (not across a feature, in no other blend) join while all their vertices lie on the
// nearest rib's fitted circle; returns whether any joined.
// Whether p lies on the nearest rib's fitted circle (to 1e-3 of the radius plus three fit RMS, or
// to `tol` when given).
bool on_profile(const Blend& b, const Vec3& p, double tol = -1) {
  double best = INFINITY, dev = INFINITY;
  for (const BlendProfile& rib : b.spine) {
    const Vec3 d = p - rib.centre;
    const double along = std::abs(OpenMesh::dot(d, rib.tangent));
    if (along >= best) continue;
    best = along;
    dev = std::abs((d - OpenMesh::dot(d, rib.tangent) * rib.tangent).norm() - std::abs(rib.radius));
  }
  return dev <= (tol >= 0 ? tol : 1e-3 * b.radius + 3 * b.fit_rms_max);
}

// A listed blend's faces with a vertex off its fitted profile by more than 0.5% of the radius
// leave it (a neighbour's row that faced the line closely enough, which also inflates the fits'
// residuals); returns whether any left. Its vertex list and interior marks
// are taken anew.
bool prune_off_profile(const Mesh& mesh, Field& f, std::vector<int>& face_blend, int id, Blend& b) {
  if (b.spine.empty()) return false;
  std::vector<int> kept;
  for (int fi : b.faces) {
    bool on = true;
    for (auto v : mesh.fv_range(FaceHandle(fi))) on = on && on_profile(b, f.pos[static_cast<std::size_t>(v.idx())], 5e-3 * b.radius);
    if (on) kept.push_back(fi);
    else face_blend[static_cast<std::size_t>(fi)] = -1;
  }
  if (kept.size() == b.faces.size() || kept.empty()) return false;
  b.faces = std::move(kept);
  for (int v : b.vertices)
    if (f.interior_of[static_cast<std::size_t>(v)] == id) f.interior_of[static_cast<std::size_t>(v)] = -1;
  b.vertices.clear();
  for (int fi : b.faces)
    for (auto v : mesh.fv_range(FaceHandle(fi))) b.vertices.push_back(v.idx());
  std::sort(b.vertices.begin(), b.vertices.end());
  b.vertices.erase(std::unique(b.vertices.begin(), b.vertices.end()), b.vertices.end());
  return true;
}

bool grow_rims(const Mesh& mesh, const Field& f, const OpenMesh::EPropHandleT<bool>& feature, std::vector<int>& face_blend,
               int id, Blend& b) {
  if (b.spine.empty()) return false;
  bool grew = false;
  const std::size_t n = b.faces.size();
  for (std::size_t i = 0; i < n; ++i)
    for (auto hh : mesh.fh_range(FaceHandle(b.faces[i]))) {
      const FaceHandle o = mesh.opposite_face_handle(hh);
      if (!o.is_valid() || mesh.property(feature, mesh.edge_handle(hh)) || face_blend[static_cast<std::size_t>(o.idx())] >= 0) continue;  // free or in a dropped strip (-2)
      bool ok = true;
      for (auto v : mesh.fv_range(o)) ok = ok && on_profile(b, f.pos[static_cast<std::size_t>(v.idx())]);
      if (!ok) continue;
      face_blend[static_cast<std::size_t>(o.idx())] = id;
      b.faces.push_back(o.idx());
      grew = true;
    }
  return grew;
}

// A listed blend's faces: every vertex within 25% of the radius from the line, off it nearly
// at right angles (within the line's span), its normal along the radial direction (within 10°);
// connected across non-feature edges; the largest such patch.
std::vector<int> manual_faces(const Mesh& mesh, const Field& f, const OpenMesh::EPropHandleT<bool>& feature, const ManualSpine& m) {
  const auto& P = m.points;
  const double r = m.radius;
  Vec3 lo = P[0], hi = P[0];
  for (const Vec3& p : P) lo.minimize(p), hi.maximize(p);
  lo -= Vec3(1.5 * r, 1.5 * r, 1.5 * r);
  hi += Vec3(1.5 * r, 1.5 * r, 1.5 * r);
  const std::size_t nv = f.pos.size();
  // Tight on the normal, loose on the distance (the user's radius is a round figure): a point on
  // a neighbouring plane a step off the rim is at nearly the radius but faces away from the line.
  // The rims' own vertices (normals averaged with the neighbours) come back by grow_rims.
  const double min_cos = std::cos(std::numbers::pi / 18);
  std::vector<std::uint8_t> ok(nv, 0);
  parallel_for_each_index(nv, [&](std::size_t i) {
    const Vec3& x = f.pos[i];
    for (int k = 0; k < 3; ++k)
      if (x[k] < lo[k] || x[k] > hi[k]) return;
    double best = INFINITY;
    Vec3 q(0, 0, 0), t(0, 0, 0);
    for (std::size_t j = 0; j + 1 < P.size(); ++j) {
      const Vec3 e = P[j + 1] - P[j];
      const double w_line = OpenMesh::dot(x - P[j], e) / e.sqrnorm();
      // Past the line's own ends is no part of it (a corner or the next fillet there).
      if ((j == 0 && w_line < 0) || (j + 2 == P.size() && w_line > 1)) continue;
      const double w = std::clamp(w_line, 0.0, 1.0);
      const Vec3 y = P[j] + w * e;
      const double d = (x - y).norm();
      if (d < best) best = d, q = y, t = e.normalized();
    }
    if (!(best > 0) || std::abs(best - r) > 0.25 * r) return;
    const Vec3 u = (x - q) / best;
    ok[i] = std::abs(OpenMesh::dot(u, t)) <= 0.3 && std::abs(OpenMesh::dot(f.nrm[i], u)) >= min_cos;
  });
  std::vector<std::uint8_t> in(mesh.n_faces(), 0);
  for (auto fh : mesh.faces()) {
    bool all = true;
    for (auto v : mesh.fv_range(fh)) all = all && ok[static_cast<std::size_t>(v.idx())];
    in[static_cast<std::size_t>(fh.idx())] = all;
  }
  std::vector<int> best, comp, stack;
  for (std::size_t s0 = 0; s0 < in.size(); ++s0) {
    if (in[s0] != 1) continue;
    comp.clear();
    stack.assign(1, static_cast<int>(s0));
    in[s0] = 2;
    while (!stack.empty()) {
      const int fi = stack.back();
      stack.pop_back();
      comp.push_back(fi);
      for (auto hh : mesh.fh_range(FaceHandle(fi))) {
        const FaceHandle o = mesh.opposite_face_handle(hh);
        if (!o.is_valid() || mesh.property(feature, mesh.edge_handle(hh)) || in[static_cast<std::size_t>(o.idx())] != 1) continue;
        in[static_cast<std::size_t>(o.idx())] = 2;
        stack.push_back(o.idx());
      }
    }
    if (comp.size() > best.size()) best = comp;
  }
  return best;
}

}  // namespace

std::vector<std::vector<int>> boundary_loops(const Mesh& mesh, const std::vector<int>& faces,
                                             const std::function<bool(FaceHandle)>& inside) {
  auto is_border = [&](HalfedgeHandle h) {
    const FaceHandle o = mesh.opposite_face_handle(h);
    return !o.is_valid() || !inside(o);
  };
  std::vector<std::vector<int>> loops;
  std::unordered_set<int> seen;
  for (int fi : faces)
    for (auto h0 : mesh.fh_range(FaceHandle(fi))) {
      if (seen.count(h0.idx()) || !is_border(h0)) continue;
      std::vector<int> loop;
      HalfedgeHandle h = h0;
      do {
        seen.insert(h.idx());
        loop.push_back(mesh.from_vertex_handle(h).idx());
        HalfedgeHandle n = mesh.next_halfedge_handle(h);
        for (std::size_t guard = 0; !is_border(n) && guard < 1024; ++guard) n = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(n));
        h = n;
      } while (h != h0 && !seen.count(h.idx()) && loop.size() <= 4 * faces.size());
      loops.push_back(std::move(loop));
    }
  return loops;
}

std::vector<Blend> detect_blends(const Mesh& mesh, const BlendDetectParams& params) {
  return detect_blends(mesh, params, angle_weighted_normals(mesh));
}

std::vector<Blend> detect_blends(const Mesh& mesh, const BlendDetectParams& params, std::vector<Vec3> normals,
                                 const std::vector<ManualSpine>& manual) {
  const FeatureHandles h = find_feature_properties(mesh);
  std::string missing;
  if (!h.edge_feature.is_valid()) missing += " e:feature";
  if (!h.vertex_class.is_valid()) missing += " v:class";
  if (!h.kmin.is_valid() || !h.kmax.is_valid() || !h.dmin.is_valid() || !h.dmax.is_valid()) missing += " v:kmin/v:kmax/v:dmin/v:dmax";
  if (!missing.empty())
    throw Error(ExitCode::InvalidInput, "resample_blends",
                "blend detection needs the features stage with curvature first; missing mesh properties:" + missing);
  const double max_r = params.max_radius > 0 ? params.max_radius : params.max_radius_rel * bbox_diagonal(mesh);
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();

  Field f{mesh, {}, std::move(normals), mesh.property(h.dmin).data_vector(), mesh.property(h.kmax).data_vector(),
          std::vector<int>(nv, -1)};
  f.pos.resize(nv);
  const auto& kmin = mesh.property(h.kmin).data_vector();
  const auto& cls = mesh.property(h.vertex_class).data_vector();
  std::vector<std::uint8_t> cand(nv);
  parallel_for_each_index(nv, [&](std::size_t i) {
    f.pos[i] = mesh.point(VertexHandle(static_cast<int>(i)));
    const double a = std::abs(f.kmax[i]);
    cand[i] = cls[i] != static_cast<std::uint8_t>(VertexClass::Corner) && a > 0 && 1 / a <= max_r &&
              std::abs(kmin[i]) <= params.anisotropy * a && !mesh.status(VertexHandle(static_cast<int>(i))).deleted();
  });
  // A face joins when every smooth vertex of it is a candidate and one is; feature vertices are
  // neutral (their curvature belongs to one sector only), corners end strips.
  std::vector<int> face_blend(nf, -1);
  std::vector<std::uint8_t> in(nf);
  parallel_for_each_index(nf, [&](std::size_t i) {
    const FaceHandle fh(static_cast<int>(i));
    if (mesh.status(fh).deleted()) return;
    bool any = false, ok = true;
    for (auto v : mesh.fv_range(fh)) {
      const auto vi = static_cast<std::size_t>(v.idx());
      if (cls[vi] == static_cast<std::uint8_t>(VertexClass::Corner)) ok = false;
      else if (cls[vi] == static_cast<std::uint8_t>(VertexClass::Smooth)) ok = ok && cand[vi], any = any || cand[vi];
    }
    in[i] = ok && any;
  });

  // Fillets that touch (a fillet running into a wider one, a chain of rounds) are separate
  // blends: an edge is crossed only while its smooth end vertices agree in radius and in the
  // κmin line (dmin's sign is arbitrary). Feature vertices are neutral, as above.
  // Only deep vertices (smooth, every neighbour a smooth candidate) judge radii: next to the
  // tangent rims the curvature fit smears κ (1/|κmax| up to 2r there), which would fray the strip.
  std::vector<std::uint8_t> deep(nv);
  parallel_for_each_index(nv, [&](std::size_t i) {
    if (!cand[i] || cls[i] != static_cast<std::uint8_t>(VertexClass::Smooth)) return;
    bool all = true;
    for (auto w : mesh.vv_range(VertexHandle(static_cast<int>(i)))) {
      const auto wi = static_cast<std::size_t>(w.idx());
      all = all && cand[wi] && cls[wi] == static_cast<std::uint8_t>(VertexClass::Smooth);
    }
    deep[i] = all;
  });
  const double cos_dir = std::cos(params.split_angle_deg * std::numbers::pi / 180);
  auto coherent = [&](int a, int c) {
    const auto ia = static_cast<std::size_t>(a), ic = static_cast<std::size_t>(c);
    if (cls[ia] != static_cast<std::uint8_t>(VertexClass::Smooth) || cls[ic] != static_cast<std::uint8_t>(VertexClass::Smooth)) return true;
    const double ra = 1 / std::abs(f.kmax[ia]), rc = 1 / std::abs(f.kmax[ic]);
    if (deep[ia] && deep[ic] && std::abs(ra - rc) > params.split_radius_rel * std::max(ra, rc)) return false;
    const double la = f.dmin[ia].norm(), lc = f.dmin[ic].norm();
    return !(la > 0 && lc > 0) || std::abs(OpenMesh::dot(f.dmin[ia], f.dmin[ic])) >= cos_dir * la * lc;
  };
  std::vector<Blend> blends;
  std::vector<int> stack;
  std::vector<int> vmark(nv, -1);
  for (std::size_t s = 0; s < nf; ++s) {
    if (!in[s] || face_blend[s] >= 0) continue;
    const int id = static_cast<int>(blends.size());
    Blend b;
    stack.assign(1, static_cast<int>(s));
    face_blend[s] = id;
    while (!stack.empty()) {
      const int fi = stack.back();
      stack.pop_back();
      b.faces.push_back(fi);
      for (auto hh : mesh.fh_range(FaceHandle(fi))) {
        const FaceHandle o = mesh.opposite_face_handle(hh);
        if (!o.is_valid() || mesh.property(h.edge_feature, mesh.edge_handle(hh))) continue;
        if (!coherent(mesh.from_vertex_handle(hh).idx(), mesh.to_vertex_handle(hh).idx())) continue;
        const auto oi = static_cast<std::size_t>(o.idx());
        if (in[oi] && face_blend[oi] < 0) face_blend[oi] = id, stack.push_back(o.idx());
      }
    }
    if (b.faces.size() < params.min_faces) {
      for (int fi : b.faces) face_blend[static_cast<std::size_t>(fi)] = -2, in[static_cast<std::size_t>(fi)] = 0;
      continue;
    }
    for (int fi : b.faces)
      for (auto v : mesh.fv_range(FaceHandle(fi)))
        if (vmark[static_cast<std::size_t>(v.idx())] != id) vmark[static_cast<std::size_t>(v.idx())] = id, b.vertices.push_back(v.idx());
    blends.push_back(std::move(b));
  }
  // Listed blends take their faces; the detected strips they overlap give way whole.
  if (!manual.empty()) {
    std::vector<std::uint8_t> gives_way(blends.size(), 0);
    std::vector<Blend> listed(manual.size());
    for (std::size_t mi = 0; mi < manual.size(); ++mi) {
      listed[mi].manual = static_cast<int>(mi);
      listed[mi].faces = manual_faces(mesh, f, h.edge_feature, manual[mi]);
      for (int fi : listed[mi].faces)
        if (const int o = face_blend[static_cast<std::size_t>(fi)]; o >= 0) gives_way[static_cast<std::size_t>(o)] = 1;
    }
    std::vector<Blend> kept;
    for (std::size_t bi = 0; bi < blends.size(); ++bi)
      if (!gives_way[bi]) kept.push_back(std::move(blends[bi]));
    for (Blend& b : listed) kept.push_back(std::move(b));
    blends = std::move(kept);
    std::replace_if(face_blend.begin(), face_blend.end(), [](int v) { return v >= 0; }, -1);
    std::fill(vmark.begin(), vmark.end(), -1);
    for (std::size_t bi = 0; bi < blends.size(); ++bi) {
      Blend& b = blends[bi];
      const int id = static_cast<int>(bi);
      std::vector<int> own;  // a face two listed blends claim stays with the first
      for (int fi : b.faces)
        if (face_blend[static_cast<std::size_t>(fi)] < 0) face_blend[static_cast<std::size_t>(fi)] = id, own.push_back(fi);
      b.faces = std::move(own);
      b.vertices.clear();
      for (int fi : b.faces)
        for (auto v : mesh.fv_range(FaceHandle(fi)))
          if (vmark[static_cast<std::size_t>(v.idx())] != id) vmark[static_cast<std::size_t>(v.idx())] = id, b.vertices.push_back(v.idx());
    }
  }
  SpineWalker walker(f);
  for (std::size_t bi = 0; bi < blends.size(); ++bi) {
    Blend& b = blends[bi];
    const int id = static_cast<int>(bi);
    if (b.faces.empty()) continue;
    // A listed blend's first selection is loose (the user's radius is approximate): faces off the
    // profile its ribs fit leave, and the ribs are fitted again.
    for (int prune = 0; b.manual >= 0 && prune < 3; ++prune) {
      mark_interior(mesh, cls, face_blend, id, f, b);
      walker.walk_along(id, b, manual[static_cast<std::size_t>(b.manual)]);
      summarise(b);
      if (!prune_off_profile(mesh, f, face_blend, id, b)) break;
    }
    for (int pass = 0; pass < 12; ++pass) {
      mark_interior(mesh, cls, face_blend, id, f, b);
      if (b.manual >= 0) walker.walk_along(id, b, manual[static_cast<std::size_t>(b.manual)]);
      else walker.walk(id, b);
      summarise(b);
      if (pass == 11 || !grow_rims(mesh, f, h.edge_feature, face_blend, id, b)) break;
      for (int fi : b.faces)
        for (auto v : mesh.fv_range(FaceHandle(fi)))
          if (vmark[static_cast<std::size_t>(v.idx())] != id) vmark[static_cast<std::size_t>(v.idx())] = id, b.vertices.push_back(v.idx());
    }
    boundary(mesh, f, face_blend, id, b);
  }
  // A strip on which no rib fits a circle (a row of CAD slivers along a rim, a few faces where
  // fillets meet) is not a blend.
  // Listed blends stay (the stage reports what was not found).
  blends.erase(std::remove_if(blends.begin(), blends.end(), [](const Blend& b) { return b.spine.empty() && b.manual < 0; }),
               blends.end());
  return blends;
}

}  // namespace meshprep::blends
