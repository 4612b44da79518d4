// Private state of the decimate stage (decimate*.cpp only): flat arrays of positions, an index
// buffer with alive flags (face ids stay stable for the whole run), a vertex→face CSR adjacency
// rebuilt per pass, quadrics, vertex classes and a feature-edge hash map keyed by vertex pair.
#pragma once

#include "pipeline/core/context.h"
#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/triangle_bvh.h"
#include "pipeline/decimate.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace meshprep {
class ReferenceSurface;
}

namespace meshprep::decimate_detail {

inline constexpr std::uint32_t kNone = 0xffffffffu;

// The collapse passes run on kSlabs slabs of the mesh at once (decimate_pass.cpp): a fixed count,
// so the output does not depend on the machine's thread count. Candidates a slab may not run
// concurrently (near a slab cut, or moving a feature vertex) form group kSerialGroup, run after.
inline constexpr int kSlabs = 4;
inline constexpr std::uint8_t kSerialGroup = kSlabs;
inline constexpr int kCutRings = 3;  // a slab's worker stays more than this many rings from other slabs
// Fewer faces than this above the target: the pass runs serially in one error order (the slabs'
// shares of a few faces would round to nothing, and the last collapses go where they cost least).
inline constexpr std::size_t kConcurrentExcess = 4096;

// Room for n elements in untouched memory marked for transparent huge pages (huge_buffer.h):
// first touch faults once per 2 MiB instead of per 4 KiB, and the collapse loop's scattered reads
// miss the TLB less. Drops the contents when it has to reallocate (call it before filling).
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  std::vector<T>().swap(v);
  v.reserve(n);
  hint_huge_pages(v.data(), n * sizeof(T));
}

// Symmetric 4x4 quadric: Q(p) = pᵀAp + 2bᵀp + c.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;
  double w = 0;  // total plane weight: eval(p) / w is the mean squared distance of p to the planes
  void add_plane(const Vec3& n, double d, double weight);  // plane n·x + d = 0 (n unit)
  Quadric& operator+=(const Quadric& q);
  double eval(const Vec3& p) const;
  bool minimizer(Vec3& out) const;  // false when A is (nearly) singular
};

// Open-addressing map from an undirected vertex pair to a feature-line id (-1 = no id).
class FeatureEdges {
 public:
  void reset(std::size_t expected);
  static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
    return a < b ? (std::uint64_t(a) << 32 | b) : (std::uint64_t(b) << 32 | a);
  }
  bool contains(std::uint32_t a, std::uint32_t b) const { return find(key(a, b)) != kNoSlot; }
  int line(std::uint32_t a, std::uint32_t b) const;
  void insert(std::uint32_t a, std::uint32_t b, int line);
  void erase(std::uint32_t a, std::uint32_t b);
  std::size_t size() const { return live_; }
  template <class Fn>
  void for_each(Fn&& fn) const {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] != kEmpty && keys_[i] != kTomb)
        fn(std::uint32_t(keys_[i] >> 32), std::uint32_t(keys_[i] & 0xffffffffu), lines_[i]);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull, kTomb = ~0ull - 1;
  static constexpr std::size_t kNoSlot = ~std::size_t{0};
  std::size_t find(std::uint64_t k) const;
  void rehash(std::size_t capacity);
  std::vector<std::uint64_t> keys_;
  std::vector<int> lines_;
  std::size_t live_ = 0, used_ = 0;  // used_ counts tombstones too
};

// One candidate collapse: vertex `from` is removed, `to` is kept and moved to `p`.
struct Candidate {
  std::uint32_t from = kNone, to = kNone;
  Vec3 p{0, 0, 0};
  double error = 0;
  bool feature_refused = false;  // kept in the ranking so refusals are counted where they bite
  std::uint8_t group = kSerialGroup;  // the slab that runs it concurrently, or kSerialGroup
};

// A face of the self-intersection test with what the pair tests need, each computed once.
struct TestFace {
  std::array<Vec3, 3> q;
  const std::uint32_t* v;  // its vertex ids (3)
  Aabb box;
  Vec3 n{0, 0, 0};         // unit normal (zero when degenerate), valid once has_normal
  bool has_normal = false;
  const Vec3& normal() {
    if (!has_normal) {
      const Vec3 u = OpenMesh::cross(q[1] - q[0], q[2] - q[0]);
      const double len = u.norm();
      n = len > 0 ? u / len : Vec3(0, 0, 0);
      has_normal = true;
    }
    return n;
  }
};

// What one collapse check fills (one per thread if checks ever run concurrently).
struct Scratch {
  std::vector<std::uint32_t> fan;             // surviving faces around both endpoints
  // The fold test's view of the fan (filled by shape_ok): per fan face its endpoint corner (from
  // or to), the other two vertices in order, and its unnormalised normals after and before the
  // collapse.
  struct FanCorner {
    std::uint32_t center, a, b;
    Vec3 n_new, n_old;
  };
  std::vector<FanCorner> fan_corners;
  std::vector<std::uint32_t> ring_a, ring_b;  // vertices around from / to
  std::vector<std::uint32_t> ring2_ids;       // 2-ring faces of the self-intersection test
  std::vector<std::uint32_t> ring2_cleared;   // those the projection certificate cleared
  std::vector<TestFace> ring2_geom;           // those near the fan, with their geometry
  // Distance bound: fan faces after the collapse, the points to reassign and their new faces, and
  // the largest point-to-fan distance of the collapse.
  std::vector<std::array<Vec3, 3>> fan_geom;
  std::vector<std::uint8_t> fan_changed;
  std::vector<std::uint32_t> points, point_slot;  // point_slot: the index into fan of its new face
  std::vector<Vec3> point_pos;                                // positions of `points`
  std::vector<std::uint32_t> slot_begin, slot_fill, slot_points;  // indices into points, by fan face
  double pending_point_distance = 0;
};

struct State {
  const DecimateParams* params = nullptr;
  // Try the projection certificate before the exact self-intersection test (decimate_embedding.cpp:
  // the exact test's verdicts, except that it also clears near-coplanar faces that only touch);
  // false only for tests comparing the two.
  bool certify_embedding = true;
  std::vector<Vec3> pos;
  std::vector<std::uint32_t> tri;  // 3 per face; a dead face's are kNone
  std::vector<std::uint8_t> face_alive;
  std::vector<int> region;
  std::vector<std::uint8_t> vertex_alive;
  std::vector<std::uint8_t> boundary;  // vertex on a boundary edge (stays so)
  std::vector<std::uint8_t> vclass;    // VertexClass
  std::vector<Quadric> quadric;
  FeatureEdges features;
  bool has_line_ids = false;
  std::size_t live_faces = 0;

  // Per pass.
  std::vector<std::uint32_t> adj_offset, adj_faces;  // vertex → faces (CSR) at pass start
  std::vector<std::uint32_t> merged_from;            // vertex merged into this one during the pass
  std::vector<std::uint8_t> locked;
  std::vector<std::uint8_t> frozen;                  // for the run: never collapsed (empty = none)
  std::vector<std::uint8_t> near_cut;                // within kCutRings of another slab's vertex
  bool concurrent_pass = false;                      // false: every candidate in kSerialGroup

  // Each vertex's half-slab, fixed for the run (2·kSlabs of equal vertex counts along the bbox's
  // longest axis), and its slab in this pass (two neighbouring half-slabs).
  std::vector<std::uint8_t> half_slab, slab;

  // Distance bound (max_error > 0): every input vertex and every quality-report sample of an input
  // face is a point assigned to an output face (the vertices first, same indices).
  const ReferenceSurface* reference = nullptr;
  double max_error = 0;
  // (max_plane_distance_rel · bbox diagonal)², 0 = off: a collapse with error > this · weight is refused.
  double plane_tol2 = 0;
  // Points [0, n) are the input vertices; point n + ns·f + k is sample k of input face f (its
  // position is computed from input_tri, not stored: 4 bytes per sample).
  std::vector<Vec3> original;                         // input vertex positions
  std::vector<std::uint32_t> input_tri;               // input faces (3 per face)
  std::vector<std::array<double, 3>> sample_bary;     // barycentrics of the ns samples per face
  std::vector<std::uint8_t> holds_point;              // vertex still at its input position (its own point)
  std::vector<std::uint32_t> face_head, point_next;   // per-face linked lists of points
  std::vector<std::uint32_t> vertex_source;           // an input face at each vertex (a search hint)
  double max_point_distance = 0;                      // largest accepted point-to-fan distance

  Scratch serial;                        // of the serial group (and of tests)
  std::array<Scratch, kSlabs> workers;   // one per slab

  template <class Fn>
  void for_each_face(std::uint32_t v, Fn&& fn) const {  // current alive faces around v
    for (int pass = 0; pass < 2; ++pass) {
      const std::uint32_t w = pass == 0 ? v : merged_from[v];
      if (w == kNone) break;
      for (std::uint32_t i = adj_offset[w]; i < adj_offset[w + 1]; ++i) {
        const std::uint32_t f = adj_faces[i];
        if (tri[3 * f] == v || tri[3 * f + 1] == v || tri[3 * f + 2] == v) fn(f);  // dead faces hold kNone
      }
    }
  }
};

// decimate.cpp
// The flat state of `mesh` (s.params set): positions, faces, adjacency, features and quadrics;
// returns true when the mesh's "e:feature" decided the features. Throws Error(InvalidInput) on a
// non-triangle face or a non-finite coordinate.
bool prepare_state(State& s, const Mesh& mesh);

// decimate_features.cpp
// Fills features, vclass and boundary from the mesh's properties or by local detection; returns
// true when "e:feature" decided. `vertex_of` maps mesh vertex idx → state index.
bool init_features(State& s, const Mesh& mesh, const std::vector<std::uint32_t>& vertex_of);
// Writes e:feature, e:feature_line, v:class on the rebuilt mesh (`state_of` maps back).
void write_features(const State& s, Mesh& out, const std::vector<std::uint32_t>& state_of);

// decimate_quadrics.cpp
void init_quadrics(State& s);
// Best collapse of edge (a, b) under the feature rules.
Candidate plan_collapse(const State& s, std::uint32_t a, std::uint32_t b);

// decimate_collapse.cpp
enum class Verdict : std::uint8_t { Ok, Flip, Fold, Link, Degenerate, Normal, Error, Quality, Feature, SelfIntersection };
inline constexpr std::size_t kVerdicts = std::size_t(Verdict::SelfIntersection) + 1;
// Link condition and duplicate-face test of c; fills sc.fan, sc.ring_a, sc.ring_b.
bool link_ok(const State& s, Scratch& sc, const Candidate& c);
// Reads s only (safe to run concurrently with separate scratches); fills sc.
Verdict check_collapse(const State& s, Scratch& sc, const Candidate& c);
// What the collapses of one slab's worker add up to in a pass (merged into s and r after it).
struct PassTally {
  std::size_t collapses = 0, faces_removed = 0;
  double max_quadric_error = 0, max_point_distance = 0;
  std::array<std::size_t, kVerdicts> refused{};  // by Verdict
};
// After check_collapse(s, sc, c) returned Ok on the current s. Writes the faces around c.from,
// both endpoints' data and, for a feature vertex c.from, s.features; counts into t.
void commit_collapse(State& s, const Scratch& sc, const Candidate& c, PassTally& t);
void init_error_bound(State& s);

// decimate_embedding.cpp
// After link_ok(s, sc, c): projects the new fan and its 2-ring onto one plane. Returns false when
// that decides nothing (run the exact test on the whole 2-ring); true when it proves that no new
// fan face can cross a 2-ring face except those left in sc.ring2_ids (with repeats), which still
// need the exact test.
bool fan_embedding_certified(const State& s, Scratch& sc, const Candidate& c);

// decimate_pass.cpp
// The ranking of one pass: candidate indices by group (slabs 0..kSlabs-1, then kSerialGroup), each
// group in increasing error; group g is order[begin[g], begin[g + 1]).
struct Ranking {
  std::vector<std::uint32_t> order, keys, histogram;
  std::array<std::size_t, kSlabs + 2> begin{};
  double goal_error = INFINITY;  // 1.5 x the error of the goal-th cheapest candidate of all groups
};
// Once per run, in prepare_state: s.half_slab.
void assign_slabs(State& s);
// Once per pass, after the adjacency is built: s.concurrent_pass, s.slab and s.near_cut.
void mark_slab_cuts(State& s, std::size_t pass, std::size_t target);
// The group of a planned candidate (after mark_slab_cuts).
std::uint8_t group_of(const State& s, const Candidate& c);
// Counting sort of `cand` by group and error; `goal` = the collapses the pass aims at.
void rank(const std::vector<Candidate>& cand, std::size_t goal, Ranking& out);
// One ranked pass: the slabs' groups concurrently, then the serial group, each until its share of
// the faces above `target`; returns the collapses done.
std::size_t run_pass(State& s, const std::vector<Candidate>& cand, const Ranking& ranking, std::size_t target,
                     DecimateResult& r);

// decimate_output.cpp
// The halfedge mesh of the alive faces, with the input's region names and, when asked, the
// feature properties.
// state_of (when given): each output vertex's state index.
Mesh rebuild_decimated(const State& s, const Mesh& input, bool write_properties, Context& ctx,
                       std::vector<std::uint32_t>* state_of_out = nullptr);
// Largest distance from the output (vertices, edge midpoints, centroids) to the reference.
double measure_forward_error(const Mesh& out, const ReferenceSurface& ref);

}  // namespace meshprep::decimate_detail
