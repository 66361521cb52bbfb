#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "velogrow/auto/petri_net.hpp"
#include "velogrow/core/errors.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {
Transition arc(const std::string &name, TransitionKind kind, int from, int to, int delay = 0) {
  Transition t;
  t.name = name;
  t.kind = kind;
  t.inputs = {from};
  t.outputs = {to};
  t.delay_steps = delay;
  return t;
}

bool contains(const std::vector<int> &v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}
} // namespace

TEST(PetriNet, SoftTransitionsMoveTheTokenOneArcPerStep) {
  PetriNet net;
  const int a = net.add_place("a", true);
  const int b = net.add_place("b");
  const int c = net.add_place("c");
  net.add_transition(arc("t1", TransitionKind::Soft, a, b));
  net.add_transition(arc("t2", TransitionKind::Soft, b, c));
  Surface s = make_sphere(3.0f, Params{});
  EXPECT_EQ(net.start(), std::vector<int>{a});
  EXPECT_EQ(net.advance(s), std::vector<int>{b});
  EXPECT_EQ(net.marking()[a], 0);
  EXPECT_EQ(net.advance(s), std::vector<int>{c});
  EXPECT_TRUE(net.finished());
  EXPECT_TRUE(net.advance(s).empty());
  EXPECT_EQ(net.marking()[c], 1);
}

TEST(PetriNet, TimedTransitionFiresExactlyKStepsAfterEntry) {
  for (int k : {1, 3, 7}) {
    PetriNet net;
    const int a = net.add_place("a", true);
    const int b = net.add_place("b");
    const int c = net.add_place("c");
    net.add_transition(arc("t1", TransitionKind::Soft, a, b));
    net.add_transition(arc("t2", TransitionKind::Timed, b, c, k));
    Surface s = make_sphere(3.0f, Params{});
    net.start();
    ASSERT_EQ(net.advance(s), std::vector<int>{b}); // b entered at the end of step 1
    for (int step = 1; step < k; ++step) {
      EXPECT_TRUE(net.advance(s).empty()) << "k=" << k << " fired early at step " << step;
      EXPECT_EQ(net.marking()[b], 1);
    }
    EXPECT_EQ(net.advance(s), std::vector<int>{c}) << "k=" << k;
  }
}

TEST(PetriNet, ConditionalFiresWhenTheMeanHeightCrossesTheThreshold) {
  PetriNet net;
  const int a = net.add_place("a", true);
  const int b = net.add_place("b");
  Transition t = arc("rise", TransitionKind::Conditional, a, b);
  t.query.kind = QueryKind::MeanHeight;
  t.query.selection = "top";
  t.query.compare = Compare::Greater;
  t.query.threshold = 4.0;
  net.add_transition(t);
  Surface s = make_sphere(3.0f, Params{});
  net.start();
  EXPECT_TRUE(net.advance(s).empty()); // no selection yet: the query does not hold
  auto &top = s.int_channel("top");
  for (int32_t i = 0; i < s.num_points(); ++i)
    top[i] = s.positions()[i].z > 1.5f ? 1 : 0;
  const double h0 = PetriNet::measure(t.query, s, 0.0, nullptr);
  ASSERT_LT(h0, 4.0);
  int fired_at = -1;
  for (int step = 0; step < 40 && fired_at < 0; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.velocities()[i] = s.int_channel("top")[i] ? glm::vec3(0, 0, 2) : glm::vec3(0.0f);
    s.step();
    const double h = PetriNet::measure(t.query, s, 0.0, nullptr);
    const auto entered = net.advance(s);
    EXPECT_EQ(!entered.empty(), h > 4.0) << "mean height " << h;
    if (!entered.empty())
      fired_at = step;
  }
  EXPECT_GT(fired_at, 0);
  EXPECT_EQ(net.marking()[b], 1);
}

TEST(PetriNet, ConditionalOnPointCount) {
  PetriNet net;
  const int a = net.add_place("a", true);
  net.add_place("b");
  Transition t = arc("grown", TransitionKind::Conditional, a, 1);
  t.query.kind = QueryKind::PointCount;
  t.query.threshold = 1e9;
  net.add_transition(t);
  Surface s = make_sphere(3.0f, Params{});
  net.start();
  EXPECT_TRUE(net.advance(s).empty());
  EXPECT_EQ(net.marking()[a], 1);
}

TEST(PetriNet, AnalyzeFindsUnreachablePlaceAndDeadTransition) {
  PetriNet net;
  const int a = net.add_place("a", true);
  const int b = net.add_place("b");
  const int island = net.add_place("island");
  const int sink = net.add_place("sink");
  net.add_transition(arc("t1", TransitionKind::Soft, a, b));
  const int dead = net.add_transition(arc("from_island", TransitionKind::Soft, island, sink));
  const NetAnalysis r = net.analyze();
  EXPECT_TRUE(r.reachable[a]);
  EXPECT_TRUE(r.reachable[b]);
  EXPECT_TRUE(contains(r.unreachable, island));
  EXPECT_TRUE(contains(r.unreachable, sink));
  EXPECT_EQ(r.dead, std::vector<int>{dead});
  EXPECT_TRUE(r.bounded);
  EXPECT_EQ(r.bound, 1);
}

TEST(PetriNet, AnalyzeReportsAnUnboundedNet) {
  PetriNet net;
  const int a = net.add_place("a", true);
  const int b = net.add_place("b");
  Transition t = arc("split", TransitionKind::Soft, a, a);
  t.outputs.push_back(b); // a -> a + b: b gains a token on every firing
  net.add_transition(t);
  const NetAnalysis r = net.analyze(1000, 8);
  EXPECT_FALSE(r.bounded);
  EXPECT_EQ(r.bound, -1);
}

TEST(PetriNet, ValidationNamesTheProblem) {
  PetriNet net;
  net.add_place("a");
  try {
    net.validate();
    FAIL() << "no initial token accepted";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("no initial token"), std::string::npos);
  }
  try {
    net.add_transition(arc("t", TransitionKind::Soft, 0, 5));
    FAIL() << "dangling arc accepted";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("dangling arc"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos);
  }
  EXPECT_THROW(net.add_place("a"), InvalidInput);
  EXPECT_THROW(net.add_transition(arc("t", TransitionKind::Timed, 0, 0, -2)), InvalidInput);
  EXPECT_THROW(parse_query_kind("volume"), InvalidInput);
  EXPECT_THROW(parse_compare("=="), InvalidInput);
  net.add_place("b", true);
  net.add_place("c", true);
  EXPECT_THROW(net.validate(), InvalidInput);
}

TEST(PetriNet, AStateRestoredIntoATwinNetRunsOnTheSame) {
  auto build = [] {
    PetriNet net;
    const int a = net.add_place("a", true);
    const int b = net.add_place("b");
    const int c = net.add_place("c");
    net.add_transition(arc("t1", TransitionKind::Soft, a, b));
    net.add_transition(arc("t2", TransitionKind::Timed, b, c, 3));
    return net;
  };
  Surface s = make_sphere(3.0f, Params{});
  PetriNet net = build();
  net.start();
  net.advance(s);
  net.advance(s); // b marked for one step
  PetriNet twin = build();
  twin.restore(net.state());
  EXPECT_EQ(twin.marking(), net.marking());
  EXPECT_EQ(twin.ages(), net.ages());
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(twin.advance(s), net.advance(s)) << k;
  EXPECT_TRUE(twin.finished());
  EXPECT_EQ(twin.fire_counts(), net.fire_counts());
  // A state of another shape, or with a negative count, is refused.
  NetState bad = net.state();
  bad.tokens.pop_back();
  EXPECT_THROW(twin.restore(bad), InvalidInput);
  bad = net.state();
  bad.ages[0] = -1;
  EXPECT_THROW(twin.restore(bad), InvalidInput);
  // A net not started has no state.
  bad = net.state();
  bad.started = false;
  EXPECT_THROW(twin.restore(bad), InvalidInput);
  EXPECT_EQ(twin.marking(), net.marking()); // refused states changed nothing
}
