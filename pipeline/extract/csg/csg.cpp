// Compiling the CSG tree to flat arrays, boolean interval evaluation along grid lines, exact
// tri-dexels and point membership.
#include "pipeline/csg.h"
#include "pipeline/extract/csg_dexel.h"

#include "pipeline/core/error.h"
#include "pipeline/extract/csg/detail.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace meshprep {

using namespace csg_detail;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Mat3 inverse(const Mat3& a) {
  const auto& m = a.m;
  const double c00 = m[4] * m[8] - m[5] * m[7], c01 = m[5] * m[6] - m[3] * m[8], c02 = m[3] * m[7] - m[4] * m[6];
  const double det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  if (!(std::abs(det) > 0) || !std::isfinite(det)) throw Error(ExitCode::InvalidJob, "csg", "a transform is singular");
  const double id = 1 / det;
  Mat3 r;
  r.m = {c00 * id, (m[2] * m[7] - m[1] * m[8]) * id, (m[1] * m[5] - m[2] * m[4]) * id,
         c01 * id, (m[0] * m[8] - m[2] * m[6]) * id, (m[2] * m[3] - m[0] * m[5]) * id,
         c02 * id, (m[1] * m[6] - m[0] * m[7]) * id, (m[0] * m[4] - m[1] * m[3]) * id};
  return r;
}

// R = Rz · Ry · Rx (extrinsic x, y, z), degrees. Multiples of 90° are exact.
Mat3 rotation(const Vec3& deg) {
  auto cs = [](double d, double& c, double& s) {
    const double q = d / 90.0;
    if (q == std::floor(q)) {
      static const double tc[4] = {1, 0, -1, 0}, ts[4] = {0, 1, 0, -1};
      const int k = static_cast<int>(((static_cast<long long>(q) % 4) + 4) % 4);
      c = tc[k], s = ts[k];
    } else {
      c = std::cos(d * M_PI / 180), s = std::sin(d * M_PI / 180);
    }
  };
  double cx, sx, cy, sy, cz, sz;
  cs(deg[0], cx, sx), cs(deg[1], cy, sy), cs(deg[2], cz, sz);
  Mat3 rx, ry, rz;
  rx.m = {1, 0, 0, 0, cx, -sx, 0, sx, cx};
  ry.m = {cy, 0, sy, 0, 1, 0, -sy, 0, cy};
  rz.m = {cz, -sz, 0, sz, cz, 0, 0, 0, 1};
  return rz * (ry * rx);
}

void box_add(Vec3& lo, Vec3& hi, const Vec3& p) {
  for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
}

class Compiler {
 public:
  Compiler(Compiled& out, bool surfaces) : out_(out), surfaces_(surfaces) {}

  int node(const csg::Node& n, const Affine& to_world, bool identity, int depth) {
    if (depth > 200) throw Error(ExitCode::InvalidJob, "csg", "the CSG tree is nested too deeply");
    return std::visit([&](const auto& x) { return visit(x, to_world, identity, depth); }, n.v);
  }

 private:
  int add_prim(Prim p, const Affine& to_world, bool identity, const Vec3& llo, const Vec3& lhi) {
    p.identity = identity;
    p.to_world = to_world;
    if (!identity) {
      p.to_local.M = inverse(to_world.M);
      p.to_local.t = -p.to_local.M.mul(to_world.t);
      // Similarity: M^T M = s^2 I.
      const Mat3 mtm = [&] {
        Mat3 t;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) t.m[3 * i + j] = to_world.M.m[i] * to_world.M.m[j] + to_world.M.m[3 + i] * to_world.M.m[3 + j] + to_world.M.m[6 + i] * to_world.M.m[6 + j];
        return t;
      }();
      const double s2 = mtm.m[0];
      double dev = std::abs(mtm.m[4] - s2) + std::abs(mtm.m[8] - s2) + std::abs(mtm.m[1]) + std::abs(mtm.m[2]) + std::abs(mtm.m[5]);
      p.similarity = dev <= 1e-12 * s2;
      p.scale = std::sqrt(s2);
      if (!p.similarity) out_.similarity_only = false;
      p.lo = Vec3(kInf, kInf, kInf), p.hi = -p.lo;
      for (int c = 0; c < 8; ++c)
        box_add(p.lo, p.hi, to_world.apply(Vec3(c & 1 ? lhi[0] : llo[0], c & 2 ? lhi[1] : llo[1], c & 4 ? lhi[2] : llo[2])));
    } else {
      p.lo = llo, p.hi = lhi;
    }
    out_.prims.push_back(p);
    OpNode op;
    op.type = OpNode::Type::Prim;
    op.prim = static_cast<int>(out_.prims.size() - 1);
    op.lo = p.lo, op.hi = p.hi;
    out_.ops.push_back(std::move(op));
    return static_cast<int>(out_.ops.size() - 1);
  }

  int visit(const csg::Sphere& s, const Affine& tw, bool id, int) {
    Prim p;
    p.kind = PrimKind::Sphere, p.p0 = s.center, p.r = s.radius;
    const Vec3 r(s.radius, s.radius, s.radius);
    return add_prim(p, tw, id, s.center - r, s.center + r);
  }
  int visit(const csg::Box& b, const Affine& tw, bool id, int) {
    Prim p;
    p.kind = PrimKind::Box, p.p0 = b.min, p.p1 = b.max;
    return add_prim(p, tw, id, b.min, b.max);
  }
  template <class T>
  int axial(const T& c, PrimKind kind, const Affine& tw, bool id) {
    Prim p;
    p.kind = kind, p.p0 = c.a, p.p1 = c.b, p.r = c.radius;
    Vec3 lo(kInf, kInf, kInf), hi = -lo;
    const Vec3 w = c.b - c.a;
    const double l = w.norm();
    if (kind == PrimKind::Cylinder && !(l > 0)) throw Error(ExitCode::InvalidJob, "csg", "a cylinder has a == b");
    Vec3 ext(c.radius, c.radius, c.radius);
    if (kind == PrimKind::Cylinder)
      for (int a = 0; a < 3; ++a) ext[a] = c.radius * std::sqrt(std::max(0.0, 1 - (w[a] / l) * (w[a] / l)));
    box_add(lo, hi, c.a - ext), box_add(lo, hi, c.a + ext), box_add(lo, hi, c.b - ext), box_add(lo, hi, c.b + ext);
    return add_prim(p, tw, id, lo, hi);
  }
  int visit(const csg::Cylinder& c, const Affine& tw, bool id, int) { return axial(c, PrimKind::Cylinder, tw, id); }
  int visit(const csg::Capsule& c, const Affine& tw, bool id, int) { return axial(c, PrimKind::Capsule, tw, id); }
  int visit(const csg::Torus& t, const Affine& tw, bool id, int) {
    Prim p;
    p.kind = PrimKind::Torus, p.p0 = t.center, p.r = t.major_radius, p.r2 = t.minor_radius;
    const double al = t.axis.norm();
    if (!(al > 0)) throw Error(ExitCode::InvalidJob, "csg", "a torus axis is zero");
    p.w = t.axis / al;
    const Vec3 a = std::abs(p.w[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    p.u = OpenMesh::cross(p.w, a).normalized();
    p.v = OpenMesh::cross(p.w, p.u);
    Vec3 ext;
    for (int k = 0; k < 3; ++k) ext[k] = t.major_radius * std::sqrt(std::max(0.0, 1 - p.w[k] * p.w[k])) + t.minor_radius;
    return add_prim(p, tw, id, t.center - ext, t.center + ext);
  }
  int visit(const csg::MeshSolid& m, const Affine& tw, bool, int) {
    if (!m.soup) throw Error(ExitCode::InvalidInput, m.path.empty() ? "csg" : m.path, "the mesh primitive is not loaded");
    const TriangleSoup& s = *m.soup;
    const std::size_t nv = s.vertex_count();
    MeshData md;
    md.tri.reserve(s.triangles.size());
    Vec3 lo(kInf, kInf, kInf), hi = -lo;
    for (std::size_t t = 0; t < s.triangle_count(); ++t) {
      Vec3 v[3];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = s.triangles[3 * t + k];
        if (i >= nv) throw Error(ExitCode::InvalidInput, m.path, "a triangle index is out of range");
        const auto q = s.vertex(i);
        v[k] = tw.apply(Vec3(q[0], q[1], q[2]));
        box_add(lo, hi, v[k]);
      }
      const Vec3 n = OpenMesh::cross(v[1] - v[0], v[2] - v[0]);
      if (!(n.norm() > 0)) continue;  // zero-area triangles cross no line
      md.tri.insert(md.tri.end(), {v[0], v[1], v[2]});
      md.normal.push_back(n / n.norm());
    }
    if (md.tri.empty()) throw Error(ExitCode::InvalidInput, m.path, "the mesh primitive has no triangles");
    build_mesh_bins(md);
    if (surfaces_) {
      orient_mesh_normals(md);
      std::vector<double> pos;
      std::vector<std::uint32_t> tris;
      pos.reserve(3 * md.tri.size());
      for (std::size_t i = 0; i < md.tri.size(); ++i)
        pos.insert(pos.end(), {md.tri[i][0], md.tri[i][1], md.tri[i][2]}), tris.push_back(static_cast<std::uint32_t>(i));
      for (std::size_t t = 0; t < md.normal.size(); ++t) {  // wind every face outward (its normal oriented)
        const Vec3 n = OpenMesh::cross(md.tri[3 * t + 1] - md.tri[3 * t], md.tri[3 * t + 2] - md.tri[3 * t]);
        if (OpenMesh::dot(n, md.normal[t]) < 0) std::swap(tris[3 * t + 1], tris[3 * t + 2]);
      }
      md.surface = std::make_unique<ReferenceSurface>(std::move(pos), std::move(tris));
    }
    out_.meshes.push_back(std::move(md));
    Prim p;
    p.kind = PrimKind::Mesh, p.mesh = static_cast<int>(out_.meshes.size() - 1);
    return add_prim(p, Affine{}, true, lo, hi);
  }
  int visit(const csg::Milling& m, const Affine& tw, bool id, int) {
    if (m.path.size() < 2) throw Error(ExitCode::InvalidJob, "csg", "a milling path needs at least 2 points");
    const double r = m.tool.radius, len = m.tool.length;
    const bool ball = m.tool.type == csg::MillingTool::Type::Ball;
    if (!(r > 0) || !(len > 0) || (ball && len < 2 * r))
      throw Error(ExitCode::InvalidJob, "csg", "a milling tool needs radius > 0 and length > 0 (ball: length >= 2·radius)");
    std::vector<int> segs;
    for (std::size_t i = 0; i + 1 < m.path.size(); ++i) {
      const Vec3 a = m.path[i], b = m.path[i + 1];
      std::vector<int> parts;
      Prim s;
      s.kind = PrimKind::Sweep, s.p0 = a, s.p1 = b, s.r = r, s.z0 = ball ? r : 0, s.z1 = len;
      Vec3 lo(kInf, kInf, kInf), hi = -lo;
      for (const Vec3& q : {a, b}) box_add(lo, hi, q + Vec3(-r, -r, s.z0)), box_add(lo, hi, q + Vec3(r, r, s.z1));
      parts.push_back(add_prim(s, tw, id, lo, hi));
      if (ball) {
        Prim c;
        c.kind = PrimKind::Capsule, c.p0 = a + Vec3(0, 0, r), c.p1 = b + Vec3(0, 0, r), c.r = r;
        Vec3 clo(kInf, kInf, kInf), chi = -clo;
        for (const Vec3& q : {c.p0, c.p1}) box_add(clo, chi, q - Vec3(r, r, r)), box_add(clo, chi, q + Vec3(r, r, r));
        parts.push_back(add_prim(c, tw, id, clo, chi));
      }
      segs.push_back(parts.size() == 1 ? parts[0] : make_op(OpNode::Type::Union, parts));
    }
    return balanced_union(segs, 0, segs.size());
  }
  int balanced_union(const std::vector<int>& items, std::size_t b, std::size_t e) {
    if (e - b == 1) return items[b];
    const std::size_t m = b + (e - b) / 2;
    return make_op(OpNode::Type::Union, {balanced_union(items, b, m), balanced_union(items, m, e)});
  }
  template <class Op>
  int op_children(const Op& o, OpNode::Type type, const Affine& tw, bool id, int depth) {
    if (o.children.empty()) throw Error(ExitCode::InvalidJob, "csg", "an operation has no children");
    std::vector<int> kids;
    kids.reserve(o.children.size());
    for (const auto& c : o.children) kids.push_back(node(c, tw, id, depth + 1));
    return kids.size() == 1 ? kids[0] : make_op(type, kids);
  }
  int visit(const csg::Union& o, const Affine& tw, bool id, int depth) { return op_children(o, OpNode::Type::Union, tw, id, depth); }
  int visit(const csg::Intersection& o, const Affine& tw, bool id, int depth) {
    return op_children(o, OpNode::Type::Intersection, tw, id, depth);
  }
  int visit(const csg::Difference& o, const Affine& tw, bool id, int depth) {
    return op_children(o, OpNode::Type::Difference, tw, id, depth);
  }
  int visit(const csg::Transform& t, const Affine& tw, bool, int depth) {
    if (t.child.size() != 1) throw Error(ExitCode::InvalidJob, "csg", "a transform needs exactly one child");
    for (int a = 0; a < 3; ++a)
      if (!(t.scale[a] > 0) || !std::isfinite(t.scale[a])) throw Error(ExitCode::InvalidJob, "csg", "a transform scale must be > 0");
    Affine local;
    local.M = rotation(t.rotate_deg);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) local.M.m[3 * i + j] *= t.scale[j];
    local.t = t.translate;
    return node(t.child[0], tw * local, false, depth + 1);
  }

  int make_op(OpNode::Type type, const std::vector<int>& kids) {
    OpNode op;
    op.type = type;
    op.kids = kids;
    const OpNode& first = out_.ops[kids[0]];
    op.lo = first.lo, op.hi = first.hi;
    for (std::size_t i = 1; i < kids.size() && type != OpNode::Type::Difference; ++i) {
      const OpNode& k = out_.ops[kids[i]];
      for (int a = 0; a < 3; ++a) {
        if (type == OpNode::Type::Union) op.lo[a] = std::min(op.lo[a], k.lo[a]), op.hi[a] = std::max(op.hi[a], k.hi[a]);
        else op.lo[a] = std::max(op.lo[a], k.lo[a]), op.hi[a] = std::min(op.hi[a], k.hi[a]);
      }
    }
    out_.ops.push_back(std::move(op));
    return static_cast<int>(out_.ops.size() - 1);
  }

  Compiled& out_;
  bool surfaces_ = false;
};

// Boolean of two sorted disjoint interval lists along a line. Events at equal t are applied
// together, so touching intervals merge and nothing of zero length is emitted.
enum class Bool { Union, Intersection, Difference };

void combine(Bool op, const std::vector<Ival>& A, const std::vector<Ival>& B, std::vector<Ival>& out) {
  out.clear();
  std::size_t ia = 0, ib = 0;  // event index: 2*interval + (0 enter, 1 leave)
  const std::size_t na = 2 * A.size(), nb = 2 * B.size();
  auto at = [](const std::vector<Ival>& L, std::size_t e) -> const Hit& { return e & 1 ? L[e >> 1].out : L[e >> 1].in; };
  bool in_a = false, in_b = false;
  auto f = [&](bool a, bool b) {
    return op == Bool::Union ? (a || b) : op == Bool::Intersection ? (a && b) : (a && !b);
  };
  bool state = false;
  Ival cur;
  while (ia < na || ib < nb) {
    const double ta = ia < na ? at(A, ia).t : kInf, tb = ib < nb ? at(B, ib).t : kInf;
    const double t = std::min(ta, tb);
    const Hit* pick_on = nullptr;
    const Hit* pick_off = nullptr;
    bool flip_on = false, flip_off = false;
    while (ia < na && at(A, ia).t == t) {
      const bool enter = (ia & 1) == 0;
      in_a = enter;
      if (enter && !pick_on) pick_on = &at(A, ia);
      if (!enter && !pick_off) pick_off = &at(A, ia);
      ++ia;
    }
    while (ib < nb && at(B, ib).t == t) {
      const bool enter = (ib & 1) == 0;
      in_b = enter;
      const bool turns_on = op == Bool::Difference ? !enter : enter;
      if (turns_on && !pick_on) pick_on = &at(B, ib), flip_on = op == Bool::Difference;
      if (!turns_on && !pick_off) pick_off = &at(B, ib), flip_off = op == Bool::Difference;
      ++ib;
    }
    const bool now = f(in_a, in_b);
    if (now == state) continue;
    if (now) {
      cur.in = *pick_on;
      if (flip_on) cur.in.n = -cur.in.n;
    } else {
      cur.out = *pick_off;
      if (flip_off) cur.out.n = -cur.out.n;
      out.push_back(cur);
    }
    state = now;
  }
}

struct Line {
  Vec3 o, d;
  int axis;
};

bool line_hits_box(const Line& l, const Vec3& lo, const Vec3& hi) {
  const int b = (l.axis + 1) % 3, c = (l.axis + 2) % 3;
  return l.o[b] >= lo[b] && l.o[b] <= hi[b] && l.o[c] >= lo[c] && l.o[c] <= hi[c] && lo[l.axis] <= hi[l.axis];
}

struct Scratch {
  std::vector<std::vector<Ival>> pool;
  std::vector<Hit> hits;
};

void eval_line(const Compiled& C, int node, const Line& L, std::size_t depth, Scratch& S, std::vector<Ival>& out) {
  out.clear();
  const OpNode& op = C.ops[node];
  if (!line_hits_box(L, op.lo, op.hi)) return;
  if (op.type == OpNode::Type::Prim) {
    const Prim& p = C.prims[op.prim];
    if (p.kind == PrimKind::Mesh) mesh_line(C.meshes[p.mesh], L.axis, L.o, L.d[L.axis], out, S.hits);
    else prim_line(C, op.prim, L.o, L.d, out);
    for (auto& iv : out) iv.in.tag = iv.out.tag = op.prim;
    return;
  }
  // S.pool is sized for the tree's depth before the first call (references into it stay valid).
  const Bool b = op.type == OpNode::Type::Union ? Bool::Union : op.type == OpNode::Type::Intersection ? Bool::Intersection : Bool::Difference;
  eval_line(C, op.kids[0], L, depth + 1, S, out);
  for (std::size_t i = 1; i < op.kids.size(); ++i) {
    if (out.empty() && b != Bool::Union) return;
    std::vector<Ival>& k2 = S.pool[2 * depth];
    std::vector<Ival>& r2 = S.pool[2 * depth + 1];
    eval_line(C, op.kids[i], L, depth + 1, S, k2);
    if (k2.empty() && b != Bool::Intersection) continue;
    combine(b, out, k2, r2);
    out.swap(r2);
  }
}

}  // namespace

namespace csg_detail {

bool eval_point(const Compiled& C, int node, const Vec3& x) {
  const OpNode& op = C.ops[node];
  for (int a = 0; a < 3; ++a)
    if (x[a] < op.lo[a] || x[a] > op.hi[a]) return false;
  switch (op.type) {
    case OpNode::Type::Prim: return prim_contains(C, op.prim, x);
    case OpNode::Type::Union:
      for (int k : op.kids)
        if (eval_point(C, k, x)) return true;
      return false;
    case OpNode::Type::Intersection:
      for (int k : op.kids)
        if (!eval_point(C, k, x)) return false;
      return true;
    case OpNode::Type::Difference:
      if (!eval_point(C, op.kids[0], x)) return false;
      for (std::size_t i = 1; i < op.kids.size(); ++i)
        if (eval_point(C, op.kids[i], x)) return false;
      return true;
  }
  return false;
}

Compiled compile(const CsgTree& tree, bool closest_queries) {
  Compiled c;
  Compiler comp(c, closest_queries);
  c.root = comp.node(tree.root, Affine{}, true, 0);
  // Depth of the operation tree (children of a node come before it in c.ops).
  std::vector<int> depth(c.ops.size(), 1);
  for (std::size_t i = 0; i < c.ops.size(); ++i)
    for (int k : c.ops[i].kids) depth[i] = std::max(depth[i], depth[k] + 1);
  c.depth = static_cast<std::size_t>(depth[c.root]);
  return c;
}

void prim_line(const Compiled& c, int prim, const Vec3& o_w, const Vec3& d_w, std::vector<Ival>& out) {
  const Prim& p = c.prims[prim];
  const std::size_t first = out.size();
  const Vec3 o = p.identity ? o_w : p.to_local.apply(o_w);
  const Vec3 d = p.identity ? d_w : p.to_local.M.mul(d_w);
  switch (p.kind) {
    case PrimKind::Sphere: sphere_line(p.p0, p.r, o, d, out); break;
    case PrimKind::Box: box_line(p.p0, p.p1, o, d, out); break;
    case PrimKind::Cylinder: cylinder_line(p.p0, p.p1, p.r, o, d, out); break;
    case PrimKind::Capsule: capsule_line(p.p0, p.p1, p.r, o, d, out); break;
    case PrimKind::Torus: torus_line(p, o, d, out); break;
    case PrimKind::Sweep: sweep_line(p, o, d, out); break;
    case PrimKind::Mesh: throw Error(ExitCode::Processing, "csg", "prim_line: mesh primitive needs an axis line");
  }
  // Safety net for rounding at near-tangent lines (e.g. two polished torus roots crossing):
  // positive lengths, strictly increasing, touching pieces merged.
  std::size_t w = first;
  for (std::size_t i = first; i < out.size(); ++i) {
    if (!(out[i].out.t > out[i].in.t)) continue;
    if (w > first && out[i].in.t <= out[w - 1].out.t) {
      if (out[i].out.t > out[w - 1].out.t) out[w - 1].out = out[i].out;
      continue;
    }
    out[w++] = out[i];
  }
  out.resize(w);
  if (!p.identity)
    for (std::size_t i = first; i < out.size(); ++i) {
      for (Hit* h : {&out[i].in, &out[i].out}) {
        const Vec3 n = p.to_local.M.mul_t(h->n);
        const double l = n.norm();
        h->n = l > 0 ? n / l : n;
      }
    }
}

bool prim_contains(const Compiled& c, int prim, const Vec3& xw) {
  const Prim& p = c.prims[prim];
  if (p.kind == PrimKind::Mesh) return mesh_contains(c.meshes[p.mesh], xw);
  const Vec3 x = p.identity ? xw : p.to_local.apply(xw);
  switch (p.kind) {
    case PrimKind::Sphere: return (x - p.p0).sqrnorm() <= p.r * p.r;
    case PrimKind::Box:
      return x[0] >= p.p0[0] && x[0] <= p.p1[0] && x[1] >= p.p0[1] && x[1] <= p.p1[1] && x[2] >= p.p0[2] && x[2] <= p.p1[2];
    case PrimKind::Sweep: return sweep_contains(p, x);
    default: return local_closest(p, x).sd <= 0;
  }
}

SurfacePoint prim_closest(const Compiled& c, int prim, const Vec3& xw, const Vec3* preferred) {
  const Prim& p = c.prims[prim];
  if (p.kind == PrimKind::Mesh) {
    const MeshData& m = c.meshes[p.mesh];
    ReferenceSurface::QueryOptions q;
    q.preferred_normal = preferred;
    const ClosestPoint cp = m.surface->closest_point(xw, q);
    SurfacePoint s;
    s.p = cp.point, s.n[0] = cp.face < m.normal.size() ? m.normal[cp.face] : cp.normal, s.normals = 1;
    s.sd = mesh_contains(m, xw) ? -cp.distance : cp.distance;
    return s;
  }
  if (p.identity) return local_closest(p, xw);
  SurfacePoint s = local_closest(p, p.to_local.apply(xw));
  s.p = p.to_world.apply(s.p);
  for (int i = 0; i < s.normals; ++i) s.n[i] = p.to_local.M.mul_t(s.n[i]).normalized();
  s.sd = p.similarity ? s.sd * p.scale : std::copysign((xw - s.p).norm(), s.sd);
  return s;
}

}  // namespace csg_detail

namespace {
TriDexel dexels_of(const Compiled& c, const Grid& grid, const TriDexel::Progress& progress) {
  TriDexel dx(grid);
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), cc = TriDexel::axis_c(a);
    Vec3 d(0, 0, 0);
    d[a] = grid.h;
    dx.build_axis(a, [&](int ib, int ic, std::vector<Crossing>& out) {
      thread_local Scratch scratch;
      thread_local std::vector<Ival> ivals;
      Line L;
      L.o = grid.origin;
      L.o[b] += ib * grid.h;
      L.o[cc] += ic * grid.h;
      L.d = d, L.axis = a;
      if (scratch.pool.size() < 2 * c.depth + 2) scratch.pool.resize(2 * c.depth + 2);
      eval_line(c, c.root, L, 0, scratch, ivals);
      for (const Ival& iv : ivals) {
        out.push_back({iv.in.t, iv.in.n, iv.in.tag});
        out.push_back({iv.out.t, iv.out.n, iv.out.tag});
      }
    }, progress);
  }
  return dx;
}
}  // namespace

CsgSolid::CsgSolid(const CsgTree& tree) : c_(std::make_unique<Compiled>(compile(tree))) {}
CsgSolid::~CsgSolid() = default;
CsgSolid::CsgSolid(CsgSolid&&) noexcept = default;
CsgSolid& CsgSolid::operator=(CsgSolid&&) noexcept = default;
std::pair<Vec3, Vec3> CsgSolid::bounds() const { return {c_->ops[c_->root].lo, c_->ops[c_->root].hi}; }
bool CsgSolid::contains(const Vec3& p) const { return eval_point(*c_, c_->root, p); }
TriDexel CsgSolid::dexels(const Grid& grid, const TriDexel::Progress& progress) const { return dexels_of(*c_, grid, progress); }

std::pair<Vec3, Vec3> csg_bounds(const CsgTree& tree) { return CsgSolid(tree).bounds(); }
TriDexel csg_dexels(const CsgTree& tree, const Grid& grid, const TriDexel::Progress& progress) {
  return CsgSolid(tree).dexels(grid, progress);
}
bool csg_contains(const CsgTree& tree, const Vec3& p) { return CsgSolid(tree).contains(p); }

}  // namespace meshprep
