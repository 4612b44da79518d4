// The resample_blends stage (pipeline/resample_blends.h): detect → per blend a spine, a frame
// (rims and ends) and a plan → long rim edges split to the rib spacing → fishbone built and
// checked against the blend's own boundary → the checked patches replace their blends.
#include "pipeline/resample_blends.h"

#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/mesh_crossings.h"
#include "pipeline/core/reference_surface.h"
#include "pipeline/core/timer.h"
#include "pipeline/features.h"
#include "pipeline/resample_blends/detect.h"
#include "pipeline/resample_blends/fishbone.h"
#include "pipeline/resample_blends/fit.h"
#include "pipeline/resample_blends/replace.h"
#include "pipeline/resample_blends/spine.h"
#include "pipeline/resample_blends/target.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace meshprep {
namespace {

using blends::Blend;
using blends::BlendFrame;
using blends::BlendPatch;

constexpr double kDeg = 180 / std::numbers::pi;

struct Work {
  Blend blend;
  BlendFrame frame;
  BlendPatch patch;
  std::size_t report = 0;  // index into result.blends
  bool active = false;     // still headed for resampling
  bool replace = false;    // gets the new profile (params.profile != keep, a fillet in the radius filter)
  blends::ReplacedEnds ends;
};

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// Rim edges of faces with an angle under this are not split (see split_rim).
constexpr double kMinSplitFaceAngle = 20 / kDeg;

double min_face_angle(const Mesh& mesh, FaceHandle f) {
  auto it = mesh.cfv_iter(f);
  const Vec3 a = mesh.point(*it), b = mesh.point(*++it), c = mesh.point(*++it);
  return geom::triangle_angles(a, b, c).min();
}

// Splits the rim edges of `chain` longer than 1.5 × spacing into equal pieces no longer than
// the spacing (on the chord), keeping the chain's vertex list, the faces' blend marks (split_copy
// copies face properties) and the feature flags: only the two halves of a feature edge stay
// features. Edges shared with another blend are left alone.
std::size_t split_rim(Mesh& mesh, std::vector<int>& chain, bool closed, double spacing, const OpenMesh::FPropHandleT<int>& work,
                      const FeatureHandles& fh) {
  std::size_t splits = 0;
  std::vector<int> out;
  const std::size_t n = chain.size(), segs = closed ? n : n - 1;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(chain[i]);
    if (i >= segs) continue;
    const VertexHandle u(chain[i]), v(chain[(i + 1) % n]);
    const HalfedgeHandle h = mesh.find_halfedge(u, v);
    if (!h.is_valid()) continue;
    const FaceHandle f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (f0.is_valid() && f1.is_valid() && mesh.property(work, f0) >= 0 && mesh.property(work, f1) >= 0) continue;
    const Vec3 a = mesh.point(u), b = mesh.point(v);
    const double len = (b - a).norm();
    if (len <= 1.5 * spacing) continue;
    // The outside face becomes a fan over the pieces: not from a needle (a CAD strip), whose fan
    // would be needles too; its long rim edge is left to the stitch and a later remesh.
    const FaceHandle out_face = f0.is_valid() && mesh.property(work, f0) < 0 ? f0 : f1;
    if (out_face.is_valid() && min_face_angle(mesh, out_face) < kMinSplitFaceAngle) continue;
    const int pieces = static_cast<int>(std::ceil(len / spacing));
    VertexHandle last = u;
    for (int k = 1; k < pieces; ++k) {
      last = blends::split_edge_at(mesh, last, v, a + (b - a) * (static_cast<double>(k) / pieces), fh);
      out.push_back(last.idx());
      ++splits;
    }
  }
  chain = std::move(out);
  return splits;
}

// Why the patch cannot replace the blend's faces, or empty: the same boundary halfedges, every
// other edge used once each way, no interior vertex kept, the same Euler characteristic.
std::string check_topology(const Mesh& mesh, const std::vector<int>& faces, const BlendPatch& p, std::vector<int>& interior) {
  // Flat arrays, no per-element allocation: vertex marks by index, and every halfedge as
  // (undirected key << 1 | direction), sorted, so each edge's uses are adjacent.
  std::vector<std::uint8_t> mark(mesh.n_vertices(), 0);  // 1 old, 2 old and used by the patch
  std::vector<std::uint64_t> old_he, new_he;
  old_he.reserve(3 * faces.size());
  new_he.reserve(3 * p.tris.size());
  auto key = [](int a, int b) {
    const bool flip = a > b;
    return (edge_key(std::min(a, b), std::max(a, b)) << 1) | static_cast<std::uint64_t>(flip);
  };
  std::size_t old_vertices = 0;
  for (int fi : faces)
    for (auto h : mesh.fh_range(FaceHandle(fi))) {
      const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
      if (!mark[static_cast<std::size_t>(a)]) mark[static_cast<std::size_t>(a)] = 1, ++old_vertices;
      old_he.push_back(key(a, b));
    }
  for (const auto& t : p.tris)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      if (a >= 0) {
        if (!mark[static_cast<std::size_t>(a)]) return "the fishbone uses a vertex outside the blend";
        mark[static_cast<std::size_t>(a)] = 2;
      }
      // New vertices as indices past the mesh's, so keys stay non-negative and ordered.
      const int aa = a >= 0 ? a : static_cast<int>(mesh.n_vertices()) - 1 - a;
      const int bb = b >= 0 ? b : static_cast<int>(mesh.n_vertices()) - 1 - b;
      new_he.push_back(key(aa, bb));
    }
  parallel_sort(old_he.begin(), old_he.end());
  parallel_sort(new_he.begin(), new_he.end());
  // Old: edges used once are the hole's boundary (kept with their direction); count edges.
  std::vector<std::uint64_t> hole;
  std::size_t old_edges = 0;
  for (std::size_t i = 0; i < old_he.size();) {
    std::size_t j = i;
    while (j < old_he.size() && (old_he[j] >> 1) == (old_he[i] >> 1)) ++j;
    ++old_edges;
    if (j - i == 1) hole.push_back(old_he[i]);
    i = j;
  }
  // New: each edge used once each way, or once in the direction of a hole halfedge.
  std::size_t new_edges = 0, on_hole = 0;
  for (std::size_t i = 0; i < new_he.size();) {
    std::size_t j = i;
    while (j < new_he.size() && (new_he[j] >> 1) == (new_he[i] >> 1)) ++j;
    ++new_edges;
    if (j - i > 2 || (j - i == 2 && new_he[i] == new_he[i + 1])) return "the fishbone uses an edge twice in one direction";
    if (j - i == 1) {
      if (!std::binary_search(hole.begin(), hole.end(), new_he[i])) return "the fishbone has an open edge inside the blend";
      ++on_hole;
    }
    i = j;
  }
  if (on_hole != hole.size()) return "the fishbone does not close the blend's boundary";
  std::size_t used_old = 0;
  interior.clear();
  for (int fi : faces)
    for (auto v : mesh.fv_range(FaceHandle(fi))) {
      std::uint8_t& m = mark[static_cast<std::size_t>(v.idx())];
      if (m == 1) interior.push_back(v.idx()), m = 3;  // once
      else if (m == 2) ++used_old, m = 4;
    }
  const long chi_old = static_cast<long>(old_vertices) - static_cast<long>(old_edges) + static_cast<long>(faces.size());
  const long chi_new = static_cast<long>(used_old + p.points.size()) - static_cast<long>(new_edges) + static_cast<long>(p.tris.size());
  if (chi_old != chi_new) return "the fishbone changes the blend's topology";
  return {};
}

// Notches: faces outside the blend with two or more edges on it (a rim ring the strip missed a
// triangle or a quad of, a one-face hole) join it, not across a feature, until none is left; the
// boundary loops are then taken anew. Rims run straight where the strip frayed.
std::size_t absorb_notches(Mesh& mesh, Blend& b, const OpenMesh::FPropHandleT<int>& work, int id, const FeatureHandles& fh) {
  std::size_t absorbed = 0;
  for (int pass = 0; pass < 8; ++pass) {
    std::vector<int> join;
    for (int fi : b.faces)
      for (auto h : mesh.fh_range(FaceHandle(fi))) {
        const FaceHandle o = mesh.opposite_face_handle(h);
        if (!o.is_valid() || mesh.property(work, o) != -1) continue;
        int on_blend = 0;
        bool feature = false;
        for (auto oh : mesh.fh_range(o)) {
          const FaceHandle x = mesh.opposite_face_handle(oh);
          if (!x.is_valid() || mesh.property(work, x) != id) continue;
          ++on_blend;
          feature = feature || (fh.edge_feature.is_valid() && mesh.property(fh.edge_feature, mesh.edge_handle(oh)));
        }
        if (on_blend >= 2 && !feature && std::find(join.begin(), join.end(), o.idx()) == join.end()) join.push_back(o.idx());
      }
    if (join.empty()) break;
    for (int f : join) {
      b.faces.push_back(f);
      mesh.property(work, FaceHandle(f)) = id;
    }
    absorbed += join.size();
  }
  if (absorbed > 0)
    b.boundary_loops = blends::boundary_loops(mesh, b.faces, [&](FaceHandle o) { return mesh.property(work, o) == id; });
  return absorbed;
}

void set_rim_normals(const Mesh& mesh, BlendFrame& frame, const OpenMesh::FPropHandleT<int>& work, int id) {
  const bool closed = frame.kind == BlendFrame::Kind::ClosedFillet;
  frame.rim_normal0 = blends::outside_face_normals(mesh, frame.rim0, closed, work, id);
  frame.rim_normal1 = blends::outside_face_normals(mesh, frame.rim1, closed, work, id);
}

// A new radius larger than the fillet's own: the strip grows over its neighbouring planes to the
// new tangent lines and is framed anew. Only between ends that lie on planes (a fillet running
// into flat sides): vertex blends would have to grow too, which they do not yet.
void grow_to_new_radius(Mesh& mesh, Work& w, const blends::Spine& spine, const std::vector<Vec3>& pos, const blends::ProfileTarget& own,
                        const OpenMesh::FPropHandleT<int>& work, int id, const FeatureHandles& fh, double jog_angle, BlendReport& rep) {
  blends::Plane end;
  blends::NewProfile mid;
  std::string why;
  if (w.frame.kind != BlendFrame::Kind::Fillet || !blends::end_plane_of(mesh, w.frame.end0, work, id, end) ||
      !blends::end_plane_of(mesh, w.frame.end1, work, id, end)) {
    rep.skipped_because = "a radius larger than the fillet's own needs both its ends on planes (vertex blends do not grow yet)";
    return;
  }
  if (!blends::profile_at(w.blend, spine, w.frame, pos, {blends::ProfileMode::Sharp, 0}, 0.5, mid, why)) {
    rep.skipped_because = why;
    return;
  }
  if (blends::grow_to_radius(mesh, w.blend, mid, own.radius, work, id, fh) == 0) return;
  w.blend.boundary_loops = blends::boundary_loops(mesh, w.blend.faces, [&](FaceHandle o) { return mesh.property(work, o) == id; });
  w.frame = blends::frame_blend(w.blend, spine, pos);
  // The grown rims lie up to the new tangent lines (and a face beyond) from the old circle.
  w.frame.rim_reach = 1.5 + 3 * own.radius * std::tan(0.5 * mid.turn()) / w.blend.radius;
  if (!w.frame.failure.empty()) {
    rep.skipped_because = w.frame.failure;
    return;
  }
  blends::trim_rim_jogs(w.blend, spine, w.frame, pos, jog_angle);
  set_rim_normals(mesh, w.frame, work, id);
}

// The largest turn between a fillet's neighbours (deg), over five ribs along its spine (0 when
// no rib reaches both rims; the plan then says why; over 170° counts too). The frame's rim normals must be set.
double largest_turn(const blends::Blend& b, const blends::Spine& spine, const BlendFrame& frame, const std::vector<Vec3>& pos) {
  double turn = 0;
  std::string why;
  for (const double at : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    blends::NewProfile p;
    blends::profile_at(b, spine, frame, pos, {blends::ProfileMode::Sharp, 0}, at, p, why);
    turn = std::max(turn, p.turn());  // set before a refusal of nearly parallel planes, else 0
  }
  return turn * 180 / std::numbers::pi;
}

void sync_positions(const Mesh& mesh, std::vector<Vec3>& pos, std::vector<Vec3>& nrm) {
  const std::size_t before = pos.size();
  pos.resize(mesh.n_vertices());
  nrm.resize(mesh.n_vertices());
  for (std::size_t i = before; i < pos.size(); ++i) {
    const VertexHandle v(static_cast<int>(i));
    pos[i] = mesh.point(v);
    Vec3 n(0, 0, 0);  // a rim split vertex: the mean of its rim neighbours' normals
    for (auto w : mesh.vv_range(v))
      if (static_cast<std::size_t>(w.idx()) < before) n += nrm[static_cast<std::size_t>(w.idx())];
    nrm[i] = n.norm() > 0 ? n.normalized() : n;
  }
}


// One pass of the stage; blends marked in `excluded` (by detection order) are kept as they are.
// Every vertex a resampled blend's patch or vertex blends use gets that blend's index in `touch`.
// copy_of_input (when not null) gets a copy of the mesh as it comes in (without `touch`), made
// while the blends are detected (both only read it).
ResampleBlendsResult resample_once(Mesh& mesh, const ResampleBlendsParams& params, Context& ctx, const std::vector<std::uint8_t>& excluded,
                                   const OpenMesh::VPropHandleT<int>& touch, Mesh* copy_of_input) {
  std::vector<blends::ManualSpine> manual;
  for (const ManualFishbone& fb : params.fishbones) manual.push_back({fb.spine, fb.radius});
  Timer timer;
  ResampleBlendsResult r;
  r.faces_in = mesh.n_faces();
  r.vertices_in = mesh.n_vertices();
  blends::BlendDetectParams dp;
  dp.max_radius = params.max_radius;
  dp.max_radius_rel = params.max_radius_rel;
  dp.anisotropy = params.anisotropy;
  dp.min_faces = params.min_faces;
  dp.split_radius_rel = params.split_radius_rel;
  dp.split_angle_deg = params.split_angle_deg;
  std::vector<Vec3> nrm;
  std::vector<Blend> found;
  auto detect = [&] {
    nrm = blends::angle_weighted_normals(mesh);
    found = blends::detect_blends(mesh, dp, nrm, manual);  // throws without features + curvature
  };
  if (copy_of_input)
    parallel_invoke(detect, [&] {
      *copy_of_input = mesh;
      OpenMesh::VPropHandleT<int> mark = touch;
      copy_of_input->remove_property(mark);  // the stage's own mark
    });
  else detect();
  FeatureHandles fh = feature_properties(mesh);
  r.detect_time_s = timer.lap_s();
  r.blends_detected = found.size();
  r.size = resolve_length(params.size, params.size_rel, bbox_diagonal(mesh));
  ctx.check_cancel();
  ctx.progress("resample_blends", 0.3);

  std::vector<Vec3> pos(mesh.n_vertices());
  for (auto v : mesh.vertices()) pos[static_cast<std::size_t>(v.idx())] = mesh.point(v);
  OpenMesh::FPropHandleT<int> work;
  mesh.add_property(work);
  for (auto f : mesh.faces()) mesh.property(work, f) = -1;
  const blends::FishboneParams fp{r.size, params.max_normal_jump_deg / kDeg, params.max_aspect_ratio, {}};
  const blends::ProfileTarget target{blends::profile_mode(params.profile), params.profile_radius};

  // Every blend's faces marked before any absorbs notches (a notch is a face of no blend).
  std::vector<Work> works(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    works[i].blend = std::move(found[i]);
    for (int f : works[i].blend.faces) mesh.property(work, FaceHandle(f)) = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < works.size(); ++i) {
    Work& w = works[i];
    absorb_notches(mesh, w.blend, work, static_cast<int>(i), fh);
    BlendReport rep;
    rep.fishbone = w.blend.manual;
    rep.faces_in = rep.faces_out = w.blend.faces.size();
    rep.radius = w.blend.radius;
    rep.radius_min = w.blend.radius_min;
    rep.radius_max = w.blend.radius_max;
    rep.fit_rms_max = w.blend.fit_rms_max;
    rep.ribs = w.blend.spine.size();
    const blends::Spine spine(w.blend);
    w.frame = blends::frame_blend(w.blend, spine, pos);
    rep.kind = blends::kind_name(w.frame.kind);
    rep.length = w.blend.spine.empty() ? 0 : spine.length();
    if (i < excluded.size() && excluded[i]) rep.skipped_because = "its fishbone would make the surface self-intersect";
    else if (w.blend.manual >= 0 && w.blend.faces.empty()) rep.skipped_because = "no faces at its radius around its spine (a listed fishbone)";
    else if (!w.frame.failure.empty()) rep.skipped_because = w.frame.failure;
    else if (w.blend.manual < 0 && w.blend.radius < params.min_radius) rep.skipped_because = "radius under min_radius";
    else {
      blends::trim_rim_jogs(w.blend, spine, w.frame, pos, 0.25 * fp.max_jump_rad);
      // Profile replacement: fillets (open profiles) whose radius passes the filter.
      // A listed fishbone's own profile wins, and the radius filter is for detected blends.
      const bool fillet = w.frame.kind == BlendFrame::Kind::Fillet || w.frame.kind == BlendFrame::Kind::ClosedFillet;
      blends::ProfileTarget own = target;
      bool chosen = w.blend.radius >= params.replace_min_radius &&
                    (params.replace_max_radius == 0 || w.blend.radius <= params.replace_max_radius);
      if (w.blend.manual >= 0) {
        const ManualFishbone& fb = params.fishbones[static_cast<std::size_t>(w.blend.manual)];
        if (!fb.profile.empty()) own.mode = blends::profile_mode(fb.profile);
        if (fb.profile_radius > 0) own.radius = fb.profile_radius;
        chosen = true;
      }
      if (own.mode == blends::ProfileMode::Radius && !(own.radius > 0)) own.mode = blends::ProfileMode::Keep;
      w.replace = own.mode != blends::ProfileMode::Keep && fillet && chosen;
      blends::FishboneParams fpb = fp;
      if (w.replace && (own.mode == blends::ProfileMode::Sharp || own.mode == blends::ProfileMode::Chamfer)) {
        set_rim_normals(mesh, w.frame, work, static_cast<int>(i));
        const double turn = largest_turn(w.blend, spine, w.frame, pos);
        if (turn > params.replace_max_turn_deg) {
          rep.profile_kept_because = "its neighbours turn by " + std::to_string(static_cast<int>(std::lround(turn))) +
                                     "°, more than replace_max_turn_deg: a rounded end, not an edge";
          w.replace = false;
          w.frame.rim_normal0.clear();
          w.frame.rim_normal1.clear();
        }
      }
      if (w.replace) {
        fpb.target = own;
        set_rim_normals(mesh, w.frame, work, static_cast<int>(i));
        if (own.mode == blends::ProfileMode::Radius && own.radius > w.blend.radius) grow_to_new_radius(mesh, w, spine, pos, own, work, static_cast<int>(i), fh, 0.25 * fp.max_jump_rad, rep);
      }
      if (rep.skipped_because.empty()) {
        blends::plan_fishbone(w.blend, spine, w.frame, pos, fpb, w.patch);
        if (!w.patch.failure.empty()) rep.skipped_because = w.patch.failure;
      }
    }
    w.active = rep.skipped_because.empty();
    w.report = r.blends.size();
    r.blends.push_back(rep);
  }
  // Rims follow the ribs: long rim edges split first (the faces on both sides, kept marked).
  for (Work& w : works) {
    if (!w.active) continue;
    const bool closed = w.frame.kind == BlendFrame::Kind::ClosedFillet;
    for (auto* rim : {&w.frame.rim0, &w.frame.rim1})
      if (!rim->empty()) r.rim_splits += split_rim(mesh, *rim, closed, w.patch.spacing, work, fh);
  }
  if (r.rim_splits > 0) sync_positions(mesh, pos, nrm);
  for (std::size_t i = 0; i < works.size(); ++i)
    if (works[i].active && works[i].replace) set_rim_normals(mesh, works[i].frame, work, static_cast<int>(i));
  // New profiles: the fillets' end chains onto them (split where a sharp one's feature line
  // crosses), undone below for blends that are not resampled after all.
  bool ends_moved = false;
  for (Work& w : works) {
    if (!w.active || !w.replace || w.frame.kind != BlendFrame::Kind::Fillet) continue;
    const blends::Spine spine(w.blend);
    std::string why;
    if (!blends::end_profiles(w.blend, spine, w.frame, pos, w.patch, w.ends.profile, why)) {
      r.blends[w.report].skipped_because = why;
      w.active = false;
      continue;
    }
    blends::move_ends(mesh, spine, w.frame, w.patch.target, w.ends, fh, work, static_cast<int>(&w - works.data()));
    ends_moved = true;
  }
  if (r.rim_splits > 0 || ends_moved) {
    sync_positions(mesh, pos, nrm);  // the vertices of the crease splits
    for (const Work& w : works)
      for (const auto& [v, old] : w.ends.moved) pos[static_cast<std::size_t>(v)] = mesh.point(VertexHandle(v));
    for (Work& w : works) w.blend.faces.clear();
    for (auto f : mesh.faces()) {
      const int id = mesh.property(work, f);
      if (id >= 0) works[static_cast<std::size_t>(id)].blend.faces.push_back(f.idx());
    }
  }
  ctx.check_cancel();
  ctx.progress("resample_blends", 0.5);

  // Build and check every patch against the mesh before any is applied.
  std::vector<std::vector<int>> interior(works.size());
  for (std::size_t i = 0; i < works.size(); ++i) {
    Work& w = works[i];
    if (!w.active) continue;
    const blends::Spine spine(w.blend);
    BlendPatch built = blends::build_fishbone(w.blend, spine, w.frame, pos, nrm, w.patch);
    std::string why = built.failure;
    if (why.empty()) why = check_topology(mesh, w.blend.faces, built, interior[i]);
    w.patch = std::move(built);
    if (!why.empty()) {
      r.blends[w.report].skipped_because = why;
      w.active = false;
      blends::restore_ends(mesh, w.ends);
      for (const auto& [v, x] : w.ends.moved) pos[static_cast<std::size_t>(v)] = x;
    }
  }

  // Apply: the blends' faces and interior vertices go, the patches come in marked.
  OpenMesh::FPropHandleT<int> blend_id;
  if (!mesh.get_property_handle(blend_id, kFaceBlend)) {
    mesh.add_property(blend_id, kFaceBlend);
    for (auto f : mesh.faces()) mesh.property(blend_id, f) = 0;
  }
  OpenMesh::MPropHandleT<std::vector<double>> steps;
  if (!mesh.get_property_handle(steps, kBlendSteps)) mesh.add_property(steps, kBlendSteps);
  const OpenMesh::FPropHandleT<int> region = region_property(mesh);
  OpenMesh::FPropHandleT<int> owner;  // the fishbone a face belongs to, -1 outside
  mesh.add_property(owner);
  for (auto f : mesh.faces()) mesh.property(owner, f) = -1;
  std::vector<blends::ReplacedBlend> replaced;
  int next_line = blends::next_feature_line(mesh, fh);
  std::vector<int> report_of_mark;  // f:blend - 1 → report index
  std::vector<FaceHandle> added_faces;
  // A profile replaced: the new shape becomes the target surface later stages follow.
  blends::TargetSurfaceBuilder new_shape(mesh, std::any_of(works.begin(), works.end(), [](const Work& w) { return w.active && w.replace; }));
  for (std::size_t i = 0; i < works.size(); ++i) {
    Work& w = works[i];
    BlendReport& rep = r.blends[w.report];
    if (!w.active) continue;
    const int reg = w.blend.faces.empty() ? 0 : mesh.property(region, FaceHandle(w.blend.faces[0]));
    if (!w.replace) new_shape.replaced_faces(w.blend.faces);
    for (int f : w.blend.faces) mesh.delete_face(FaceHandle(f), false);
    for (int v : interior[i]) mesh.delete_vertex(VertexHandle(v), false);
    std::vector<VertexHandle> added;
    added.reserve(w.patch.points.size());
    for (const Vec3& p : w.patch.points) added.push_back(mesh.add_vertex(p));
    auto handle = [&](int id) { return id >= 0 ? VertexHandle(id) : added[static_cast<std::size_t>(-1 - id)]; };
    mesh.property(steps).push_back(w.patch.step_rad * kDeg);
    const int mark = static_cast<int>(mesh.property(steps).size());
    for (std::size_t k = 0; k < w.patch.tris.size(); ++k) {
      const auto& t = w.patch.tris[k];
      const FaceHandle f = mesh.add_face(handle(t[0]), handle(t[1]), handle(t[2]));
      if (!f.is_valid())
        throw Error(ExitCode::Processing, "resample_blends", "a checked fishbone patch could not be added to the mesh (blend " +
                                                                 std::to_string(w.report) + ")");
      mesh.property(region, f) = reg;
      mesh.property(blend_id, f) = w.patch.locked[k] ? mark : 0;
      mesh.property(work, f) = -2;
      mesh.property(owner, f) = static_cast<int>(i);
      if (!w.replace && !w.patch.locked[k]) new_shape.stitch(f);
      added_faces.push_back(f);
    }
    // Edges inside the patch are new: not features, on no line (the boundary keeps its flags).
    for (FaceHandle f : added_faces) {
      for (auto h : mesh.fh_range(f)) {
        const FaceHandle o = mesh.opposite_face_handle(h);
        if (!o.is_valid() || mesh.property(work, o) != -2) continue;
        mesh.property(fh.edge_feature, mesh.edge_handle(h)) = false;
        mesh.property(fh.edge_line, mesh.edge_handle(h)) = -1;
      }
    }
    for (FaceHandle f : added_faces) mesh.property(work, f) = -1;
    added_faces.clear();
    for (VertexHandle v : added) mesh.property(fh.vertex_class, v) = static_cast<std::uint8_t>(VertexClass::Smooth);
    for (const auto& t : w.patch.tris)
      for (int id : t) mesh.property(touch, handle(id)) = static_cast<int>(w.report);
    if (w.replace) {
      blends::ReplacedBlend& rb = replaced.emplace_back();
      rb.target = w.patch.target;
      rb.radius = w.blend.radius;
      rb.rim[0] = w.frame.rim0;
      rb.rim[1] = w.frame.rim1;
      rb.end[0] = w.frame.end0;
      rb.end[1] = w.frame.end1;
      rb.end_crease[0] = w.frame.end_crease[0];
      rb.end_crease[1] = w.frame.end_crease[1];
      rb.ends = &w.ends;
      rb.report = static_cast<int>(w.report);
      for (const auto& c : w.patch.creases) rb.creases.push_back({handle(c[0]), handle(c[1])});
      blends::mark_new_features(mesh, rb, fh, next_line);
      rep.profile = w.blend.manual >= 0 && !params.fishbones[static_cast<std::size_t>(w.blend.manual)].profile.empty()
                        ? params.fishbones[static_cast<std::size_t>(w.blend.manual)].profile
                        : params.profile;
      ++r.profiles_replaced;
    }
    rep.resampled = true;
    rep.faces_out = w.patch.tris.size();
    rep.strip_faces = static_cast<std::size_t>(std::count(w.patch.locked.begin(), w.patch.locked.end(), 1));
    rep.ribs = w.patch.ribs;
    rep.segments = w.patch.segments;
    rep.profile_step_deg = w.patch.step_rad * kDeg;
    report_of_mark.resize(static_cast<std::size_t>(mark), 0);
    report_of_mark[static_cast<std::size_t>(mark - 1)] = static_cast<int>(w.report);
    ++r.blends_resampled;
  }
  r.vertex_blends_replaced = blends::replace_vertex_blends(mesh, replaced, owner, fh, next_line, touch);
  mesh.remove_property(owner);
  mesh.remove_property(work);
  if (fh.kmin.is_valid()) mesh.remove_property(fh.kmin);
  if (fh.kmax.is_valid()) mesh.remove_property(fh.kmax);
  if (fh.dmin.is_valid()) mesh.remove_property(fh.dmin);
  if (fh.dmax.is_valid()) mesh.remove_property(fh.dmax);
  new_shape.collect_garbage_and_attach();
  mesh.update_face_normals();
  r.blends_skipped = r.blends_detected - r.blends_resampled;

  const BlendJumpFigure fig = blend_jump_figure(mesh);
  for (std::size_t m = 0; m < report_of_mark.size() && m < fig.max_jump_deg.size(); ++m) {
    BlendReport& rep = r.blends[static_cast<std::size_t>(report_of_mark[m])];
    rep.max_normal_jump_deg = fig.max_jump_deg[m];
    rep.two_spike_share = fig.two_spike_share[m];
  }
  r.two_spike_share = fig.share;
  r.faces_out = mesh.n_faces();
  r.vertices_out = mesh.n_vertices();
  r.resample_time_s = timer.lap_s();
  r.time_s = timer.elapsed_s();
  ctx.progress("resample_blends", 1.0);
  return r;
}

// Crossing face pairs of the mesh (only: those with a marked face, by face index), the first
// max_pairs listed; the search stops at a cancellation, which then throws.
MeshCrossings crossings(const Context& ctx, const Mesh& mesh, std::size_t max_pairs, const std::vector<std::uint8_t>* only = nullptr) {
  MeshCrossings x = find_mesh_crossings(mesh, only, ctx.cancel_flag(), max_pairs);
  ctx.check_cancel();
  return x;
}

}  // namespace

ResampleBlendsResult resample_blends(Mesh& mesh, const ResampleBlendsParams& params, Context& ctx) {
  check_params(resample_blends_param_table(), params, "resample_blends");
  if (params.fishbones.size() > ManualFishbone::kMaxCount)
    throw Error(ExitCode::InvalidJob, "resample_blends.fishbones", "more than " + std::to_string(ManualFishbone::kMaxCount) + " fishbones");
  for (std::size_t i = 0; i < params.fishbones.size(); ++i)
    if (const auto [field, why] = params.fishbones[i].violation(); !field.empty())
      throw Error(ExitCode::InvalidJob, "resample_blends.fishbones/" + std::to_string(i) + "/" + field, why);
  ctx.check_cancel();
  Timer timer;
  // No self-intersection introduced: when faces the stage made cross the mesh, the output's
  // crossing face pairs are counted against the input's; blends whose patches or vertex blends
  // take part in a new one are kept as they were and the stage runs again from the input (at
  // most twice more). Usually no new face crosses and the input is never counted.
  Mesh input;  // filled by the first pass when check_self_intersections
  // The surface resampled: what a later remesh or decimate projects onto (and measures against)
  // where no profile was replaced, unless an earlier stage left one.
  const std::shared_ptr<const ReferenceSurface> sampled =
      target_surface(mesh) ? nullptr : std::make_shared<const ReferenceSurface>(mesh);
  std::size_t before = 0;
  bool before_known = false;
  std::vector<std::uint8_t> excluded;
  for (int attempt = 0;; ++attempt) {
    OpenMesh::VPropHandleT<int> touch;
    mesh.add_property(touch);
    for (auto v : mesh.vertices()) mesh.property(touch, v) = -1;
    ResampleBlendsResult r;
    {
      const auto [lo, hi] = attempt_share(attempt);
      const ProgressScope attempt_progress(ctx, lo, hi);
      r = resample_once(mesh, params, ctx, excluded, touch, params.check_self_intersections && attempt == 0 ? &input : nullptr);
    }
    r.attempts = static_cast<std::size_t>(attempt + 1);
    bool again = false;
    if (params.check_self_intersections) {
      // Faces with a vertex the stage made or moved, but the locked grids: a grid lies on its
      // fitted circles, within a sagitta of the faces it replaced, and its triangles passed the
      // 60° check, so it is the stitches, the moved ends and the vertex blends that can cross.
      OpenMesh::FPropHandleT<int> grid;
      const bool has_grid = mesh.get_property_handle(grid, kFaceBlend);
      std::vector<std::uint8_t> changed(mesh.n_faces(), 0);
      bool any = false;
      for (auto f : mesh.faces()) {
        if (has_grid && mesh.property(grid, f) > 0) continue;
        for (auto v : mesh.fv_range(f)) changed[static_cast<std::size_t>(f.idx())] |= mesh.property(touch, v) >= 0;
        any = any || changed[static_cast<std::size_t>(f.idx())];
      }
      r.crossings_made = any ? crossings(ctx, mesh, 0, &changed).pairs : 0;
      const bool crossing = r.crossings_made > 0;
      if (crossing && !before_known) before = crossings(ctx, input, 0).pairs, before_known = true;
      if (crossing && attempt < 2) {
        const MeshCrossings all = crossings(ctx, mesh, std::size_t{1} << 20);
        if (all.pairs > before) {
          excluded.resize(r.blends.size(), 0);
          for (const FaceHandle f : all.faces)
            for (auto v : mesh.fv_range(f))
              if (const int t = mesh.property(touch, v); t >= 0 && !excluded[static_cast<std::size_t>(t)])
                excluded[static_cast<std::size_t>(t)] = 1, again = true;
        }
      }
    }
    mesh.remove_property(touch);
    if (!again) {
      if (sampled && r.blends_resampled > 0 && !target_surface(mesh)) set_target_surface(mesh, sampled);
      r.time_s = timer.elapsed_s();
      ctx.progress("resample_blends", 1.0);
      return r;
    }
    mesh = input;
    ctx.check_cancel();
  }
}

BlendJumpFigure blend_jump_figure(const Mesh& mesh, double tolerance_deg) {
  BlendJumpFigure fig;
  OpenMesh::FPropHandleT<int> blend_id;
  OpenMesh::MPropHandleT<std::vector<double>> steps;
  if (!mesh.get_property_handle(blend_id, kFaceBlend) || !mesh.get_property_handle(steps, kBlendSteps)) return fig;
  const std::vector<double>& step = mesh.property(steps);
  fig.max_jump_deg.assign(step.size(), 0);
  fig.two_spike_share.assign(step.size(), 0);
  std::vector<std::size_t> edges(step.size(), 0), spiked(step.size(), 0);
  auto normal = [&](FaceHandle f) {
    auto it = mesh.cfv_iter(f);
    const Vec3 a = mesh.point(*it), b = mesh.point(*++it), c = mesh.point(*++it);
    const Vec3 n = OpenMesh::cross(b - a, c - a);
    return n.norm() > 0 ? n.normalized() : n;
  };
  std::size_t all_spiked = 0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e) || mesh.status(e).deleted()) continue;
    const FaceHandle f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)), f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
    const int m = mesh.property(blend_id, f0);
    if (m <= 0 || m != mesh.property(blend_id, f1) || static_cast<std::size_t>(m) > step.size()) continue;
    const auto k = static_cast<std::size_t>(m - 1);
    const double jump = std::acos(std::clamp(OpenMesh::dot(normal(f0), normal(f1)), -1.0, 1.0)) * kDeg;
    fig.max_jump_deg[k] = std::max(fig.max_jump_deg[k], jump);
    const bool spike = jump <= tolerance_deg || std::abs(jump - step[k]) <= tolerance_deg;
    ++edges[k];
    spiked[k] += spike;
    ++fig.interior_edges;
    all_spiked += spike;
  }
  for (std::size_t k = 0; k < step.size(); ++k)
    fig.two_spike_share[k] = edges[k] ? static_cast<double>(spiked[k]) / static_cast<double>(edges[k]) : 0;
  fig.share = fig.interior_edges ? static_cast<double>(all_spiked) / static_cast<double>(fig.interior_edges) : 0;
  return fig;
}

}  // namespace meshprep
