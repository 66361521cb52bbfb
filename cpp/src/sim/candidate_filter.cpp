#include "velogrow/sim/candidate_filter.hpp"

#include <algorithm>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VELOGROW_X86_FILTER 1
#include <immintrin.h>
#endif

namespace velogrow {

// A candidate within reach of q now or after its move is within reach +
// max_move of q now, so judge's first reject (beyond reach + max_move) needs
// no test here.
bool filter_candidates_plain(const CandidateQuery &a, uint64_t *bits) {
  std::fill(bits, bits + (a.count + 63) / 64, uint64_t{0});
  uint64_t any = 0;
  for (int k = 0; k < a.count; ++k) {
    const float ax = a.x[k] - a.q.x, ay = a.y[k] - a.q.y, az = a.z[k] - a.q.z;
    const float bx = a.x2[k] - a.q.x, by = a.y2[k] - a.q.y, bz = a.z2[k] - a.q.z;
    const float cx = a.x[k] - a.p.x, cy = a.y[k] - a.p.y, cz = a.z[k] - a.p.z;
    const float near2 = std::min(ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz);
    const float old2 = cx * cx + cy * cy + cz * cz;
    const uint64_t hit = static_cast<uint64_t>(near2 < a.reach2m) &
                         static_cast<uint64_t>(near2 < old2 * kCandidateMargin);
    bits[k >> 6] |= hit << (k & 63);
    any |= hit;
  }
  return any != 0;
}

#ifdef VELOGROW_X86_FILTER
namespace {
__attribute__((target("avx2,fma"), always_inline)) inline __m256 len2(__m256 x, __m256 y,
                                                                      __m256 z) {
  return _mm256_fmadd_ps(z, z, _mm256_fmadd_ps(y, y, _mm256_mul_ps(x, x)));
}

__attribute__((target("avx2,fma"))) bool filter_avx2(const CandidateQuery &a, uint64_t *bits) {
  const __m256 qx = _mm256_set1_ps(a.q.x), qy = _mm256_set1_ps(a.q.y), qz = _mm256_set1_ps(a.q.z);
  const __m256 px = _mm256_set1_ps(a.p.x), py = _mm256_set1_ps(a.p.y), pz = _mm256_set1_ps(a.p.z);
  const __m256 r2 = _mm256_set1_ps(a.reach2m), margin = _mm256_set1_ps(kCandidateMargin);
  uint64_t any = 0;
  for (int k0 = 0; k0 < a.count; k0 += 64) {
    uint64_t word = 0;
    const int end = std::min(a.count, k0 + 64);
    for (int k = k0; k < end; k += 8) {
      const __m256 x = _mm256_loadu_ps(a.x + k), y = _mm256_loadu_ps(a.y + k),
                   z = _mm256_loadu_ps(a.z + k);
      const __m256 now2 = len2(_mm256_sub_ps(x, qx), _mm256_sub_ps(y, qy), _mm256_sub_ps(z, qz));
      const __m256 next2 = len2(_mm256_sub_ps(_mm256_loadu_ps(a.x2 + k), qx),
                                _mm256_sub_ps(_mm256_loadu_ps(a.y2 + k), qy),
                                _mm256_sub_ps(_mm256_loadu_ps(a.z2 + k), qz));
      const __m256 old2 = len2(_mm256_sub_ps(x, px), _mm256_sub_ps(y, py), _mm256_sub_ps(z, pz));
      const __m256 near2 = _mm256_min_ps(now2, next2);
      const __m256 hit =
          _mm256_and_ps(_mm256_cmp_ps(near2, r2, _CMP_LT_OQ),
                        _mm256_cmp_ps(near2, _mm256_mul_ps(old2, margin), _CMP_LT_OQ));
      word |= static_cast<uint64_t>(static_cast<uint32_t>(_mm256_movemask_ps(hit))) << (k - k0);
    }
    bits[k0 >> 6] = word;
    any |= word;
  }
  return any != 0;
}
} // namespace
#endif

CandidateFilter avx2_candidate_filter() {
#ifdef VELOGROW_X86_FILTER
  return filter_avx2;
#else
  return nullptr;
#endif
}

CandidateFilter pick_candidate_filter() {
#ifdef VELOGROW_X86_FILTER
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return filter_avx2;
#endif
  return filter_candidates_plain;
}

} // namespace velogrow
