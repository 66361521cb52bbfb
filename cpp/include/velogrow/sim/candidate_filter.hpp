#pragma once
// The branch-free pre-filter of evolution control's fast path: over the
// candidates gathered around a cell (structure of arrays), flag those that
// could hold a move of a point from p to q -- those that come within reach
// of q, now or after their own move, and approach q more than they are
// near p (judge's tests in controlled_move, with a margin for rounding).
//
// It decides nothing by itself: the scalar judge tests every flagged
// candidate again and unflagged ones could not hold the move. So the vector
// version (picked once per call of controlled_move, by what the CPU has) and
// the plain loop give the same step result, and the vector one may use FMA.
#include <cstdint>

#include <glm/vec3.hpp>

namespace velogrow {

/// Relative margin of the filter's tests.
inline constexpr float kCandidateMargin = 1.0001f;
/// The candidate count must be a multiple of this (pad with far points).
inline constexpr int kCandidatePad = 16;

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

bool filter_candidates_plain(const CandidateQuery &a, uint64_t *bits);
/// The AVX2 + FMA version, or null where it is not built (non-x86-64).
CandidateFilter avx2_candidate_filter();
/// The AVX2 version if this CPU has AVX2 and FMA, else the plain loop.
CandidateFilter pick_candidate_filter();

} // namespace velogrow
