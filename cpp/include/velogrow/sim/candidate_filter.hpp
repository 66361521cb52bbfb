#pragma once
// The two branch-free kernels of evolution control's fast path.
//
// - cull: while the candidates of a cell are gathered from the grid's
//   columns, keep those whose position or destination lies within reach of
//   the box of the cell's destinations (no other can hold a move that ends
//   in that box).
// - flag: over the gathered candidates, flag those that could hold a move of
//   a point from p to q -- that come within reach of q, now or after their
//   own move, and approach q more than they are near p (judge's tests in
//   controlled_move, with a margin for rounding).
//
// Neither decides anything: the scalar judge tests every flagged candidate
// again, and a candidate culled or left unflagged could not hold the move.
// So the vector versions (picked once per call of controlled_move, by what
// the CPU has) and the plain loops give the same step result, and the
// vector ones may use FMA.
#include <cstdint>

#include <glm/vec3.hpp>

namespace velogrow {

/// Relative margin of the flag test.
inline constexpr float kCandidateMargin = 1.0001f;
/// The gathered count must be a multiple of this (pad with far points).
inline constexpr int kCandidatePad = 16;
/// Values readable past the end of the source columns and past the end of
/// what the cull writes: vector loads and stores run over by up to this.
inline constexpr int kCandidateSlack = 8;

/// Source columns (the grid's, in entry order).
struct CandidateColumns {
  const float *x, *y, *z, *x2, *y2, *z2;
};
/// Gathered candidates: positions, positions after their move, grid entry.
struct CandidateArrays {
  float *x, *y, *z, *x2, *y2, *z2;
  int32_t *entry;
};

/// Appends entries [k0, k1) of `src` whose position or destination is
/// within sqrt(cull2) of the box [lo, hi] to `out` from index `count`, in
/// order, and returns the new count. `out` needs room for
/// count + (k1 - k0) + kCandidateSlack values.
using CandidateCull = int (*)(const CandidateColumns &src, int32_t k0, int32_t k1, glm::vec3 lo,
                              glm::vec3 hi, float cull2, const CandidateArrays &out, int count);

struct CandidateQuery {
  const float *x, *y, *z;    ///< candidate positions
  const float *x2, *y2, *z2; ///< candidate positions after their move
  int count;                 ///< a multiple of kCandidatePad
  glm::vec3 q;               ///< where the moving point is going
  glm::vec3 p;               ///< where it is
  float reach2m;             ///< reach^2 times kCandidateMargin
};
/// Sets bit k of bits[k / 64] (all ceil(count / 64) words are written) for
/// each flagged candidate k; returns whether any is flagged.
using CandidateFilter = bool (*)(const CandidateQuery &, uint64_t *bits);

struct CandidateKernels {
  CandidateCull cull;
  CandidateFilter flag;
};
/// The plain loops (any CPU).
CandidateKernels plain_candidate_kernels();
/// The AVX2 + FMA versions; both null where they are not built (not x86-64).
CandidateKernels avx2_candidate_kernels();
/// The AVX2 versions if this CPU has AVX2 and FMA, else the plain loops.
CandidateKernels pick_candidate_kernels();

} // namespace velogrow
