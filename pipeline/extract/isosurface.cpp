// Extended Marching Cubes driver (emc.h): the band of cells near the surface, two passes
// over it (count, then emit with global vertex ids), the feature flips and the output mesh.
// Cells are keyed in 8³ blocks, so a sorted band is spatially coherent and neighbour lookups
// stay inside a short block range.
#include "pipeline/extract/emc.h"

#include "pipeline/core/huge_buffer.h"
#include "pipeline/core/mesh_build.h"
#include "pipeline/core/parallel.h"
#include "pipeline/core/timer.h"
#include "pipeline/extract/emc/detail.h"
#include "pipeline/extract/emc/flip.h"
#include "pipeline/extract/emc/mesh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <span>
#include <string>

namespace meshprep {
namespace {

// Cell keys: 8³ blocks in x-fastest block order, x-fastest inside a block.
struct CellKeys {
  std::array<int, 3> cells{};   // cells per axis
  std::array<int, 3> blocks{};  // blocks per axis
  explicit CellKeys(const Grid& g) {
    for (int a = 0; a < 3; ++a) cells[a] = g.n[a] - 1, blocks[a] = (cells[a] + 7) / 8;
  }
  std::uint64_t key(int i, int j, int k) const {
    const std::uint64_t blk = (std::uint64_t(k >> 3) * blocks[1] + std::uint64_t(j >> 3)) * blocks[0] + std::uint64_t(i >> 3);
    return (blk << 9) | std::uint64_t(((k & 7) << 6) | ((j & 7) << 3) | (i & 7));
  }
  std::array<int, 3> cell(std::uint64_t key) const {
    const std::uint64_t blk = key >> 9;
    const int local = static_cast<int>(key & 511);
    const int bx = static_cast<int>(blk % blocks[0]), by = static_cast<int>((blk / blocks[0]) % blocks[1]);
    const int bz = static_cast<int>(blk / (std::uint64_t(blocks[0]) * blocks[1]));
    return {8 * bx + (local & 7), 8 * by + ((local >> 3) & 7), 8 * bz + (local >> 6)};
  }
  std::size_t block_count() const { return std::size_t(blocks[0]) * blocks[1] * blocks[2]; }
  bool valid(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < cells[0] && j < cells[1] && k < cells[2];
  }
};

// The sorted band with a two-level index instead of a search: a dense slot per 8³ block (kNone
// when the block has no band cell) and, per occupied block, its 512-bit cell mask and the band
// index of the first cell of each 64-bit word, so find() is two loads and a popcount.
struct Band {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint64_t> keys;
  Buffer<std::uint32_t> slot;               // per block
  std::vector<std::uint64_t> mask;          // 8 words per occupied block
  std::vector<std::uint32_t> word_first;    // 8 per occupied block
  std::vector<std::uint32_t> block_of;      // occupied block -> block

  // Index of sorted, unique `keys`.
  void index(std::size_t blocks) {
    if (keys.size() >= kNone) throw Error(ExitCode::ResourceLimit, "isosurface", "the band has over 4e9 cells");
    slot = make_buffer<std::uint32_t>(blocks);
    parallel_for_range(blocks, [&](std::size_t b, std::size_t e) { std::fill(slot.get() + b, slot.get() + e, kNone); }, 1 << 16);
    mask.clear();
    block_of.clear();
    for (const std::uint64_t k : keys) {
      const std::size_t blk = k >> 9;
      if (slot[blk] == kNone) {
        slot[blk] = static_cast<std::uint32_t>(block_of.size());
        block_of.push_back(static_cast<std::uint32_t>(blk));
        mask.resize(mask.size() + 8, 0);
      }
      mask[8 * std::size_t(slot[blk]) + ((k & 511) >> 6)] |= std::uint64_t(1) << (k & 63);
    }
    prefix();
  }
  // word_first from mask.
  void prefix() {
    word_first.resize(mask.size());
    std::uint32_t run = 0;
    for (std::size_t w = 0; w < mask.size(); ++w) word_first[w] = run, run += static_cast<std::uint32_t>(__builtin_popcountll(mask[w]));
  }
  std::int64_t find(std::uint64_t key) const {
    const std::uint32_t s = slot[key >> 9];
    if (s == kNone) return -1;
    const std::size_t w = 8 * std::size_t(s) + ((key & 511) >> 6);
    const std::uint64_t bit = std::uint64_t(1) << (key & 63);
    if (!(mask[w] & bit)) return -1;
    return std::int64_t(word_first[w]) + __builtin_popcountll(mask[w] & (bit - 1));
  }
};

void check_params(const IsosurfaceParams& p) {
  const auto bad = [](const char* what) { throw Error(ExitCode::InvalidJob, "isosurface", what); };
  if (!(p.feature_angle_deg > 0 && p.feature_angle_deg <= 180)) bad("feature_angle_deg must be in (0, 180]");
  if (!(p.corner_angle_deg > 0 && p.corner_angle_deg <= 90)) bad("corner_angle_deg must be in (0, 90]");
  if (!(p.singular_value_threshold >= 0 && p.singular_value_threshold < 1)) bad("singular_value_threshold must be in [0, 1)");
  if (!(p.feature_clamp_margin >= 0 && p.feature_clamp_margin <= 1)) bad("feature_clamp_margin must be in [0, 1]");
  if (!(p.vertex_clearance >= 0 && p.vertex_clearance <= 0.1)) bad("vertex_clearance must be in [0, 0.1]");
  if (p.max_faces < 1) bad("max_faces must be >= 1");
}

// fn(key) for the cells around every crossing's edge (a cell may come several times), lines in
// parallel.
template <class Fn>
void for_touched_cells(const TriDexel& d, const CellKeys& ck, Fn&& fn) {
  const auto& n = d.grid().n;
  for (int a = 0; a < 3; ++a) {
    const int b = TriDexel::axis_b(a), c = TriDexel::axis_c(a);
    parallel_for_range(std::size_t(n[c]), [&](std::size_t c0, std::size_t c1) {
      for (int ic = int(c0); ic < int(c1); ++ic)
        for (int ib = 0; ib < n[b]; ++ib) {
          const auto line = d.line(a, ib, ic);
          int last = -1;
          for (const Crossing& x : line) {
            const int va = std::clamp(static_cast<int>(std::floor(x.s)), 0, n[a] - 2);
            if (va == last) continue;
            last = va;
            std::array<int, 3> v{};
            v[a] = va;
            for (int db = -1; db <= 0; ++db)
              for (int dc = -1; dc <= 0; ++dc) {
                v[b] = ib + db, v[c] = ic + dc;
                if (ck.valid(v[0], v[1], v[2])) fn(ck.key(v[0], v[1], v[2]));
              }
          }
        }
    }, 1);
  }
}

// The band of the cells around every crossing's edge, sort-free: blocks flagged, numbered, cell
// bits set, keys read off the masks in block order (which is key order).
Band touched_band(const TriDexel& d, const CellKeys& ck) {
  Band band;
  const std::size_t blocks = ck.block_count();
  band.slot = make_buffer<std::uint32_t>(blocks);
  std::uint32_t* slot = band.slot.get();
  parallel_for_range(blocks, [&](std::size_t b, std::size_t e) { std::fill(slot + b, slot + e, 0u); }, 1 << 16);
  for_touched_cells(d, ck, [&](std::uint64_t key) { std::atomic_ref<std::uint32_t>(slot[key >> 9]).store(1, std::memory_order_relaxed); });
  for (std::size_t b = 0; b < blocks; ++b)
    if (slot[b]) {
      slot[b] = static_cast<std::uint32_t>(band.block_of.size());
      band.block_of.push_back(static_cast<std::uint32_t>(b));
    } else {
      slot[b] = Band::kNone;
    }
  band.mask.assign(8 * band.block_of.size(), 0);
  std::uint64_t* mask = band.mask.data();
  for_touched_cells(d, ck, [&](std::uint64_t key) {
    std::atomic_ref<std::uint64_t>(mask[8 * std::size_t(slot[key >> 9]) + ((key & 511) >> 6)])
        .fetch_or(std::uint64_t(1) << (key & 63), std::memory_order_relaxed);
  });
  std::uint64_t total = 0;
  for (const std::uint64_t m : band.mask) total += static_cast<std::uint64_t>(__builtin_popcountll(m));
  if (total >= Band::kNone) throw Error(ExitCode::ResourceLimit, "isosurface", "the band has over 4e9 cells");
  band.prefix();
  band.keys.resize(total);
  parallel_for_each_index(band.block_of.size(), [&](std::size_t sl) {
    std::uint64_t* out = band.keys.data() + band.word_first[8 * sl];
    for (int w = 0; w < 8; ++w)
      for (std::uint64_t m = band.mask[8 * sl + w]; m; m &= m - 1)
        *out++ = (std::uint64_t(band.block_of[sl]) << 9) | std::uint64_t(64 * w + __builtin_ctzll(m));
  }, 64);
  return band;
}

// Corner masks of the 4 corners of each face.
constexpr std::uint8_t kFaceMask[6] = {0x55, 0xAA, 0x33, 0xCC, 0x0F, 0xF0};

bool face_mixed(std::uint8_t signs, int f) {
  const std::uint8_t m = signs & kFaceMask[f];
  return m != 0 && m != kFaceMask[f];
}

// Adds the cells across every mixed face until the band is closed. Returns the cells added.
std::size_t close_band(const TriDexel& d, const CellKeys& ck, Band& band, std::vector<std::uint8_t>& signs, bool consistent) {
  const auto signs_of = [&](const std::vector<std::uint64_t>& keys, std::vector<std::uint8_t>& out) {
    out.resize(keys.size());
    parallel_for_each_index(keys.size(), [&](std::size_t q) {
      const auto c = ck.cell(keys[q]);
      out[q] = emc::cell_signs(d, c[0], c[1], c[2], consistent);
    }, 256);
  };
  signs_of(band.keys, signs);  // the band comes indexed
  if (consistent) return 0;
  std::size_t added = 0;
  // Cells whose faces are still to be checked: all at first, then only the ones just added.
  std::vector<std::uint64_t> check_keys;
  std::vector<std::uint8_t> check_signs;
  const std::vector<std::uint64_t>* ck_keys = &band.keys;
  const std::vector<std::uint8_t>* ck_signs = &signs;
  for (;;) {
    PerThread<std::vector<std::uint64_t>> local;
    parallel_for_range(ck_keys->size(), [&](std::size_t b, std::size_t e) {
      auto& out = local.local();
      for (std::size_t q = b; q < e; ++q) {
        const std::uint8_t s = (*ck_signs)[q];
        if (s == 0 || s == 0xff) continue;
        const auto c = ck.cell((*ck_keys)[q]);
        for (int f = 0; f < 6; ++f) {
          if (!face_mixed(s, f)) continue;
          std::array<int, 3> nb = c;
          nb[f / 2] += (f & 1) ? 1 : -1;
          if (!ck.valid(nb[0], nb[1], nb[2])) continue;
          const std::uint64_t key = ck.key(nb[0], nb[1], nb[2]);
          if (band.find(key) < 0) out.push_back(key);
        }
      }
    }, 256);
    std::vector<std::uint64_t> extra;
    local.for_each([&](const std::vector<std::uint64_t>& v) { extra.insert(extra.end(), v.begin(), v.end()); });
    std::sort(extra.begin(), extra.end());
    extra.erase(std::unique(extra.begin(), extra.end()), extra.end());
    if (extra.empty()) return added;
    added += extra.size();
    std::vector<std::uint8_t> extra_signs;
    signs_of(extra, extra_signs);
    std::vector<std::uint64_t> keys(band.keys.size() + extra.size());
    std::vector<std::uint8_t> merged(keys.size());
    std::size_t x = 0, y = 0, o = 0;
    while (x < band.keys.size() || y < extra.size()) {
      if (y == extra.size() || (x < band.keys.size() && band.keys[x] < extra[y])) keys[o] = band.keys[x], merged[o++] = signs[x++];
      else keys[o] = extra[y], merged[o++] = extra_signs[y++];
    }
    band.keys.swap(keys);
    signs.swap(merged);
    band.index(ck.block_count());
    check_keys.swap(extra);
    check_signs.swap(extra_signs);
    ck_keys = &check_keys;
    ck_signs = &check_signs;
  }
}

emc::Settings emc_settings(const IsosurfaceParams& params) {
  emc::Settings set;
  constexpr double kDeg = 3.14159265358979323846 / 180;
  set.features = params.feature_angle_deg < 180;
  set.cos_feature = std::cos(params.feature_angle_deg * kDeg);
  set.sin_corner = std::sin(params.corner_angle_deg * kDeg);
  set.sv_threshold = params.singular_value_threshold;
  set.clamp_margin = params.feature_clamp_margin;
  set.clearance = params.vertex_clearance;
  return set;
}

// Edges 0, 4, 8 (one per axis, at the minimum corner) whose sign changes: the edges a cell owns.
int owned_mask(std::uint8_t s) {
  int m = 0;
  for (int a = 0; a < 3; ++a)
    if (((s >> 0) & 1) != ((s >> (1 << a)) & 1)) m |= 1 << a;
  return m;
}

struct CellStats {
  std::size_t surface = 0, loops = 0, feature = 0, edge = 0, corner = 0, center = 0, synth = 0, rejected = 0;
};
struct RefBase {
  std::uint64_t a, b;
  std::uint32_t tri;  // chunk-local
};
// The cell pass's output for one contiguous range of the band.
struct Chunk {
  std::vector<double> pos;
  std::vector<std::uint8_t> vclass;
  std::vector<std::uint64_t> ref;  // 3 per face: (cell << 4) | slot
  std::vector<std::int32_t> tag;
  std::vector<RefBase> bases;
};
constexpr std::size_t kChunk = 1024;

// One pass over chunks of the band: each cell's patch is evaluated once and emitted into its
// chunk's buffers with vertex references (cell, slot). A cell owns the vertices of its three
// edges at the minimum corner (edges 0, 4, 8; slots 0..2 in axis order), then its loops' extra
// vertices. After a prefix sum over the per-cell vertex counts the references become indices;
// chunks are contiguous band ranges, so concatenating them gives the global order.
class CellPass {
 public:
  CellPass(const TriDexel& d, const emc::Settings& set, const CellKeys& ck, const Band& band,
           const std::vector<std::uint8_t>& signs)
      : d_(d), set_(set), ck_(ck), band_(band), signs_(signs) {}

  // Every band cell emitted; vbase[q + 1] is cell q's vertex count. `progress` gets the share of
  // the chunks done, on the calling thread.
  template <class Progress>
  std::vector<Chunk> run(std::vector<std::uint64_t>& vbase, IsosurfaceResult& res, Progress&& progress) const {
    const std::size_t nb = band_.keys.size();
    const std::size_t nchunks = (nb + kChunk - 1) / kChunk;
    std::vector<Chunk> chunks(nchunks);
    vbase.assign(nb + 1, 0);
    PerThread<CellStats> stats;
    std::atomic<bool> band_defect{false};
    parallel_for_each_task(nchunks, [&](std::size_t ci) {
      Chunk& ch = chunks[ci];
      CellStats& st = stats.local();
      emc::CellPatch patch;
      const std::size_t q0 = ci * kChunk, q1 = std::min(nb, q0 + kChunk);
      ch.pos.reserve(3 * 2 * (q1 - q0));
      ch.vclass.reserve(2 * (q1 - q0));
      ch.ref.reserve(3 * 3 * (q1 - q0));
      ch.tag.reserve(3 * (q1 - q0));
      for (std::size_t q = q0; q < q1; ++q) emit_cell(q, ch, st, patch, vbase, band_defect);
    }, [&](std::size_t done) { progress(double(done) / double(nchunks)); });
    if (band_defect) throw Error(ExitCode::Processing, "isosurface", "internal: the band misses the owner of an edge");
    stats.for_each([&](const CellStats& s) {
      res.surface_cells += s.surface, res.loops += s.loops, res.feature_loops += s.feature;
      res.edge_points += s.edge, res.corner_points += s.corner, res.center_points += s.center;
      res.synthesized_crossings += s.synth;
      res.rejected_feature_points += s.rejected;
    });
    return chunks;
  }

 private:
  void emit_cell(std::size_t q, Chunk& ch, CellStats& st, emc::CellPatch& patch, std::vector<std::uint64_t>& vbase,
                 std::atomic<bool>& band_defect) const {
    const std::uint8_t s = signs_[q];
    if (s == 0 || s == 0xff) return;
    const auto c = ck_.cell(band_.keys[q]);
    emc::evaluate_cell(d_, set_, c[0], c[1], c[2], s, patch);
    const Vec3 base = d_.grid().vertex(c[0], c[1], c[2]);
    const auto put = [&](const Vec3& local, std::uint8_t cls) {
      const Vec3 w = base + d_.grid().h * local;
      ch.pos.insert(ch.pos.end(), {w[0], w[1], w[2]});
      ch.vclass.push_back(cls);
    };
    std::array<std::uint64_t, 12> ref{};
    const int own = owned_mask(s);
    std::uint64_t slot = 0;
    for (int a = 0; a < 3; ++a)
      if (own >> a & 1) {
        ref[4 * a] = (std::uint64_t(q) << 4) | slot++;
        put(patch.pt[4 * a].p, 0);
      }
    if (!neighbour_refs(c, patch, ref)) band_defect = true;
    const auto tri = [&](std::uint64_t x, std::uint64_t y, std::uint64_t z, std::int32_t tag) {
      ch.ref.insert(ch.ref.end(), {x, y, z});
      ch.tag.push_back(tag);
      return static_cast<std::uint32_t>(ch.tag.size() - 1);
    };
    for (int l = 0; l < patch.loops; ++l) {
      const int n = patch.loop_size(l);
      const std::uint8_t* le = patch.loop_edge.data() + patch.loop_begin[l];
      if (patch.kind[l] == emc::LoopKind::Fan) {
        const int ap = patch.apex[l];
        for (int r = 1; r + 1 < n; ++r) {
          const int e1 = le[(ap + r) % n], e2 = le[(ap + r + 1) % n];
          tri(ref[le[ap]], ref[e1], ref[e2], patch.pt[e1].tag);
        }
        continue;
      }
      const bool feature = patch.kind[l] == emc::LoopKind::Feature;
      const std::uint64_t x = (std::uint64_t(q) << 4) | slot++;
      put(patch.extra[l], feature ? static_cast<std::uint8_t>(patch.rank[l] == 3 ? VertexClass::Corner : VertexClass::Line) : 0);
      for (int r = 0; r < n; ++r) {
        const int e1 = le[r], e2 = le[(r + 1) % n];
        const std::uint32_t ti = tri(x, ref[e1], ref[e2], patch.pt[e1].tag);
        if (feature) ch.bases.push_back({std::min(ref[e1], ref[e2]), std::max(ref[e1], ref[e2]), ti});
      }
      st.feature += feature;
      st.edge += feature && patch.rank[l] == 2;
      st.corner += feature && patch.rank[l] == 3;
      st.center += !feature;
    }
    vbase[q + 1] = slot;
    ++st.surface;
    st.loops += patch.loops;
    st.rejected += patch.rejected_features;
    // Synthesized points counted once, by the owner of the edge.
    for (int a = 0; a < 3; ++a)
      if ((own >> a & 1) && patch.pt[4 * a].synthesized) ++st.synth;
  }

  // References of the patch's sign-change edges that cell c does not own, into the neighbour
  // cell that does. Returns false when such a neighbour is not in the band.
  bool neighbour_refs(const std::array<int, 3>& c, const emc::CellPatch& patch, std::array<std::uint64_t, 12>& ref) const {
    bool complete = true;
    for (int ed = 0; ed < 12; ++ed) {
      if (!(patch.edge_mask >> ed & 1) || (ed & 3) == 0) continue;
      const int a = ed / 4, db = ed & 1, dc = (ed >> 1) & 1;
      std::array<int, 3> o = c;
      o[TriDexel::axis_b(a)] += db;
      o[TriDexel::axis_c(a)] += dc;
      const std::int64_t oq = band_.find(ck_.key(o[0], o[1], o[2]));
      if (oq < 0) {
        complete = false;
        continue;
      }
      const int om = owned_mask(signs_[oq]);
      ref[ed] = (std::uint64_t(oq) << 4) | std::uint64_t(__builtin_popcount(om & ((1 << a) - 1)));
    }
    return complete;
  }

  const TriDexel& d_;
  const emc::Settings& set_;
  const CellKeys& ck_;
  const Band& band_;
  const std::vector<std::uint8_t>& signs_;
};

// A surface over max_faces (`faces`: how many, or how many at least).
[[noreturn]] void too_many_faces(const std::string& faces, std::size_t max_faces) {
  throw Error(ExitCode::ResourceLimit, "grid.max_faces",
              faces + " faces, over max_faces = " + std::to_string(max_faces) +
                  "; use a coarser grid (larger voxel_size / lower resolution) or raise max_faces");
}

// First face of every chunk (tfirst[nchunks]: the face count), within max_faces.
std::vector<std::size_t> face_offsets(const std::vector<Chunk>& chunks, std::size_t max_faces) {
  const std::size_t nchunks = chunks.size();
  std::vector<std::size_t> tfirst(nchunks + 1, 0);
  for (std::size_t ci = 0; ci < nchunks; ++ci) tfirst[ci + 1] = tfirst[ci] + chunks[ci].tag.size();
  const std::size_t ttotal = tfirst[nchunks];
  if (ttotal > max_faces) too_many_faces("the surface has " + std::to_string(ttotal), max_faces);
  return tfirst;
}

// Per-cell vertex counts into first vertex indices (vbase[nb]: the vertex count).
std::uint64_t vertex_offsets(std::vector<std::uint64_t>& vbase) {
  const std::size_t nb = vbase.size() - 1;
  for (std::size_t q = 0; q < nb; ++q) vbase[q + 1] += vbase[q];
  const std::uint64_t vtotal = vbase[nb];
  if (vtotal >= 0xffffffffull) throw Error(ExitCode::ResourceLimit, "isosurface", "the surface has over 4e9 vertices");
  return vtotal;
}

// The extracted triangle soup in global order.
struct Surface {
  std::uint64_t vertices = 0;
  std::size_t faces = 0;
  Buffer<double> positions;
  Buffer<std::uint32_t> triangles;
  Buffer<std::int32_t> tri_tag;
  Buffer<std::uint8_t> vclass;
  std::vector<emc::FanBase> bases;
};

// The chunks concatenated, their (cell, slot) references turned into vertex indices; each
// chunk's buffers are freed as it is copied.
Surface concatenate_chunks(std::vector<Chunk>& chunks, const std::vector<std::uint64_t>& vbase,
                           const std::vector<std::size_t>& tfirst) {
  const std::size_t nchunks = chunks.size(), nb = vbase.size() - 1;
  Surface out;
  out.vertices = vbase[nb];
  out.faces = tfirst[nchunks];
  // Output arrays uninitialised on huge pages: every entry is written by the copy below.
  out.positions = make_buffer<double>(3 * out.vertices);
  out.triangles = make_buffer<std::uint32_t>(3 * out.faces);
  out.tri_tag = make_buffer<std::int32_t>(out.faces);
  out.vclass = make_buffer<std::uint8_t>(out.vertices);
  std::vector<std::size_t> bfirst(nchunks + 1, 0);
  for (std::size_t ci = 0; ci < nchunks; ++ci) bfirst[ci + 1] = bfirst[ci] + chunks[ci].bases.size();
  out.bases.resize(bfirst[nchunks]);
  const auto index_of = [&](std::uint64_t r) { return static_cast<std::uint32_t>(vbase[r >> 4] + (r & 15)); };
  parallel_for_each_task(nchunks, [&](std::size_t ci) {
    Chunk& ch = chunks[ci];
    const std::size_t v0 = vbase[std::min(nb, ci * kChunk)];
    std::copy(ch.pos.begin(), ch.pos.end(), out.positions.get() + 3 * v0);
    std::copy(ch.vclass.begin(), ch.vclass.end(), out.vclass.get() + v0);
    const std::size_t t0 = tfirst[ci];
    for (std::size_t k = 0; k < ch.ref.size(); ++k) out.triangles[3 * t0 + k] = index_of(ch.ref[k]);
    std::copy(ch.tag.begin(), ch.tag.end(), out.tri_tag.get() + t0);
    for (std::size_t k = 0; k < ch.bases.size(); ++k) {
      const RefBase& rb = ch.bases[k];
      out.bases[bfirst[ci] + k] = {index_of(rb.a), index_of(rb.b), static_cast<std::uint32_t>(t0 + rb.tri)};
    }
    Chunk().pos.swap(ch.pos);
    std::vector<std::uint64_t>().swap(ch.ref);
  });
  std::vector<Chunk>().swap(chunks);
  return out;
}

// The soup into `out`: the closed-mesh builder, or the general one should the soup not be closed.
void build_output_mesh(Surface& sf, Mesh& out, IsosurfaceResult& res, Context& ctx) {
  const std::size_t vtotal = sf.vertices, ttotal = sf.faces;
  Buffer<std::int32_t>& tri_tag = sf.tri_tag;
  // Regions: the tags (untagged -1 -> 0) in place, none when no face is tagged.
  const bool tagged = parallel_reduce_range(ttotal, false, [&](std::size_t b, std::size_t e) {
    bool any = false;
    for (std::size_t f = b; f < e; ++f) any |= tri_tag[f] > 0, tri_tag[f] = std::max(0, tri_tag[f]);
    return any;
  }, [](bool x, bool y) { return x || y; });
  const std::span<const std::int32_t> regions(tri_tag.get(), tagged ? ttotal : 0);
  std::size_t pinched = 0;
  if (emc::build_closed_mesh({sf.positions.get(), 3 * vtotal}, {sf.triangles.get(), 3 * ttotal}, regions, {}, out, pinched)) {
    res.closed = true;
    res.manifold = pinched == 0;
  } else {
    // Not reached by construction; kept so a defect shows in the result instead of a crash.
    TriangleSoup soup;
    soup.positions.assign(sf.positions.get(), sf.positions.get() + 3 * vtotal);
    soup.triangles.assign(sf.triangles.get(), sf.triangles.get() + 3 * ttotal);
    soup.face_region.assign(regions.begin(), regions.end());
    BuildStats bs;
    out = build_mesh(soup, &bs);
    std::size_t boundary = 0;
    for (auto eh : out.edges()) boundary += out.is_boundary(eh);
    res.closed = boundary == 0;
    res.manifold = bs.nonmanifold_edges == 0 && bs.vertices_split == 0 && bs.faces_isolated == 0;
    ctx.log().warn("isosurface: the output needed the general mesh builder ({} boundary edges)", boundary);
  }
}

// e:feature on the flipped feature edges and v:class from the cells' vertex classes.
void write_feature_properties(Mesh& out, const Surface& sf, const std::vector<std::array<std::uint32_t, 2>>& feature_edges,
                              IsosurfaceResult& res) {
  OpenMesh::EPropHandleT<bool> feat;
  if (!out.get_property_handle(feat, kEdgeFeature)) out.add_property(feat, kEdgeFeature);
  for (auto eh : out.edges()) out.property(feat, eh) = false;
  OpenMesh::VPropHandleT<std::uint8_t> cls;
  if (!out.get_property_handle(cls, kVertexClass)) out.add_property(cls, kVertexClass);
  // build_mesh keeps vertex order (and adds no copies for a manifold soup).
  for (auto vh : out.vertices())
    out.property(cls, vh) = std::size_t(vh.idx()) < sf.vertices ? sf.vclass[std::size_t(vh.idx())] : 0;
  for (const auto& fe : feature_edges) {
    const auto heh = out.find_halfedge(VertexHandle(int(fe[0])), VertexHandle(int(fe[1])));
    if (heh.is_valid()) {
      out.property(feat, out.edge_handle(heh)) = true;
      ++res.feature_edges;
    }
  }
}

}  // namespace

IsosurfaceResult extract_isosurface(const TriDexel& d, const IsosurfaceParams& params, Mesh& out, Context& ctx) {
  check_params(params);
  IsosurfaceResult res;
  const Timer timer;
  const Grid& grid = d.grid();
  if (grid.n[0] < 2 || grid.n[1] < 2 || grid.n[2] < 2) throw Error(ExitCode::InvalidInput, "isosurface", "the grid has no cells");
  const emc::Settings set = emc_settings(params);
  // max_faces before the band and the cells take their memory (a 2048 grid with max_faces 1 took
  // 3.5 GB before the count below refused it): a cell the surface crosses has at least 3 of its
  // 12 edges cut, each cut edge is in 4 cells, and each such cell gives a face, so there are at
  // least crossings / 3 faces.
  if (const std::size_t at_least = d.crossing_count() / 3; at_least > params.max_faces)
    too_many_faces("the surface crosses the grid " + std::to_string(d.crossing_count()) + " times, so it has at least " +
                       std::to_string(at_least),
                   params.max_faces);

  // Band.
  const CellKeys ck(grid);
  Band band = touched_band(d, ck);
  std::vector<std::uint8_t> signs;
  res.closure_cells = close_band(d, ck, band, signs, params.consistent_dexels);
  res.band_cells = band.keys.size();
  res.time_band_s = timer.elapsed_s();
  ctx.check_cancel();
  ctx.progress("isosurface", 0.2);

  // Cells: patches into chunks, then one soup in global order.
  const Timer cells_timer;
  std::vector<std::uint64_t> vbase;
  std::vector<Chunk> chunks =
      CellPass(d, set, ck, band, signs).run(vbase, res, [&](double f) { ctx.progress("isosurface", 0.2 + 0.3 * f); });
  const std::vector<std::size_t> tfirst = face_offsets(chunks, params.max_faces);
  vertex_offsets(vbase);
  ctx.check_cancel();
  ctx.progress("isosurface", 0.5);
  Surface sf = concatenate_chunks(chunks, vbase, tfirst);
  res.memory_peak_bytes = d.memory_bytes() + band.keys.capacity() * 8 + ck.block_count() * 4 + band.mask.capacity() * 12 +
                          signs.capacity() + vbase.capacity() * 8 + sf.vertices * 25 + sf.faces * 16;
  // The band is done: its memory would add to the mesh build's peak.
  band = Band();
  std::vector<std::uint8_t>().swap(signs);
  std::vector<std::uint64_t>().swap(vbase);
  res.time_cells_s = cells_timer.elapsed_s();
  ctx.check_cancel();
  ctx.progress("isosurface", 0.7);

  const Timer flip_timer;
  std::vector<std::array<std::uint32_t, 2>> feature_edges;
  if (params.flip_features) {
    res.flips = emc::flip_fan_edges({sf.positions.get(), 3 * sf.vertices}, {sf.triangles.get(), 3 * sf.faces}, sf.bases,
                                    feature_edges);
  }
  res.time_flip_s = flip_timer.elapsed_s();

  const Timer mesh_timer;
  build_output_mesh(sf, out, res, ctx);
  res.faces = out.n_faces();
  res.vertices = out.n_vertices();
  if (params.write_feature_properties) write_feature_properties(out, sf, feature_edges, res);
  res.time_mesh_s = mesh_timer.elapsed_s();
  res.time_s = timer.elapsed_s();
  ctx.progress("isosurface", 1.0);
  ctx.log().info("isosurface: {} band cells ({} surface), {} faces, {} feature points ({} corners), {} flips, {:.3f} s",
                 res.band_cells, res.surface_cells, res.faces, res.edge_points + res.corner_points, res.corner_points,
                 res.flips, res.time_s);
  return res;
}

}  // namespace meshprep
