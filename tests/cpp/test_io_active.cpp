// Active operators in the surface files: saved with their kind, name, clock
// and parameters, rebuilt exactly (a loaded surface continues bit for bit as
// the saved one), old files without them still load, and broken records are
// rejected with a message naming the problem.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "velogrow/core/errors.hpp"
#include "velogrow/io/binary_format.hpp"
#include "velogrow/io/text_format.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/ops/gravity.hpp"
#include "velogrow/ops/select.hpp"
#include "velogrow/ops/thorn.hpp"
#include "velogrow/ops/twist.hpp"
#include "velogrow/ops/velocity.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {

constexpr std::size_t kVersionAt = 8;

#define EXPECT_HAS(msg, words)                                                                     \
  EXPECT_NE((msg).find(words), std::string::npos) << "message: " << (msg)

constexpr int kThorn = 1, kGravity = 2, kTwist = 4;

/// A small inflating sphere with the chosen operators attached, each with a
/// finite duration that ends after the save of the tests below (5 steps of
/// 0.1 s) and before their continuation does (12 more steps).
Surface make_surface(int ops) {
  Surface s = make_sphere(4.0f, Params{});
  inflate(s, 1.5f);
  if (ops & kThorn) {
    ThornParams tp;
    tp.radius = 2.5f;
    tp.trend = {1.0f, 0.0f, 1.0f};
    tp.trend_strength = 0.7f;
    tp.duration = 0.75f;
    thorn(s, glm::vec3(0.0f, 0.0f, 4.0f), tp);
  }
  if (ops & kGravity) {
    GravityParams gp;
    gp.axis_origin = {0.1f, -0.2f, 0.0f};
    gp.axis = {0.0f, 1.0f, 1.0f};
    gp.strength = 0.13f;
    gp.duration = 0.9f;
    Mask m(static_cast<std::size_t>(s.num_points()), 0);
    for (int32_t i = 0; i < s.num_points(); ++i)
      m[i] = s.positions()[i].x > 0.0f ? 1 : 0;
    gravity(s, gp, m);
  }
  if (ops & kTwist) {
    TwistParams tw;
    tw.pivot = {0.0f, 0.3f, 0.0f};
    tw.axis = {0.0f, 0.0f, 1.0f};
    tw.angular_speed = -0.7f;
    tw.angle = 0.6f;
    twist(s, tw);
  }
  return s;
}

void expect_same_operators(const Surface &a, const Surface &b) {
  ASSERT_EQ(a.active_operators().size(), b.active_operators().size());
  for (std::size_t k = 0; k < a.active_operators().size(); ++k) {
    const ActiveOperator &x = *a.active_operators()[k], &y = *b.active_operators()[k];
    EXPECT_EQ(x.kind(), y.kind());
    EXPECT_EQ(x.name(), y.name());
    EXPECT_EQ(std::bit_cast<uint64_t>(x.duration()), std::bit_cast<uint64_t>(y.duration()));
    EXPECT_EQ(std::bit_cast<uint64_t>(x.elapsed()), std::bit_cast<uint64_t>(y.elapsed()));
    EXPECT_EQ(x.state(), y.state());
  }
}

void put_u32(std::string &b, std::size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k)
    b[at + k] = static_cast<char>(v >> (8 * k));
}
void append_u32(std::string &b, uint32_t v) {
  for (int k = 0; k < 4; ++k)
    b.push_back(static_cast<char>(v >> (8 * k)));
}
void append_u64(std::string &b, uint64_t v) {
  for (int k = 0; k < 8; ++k)
    b.push_back(static_cast<char>(v >> (8 * k)));
}
void append_f64(std::string &b, double v) {
  append_u64(b, std::bit_cast<uint64_t>(v));
}
void append_str(std::string &b, const std::string &s) {
  append_u32(b, static_cast<uint32_t>(s.size()));
  b += s;
}
void seal(std::string &b) {
  append_u64(b, surface_checksum(b));
}

/// One operator record of the binary format.
std::string record(const std::string &kind, const std::string &name, double duration,
                   double elapsed, const std::vector<double> &state) {
  std::string r;
  append_str(r, kind);
  append_str(r, name);
  append_f64(r, duration);
  append_f64(r, elapsed);
  append_u32(r, static_cast<uint32_t>(state.size()));
  for (double v : state)
    append_f64(r, v);
  return r;
}

/// A version 2 file of s (which must have no operators) with the operator
/// section replaced by `count` and `records`, checksum valid.
std::string with_records(const Surface &s, uint32_t count, const std::string &records) {
  EXPECT_TRUE(s.active_operators().empty());
  std::string b = serialize_binary(s);
  b.resize(b.size() - 12); // operator count 0 and checksum
  append_u32(b, count);
  b += records;
  seal(b);
  return b;
}

std::string binary_error(const std::string &b) {
  try {
    deserialize_binary(b, "test.vgs");
  } catch (const FormatError &e) {
    return e.what();
  }
  return "";
}
std::string text_error(const std::string &t) {
  try {
    deserialize_text(t, "test.vgt");
  } catch (const FormatError &e) {
    return e.what();
  }
  return "";
}

const std::vector<double> kThornState = {0.0, 0.0, 1.0, 2.5, 0.5, 1.0};

/// A surface whose thorn1 channels exist, for hand-made thorn records.
Surface thorn_channels() {
  Surface s = make_sphere(3.0f, Params{});
  s.int_channel("thorn1");
  for (const char *suffix : {".dvx", ".dvy", ".dvz", ".ox", ".oy", ".oz"})
    s.float_channel(std::string("thorn1") + suffix);
  return s;
}

} // namespace

TEST(IoActive, OperatorsRoundTripInBothFormats) {
  Surface s = make_surface(kThorn | kGravity | kTwist);
  s.step(5);
  ASSERT_EQ(active_names(s), (std::vector<std::string>{"thorn1", "gravity1", "twist1"}));
  const std::string bytes = serialize_binary(s);
  const Surface b = deserialize_binary(bytes);
  expect_same_operators(s, b);
  EXPECT_EQ(serialize_binary(b), bytes);
  const std::string text = serialize_text(s);
  EXPECT_NE(text.find("\nactive thorn thorn1 "), std::string::npos);
  const Surface t = deserialize_text(text);
  expect_same_operators(s, t);
  EXPECT_EQ(serialize_text(t), text);
  EXPECT_EQ(serialize_binary(t), bytes);
  // The twist's duration is angle / |speed|, a double no float holds.
  const double d = s.active_operators()[2]->duration();
  EXPECT_NE(static_cast<double>(static_cast<float>(d)), d);
  EXPECT_GT(s.active_operators()[0]->elapsed(), 0.0);
}

TEST(IoActive, LoadedSurfacesContinueIdentically) {
  for (int ops : {kThorn, kGravity, kTwist, kThorn | kGravity | kTwist}) {
    SCOPED_TRACE("operators " + std::to_string(ops));
    Surface s = make_surface(ops);
    s.step(5); // durations partly elapsed
    Surface b = deserialize_binary(serialize_binary(s));
    Surface t = deserialize_text(serialize_text(s));
    const std::size_t attached = s.active_operators().size();
    EXPECT_EQ(b.active_operators().size(), attached);
    s.step(12); // every operator ends on the way
    b.step(12);
    t.step(12);
    EXPECT_TRUE(s.active_operators().empty());
    const std::string want = serialize_binary(s);
    EXPECT_TRUE(serialize_binary(b) == want) << "binary round trip diverged";
    EXPECT_TRUE(serialize_binary(t) == want) << "text round trip diverged";
  }
}

TEST(IoActive, UnendingOperatorContinuesAndDetachesIdentically) {
  Surface s = make_sphere(4.0f, Params{});
  inflate(s, 1.0f);
  ThornParams tp;
  tp.radius = 3.0f;
  tp.stop_at_end = true;
  thorn(s, glm::vec3(0.0f, 0.0f, 4.0f), tp);
  s.step(4);
  Surface b = deserialize_binary(serialize_binary(s));
  s.step(6);
  b.step(6);
  EXPECT_EQ(serialize_binary(b), serialize_binary(s));
  detach_active(s, "thorn1");
  detach_active(b, "thorn1"); // stops the thorn's points, removes its channels
  EXPECT_EQ(serialize_binary(b), serialize_binary(s));
  EXPECT_FALSE(b.int_channels().count("thorn1"));
}

TEST(IoActive, LiveThornIsStoredSparsely) {
  // Off the thorn its channels hold zeros (membership, velocity share) and
  // the positions (origins): the file stores only the thorn's points.
  Surface s = make_sphere(8.0f, Params{});
  inflate(s, 1.0f);
  ThornParams tp;
  tp.radius = 2.5f;
  thorn(s, glm::vec3(0.0f, 0.0f, 8.0f), tp);
  s.step(4); // every point moved, and points were spawned
  ASSERT_GT(s.num_points(), 800);
  const auto &m = s.int_channel("thorn1");
  const auto members =
      static_cast<uint32_t>(std::count_if(m.begin(), m.end(), [](int32_t v) { return v != 0; }));
  ASSERT_GT(members, 10u);
  ASSERT_LT(members, static_cast<uint32_t>(s.num_points()) / 8);
  const std::string bytes = serialize_binary(s);
  const auto u32_at = [&](std::size_t at) {
    uint32_t v = 0;
    for (int k = 3; k >= 0; --k)
      v = (v << 8) | static_cast<uint8_t>(bytes[at + static_cast<std::size_t>(k)]);
    return v;
  };
  const std::pair<const char *, int> want[] = {
      {"thorn1", 1},    {"thorn1.dvx", 1}, {"thorn1.dvy", 1}, {"thorn1.dvz", 1},
      {"thorn1.ox", 2}, {"thorn1.oy", 3},  {"thorn1.oz", 4}};
  for (const auto &[name, encoding] : want) {
    SCOPED_TRACE(name);
    const std::string key =
        std::string(1, static_cast<char>(std::strlen(name))) + std::string(3, '\0') + name;
    const std::size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    EXPECT_EQ(bytes[at + key.size()], encoding);
    EXPECT_LE(u32_at(at + key.size() + 1), members);
  }
  EXPECT_EQ(u32_at(bytes.find(std::string("\x06\0\0\0thorn1", 10)) + 11), members);
  // And it continues exactly as the unsaved surface.
  Surface b = deserialize_binary(bytes);
  s.step(3);
  b.step(3);
  EXPECT_EQ(serialize_binary(b), serialize_binary(s));
}

TEST(IoActive, NewOperatorsAfterLoadingGetFreshNames) {
  Surface s = make_surface(kGravity);
  Surface b = deserialize_binary(serialize_binary(s));
  EXPECT_EQ(gravity(b), "gravity2");
}

TEST(IoActive, VersionOneFilesLoadWithoutOperators) {
  const Surface s = make_sphere(3.0f, Params{});
  std::string b = serialize_binary(s);
  b.resize(b.size() - 12); // a version 1 file has no operator count
  put_u32(b, kVersionAt, 1);
  seal(b);
  const Surface v1 = deserialize_binary(b);
  EXPECT_TRUE(v1.active_operators().empty());
  EXPECT_EQ(serialize_binary(v1), serialize_binary(s));

  std::string text = serialize_text(s);
  ASSERT_EQ(text.rfind("velogrow-surface-text 2\n", 0), 0u);
  text[22] = '1';
  const Surface t1 = deserialize_text(text);
  EXPECT_TRUE(t1.active_operators().empty());
  EXPECT_EQ(serialize_binary(t1), serialize_binary(s));
  // Version 1 has no active lines.
  const std::string with_op = serialize_text(make_surface(kGravity));
  std::string old = with_op;
  old[22] = '1';
  EXPECT_HAS(text_error(old), "expected 'channel' or 'end', found 'active'");
}

TEST(IoActive, FactoryRebuildsAndRejects) {
  const auto op = make_active_operator("thorn", "thorn1", 2.0, 0.5, kThornState);
  EXPECT_EQ(op->kind(), "thorn");
  EXPECT_EQ(op->name(), "thorn1");
  EXPECT_EQ(op->duration(), 2.0);
  EXPECT_EQ(op->elapsed(), 0.5);
  EXPECT_EQ(op->state(), kThornState);
  EXPECT_FALSE(op->finished());
  const auto done = make_active_operator("thorn", "thorn1", 2.0, 2.0, kThornState);
  EXPECT_TRUE(done->finished());

  auto error = [](const std::string &kind, const std::string &name, double d, double e,
                  const std::vector<double> &st) -> std::string {
    try {
      make_active_operator(kind, name, d, e, st);
    } catch (const InvalidInput &x) {
      return x.what();
    }
    return "";
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_HAS(error("blob", "blob1", 0, 0, {}), "unknown active operator kind 'blob'");
  EXPECT_HAS(error("thorn", "", 0, 0, kThornState), "empty name");
  EXPECT_HAS(error("thorn", "thorn1", -1, 0, kThornState), "duration -1");
  EXPECT_HAS(error("thorn", "thorn1", nan, 0, kThornState), "duration nan");
  EXPECT_HAS(error("thorn", "thorn1", 0, -0.5, kThornState), "elapsed -0.5");
  EXPECT_HAS(error("thorn", "thorn1", 0, 0, {1, 2, 3}), "state has 3 values, expected 6");
  EXPECT_HAS(error("gravity", "g", 0, 0, kThornState), "state has 6 values, expected 10");
  EXPECT_HAS(error("twist", "t", 0, 0, {0, 0, 0, 0, 0, 1e300}), "state value 5 = 1e+300");
  EXPECT_HAS(error("twist", "t", 0, 0, {0, nan, 0, 0, 0, 1}), "state value 1 = nan");
  EXPECT_HAS(error("thorn", "thorn1", 0, 0, {0, 0, 1, 0, 0.5, 1}), "radius");
  EXPECT_HAS(error("thorn", "thorn1", 0, 0, {0, 0, 1, 1, -0.5, 1}), "trend_strength");
  EXPECT_HAS(error("thorn", "thorn1", 0, 0, {0, 0, 1, 1, 0.5, 2}), "stop_at_end");
}

TEST(IoActive, HandMadeRecordsLoad) {
  const Surface s = thorn_channels();
  const Surface t =
      deserialize_binary(with_records(s, 1, record("thorn", "thorn1", 1.0, 0.25, kThornState)));
  ASSERT_EQ(active_names(t), std::vector<std::string>{"thorn1"});
  EXPECT_EQ(t.active_operators()[0]->state(), kThornState);
  EXPECT_EQ(t.active_operators()[0]->elapsed(), 0.25);
}

TEST(IoActive, BrokenBinaryRecordsAreRejected) {
  const Surface s = thorn_channels();
  const std::string good = record("thorn", "thorn1", 1.0, 0.25, kThornState);
  auto err = [&](uint32_t count, const std::string &records) {
    return binary_error(with_records(s, count, records));
  };
  EXPECT_HAS(err(1, record("thorx", "thorn1", 0, 0, kThornState)),
             "active operator 0: unknown active operator kind 'thorx'");
  EXPECT_HAS(err(1, record("thorn", "thorn1", 0, 0, {1, 2})), "state has 2 values, expected 6");
  EXPECT_HAS(err(1, record("thorn", "thorn1", 0, -1, kThornState)), "elapsed -1");
  EXPECT_HAS(
      err(1, record("thorn", "thorn1", std::numeric_limits<double>::infinity(), 0, kThornState)),
      "duration inf");
  EXPECT_HAS(err(1, record("", "thorn1", 0, 0, kThornState)),
             "active operator 0 has kind length 0");
  EXPECT_HAS(err(1, record(std::string(65, 'k'), "x", 0, 0, {})), "kind length 65");
  EXPECT_HAS(err(1, record("thorn", "", 0, 0, kThornState)), "name length 0");
  EXPECT_HAS(err(2, good + good), "two active operators are named 'thorn1'");
  // The counts are bounded by the bytes that are there: no huge allocation.
  EXPECT_HAS(err(0xffffffffu, good), "active operator count 4294967295 at byte");
  std::string big = good;
  put_u32(big, big.size() - 6 * 8 - 4, 0x7fffffffu);
  EXPECT_HAS(err(1, big), "state values");
  // A trailing record the count does not announce.
  EXPECT_HAS(err(0, good), "trailing garbage");
}

TEST(IoActive, OperatorChannelsOfTheWrongTypeAreRejected) {
  Surface s = make_sphere(3.0f, Params{});
  s.float_channel("gravity1"); // the members channel must be an int channel
  const std::string m = binary_error(
      with_records(s, 1, record("gravity", "gravity1", 0, 0, std::vector<double>(10, 0.5))));
  EXPECT_HAS(m, "gravity operator 'gravity1' keeps its state in int channel 'gravity1'");
}

TEST(IoActive, TruncationInTheOperatorSectionIsAFormatError) {
  Surface s = make_surface(kThorn | kTwist);
  s.step(2);
  const std::string b = serialize_binary(s);
  const std::size_t ops_at = b.size() - 8 - 2 * (4 + 5 + 4 + 6 + 16 + 4 + 6 * 8) - 4;
  for (std::size_t len = ops_at; len < b.size(); ++len) {
    const std::string m = binary_error(b.substr(0, len));
    EXPECT_HAS(m, "truncated") << "length " << len;
  }
}

TEST(IoActive, BrokenTextRecordsAreRejected) {
  Surface s = make_surface(kGravity);
  s.step(1);
  const std::string text = serialize_text(s);
  const std::size_t at = text.find("\nactive gravity gravity1 ");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find('\n', at + 1);
  const std::string head = text.substr(0, at + 1), tail = text.substr(end);
  auto err = [&](const std::string &line) { return text_error(head + line + tail); };
  // The line number of the active line in the messages.
  int line_no = 1;
  for (std::size_t k = 0; k <= at; ++k)
    line_no += text[k] == '\n';
  const std::string where = "test.vgt: line " + std::to_string(line_no) + ": ";
  EXPECT_HAS(err("active gravity gravity1 0.9 0.1 0 0 0 0 1 0 0 0 -1"),
             where + "active operator 0: gravity operator 'gravity1': state has 9 values, "
                     "expected 10");
  EXPECT_HAS(err("active gravitz gravity1 0.9 0.1 0 0 0 0 1 0 0 0 -1 0.1"),
             "unknown active operator kind 'gravitz'");
  EXPECT_HAS(err("active gravity gravity1 0.9 x 0 0 0 0 1 0 0 0 -1 0.1"),
             "bad number 'x' for the elapsed time of gravity operator 'gravity1'");
  EXPECT_HAS(err("active gravity gravity1 0.9 0.1 0 0 0 0 1 0 0 0 nan 0.1"),
             "non-finite value 'nan' for state value 8 of gravity operator 'gravity1'");
  EXPECT_HAS(err("active gravity"), where + "active operator 0 (gravity) has no name");
  EXPECT_HAS(err("active"), where + "active operator 0 has no kind");
  EXPECT_HAS(err("active gravity gravity1 0.9"), "missing the elapsed time");
  EXPECT_HAS(err("active gravity gravity1 -0.9 0 0 0 0 0 1 0 0 0 -1 0.1"), "duration -0.9");
  // A good line reads back.
  EXPECT_EQ(err(text.substr(at + 1, end - at - 1)), "");
}
