#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/crack.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

TEST(OpsCrack, SinksAConnectedPathThroughTheSeed) {
  Surface s = make_plane(30.0f, 30.0f, Params{});
  CrackParams cp;
  cp.radius = 12.0f;
  cp.max_width = 3;
  cp.seed = 1;
  const CrackResult r = crack(s, glm::vec3(0.0f), cp);
  ASSERT_GT(r.path.size(), 10u);
  EXPECT_GT(r.tree_points, static_cast<int32_t>(r.path.size()));
  for (std::size_t k = 1; k < r.path.size(); ++k)
    EXPECT_TRUE(s.has_edge(r.path[k - 1], r.path[k]));
  // The selection is connected: flood it from the seed.
  std::vector<uint8_t> seen(r.selected.size(), 0);
  std::vector<int32_t> st = {r.path[0]};
  seen[r.path[0]] = 1;
  int reached = 1, selected = 0;
  while (!st.empty()) {
    const int32_t v = st.back();
    st.pop_back();
    for (int32_t j : s.ring(v))
      if (r.selected[j] && !seen[j]) {
        seen[j] = 1;
        ++reached;
        st.push_back(j);
      }
  }
  for (uint8_t f : r.selected)
    selected += f;
  EXPECT_EQ(reached, selected);
  EXPECT_GT(selected, static_cast<int>(r.path.size()));
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (r.selected[i]) {
      EXPECT_LT(s.velocities()[i].z, 0.0f);
    } else {
      EXPECT_EQ(s.velocities()[i], glm::vec3(0.0f));
    }
  }
  s.step(10);
  EXPECT_NO_THROW(check(s));
}

TEST(OpsCrack, WidestAtTheMiddleAndSeedDecides) {
  Surface s = make_plane(30.0f, 30.0f, Params{});
  CrackParams cp;
  cp.radius = 12.0f;
  const CrackResult a = crack(s, glm::vec3(0.0f), cp);
  const CrackResult b = crack(s, glm::vec3(0.0f), cp);
  EXPECT_EQ(a.path, b.path);
  cp.seed = 7;
  const CrackResult c = crack(s, glm::vec3(0.0f), cp);
  EXPECT_NE(a.path, c.path);
  const std::size_t mid = a.path.size() / 2;
  EXPECT_EQ(a.width[a.path[mid]], 5);
  EXPECT_LE(a.width[a.path.front()], 1);
  EXPECT_LE(a.width[a.path.back()], 1);
  CrackParams bad;
  bad.threshold = 1.5f;
  EXPECT_THROW(crack(s, int32_t{0}, bad), InvalidInput);
  bad = {};
  bad.radius = -2.0f;
  EXPECT_THROW(crack(s, int32_t{0}, bad), InvalidInput);
}
