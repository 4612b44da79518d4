// One ranked collapse pass of the decimate stage (as meshoptimizer's simplifier): candidates in
// error order, each checked against the current geometry and committed at once; a commit locks
// both endpoints for the rest of the pass, so the pass's collapses form an independent set.
//
// The pass runs on kSlabs slabs at once. Each vertex has a half-slab for the whole run (2·kSlabs
// equal vertex counts along the longest bbox axis); a slab is two neighbouring half-slabs, paired
// differently on even and odd passes, so a band deferred in one pass lies inside a slab in the
// next. A candidate runs in its slab's worker when both endpoints are more than kCutRings rings
// (in the mesh at the pass start) from any vertex of another slab and the removed vertex is
// smooth (a feature vertex's commit writes the shared feature-edge map); every other candidate is
// deferred to the serial group, run after the slabs, and a pass that starts within
// kConcurrentExcess faces of the target runs serially in one error order.
// Why two workers cannot touch the same data: within a pass a vertex's current 1-ring lies in its
// 2-ring at the pass start (a vertex joins a ring only as the kept end of a collapse of a ring
// vertex, and is locked then), so a check reads vertices within 4 rings of its endpoints and faces
// with a vertex within 3 rings, and a commit writes its two endpoints and the faces around the
// removed one (the error bound's point lists belong to faces). Concurrent candidates are at least
// 2·kCutRings + 1 = 7 > 4 rings apart. Each slab stops at its share of the faces above the
// target, so the output is the same for any thread count.
//
// Measured and rejected before the slabs: a batched parallel validation over strongly independent
// sets (disjoint closed 1-rings) of the global order, and speculative checking (verdicts computed
// in parallel against the state at the start of a block of the order, reused unless an earlier
// commit of the block touched the closed 1-rings): the rank order is spatially coherent, so most
// of a block conflicts (~2% of the checks had clean 1-rings for blocks of 256 on the 1M torus).
#include "pipeline/core/geometry.h"
#include "pipeline/core/parallel.h"
#include "pipeline/decimate/detail.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#if defined(__SANITIZE_THREAD__)
#include <thread>
#endif

namespace meshprep::decimate_detail {

namespace {

void add_refusals(DecimateResult& r, const PassTally& t) {
  auto n = [&](Verdict v) { return t.refused[std::size_t(v)]; };
  r.refused_by_flip += n(Verdict::Flip);
  r.refused_by_fold += n(Verdict::Fold);
  r.refused_by_link += n(Verdict::Link);
  r.refused_by_degenerate += n(Verdict::Degenerate);
  r.refused_by_normal += n(Verdict::Normal);
  r.refused_by_error += n(Verdict::Error);
  r.refused_by_quality += n(Verdict::Quality);
  r.refused_by_feature += n(Verdict::Feature);
  r.refused_by_self_intersection += n(Verdict::SelfIntersection);
}

// The candidates order[b, e) in order while the faces removed stay within `budget` (exact when
// `exact_budget`, else the last collapse may pass it by one face) and the errors below the goal.
void run_group(State& s, Scratch& sc, const std::vector<Candidate>& cand, const Ranking& ranking, std::size_t b,
               std::size_t e, std::size_t budget, bool exact_budget, std::size_t goal, PassTally& t) {
  const std::vector<std::uint32_t>& order = ranking.order;
  for (std::size_t at = b; at < e; ++at) {
    if (exact_budget ? t.faces_removed + 2 > budget : t.faces_removed >= budget) break;
    // The rank order scatters over the mesh: fetch the candidates ahead of time, and the first
    // vertex data of the nearer ones (the loop is bound by these cache misses more than by its
    // arithmetic: commit CPU time 0.75 -> 0.48 s on the 500k-face torus, min of 5; prefetching
    // the adjacent faces too measured no better).
    if (at + 16 < e) __builtin_prefetch(&cand[order[at + 16]]);
    if (at + 8 < e) {
      const Candidate& ahead = cand[order[at + 8]];
      for (const std::uint32_t w : {ahead.from, ahead.to}) {
        __builtin_prefetch(&s.locked[w]);
        __builtin_prefetch(&s.adj_offset[w]);
        __builtin_prefetch(&s.pos[w]);
      }
    }
    const Candidate& c = cand[order[at]];
    if (c.error > ranking.goal_error && t.collapses > goal / 10) break;
    if (s.locked[c.from] || s.locked[c.to]) continue;
    const Verdict v = check_collapse(s, sc, c);
    if (v != Verdict::Ok) {
      ++t.refused[std::size_t(v)];
      continue;
    }
    commit_collapse(s, sc, c, t);
  }
}

// The float error's top 16 bits (sign, exponent, 7 mantissa bits): monotone in the error.
std::uint32_t error_key(double error) {
  const float e = static_cast<float>(std::min(error, 3e38));
  std::uint32_t bits;
  std::memcpy(&bits, &e, 4);
  return bits >> 16;
}

}  // namespace

void assign_slabs(State& s) {
  const std::size_t n = s.pos.size();
  s.half_slab.assign(n, 0);
  s.slab.assign(n, 0);
  if (n == 0) return;
  Aabb box{s.pos[0], s.pos[0]};
  for (const Vec3& p : s.pos) box.grow(p);
  const Vec3 ext = box.hi - box.lo;
  const int axis = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : ext[1] >= ext[2] ? 1 : 2;
  // The cuts: quantiles of a strided sample of at most 65536 vertices (a full copy of the
  // coordinates would cost more in page faults than the cuts are worth; the slabs need not be
  // exactly equal).
  const std::size_t m = std::min<std::size_t>(n, 1u << 16);
  std::vector<double> x(m);
  for (std::size_t i = 0; i < m; ++i) x[i] = s.pos[i * n / m][axis];
  std::sort(x.begin(), x.end());
  std::array<double, 2 * kSlabs - 1> cut;
  for (int k = 1; k < 2 * kSlabs; ++k) cut[k - 1] = x[m * std::size_t(k) / (2 * kSlabs)];
  parallel_for_each_index(n, [&](std::size_t v) {
    s.half_slab[v] = std::uint8_t(std::upper_bound(cut.begin(), cut.end(), s.pos[v][axis]) - cut.begin());
  });
}

void mark_slab_cuts(State& s, std::size_t pass, std::size_t target) {
  const std::size_t n = s.pos.size(), m = s.tri.size() / 3;
  s.concurrent_pass = s.live_faces >= target + kConcurrentExcess;
  if (!s.concurrent_pass) return;
  // Even passes cut at the even half-slab bounds, odd passes at the odd ones (the first and last
  // half-slabs then form one slab): a band deferred in one pass lies inside a slab in the next.
  const unsigned shift = pass % 2;
  parallel_for_each_index(n, [&](std::size_t v) { s.slab[v] = std::uint8_t((s.half_slab[v] + shift) % (2 * kSlabs) / 2); });
  s.near_cut.assign(n, 0);
  // Ring 1: the vertices of faces with vertices of two slabs (concurrent stores of the same 1).
  parallel_for_each_index(m, [&](std::size_t f) {
    const std::uint32_t* t = &s.tri[3 * f];
    if (t[0] == kNone) return;
    if (s.slab[t[0]] == s.slab[t[1]] && s.slab[t[1]] == s.slab[t[2]]) return;
    for (int k = 0; k < 3; ++k) std::atomic_ref<std::uint8_t>(s.near_cut[t[k]]).store(1, std::memory_order_relaxed);
  }, 4096);
  std::vector<std::uint32_t> frontier, next;
  for (std::uint32_t v = 0; v < n; ++v)
    if (s.near_cut[v]) frontier.push_back(v);
  // Rings 2..kCutRings: breadth first over the adjacency of the pass start.
  for (int ring = 2; ring <= kCutRings; ++ring) {
    next.clear();
    for (std::uint32_t v : frontier)
      for (std::uint32_t i = s.adj_offset[v]; i < s.adj_offset[v + 1]; ++i)
        for (int k = 0; k < 3; ++k)
          if (const std::uint32_t w = s.tri[3 * s.adj_faces[i] + k]; !s.near_cut[w]) {
            s.near_cut[w] = 1;
            next.push_back(w);
          }
    frontier.swap(next);
  }
}

std::uint8_t group_of(const State& s, const Candidate& c) {
  if (!s.concurrent_pass || s.near_cut[c.from] || s.near_cut[c.to] || s.vclass[c.from] != std::uint8_t(VertexClass::Smooth)) return kSerialGroup;
  return s.slab[c.from];  // == s.slab[c.to]: neighbours of another slab's vertex are near a cut
}

void rank(const std::vector<Candidate>& cand, std::size_t goal, Ranking& out) {
  constexpr std::size_t kBuckets = 1u << 16, kGroups = kSlabs + 1;
  std::vector<std::uint32_t>& histogram = out.histogram;
  histogram.assign(kGroups * kBuckets + 1, 0);
  reserve_huge(out.keys, cand.size());
  out.keys.resize(cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i) {
    out.keys[i] = std::uint32_t(cand[i].group) << 16 | error_key(cand[i].error);
    ++histogram[out.keys[i] + 1];
  }
  // The goal-th cheapest error over all groups, as its bucket's upper end.
  out.goal_error = INFINITY;
  std::size_t below = 0;
  for (std::uint32_t b = 0; b < kBuckets && goal < cand.size(); ++b) {
    for (std::size_t g = 0; g < kGroups; ++g) below += histogram[g * kBuckets + b + 1];
    if (below > goal) {
      const std::uint32_t bits = b << 16 | 0xffffu;
      float e;
      std::memcpy(&e, &bits, 4);
      out.goal_error = 1.5 * double(e);
      break;
    }
  }
  for (std::size_t b = 0; b < kGroups * kBuckets; ++b) histogram[b + 1] += histogram[b];
  for (std::size_t g = 0; g <= kGroups; ++g) out.begin[g] = histogram[std::min(g * kBuckets, kGroups * kBuckets)];
  reserve_huge(out.order, cand.size());
  out.order.resize(cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i) out.order[histogram[out.keys[i]]++] = static_cast<std::uint32_t>(i);
}

std::size_t run_pass(State& s, const std::vector<Candidate>& cand, const Ranking& ranking, std::size_t target,
                     DecimateResult& r) {
  if (s.live_faces <= target || ranking.order.empty()) return 0;
  const std::size_t excess = s.live_faces - target, goal = (excess + 1) / 2, total = ranking.order.size();
  auto share = [&](std::size_t of, std::size_t g) {
    return std::size_t(double(of) * double(ranking.begin[g + 1] - ranking.begin[g]) / double(total));
  };
  std::array<PassTally, kSlabs + 1> tally{};
  std::size_t removed = 0;
  auto slab = [&](int g) {
    run_group(s, s.workers[g], cand, ranking, ranking.begin[g], ranking.begin[g + 1], share(excess, g), true,
              share(goal, g), tally[g]);
  };
#if defined(__SANITIZE_THREAD__)
  {  // ThreadSanitizer does not see TBB's (uninstrumented) synchronisation, but sees thread joins
    std::vector<std::thread> threads;
    for (int g = 0; g < kSlabs; ++g) threads.emplace_back(slab, g);
    for (std::thread& t : threads) t.join();
  }
#else
  parallel_for_each_task(kSlabs, slab);
#endif
  for (int g = 0; g < kSlabs; ++g) {
    removed += tally[g].faces_removed;
    r.concurrent_collapses += tally[g].collapses;
  }
  run_group(s, s.serial, cand, ranking, ranking.begin[kSlabs], ranking.begin[kSlabs + 1], excess - removed, false,
            share(goal, kSlabs), tally[kSlabs]);
  std::size_t done = 0;
  for (const PassTally& t : tally) {
    s.live_faces -= t.faces_removed;
    s.max_point_distance = std::max(s.max_point_distance, t.max_point_distance);
    r.max_quadric_error = std::max(r.max_quadric_error, t.max_quadric_error);
    add_refusals(r, t);
    done += t.collapses;
  }
  return done;
}

}  // namespace meshprep::decimate_detail
