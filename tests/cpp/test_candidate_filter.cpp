// Evolution control's candidate kernels: the plain loops and the vector
// versions keep (cull) and flag every candidate the exact tests would,
// nothing clearly outside them, in order, at the right place, for any run
// length and count.
#include <cmath>
#include <cstdint>
#include <utility>
#include <random>
#include <vector>

#include <glm/common.hpp>
#include <gtest/gtest.h>

#include "velogrow/sim/candidate_filter.hpp"

using namespace velogrow;

namespace {

struct Candidates {
  std::vector<float> x, y, z, x2, y2, z2;
};

// Candidates scattered around p, moving by up to `move`, so that every
// combination of near/far and approaching/receding occurs.
Candidates scatter(int n, glm::vec3 p, float extent, float move, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Candidates c;
  for (int k = 0; k < n; ++k) {
    const glm::vec3 a = p + extent * glm::vec3(u(rng), u(rng), u(rng));
    const glm::vec3 b = a + move * glm::vec3(u(rng), u(rng), u(rng));
    c.x.push_back(a.x), c.y.push_back(a.y), c.z.push_back(a.z);
    c.x2.push_back(b.x), c.y2.push_back(b.y), c.z2.push_back(b.z);
  }
  return c;
}

// The exact tests in double; `slack` widens (> 1) or narrows (< 1) them.
bool flagged_exactly(const Candidates &c, int k, glm::dvec3 q, glm::dvec3 p, double reach2,
                     double slack) {
  auto d2 = [](glm::dvec3 a, glm::dvec3 b) {
    const glm::dvec3 e = a - b;
    return e.x * e.x + e.y * e.y + e.z * e.z;
  };
  const glm::dvec3 now(c.x[k], c.y[k], c.z[k]), next(c.x2[k], c.y2[k], c.z2[k]);
  const double near2 = std::min(d2(now, q), d2(next, q));
  return near2 < reach2 * slack && near2 < d2(now, p) * slack;
}

void expect_flags_match_exact_tests(CandidateFilter filter, const char *name) {
  const float reach = 0.75f;
  for (int count : {16, 48, 64, 80, 192}) {
    for (uint32_t seed = 1; seed <= 20; ++seed) {
      const glm::vec3 p(3.0f, -2.0f, 0.5f), q = p + glm::vec3(0.1f, 0.2f, -0.15f);
      const Candidates c = scatter(count, p, 1.5f, 0.3f, seed * 31 + static_cast<uint32_t>(count));
      const CandidateQuery query{
          c.x.data(),  c.y.data(), c.z.data(), c.x2.data(), c.y2.data(),
          c.z2.data(), count,      q,          p,           reach * reach * kCandidateMargin};
      // Garbage in the words first: the filter must write every one.
      std::vector<uint64_t> bits(static_cast<std::size_t>((count + 63) / 64), ~uint64_t{0});
      const bool any = filter(query, bits.data());
      bool expect_any = false;
      int flagged = 0;
      for (int k = 0; k < count; ++k) {
        const bool bit = (bits[static_cast<std::size_t>(k / 64)] >> (k % 64)) & 1;
        flagged += bit;
        // Within the margin the answer may go either way.
        if (flagged_exactly(c, k, q, p, reach * reach, 0.999)) {
          EXPECT_TRUE(bit) << name << ": candidate " << k << " of " << count << " not flagged";
        }
        if (!flagged_exactly(c, k, q, p, reach * reach, 1.001)) {
          EXPECT_FALSE(bit) << name << ": candidate " << k << " of " << count
                            << " flagged but clearly out of the tests";
        }
        expect_any = expect_any || bit;
      }
      EXPECT_EQ(any, expect_any) << name;
      if (count % 64 != 0) { // bits past count stay clear
        EXPECT_EQ(bits.back() >> (count % 64), 0u) << name;
      }
      if (count >= 64) {
        EXPECT_GT(flagged, 0) << name << ": the scatter should give flagged candidates";
      }
    }
  }
}

} // namespace

TEST(CandidateFilter, PlainLoopFlagsExactlyTheCandidatesOfTheTests) {
  expect_flags_match_exact_tests(plain_candidate_kernels().flag, "plain");
}

TEST(CandidateFilter, VectorVersionFlagsExactlyTheCandidatesOfTheTests) {
  const CandidateFilter avx2 = avx2_candidate_kernels().flag;
  if (!avx2) {
    // Not an x86-64 build: the plain loop is the only one and is picked.
    EXPECT_EQ(pick_candidate_kernels().flag, plain_candidate_kernels().flag);
    return;
  }
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    EXPECT_EQ(pick_candidate_kernels().flag, avx2);
    expect_flags_match_exact_tests(avx2, "avx2");
  } else {
    EXPECT_EQ(pick_candidate_kernels().flag, plain_candidate_kernels().flag);
  }
}

namespace {

void expect_cull_keeps_exactly_the_near_ones(CandidateCull cull, const char *name) {
  const glm::vec3 lo(-0.5f, -0.4f, -0.3f), hi(0.6f, 0.5f, 0.4f);
  const float reach = 0.75f, cull2 = reach * reach * 1.001f;
  const int n = 200;
  const Candidates c = scatter(n, glm::vec3(0.0f), 2.0f, 0.4f, 11);
  // The source columns with the slack vector loads may read.
  auto padded = [&](const std::vector<float> &v) {
    std::vector<float> out = v;
    out.resize(v.size() + kCandidateSlack, 0.0f);
    return out;
  };
  const auto sx = padded(c.x), sy = padded(c.y), sz = padded(c.z), sx2 = padded(c.x2),
             sy2 = padded(c.y2), sz2 = padded(c.z2);
  const CandidateColumns src{sx.data(), sy.data(), sz.data(), sx2.data(), sy2.data(), sz2.data()};
  auto dist2 = [&](float x, float y, float z) {
    const glm::dvec3 v(x, y, z);
    const glm::dvec3 g = glm::max(glm::max(glm::dvec3(lo) - v, v - glm::dvec3(hi)), glm::dvec3(0));
    return g.x * g.x + g.y * g.y + g.z * g.z;
  };
  int kept_total = 0;
  // Runs of every length mod 8, starting anywhere, appended after others.
  for (auto [k0, k1] : std::vector<std::pair<int, int>>{
           {0, 0}, {3, 4}, {5, 13}, {17, 40}, {41, 90}, {90, 91}, {100, 163}, {163, 200}}) {
    const int start = 5; // candidates already gathered
    const int room = start + (k1 - k0) + kCandidateSlack;
    std::vector<float> x(room + 8, -7.0f), y = x, z = x, x2 = x, y2 = x, z2 = x;
    std::vector<int32_t> entry(room + 8, -7);
    const CandidateArrays out{x.data(),  y.data(),  z.data(),    x2.data(),
                              y2.data(), z2.data(), entry.data()};
    const int count = cull(src, k0, k1, lo, hi, cull2, out, start);
    // Nothing before `start` and nothing past the room is touched.
    for (int k = 0; k < start; ++k)
      ASSERT_EQ(entry[static_cast<std::size_t>(k)], -7) << name;
    for (int k = room; k < room + 8; ++k)
      ASSERT_EQ(entry[static_cast<std::size_t>(k)], -7) << name << ": wrote past the room";
    int at = start;
    for (int k = k0; k < k1; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const double d = std::min(dist2(c.x[u], c.y[u], c.z[u]), dist2(c.x2[u], c.y2[u], c.z2[u]));
      const bool kept = at < count && entry[static_cast<std::size_t>(at)] == k;
      if (d < reach * reach * 0.999) {
        EXPECT_TRUE(kept) << name << ": candidate " << k << " at " << std::sqrt(d) << " culled";
      }
      if (d > reach * reach * 1.01) {
        EXPECT_FALSE(kept) << name << ": candidate " << k << " at " << std::sqrt(d) << " kept";
      }
      if (kept) {
        const auto o = static_cast<std::size_t>(at++);
        EXPECT_EQ(glm::vec3(x[o], y[o], z[o]), glm::vec3(c.x[u], c.y[u], c.z[u])) << name;
        EXPECT_EQ(glm::vec3(x2[o], y2[o], z2[o]), glm::vec3(c.x2[u], c.y2[u], c.z2[u])) << name;
      }
    }
    EXPECT_EQ(at, count) << name << ": kept entries out of order or invented";
    kept_total += count - start;
  }
  EXPECT_GT(kept_total, 20) << name << ": the scatter should keep some";
  EXPECT_LT(kept_total, 150) << name << ": the scatter should cull some";
}

} // namespace

TEST(CandidateFilter, CullKeepsExactlyTheCandidatesNearTheBoxInOrder) {
  expect_cull_keeps_exactly_the_near_ones(plain_candidate_kernels().cull, "plain");
  const CandidateKernels avx2 = avx2_candidate_kernels();
  __builtin_cpu_init();
  if (avx2.cull && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    expect_cull_keeps_exactly_the_near_ones(avx2.cull, "avx2");
}

TEST(CandidateFilter, NothingFlaggedWhenEveryCandidateRecedesOrIsFar) {
  // Padding points (very far) and points moving away are never flagged.
  const int count = 32;
  std::vector<float> x(count, 1e18f), y(count, 1e18f), z(count, 1e18f);
  x[3] = 0.5f, y[3] = 0.0f, z[3] = 0.0f; // near p, and q moves away from it
  std::vector<float> x2 = x, y2 = y, z2 = z;
  x2[3] = 0.6f;
  const CandidateQuery query{x.data(),        y.data(),
                             z.data(),        x2.data(),
                             y2.data(),       z2.data(),
                             count,           glm::vec3(-0.2f, 0, 0),
                             glm::vec3(0.0f), 0.75f * 0.75f * kCandidateMargin};
  for (CandidateFilter f : {plain_candidate_kernels().flag, pick_candidate_kernels().flag}) {
    uint64_t bits = ~uint64_t{0};
    EXPECT_FALSE(f(query, &bits));
    EXPECT_EQ(bits, 0u);
  }
}
