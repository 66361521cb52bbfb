#include "velogrow/sim/candidate_filter.hpp"

#include <algorithm>
#include <array>
#include <bit>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "velogrow/sim/grid.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VELOGROW_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace velogrow {

namespace {

int cull_plain(const CandidateColumns &s, int32_t k0, int32_t k1, glm::vec3 lo, glm::vec3 hi,
               float cull2, const CandidateArrays &out, int count) {
  for (int32_t k = k0; k < k1; ++k) {
    const auto u = static_cast<std::size_t>(k);
    const float a = box_distance2({s.x[u], s.y[u], s.z[u]}, lo, hi);
    const float b = box_distance2({s.x2[u], s.y2[u], s.z2[u]}, lo, hi);
    const auto o = static_cast<std::size_t>(count);
    out.x[o] = s.x[u], out.y[o] = s.y[u], out.z[o] = s.z[u];
    out.x2[o] = s.x2[u], out.y2[o] = s.y2[u], out.z2[o] = s.z2[u];
    out.entry[o] = k;
    count += static_cast<int>(std::min(a, b) <= cull2);
  }
  return count;
}

// A candidate within reach of q now or after its move is within reach +
// max_move of q now, so judge's first reject (beyond reach + max_move) needs
// no test here.
bool flag_plain(const CandidateQuery &a, uint64_t *bits) {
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

#ifdef VELOGROW_X86_KERNELS
// For each 8-bit keep mask, the lanes to keep, first to last (the rest 0):
// a permutation that packs them to the front.
constexpr std::array<std::array<int32_t, 8>, 256> kPack = [] {
  std::array<std::array<int32_t, 8>, 256> t{};
  for (int m = 0; m < 256; ++m) {
    int n = 0;
    for (int lane = 0; lane < 8; ++lane)
      if (m >> lane & 1)
        t[static_cast<std::size_t>(m)][static_cast<std::size_t>(n++)] = lane;
  }
  return t;
}();

__attribute__((target("avx2,fma"), always_inline)) inline __m256 len2(__m256 x, __m256 y,
                                                                      __m256 z) {
  return _mm256_fmadd_ps(z, z, _mm256_fmadd_ps(y, y, _mm256_mul_ps(x, x)));
}

__attribute__((target("avx2,fma"), always_inline)) inline __m256 gap(__m256 v, __m256 lo,
                                                                     __m256 hi) {
  return _mm256_max_ps(_mm256_max_ps(_mm256_sub_ps(lo, v), _mm256_sub_ps(v, hi)),
                       _mm256_setzero_ps());
}

__attribute__((target("avx2,fma"))) int cull_avx2(const CandidateColumns &s, int32_t k0, int32_t k1,
                                                  glm::vec3 lo, glm::vec3 hi, float cull2,
                                                  const CandidateArrays &out, int count) {
  const __m256 lx = _mm256_set1_ps(lo.x), ly = _mm256_set1_ps(lo.y), lz = _mm256_set1_ps(lo.z);
  const __m256 hx = _mm256_set1_ps(hi.x), hy = _mm256_set1_ps(hi.y), hz = _mm256_set1_ps(hi.z);
  const __m256 c2 = _mm256_set1_ps(cull2);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int32_t k = k0; k < k1; k += 8) {
    const __m256 x = _mm256_loadu_ps(s.x + k), y = _mm256_loadu_ps(s.y + k),
                 z = _mm256_loadu_ps(s.z + k);
    const __m256 x2 = _mm256_loadu_ps(s.x2 + k), y2 = _mm256_loadu_ps(s.y2 + k),
                 z2 = _mm256_loadu_ps(s.z2 + k);
    const __m256 a = len2(gap(x, lx, hx), gap(y, ly, hy), gap(z, lz, hz));
    const __m256 b = len2(gap(x2, lx, hx), gap(y2, ly, hy), gap(z2, lz, hz));
    // Lanes past k1 (the loads run over by up to 7 values) are dropped.
    const int tail = std::min(8, k1 - k);
    const int keep =
        _mm256_movemask_ps(_mm256_cmp_ps(_mm256_min_ps(a, b), c2, _CMP_LE_OQ)) & ((1 << tail) - 1);
    const __m256i perm = _mm256_loadu_si256(
        reinterpret_cast<const __m256i *>(kPack[static_cast<std::size_t>(keep)].data()));
    _mm256_storeu_ps(out.x + count, _mm256_permutevar8x32_ps(x, perm));
    _mm256_storeu_ps(out.y + count, _mm256_permutevar8x32_ps(y, perm));
    _mm256_storeu_ps(out.z + count, _mm256_permutevar8x32_ps(z, perm));
    _mm256_storeu_ps(out.x2 + count, _mm256_permutevar8x32_ps(x2, perm));
    _mm256_storeu_ps(out.y2 + count, _mm256_permutevar8x32_ps(y2, perm));
    _mm256_storeu_ps(out.z2 + count, _mm256_permutevar8x32_ps(z2, perm));
    const __m256i entry = _mm256_add_epi32(_mm256_set1_epi32(k), lanes);
    _mm256_storeu_si256(reinterpret_cast<__m256i *>(out.entry + count),
                        _mm256_permutevar8x32_epi32(entry, perm));
    count += std::popcount(static_cast<unsigned>(keep));
  }
  return count;
}

__attribute__((target("avx2,fma"))) bool flag_avx2(const CandidateQuery &a, uint64_t *bits) {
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
#endif

} // namespace

CandidateKernels plain_candidate_kernels() {
  return {cull_plain, flag_plain};
}

CandidateKernels avx2_candidate_kernels() {
#ifdef VELOGROW_X86_KERNELS
  return {cull_avx2, flag_avx2};
#else
  return {nullptr, nullptr};
#endif
}

CandidateKernels pick_candidate_kernels() {
#ifdef VELOGROW_X86_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return avx2_candidate_kernels();
#endif
  return plain_candidate_kernels();
}

} // namespace velogrow
