// Evolution control's pre-filter: the plain loop and the vector version flag
// every candidate the exact tests would flag, nothing clearly outside them,
// at the right bit, for any count.
#include <cstdint>
#include <random>
#include <vector>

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
  expect_flags_match_exact_tests(filter_candidates_plain, "plain");
}

TEST(CandidateFilter, VectorVersionFlagsExactlyTheCandidatesOfTheTests) {
  const CandidateFilter avx2 = avx2_candidate_filter();
  if (!avx2) {
    // Not an x86-64 build: the plain loop is the only one and is picked.
    EXPECT_EQ(pick_candidate_filter(), &filter_candidates_plain);
    return;
  }
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    EXPECT_EQ(pick_candidate_filter(), avx2);
    expect_flags_match_exact_tests(avx2, "avx2");
  } else {
    EXPECT_EQ(pick_candidate_filter(), &filter_candidates_plain);
  }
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
  for (CandidateFilter f : {&filter_candidates_plain, pick_candidate_filter()}) {
    uint64_t bits = ~uint64_t{0};
    EXPECT_FALSE(f(query, &bits));
    EXPECT_EQ(bits, 0u);
  }
}
