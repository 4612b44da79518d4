// Profile replacement around the fishbones (replace.h): end chains onto the new profile, the new
// feature lines, and the vertex blends between replaced fillets.
#include "pipeline/resample_blends/replace.h"

#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>

namespace meshprep::blends {
namespace {

std::uint64_t undirected_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// The planes a replaced profile's neighbourhood is projected onto, and the rounding radius.
std::vector<Plane> target_planes(const NewProfile& p, const ProfileTarget& t) {
  if (t.mode == ProfileMode::Chamfer) return {p.chamfer};
  return {p.plane0, p.plane1};
}
double target_radius(const ProfileTarget& t) { return t.mode == ProfileMode::Radius ? t.radius : 0; }

// Ray parameters from c towards x to the two planes (INFINITY when the ray runs away from one).
void plane_hits(const Vec3& c, const Vec3& x, const Plane& a, const Plane& b, double& ta, double& tb) {
  const Vec3 u = x - c;
  const double na = OpenMesh::dot(a.n, u), nb = OpenMesh::dot(b.n, u);
  ta = na > 0 ? (a.d - OpenMesh::dot(a.n, c)) / na : INFINITY;
  tb = nb > 0 ? (b.d - OpenMesh::dot(b.n, c)) / nb : INFINITY;
}

// The point of the planes' intersection line nearest x.
Vec3 nearest_on_crease(const NewProfile& p, const Vec3& x) {
  const Vec3 &a = p.plane0.n, &b = p.plane1.n;
  const double ab = OpenMesh::dot(a, b), det = 1 - ab * ab;
  const double ra = OpenMesh::dot(a, x) - p.plane0.d, rb = OpenMesh::dot(b, x) - p.plane1.d;
  // x - (la a + lb b) on both planes: [1 ab; ab 1] (la, lb) = (ra, rb).
  const double la = (ra - ab * rb) / det, lb = (rb - ab * ra) / det;
  return x - la * a - lb * b;
}

Vec3 spine_centre(const Spine& spine, const Vec3& x) {
  Vec3 c, t;
  double r;
  spine.at(spine.param(x), c, t, r);
  return c;
}

// Where an end chain's vertex is projected from: the spine's centre level with it, moved into
// the end's own plane when the faces beyond the end are one plane (a fillet running into a flat
// side), so the end stays in that plane.
Vec3 projection_centre(const Spine& spine, const Vec3& x, const Plane* end_plane) {
  Vec3 c = spine_centre(spine, x);
  if (end_plane) c -= (OpenMesh::dot(end_plane->n, c) - end_plane->d) * end_plane->n;
  return c;
}

// Sharp: the vertex of `chain` on the crease, splitting the edge that crosses it (-1: none).
int crease_vertex(Mesh& mesh, const Spine& spine, std::vector<int>& chain, const NewProfile& p, const FeatureHandles& fh,
                  const Plane* end_plane) {
  // side < 0: plane 0 is hit first; > 0: plane 1; 0: both at once (on the crease).
  auto side = [&](const Vec3& x) {
    double t0, t1;
    plane_hits(projection_centre(spine, x, end_plane), x, p.plane0, p.plane1, t0, t1);
    if (std::abs(t0 - t1) <= 1e-9 * std::max(1.0, std::min(t0, t1))) return 0;
    return t0 < t1 ? -1 : 1;
  };
  for (std::size_t i = 1; i + 1 < chain.size(); ++i)
    if (side(mesh.point(VertexHandle(chain[i]))) == 0) return chain[i];
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    const Vec3 a = mesh.point(VertexHandle(chain[i])), b = mesh.point(VertexHandle(chain[i + 1]));
    if (!(side(a) < 0 && side(b) > 0)) continue;
    double lo = 0, hi = 1;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (side(a + mid * (b - a)) < 0 ? lo : hi) = mid;
    }
    // Near an inner vertex (a profile sampled through the bisector, up to rounding): that vertex,
    // moved onto the crease by move_ends, rather than a sliver beside it.
    if (lo < 0.1 && i > 0) return chain[i];
    if (lo > 0.9 && i + 2 < chain.size()) return chain[i + 1];
    const VertexHandle w = split_edge_at(mesh, VertexHandle(chain[i]), VertexHandle(chain[i + 1]), a + (0.5 * (lo + hi)) * (b - a), fh);
    chain.insert(chain.begin() + static_cast<std::ptrdiff_t>(i + 1), w.idx());
    return w.idx();
  }
  return -1;
}

void set_class(Mesh& mesh, const FeatureHandles& fh, VertexHandle v, VertexClass c) {
  if (fh.vertex_class.is_valid()) mesh.property(fh.vertex_class, v) = static_cast<std::uint8_t>(c);
}

void set_feature(Mesh& mesh, const FeatureHandles& fh, VertexHandle a, VertexHandle b, int line) {
  const HalfedgeHandle h = mesh.find_halfedge(a, b);
  if (!h.is_valid()) return;
  const EdgeHandle e = mesh.edge_handle(h);
  if (fh.edge_feature.is_valid()) mesh.property(fh.edge_feature, e) = true;
  if (fh.edge_line.is_valid()) mesh.property(fh.edge_line, e) = line;
  for (VertexHandle v : {a, b})
    if (fh.vertex_class.is_valid() && mesh.property(fh.vertex_class, v) == static_cast<std::uint8_t>(VertexClass::Smooth))
      set_class(mesh, fh, v, VertexClass::Line);
}

}  // namespace

std::vector<Vec3> outside_face_normals(const Mesh& mesh, const std::vector<int>& chain, bool closed,
                                       const OpenMesh::FPropHandleT<int>& work, int id) {
  std::vector<Vec3> out;
  const std::size_t n = chain.size(), segs = closed ? n : n - 1;
  for (std::size_t k = 0; k < segs; ++k) {
    const HalfedgeHandle h = mesh.find_halfedge(VertexHandle(chain[k]), VertexHandle(chain[(k + 1) % n]));
    Vec3 normal(0, 0, 0);
    if (h.is_valid())
      for (const FaceHandle f : {FaceHandle(mesh.face_handle(h)), FaceHandle(mesh.opposite_face_handle(h))})
        if (f.is_valid() && mesh.property(work, f) != id) normal = mesh.calc_face_normal(f);
    out.push_back(normal);
  }
  return out;
}

// One plane: normals within 1°, every chain vertex on it to 1e-9 of the chain's length.
bool end_plane_of(const Mesh& mesh, const std::vector<int>& chain, const OpenMesh::FPropHandleT<int>& work, int id, Plane& out) {
  if (chain.size() < 2) return false;
  const std::vector<Vec3> normals = outside_face_normals(mesh, chain, false, work, id);
  Vec3 n(0, 0, 0);
  double length = 0;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    if (!(normals[k].norm() > 0) || OpenMesh::dot(normals[k], normals[0]) < std::cos(std::numbers::pi / 180)) return false;
    n += normals[k];
    length += (mesh.point(VertexHandle(chain[k + 1])) - mesh.point(VertexHandle(chain[k]))).norm();
  }
  out.n = n.normalized();
  out.d = OpenMesh::dot(out.n, mesh.point(VertexHandle(chain[0])));
  for (int v : chain)
    if (std::abs(OpenMesh::dot(out.n, mesh.point(VertexHandle(v))) - out.d) > 1e-9 * std::max(1.0, length)) return false;
  return true;
}

std::size_t grow_to_radius(Mesh& mesh, Blend& b, const NewProfile& mid, double radius, const OpenMesh::FPropHandleT<int>& work, int id,
                           const FeatureHandles& fh) {
  const double tau = radius * std::tan(0.5 * mid.turn());
  Vec3 dir = OpenMesh::cross(mid.plane0.n, mid.plane1.n);
  if (!(dir.norm() > 0)) return 0;
  dir.normalize();
  const double tol = 1e-6 * std::max(radius, b.radius);
  auto on_planes = [&](const Vec3& x) {
    return std::abs(OpenMesh::dot(mid.plane0.n, x) - mid.plane0.d) <= tol || std::abs(OpenMesh::dot(mid.plane1.n, x) - mid.plane1.d) <= tol;
  };
  auto reach = [&](const Vec3& x) {  // distance from the corner line
    const Vec3 d = x - mid.corner;
    return (d - OpenMesh::dot(d, dir) * dir).norm();
  };
  std::size_t joined = 0;
  for (int pass = 0; pass < 256; ++pass) {
    const std::size_t n = b.faces.size(), before = joined;
    for (std::size_t i = 0; i < n; ++i)
      for (auto h : mesh.fh_range(FaceHandle(b.faces[i]))) {
        const FaceHandle o = mesh.opposite_face_handle(h);
        if (!o.is_valid() || mesh.property(work, o) != -1) continue;
        if (fh.edge_feature.is_valid() && mesh.property(fh.edge_feature, mesh.edge_handle(h))) continue;
        bool planar = true;
        double nearest = INFINITY;
        for (auto v : mesh.fv_range(o)) {
          planar = planar && on_planes(mesh.point(v));
          nearest = std::min(nearest, reach(mesh.point(v)));
        }
        if (!planar || !(nearest < tau * (1 - 1e-9))) continue;
        mesh.property(work, o) = id;  // joins now: never twice
        b.faces.push_back(o.idx());
        ++joined;
      }
    if (joined == before) break;
  }
  return joined;
}

VertexHandle split_edge_at(Mesh& mesh, VertexHandle u, VertexHandle v, const Vec3& x, const FeatureHandles& fh) {
  const HalfedgeHandle h = mesh.find_halfedge(u, v);
  const bool feature = fh.edge_feature.is_valid() && mesh.property(fh.edge_feature, mesh.edge_handle(h));
  const VertexHandle w = mesh.add_vertex(x);
  mesh.split_copy(mesh.edge_handle(h), w);
  if (fh.vertex_class.is_valid())
    mesh.property(fh.vertex_class, w) = static_cast<std::uint8_t>(feature ? VertexClass::Line : VertexClass::Smooth);
  for (auto e : mesh.ve_range(w)) {
    const HalfedgeHandle eh = mesh.halfedge_handle(e, 0);
    const VertexHandle o = mesh.to_vertex_handle(eh) == w ? mesh.from_vertex_handle(eh) : mesh.to_vertex_handle(eh);
    if (o == u || o == v) continue;  // a half of the split edge keeps its flags
    if (fh.edge_feature.is_valid()) mesh.property(fh.edge_feature, e) = false;
    if (fh.edge_line.is_valid()) mesh.property(fh.edge_line, e) = -1;
  }
  return w;
}

void move_ends(Mesh& mesh, const Spine& spine, BlendFrame& frame, const ProfileTarget& target, ReplacedEnds& ends,
               const FeatureHandles& fh, const OpenMesh::FPropHandleT<int>& work, int id) {
  std::vector<int>* chains[2] = {&frame.end0, &frame.end1};
  for (int e = 0; e < 2; ++e) {
    std::vector<int>& chain = *chains[e];
    const NewProfile& p = ends.profile[e];
    Plane end;
    const Plane* end_plane = end_plane_of(mesh, chain, work, id, end) ? &end : nullptr;
    if (target.mode == ProfileMode::Sharp) frame.end_crease[e] = crease_vertex(mesh, spine, chain, p, fh, end_plane);
    const std::vector<Plane> planes = target_planes(p, target);
    const double radius = target_radius(target);
    for (std::size_t k = 1; k + 1 < chain.size(); ++k) {
      const VertexHandle v(chain[k]);
      const Vec3 x = mesh.point(v);
      ends.moved.emplace_back(v.idx(), x);
      Vec3 to;
      if (chain[k] != frame.end_crease[e]) {
        // Radius: from the new arc's centre line (the old centre is out of reach of a larger one).
        Vec3 from = projection_centre(spine, x, end_plane);
        if (target.mode == ProfileMode::Radius) {
          Vec3 c, t;
          double r;
          spine.at(spine.param(x), c, t, r);
          from = p.arc_centre() + OpenMesh::dot(x - p.arc_centre(), t) * t;
          if (end_plane) from -= (OpenMesh::dot(end_plane->n, from) - end_plane->d) * end_plane->n;
        }
        to = central_projection(from, x, planes, radius);
      }
      else if (!end_plane || !planes_point({p.plane0, p.plane1, end}, 0, to)) to = nearest_on_crease(p, x);
      mesh.set_point(v, to);
    }
  }
}

void restore_ends(Mesh& mesh, const ReplacedEnds& ends) {
  for (auto it = ends.moved.rbegin(); it != ends.moved.rend(); ++it) mesh.set_point(VertexHandle(it->first), it->second);
}

int next_feature_line(const Mesh& mesh, const FeatureHandles& fh) {
  int next = 0;
  if (fh.edge_line.is_valid())
    for (auto e : mesh.edges()) next = std::max(next, mesh.property(fh.edge_line, e) + 1);
  return next;
}

void mark_new_features(Mesh& mesh, ReplacedBlend& b, const FeatureHandles& fh, int& next_line) {
  if (b.target.mode == ProfileMode::Sharp) {
    b.line = next_line++;
    for (const auto& c : b.creases) set_feature(mesh, fh, c[0], c[1], b.line);
    for (int v : b.end_crease)
      if (v >= 0) set_class(mesh, fh, VertexHandle(v), VertexClass::Corner);  // where it meets the end's neighbour
  } else if (b.target.mode == ProfileMode::Chamfer) {
    for (const auto& rim : b.rim) {
      if (rim.size() < 2) continue;
      const int line = next_line++;
      const bool closed = b.end[0].empty() && b.end[1].empty();  // a closed fillet: its rims are loops
      for (std::size_t k = 0; k + 1 < rim.size(); ++k) set_feature(mesh, fh, VertexHandle(rim[k]), VertexHandle(rim[k + 1]), line);
      if (closed) set_feature(mesh, fh, VertexHandle(rim.back()), VertexHandle(rim.front()), line);
      else
        for (int v : {rim.front(), rim.back()}) set_class(mesh, fh, VertexHandle(v), VertexClass::Corner);
    }
  }
}

std::size_t replace_vertex_blends(Mesh& mesh, const std::vector<ReplacedBlend>& blends, const OpenMesh::FPropHandleT<int>& owner,
                                  const FeatureHandles& fh, int& next_line, const OpenMesh::VPropHandleT<int>& touch) {
  // End chain edges of the replaced fillets: key -> (blend, end).
  std::unordered_map<std::uint64_t, std::pair<int, int>> end_edge;
  for (std::size_t i = 0; i < blends.size(); ++i)
    for (int e = 0; e < 2; ++e) {
      const std::vector<int>& c = blends[i].end[e];
      for (std::size_t k = 0; k + 1 < c.size(); ++k) end_edge[undirected_key(c[k], c[k + 1])] = {static_cast<int>(i), e};
    }
  if (end_edge.empty()) return 0;
  const OpenMesh::FPropHandleT<int> region = region_property(mesh);
  std::vector<std::uint8_t> seen(mesh.n_faces(), 0);
  std::size_t replaced = 0;
  std::vector<FaceHandle> comp, stack;
  std::vector<HalfedgeHandle> border;
  // Every replaced end's planes: faces lying on one (all three vertices within tol) are the
  // extended neighbours themselves, which bound a vertex blend together with the ends.
  std::vector<Plane> all_planes;
  double tol = INFINITY;
  for (const ReplacedBlend& b : blends) {
    for (int e = 0; e < 2; ++e)
      if (!b.end[e].empty())
        for (const Plane& p : target_planes(b.ends->profile[e], b.target)) all_planes.push_back(p);
    tol = std::min(tol, 1e-6 * b.radius);
  }
  all_planes = distinct_planes(all_planes, tol);
  auto on_a_plane = [&](FaceHandle f) {
    for (const Plane& p : all_planes) {
      bool on = true;
      for (auto v : mesh.fv_range(f)) on = on && std::abs(OpenMesh::dot(p.n, mesh.point(v)) - p.d) <= tol;
      if (on) return true;
    }
    return false;
  };
  std::vector<FaceHandle> seeds;
  for (const ReplacedBlend& b : blends)
    for (int e = 0; e < 2; ++e)
      for (std::size_t k = 0; k + 1 < b.end[e].size(); ++k) {
        const HalfedgeHandle h = mesh.find_halfedge(VertexHandle(b.end[e][k]), VertexHandle(b.end[e][k + 1]));
        if (!h.is_valid()) continue;
        for (const FaceHandle f : {FaceHandle(mesh.face_handle(h)), FaceHandle(mesh.opposite_face_handle(h))})
          if (f.is_valid() && mesh.property(owner, f) < 0) seeds.push_back(f);
      }
  for (const FaceHandle f0 : seeds) {  // faces added by a replacement are past seen's end
    if (seen[static_cast<std::size_t>(f0.idx())] || mesh.status(f0).deleted() || on_a_plane(f0)) continue;
    // The patch of curved faces outside the fishbones reachable from f0 across smooth edges.
    comp.clear();
    border.clear();
    stack.assign(1, f0);
    seen[static_cast<std::size_t>(f0.idx())] = 1;
    bool on_planes = false;  // part of its border runs along an extended neighbour's faces
    while (!stack.empty()) {
      const FaceHandle f = stack.back();
      stack.pop_back();
      comp.push_back(f);
      for (auto h : mesh.fh_range(f)) {
        const FaceHandle o = mesh.opposite_face_handle(h);
        const bool crosses = o.is_valid() && static_cast<std::size_t>(o.idx()) < seen.size() && mesh.property(owner, o) < 0 &&
                             !(fh.edge_feature.is_valid() && mesh.property(fh.edge_feature, mesh.edge_handle(h))) && !on_a_plane(o);
        if (!crosses) {
          border.push_back(h);
          continue;
        }
        if (!seen[static_cast<std::size_t>(o.idx())]) seen[static_cast<std::size_t>(o.idx())] = 1, stack.push_back(o);
      }
    }
    // A vertex blend: its border on replaced ends (two at least, all of one profile) and on the
    // faces of the extended neighbours.
    std::vector<std::pair<int, int>> ends_seen;
    bool enclosed = !border.empty();
    for (HalfedgeHandle h : border) {
      const auto it = end_edge.find(undirected_key(mesh.from_vertex_handle(h).idx(), mesh.to_vertex_handle(h).idx()));
      if (it != end_edge.end()) {
        if (std::find(ends_seen.begin(), ends_seen.end(), it->second) == ends_seen.end()) ends_seen.push_back(it->second);
        continue;
      }
      const FaceHandle o = mesh.opposite_face_handle(h);
      const bool neighbour = o.is_valid() && mesh.property(owner, o) < 0 && on_a_plane(o);
      on_planes = on_planes || neighbour;
      if (!neighbour) {
        enclosed = false;
        break;
      }
    }
    if (!enclosed || ends_seen.size() < 2) continue;
    const ProfileTarget target = blends[static_cast<std::size_t>(ends_seen[0].first)].target;
    if (target.mode == ProfileMode::Chamfer && on_planes) continue;  // the chamfer corner is one plane
    bool same = true;
    std::vector<Plane> planes;
    double radius_sum = 0;
    for (const auto& [i, e] : ends_seen) {
      const ReplacedBlend& b = blends[static_cast<std::size_t>(i)];
      same = same && b.target.mode == target.mode && b.target.radius == target.radius;
      for (const Plane& p : target_planes(b.ends->profile[e], b.target)) planes.push_back(p);
      radius_sum += b.radius;
    }
    if (!same) continue;
    const double radius = radius_sum / static_cast<double>(ends_seen.size());
    planes = distinct_planes(planes, 1e-3 * radius);
    // The border as one loop, in the patch's orientation.
    std::unordered_map<int, HalfedgeHandle> out_of;
    bool simple = true;
    for (HalfedgeHandle h : border) simple = out_of.emplace(mesh.from_vertex_handle(h).idx(), h).second && simple;
    if (!simple) continue;
    std::vector<VertexHandle> loop;
    for (HalfedgeHandle h = border[0]; loop.size() <= border.size();) {
      loop.push_back(mesh.from_vertex_handle(h));
      const auto it = out_of.find(mesh.to_vertex_handle(h).idx());
      if (it == out_of.end()) break;
      h = it->second;
      if (h == border[0]) break;
    }
    if (loop.size() != border.size()) continue;
    auto on_loop = [&](VertexHandle v) { return out_of.count(v.idx()) > 0; };
    // The patch's vertices off its border, each once.
    auto inner_vertices = [&] {
      std::vector<VertexHandle> inner;
      for (FaceHandle f : comp)
        for (auto v : mesh.fv_range(f))
          if (!on_loop(v)) inner.push_back(v);
      std::sort(inner.begin(), inner.end());
      inner.erase(std::unique(inner.begin(), inner.end()), inner.end());
      return inner;
    };

    if (target.mode == ProfileMode::Radius) {
      // The vertex blend carried onto the neighbours rounded by the new radius, by central
      // projection from its old centre; undone when a face would turn over.
      Vec3 centre;
      if (!planes_point(planes, radius, centre)) continue;
      std::vector<std::pair<VertexHandle, Vec3>> old;
      for (VertexHandle v : inner_vertices()) old.emplace_back(v, mesh.point(v));
      std::vector<Vec3> before;
      for (FaceHandle f : comp) before.push_back(mesh.calc_face_normal(f));
      for (auto& [v, x] : old) {
        mesh.set_point(v, central_projection(centre, x, planes, target.radius));
        mesh.property(touch, v) = blends[static_cast<std::size_t>(ends_seen[0].first)].report;
      }
      bool folds = false;
      for (std::size_t k = 0; k < comp.size() && !folds; ++k) folds = OpenMesh::dot(mesh.calc_face_normal(comp[k]), before[k]) <= 0;
      if (folds) {
        for (auto& [v, x] : old) mesh.set_point(v, x);
        continue;
      }
      ++replaced;
      continue;
    }
    // Sharp: one planar polygon per extended neighbour, from one end's crease vertex along the
    // border to the next and back through the corner where the neighbours meet; Chamfer: the
    // border itself (a plane). Each is ear-clipped (a jagged end is no star around the corner).
    Vec3 apex(0, 0, 0);
    std::vector<std::vector<int>> polygons;  // loop indices; -1 = the apex
    if (target.mode == ProfileMode::Sharp) {
      if (!planes_point(planes, 0, apex)) continue;
      std::vector<std::size_t> at;
      for (const auto& [i, e] : ends_seen) {
        const int c = blends[static_cast<std::size_t>(i)].end_crease[e];
        for (std::size_t k = 0; k < loop.size(); ++k)
          if (loop[k].idx() == c) at.push_back(k);
      }
      if (at.size() != ends_seen.size()) continue;
      std::sort(at.begin(), at.end());
      for (std::size_t q = 0; q < at.size(); ++q) {
        std::vector<int>& poly = polygons.emplace_back();
        for (std::size_t k = at[q];; k = (k + 1) % loop.size()) {
          poly.push_back(static_cast<int>(k));
          if (k == at[(q + 1) % at.size()]) break;
        }
        poly.push_back(-1);
      }
    } else {
      std::vector<int>& poly = polygons.emplace_back();
      for (std::size_t k = 0; k < loop.size(); ++k) poly.push_back(static_cast<int>(k));
    }
    // No triangle turned against the patch's vector area (the old faces along the border are
    // stretched by the moved end chains and say little one by one).
    Vec3 area(0, 0, 0);
    for (FaceHandle f : comp) {
      auto it = mesh.cfv_iter(f);
      const Vec3 x = mesh.point(*it), y = mesh.point(*++it), z = mesh.point(*++it);
      area += OpenMesh::cross(y - x, z - x);
    }
    auto point_of = [&](int k) { return k < 0 ? apex : mesh.point(loop[static_cast<std::size_t>(k)]); };
    std::vector<std::array<int, 3>> tris;
    bool ok = true;
    for (const auto& poly : polygons) {
      std::vector<Vec3> pts;
      for (int k : poly) pts.push_back(point_of(k));
      std::vector<std::array<std::size_t, 3>> ears;
      ok = ok && ear_clip(pts, ears, true);
      for (const auto& t : ears) {
        const std::array<int, 3> tri{poly[t[0]], poly[t[1]], poly[t[2]]};
        const Vec3 x = point_of(tri[0]), n = OpenMesh::cross(point_of(tri[1]) - x, point_of(tri[2]) - x);
        ok = ok && n.norm() > 0 && OpenMesh::dot(n, area) > 0;
        tris.push_back(tri);
      }
    }
    if (!ok) continue;
    const int reg = mesh.property(region, comp[0]);
    const std::vector<VertexHandle> inner = inner_vertices();
    for (FaceHandle f : comp) mesh.delete_face(f, false);
    for (VertexHandle v : inner) mesh.delete_vertex(v, false);
    const VertexHandle a = target.mode == ProfileMode::Sharp ? mesh.add_vertex(apex) : VertexHandle();
    if (a.is_valid()) mesh.property(touch, a) = blends[static_cast<std::size_t>(ends_seen[0].first)].report;
    auto handle = [&](int k) { return k < 0 ? a : loop[static_cast<std::size_t>(k)]; };
    for (const auto& t : tris) {
      const FaceHandle f = mesh.add_face(handle(t[0]), handle(t[1]), handle(t[2]));
      if (!f.is_valid()) continue;
      mesh.property(region, f) = reg;
      mesh.property(owner, f) = -1;
    }
    if (target.mode == ProfileMode::Sharp) {
      set_class(mesh, fh, a, VertexClass::Corner);
      for (const auto& [i, e] : ends_seen) {
        const int c = blends[static_cast<std::size_t>(i)].end_crease[e];
        set_feature(mesh, fh, a, VertexHandle(c), blends[static_cast<std::size_t>(i)].line);
        set_class(mesh, fh, VertexHandle(c), VertexClass::Line);
      }
    } else {
      const int line = next_line++;
      for (std::size_t k = 0; k < loop.size(); ++k) set_feature(mesh, fh, loop[k], loop[(k + 1) % loop.size()], line);
    }
    ++replaced;
  }
  return replaced;
}

}  // namespace meshprep::blends
