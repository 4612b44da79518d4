// One ranked collapse pass of the decimate stage (as meshoptimizer's simplifier): candidates in
// error order, each checked against the current geometry and committed at once; a commit locks
// both endpoints for the rest of the pass, so the pass's collapses form an independent set.
// The checks read the state only (check_collapse takes it const, with its own Scratch), which
// keeps them safe to run concurrently. A batched parallel validation over strongly independent
// sets (disjoint closed 1-rings) was measured slower here: the rank order is spatially coherent,
// so most of a batch conflicts and is deferred, and scattering the order costs cache locality.
// Speculative checking (verdicts computed in parallel against the state at the start of a block
// of the order, reused unless an earlier commit of the block touched the closed 1-rings) was
// measured useless for the same reason: on the 1M-face torus only ~2% of the checks had clean
// 1-rings even for blocks of 256 candidates (0.2% for 16384).
#include "pipeline/decimate_detail.h"

#include <algorithm>
#include <cmath>

namespace meshprep::decimate_detail {

namespace {

void count_refusal(DecimateResult& r, Verdict v) {
  switch (v) {
    case Verdict::Flip: ++r.refused_by_flip; break;
    case Verdict::Link: ++r.refused_by_link; break;
    case Verdict::Degenerate: ++r.refused_by_degenerate; break;
    case Verdict::Normal: ++r.refused_by_normal; break;
    case Verdict::Error: ++r.refused_by_error; break;
    case Verdict::Quality: ++r.refused_by_quality; break;
    case Verdict::Feature: ++r.refused_by_feature; break;
    case Verdict::SelfIntersection: ++r.refused_by_self_intersection; break;
    case Verdict::Ok: break;
  }
}

}  // namespace

std::size_t run_pass(State& s, const std::vector<Candidate>& cand, const std::vector<std::uint32_t>& order,
                     std::size_t target, DecimateResult& r) {
  const std::size_t goal = (s.live_faces - target + 1) / 2;
  const double error_goal = goal < order.size() ? 1.5 * cand[order[goal]].error : INFINITY;
  std::size_t done = 0;
  const std::size_t n = order.size();
  for (std::size_t at = 0; at < n; ++at) {
    if (s.live_faces <= target) break;
    // The rank order scatters over the mesh: fetch the candidates ahead of time, and the first
    // vertex data of the nearer ones (the loop is bound by these cache misses more than by its
    // arithmetic: commit CPU time 0.75 -> 0.48 s on the 500k-face torus, min of 5; prefetching
    // the adjacent faces too measured no better).
    if (at + 16 < n) __builtin_prefetch(&cand[order[at + 16]]);
    if (at + 8 < n) {
      const Candidate& ahead = cand[order[at + 8]];
      for (const std::uint32_t w : {ahead.from, ahead.to}) {
        __builtin_prefetch(&s.locked[w]);
        __builtin_prefetch(&s.adj_offset[w]);
        __builtin_prefetch(&s.pos[w]);
      }
    }
    const Candidate& c = cand[order[at]];
    if (c.error > error_goal && done > goal / 10) break;
    if (s.locked[c.from] || s.locked[c.to]) continue;
    const Verdict v = check_collapse(s, s.serial, c);
    if (v != Verdict::Ok) {
      count_refusal(r, v);
      continue;
    }
    commit_collapse(s, s.serial, c);
    r.max_quadric_error = std::max(r.max_quadric_error, c.error);
    ++done;
  }
  return done;
}

}  // namespace meshprep::decimate_detail
