// Persistence of a surface's state: exact round trips in both formats, and
// loaders that reject truncated, corrupted and hostile files cleanly.
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "velogrow/core/errors.hpp"
#include "velogrow/io/surface_file.hpp"
#include "velogrow/io/surface_state.hpp"

namespace fs = std::filesystem;
using namespace velogrow;

namespace {

// Binary layout offsets (see binary_format.hpp).
constexpr std::size_t kVersionAt = 8;
constexpr std::size_t kMarkerAt = 12;
constexpr std::size_t kRMinAt = 16;
constexpr std::size_t kAppendedAt = 69;
constexpr std::size_t kNumPointsAt = 77;
constexpr std::size_t kArraysAt = 85;

Params test_params() {
  Params p;
  p.r_min = 0.25f;
  p.r_max = 0.6f;
  p.dt = 0.05f;
  p.cell_size = 0.7f;
  p.substep_fraction = 0.5f;
  p.relax = 0.1f;
  p.face_normals = false;
  p.threads = 3;
  p.reorder_fraction = 0.25f;
  return p;
}

/// An octahedron (points 0-5, closed) and an open square of two triangles
/// (points 6-9, all on the boundary), with every attribute and two channels
/// set to values that are awkward to round-trip.
Surface make_test_surface() {
  const std::vector<glm::vec3> pos = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1},
                                      {0, 0, -1}, {3, 0, 0},  {4, 0, 0}, {4, 1, 0},  {3, 1, 0}};
  const std::vector<std::array<int32_t, 3>> tris = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5},
                                                    {6, 7, 8}, {6, 8, 9}};
  Surface s = Surface::from_triangles(pos, tris, test_params());
  const int32_t n = s.num_points();
  for (int32_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    s.positions()[i] += glm::vec3(1.0f / 3.0f, -0.0f, 1e-7f * f);
    s.velocities()[i] = glm::vec3(0.1f * f, -f / 7.0f, 1e-40f); // 1e-40 is subnormal
    s.colors()[i] = glm::vec3(f / 9.0f, 1.0f - f / 11.0f, 0.5f);
    s.uvs()[i] = glm::vec2(f / 13.0f, std::nextafter(1.0f, 2.0f));
  }
  auto &w = s.float_channel("weight");
  auto &r = s.int_channel("region");
  for (int32_t i = 0; i < n; ++i) {
    w[i] = std::sqrt(static_cast<float>(i) + 0.5f);
    r[i] = i % 3 == 0 ? std::numeric_limits<int32_t>::min() : i * 1000 - 4000;
  }
  s.float_channel("name with spaces %");
  // Start point 4's closed ring at another neighbour: still valid, and the
  // file must keep the rotation exactly.
  int32_t *ring = s.ring_data(4);
  std::rotate(ring, ring + 1, ring + s.valence(4));
  s.set_time(1.0 / 3.0);
  s.set_steps_done(12345);
  s.set_initial_components(2);
  return s;
}

template <class T> bool same_bits(const T &a, const T &b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

template <class A> void expect_same_array(const A &a, const A &b, const char *what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_TRUE(same_bits(a[i], b[i])) << what << " differs at point " << i;
}

void expect_same_surface(const Surface &a, const Surface &b) {
  const Params &p = a.params(), &q = b.params();
  EXPECT_TRUE(same_bits(p.r_min, q.r_min));
  EXPECT_TRUE(same_bits(p.r_max, q.r_max));
  EXPECT_TRUE(same_bits(p.dt, q.dt));
  EXPECT_TRUE(same_bits(p.cell_size, q.cell_size));
  EXPECT_TRUE(same_bits(p.substep_fraction, q.substep_fraction));
  EXPECT_TRUE(same_bits(p.relax, q.relax));
  EXPECT_EQ(p.face_normals, q.face_normals);
  EXPECT_EQ(p.threads, q.threads);
  EXPECT_TRUE(same_bits(p.reorder_fraction, q.reorder_fraction));
  EXPECT_TRUE(same_bits(a.time(), b.time()));
  EXPECT_EQ(a.steps_done(), b.steps_done());
  EXPECT_EQ(a.initial_components(), b.initial_components());
  EXPECT_EQ(a.appended_since_reorder(), b.appended_since_reorder());
  ASSERT_EQ(a.num_points(), b.num_points());
  expect_same_array(a.positions(), b.positions(), "position");
  expect_same_array(a.normals(), b.normals(), "normal");
  expect_same_array(a.velocities(), b.velocities(), "velocity");
  expect_same_array(a.colors(), b.colors(), "color");
  expect_same_array(a.uvs(), b.uvs(), "uv");
  for (int32_t i = 0; i < a.num_points(); ++i) {
    EXPECT_EQ(a.is_boundary(i), b.is_boundary(i)) << "point " << i;
    EXPECT_EQ(a.is_dead(i), b.is_dead(i)) << "point " << i;
    const auto ra = a.ring(i), rb = b.ring(i);
    EXPECT_EQ(std::vector<int32_t>(ra.begin(), ra.end()),
              std::vector<int32_t>(rb.begin(), rb.end()))
        << "ring of point " << i;
  }
  ASSERT_EQ(a.float_channels().size(), b.float_channels().size());
  ASSERT_EQ(a.int_channels().size(), b.int_channels().size());
  for (const auto &[name, ch] : a.float_channels()) {
    ASSERT_TRUE(b.float_channels().count(name)) << name;
    expect_same_array(ch, b.float_channels().at(name), name.c_str());
  }
  for (const auto &[name, ch] : a.int_channels()) {
    ASSERT_TRUE(b.int_channels().count(name)) << name;
    expect_same_array(ch, b.int_channels().at(name), name.c_str());
  }
}

void put_u32(std::string &b, std::size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k)
    b[at + k] = static_cast<char>(v >> (8 * k));
}
void put_u64(std::string &b, std::size_t at, uint64_t v) {
  for (int k = 0; k < 8; ++k)
    b[at + k] = static_cast<char>(v >> (8 * k));
}
/// Rewrites the checksum so that a patched file gets past it.
void reseal(std::string &b) {
  put_u64(b, b.size() - 8, surface_checksum(std::string_view(b).substr(0, b.size() - 8)));
}

/// The message of the FormatError that decoding throws ("" if none).
template <class F> std::string format_error_of(F &&f) {
  try {
    f();
  } catch (const FormatError &e) {
    return e.what();
  }
  return "";
}
std::string binary_error(const std::string &b) {
  return format_error_of([&] { deserialize_binary(b, "test.vgs"); });
}
std::string text_error(const std::string &t) {
  return format_error_of([&] { deserialize_text(t, "test.vgt"); });
}

#define EXPECT_HAS(msg, words)                                                                     \
  EXPECT_NE((msg).find(words), std::string::npos) << "message: " << (msg)
#define ASSERT_HAS(msg, words)                                                                     \
  ASSERT_NE((msg).find(words), std::string::npos) << "message: " << (msg)

struct Layout {
  std::size_t n, pos, nrm, vel, col, uv, val, bnd, ring;
};
Layout layout(int32_t n) {
  const auto un = static_cast<std::size_t>(n);
  Layout L{un, kArraysAt, 0, 0, 0, 0, 0, 0, 0};
  L.nrm = L.pos + 12 * un;
  L.vel = L.nrm + 12 * un;
  L.col = L.vel + 12 * un;
  L.uv = L.col + 12 * un;
  L.val = L.uv + 8 * un;
  L.bnd = L.val + un;
  L.ring = L.bnd + un;
  return L;
}
/// Offset of ring entry k of point i.
std::size_t ring_at(const Surface &s, int32_t i, int k) {
  std::size_t at = layout(s.num_points()).ring;
  for (int32_t j = 0; j < i; ++j)
    at += 4u * static_cast<std::size_t>(s.valence(j));
  return at + 4u * static_cast<std::size_t>(k);
}

class TempDir {
public:
  TempDir() {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("velogrow_surface_file_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string operator/(const std::string &name) const { return (dir_ / name).string(); }
  const fs::path &path() const { return dir_; }

private:
  fs::path dir_;
};

} // namespace

// --- round trips ---------------------------------------------------------------

TEST(SurfaceFile, TestSurfaceIsSound) {
  const Surface s = make_test_surface();
  EXPECT_EQ(find_state_defect(s), "");
  EXPECT_EQ(s.num_points(), 10);
  EXPECT_EQ(s.count_components(), 2);
}

TEST(SurfaceFile, BinaryRoundTripIsBitExact) {
  const Surface s = make_test_surface();
  const std::string bytes = serialize_binary(s);
  ASSERT_EQ(bytes.substr(0, 8), "VELOGROW");
  const Surface t = deserialize_binary(bytes);
  expect_same_surface(s, t);
  EXPECT_EQ(serialize_binary(t), bytes);
}

TEST(SurfaceFile, TextRoundTripIsBitExact) {
  const Surface s = make_test_surface();
  const std::string text = serialize_text(s);
  ASSERT_EQ(text.rfind("velogrow-surface-text 2\n", 0), 0u);
  const Surface t = deserialize_text(text);
  expect_same_surface(s, t);
  EXPECT_EQ(serialize_text(t), text);
  // The two formats carry the same state.
  EXPECT_EQ(serialize_binary(t), serialize_binary(s));
}

TEST(SurfaceFile, EmptySurfaceRoundTrips) {
  const Surface s(test_params());
  expect_same_surface(s, deserialize_binary(serialize_binary(s)));
  expect_same_surface(s, deserialize_text(serialize_text(s)));
}

TEST(SurfaceFile, AppendedCounterRoundTrips) {
  EXPECT_EQ(make_blank_surface(test_params(), 10, 4).appended_since_reorder(), 4);
  EXPECT_EQ(make_blank_surface(test_params(), 10, 7).appended_since_reorder(), 7);
  EXPECT_EQ(make_blank_surface(test_params(), 10, 0).appended_since_reorder(), 0);
  std::string bytes = serialize_binary(make_test_surface());
  put_u64(bytes, kAppendedAt, 5);
  reseal(bytes);
  const Surface t = deserialize_binary(bytes);
  EXPECT_EQ(t.appended_since_reorder(), 5);
  EXPECT_EQ(serialize_binary(t), bytes);
  EXPECT_EQ(deserialize_text(serialize_text(t)).appended_since_reorder(), 5);
  // More than the points (appended, then fused away): kept as it is, so a
  // file round-trips byte for byte. It was cut to num_points - 3.
  const auto big = static_cast<uint64_t>(t.num_points()) + 1000;
  put_u64(bytes, kAppendedAt, big);
  reseal(bytes);
  const Surface u = deserialize_binary(bytes);
  EXPECT_EQ(u.appended_since_reorder(), static_cast<int64_t>(big));
  EXPECT_EQ(serialize_binary(u), bytes);
  EXPECT_EQ(deserialize_text(serialize_text(u)).appended_since_reorder(),
            static_cast<int64_t>(big));
}

TEST(SurfaceFile, SaveAndLoadFilesInBothFormats) {
  TempDir dir;
  const Surface s = make_test_surface();
  for (const char *name : {"a.vgs", "b.bin", "c.vgt", "d.TXT", "e.VgT"}) {
    const std::string path = dir / name;
    save_surface(s, path);
    EXPECT_FALSE(fs::exists(path + ".tmp")) << name;
    std::ifstream in(path, std::ios::binary);
    std::string head(8, '\0');
    in.read(head.data(), 8);
    EXPECT_EQ(head == "VELOGROW", !is_text_surface_path(path)) << name;
    expect_same_surface(s, load_surface(path));
    save_surface(s, path); // overwriting an existing file works
    expect_same_surface(s, load_surface(path));
  }
  // The format is recognised by content, not by name.
  fs::copy_file(dir / "c.vgt", dir / "text_named.vgs");
  expect_same_surface(s, load_surface(dir / "text_named.vgs"));
}

// --- truncation and corruption -------------------------------------------------

TEST(SurfaceFile, BinaryTruncationAtEveryOffsetThrowsFormatError) {
  const std::string bytes = serialize_binary(make_test_surface());
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    const std::string msg = binary_error(bytes.substr(0, len));
    ASSERT_HAS(msg, "truncated") << " at length " << len;
    ASSERT_HAS(msg, "test.vgs: ") << " at length " << len;
  }
  EXPECT_HAS(binary_error(bytes.substr(0, layout(10).nrm + 12 * 7 + 5)),
             "while reading normals of point 7");
}

TEST(SurfaceFile, TextTruncationAtEveryOffsetThrowsOrLosesOnlyTheLastNewline) {
  const Surface s = make_test_surface();
  const std::string text = serialize_text(s);
  for (std::size_t len = 0; len < text.size(); ++len) {
    try {
      const Surface t = deserialize_text(text.substr(0, len));
      ASSERT_EQ(len, text.size() - 1) << "a truncated text loaded";
      expect_same_surface(s, t);
    } catch (const FormatError &) {
    }
  }
}

TEST(SurfaceFile, RandomByteFlipsAreDetected) {
  const std::string bytes = serialize_binary(make_test_surface());
  std::mt19937 rng(20240601);
  std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1);
  std::uniform_int_distribution<int> mask(1, 255), flips(1, 3);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string b = bytes;
    for (int f = flips(rng); f > 0; --f)
      b[where(rng)] ^= static_cast<char>(mask(rng));
    if (b == bytes)
      continue;
    // FNV-1a catches every single-byte change; the structure checks run first.
    EXPECT_NE(binary_error(b), "") << "trial " << trial;
  }
}

TEST(SurfaceFile, RandomByteFlipsBehindAValidChecksumLoadOnlySoundSurfaces) {
  // A hostile file carries a correct checksum: the validation must hold alone.
  const std::string bytes = serialize_binary(make_test_surface());
  std::mt19937 rng(77);
  std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 9);
  std::uniform_int_distribution<int> mask(1, 255), flips(1, 3);
  int loaded = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    std::string b = bytes;
    for (int f = flips(rng); f > 0; --f)
      b[where(rng)] ^= static_cast<char>(mask(rng));
    reseal(b);
    try {
      const Surface t = deserialize_binary(b);
      EXPECT_EQ(find_state_defect(t), "");
      ++loaded;
    } catch (const FormatError &) {
    }
  }
  EXPECT_GT(loaded, 0); // flips in floats and channel values are legitimate
}

TEST(SurfaceFile, RandomTextCorruptionLoadsOnlySoundSurfaces) {
  const std::string text = serialize_text(make_test_surface());
  std::mt19937 rng(4242);
  std::uniform_int_distribution<std::size_t> where(0, text.size() - 1);
  const std::string alphabet = "0123456789-+.e eE\n#%abc=nan\r\t";
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string t = text;
    for (int f = 0; f < 2; ++f)
      t[where(rng)] = alphabet[pick(rng)];
    try {
      EXPECT_EQ(find_state_defect(deserialize_text(t)), "");
    } catch (const FormatError &) {
    }
  }
}

TEST(SurfaceFile, HugePointCountIsRejectedWithoutAllocating) {
  const std::string bytes = serialize_binary(make_test_surface());
  const auto start = std::chrono::steady_clock::now();
  std::string b = bytes;
  put_u64(b, kNumPointsAt, uint64_t{1} << 40);
  EXPECT_HAS(binary_error(b), "num_points = 1099511627776");
  // Within the index range but far more than the bytes can hold (an
  // allocation this large would abort under AddressSanitizer).
  put_u64(b, kNumPointsAt, std::numeric_limits<int32_t>::max());
  reseal(b);
  EXPECT_HAS(binary_error(b), "truncated");
  std::string t = serialize_text(make_test_surface());
  const std::size_t at = t.find("num_points = 10");
  ASSERT_NE(at, std::string::npos);
  EXPECT_HAS(text_error(t.substr(0, at) + "num_points = 2000000000" + t.substr(at + 15)),
             "can hold at most");
  EXPECT_HAS(text_error(t.substr(0, at) + "num_points = 1099511627776" + t.substr(at + 15)),
             "out of range");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(SurfaceFile, HeaderErrorsNameTheProblem) {
  const std::string bytes = serialize_binary(make_test_surface());
  std::string b = bytes;
  b[0] = 'X';
  EXPECT_HAS(binary_error(b), "bad magic: not a velogrow surface file");
  EXPECT_HAS(binary_error("hello"), "bad magic");
  b = bytes;
  put_u32(b, kVersionAt, 7);
  EXPECT_HAS(binary_error(b), "unsupported format version 7 (this build reads 1 to 3)");
  b = bytes;
  put_u32(b, kMarkerAt, 0x04030201u);
  EXPECT_HAS(binary_error(b), "big-endian");
  b = bytes;
  b[layout(10).pos + 5] ^= 1;
  EXPECT_HAS(binary_error(b), "checksum mismatch: file corrupted");
  b = bytes;
  b[b.size() - 1] ^= 0x40;
  EXPECT_HAS(binary_error(b), "checksum mismatch");
  EXPECT_HAS(binary_error(bytes + "x"), "1 bytes of trailing garbage");
}

TEST(SurfaceFile, HostileContentBehindAValidChecksumIsRejected) {
  const Surface s = make_test_surface();
  const std::string bytes = serialize_binary(s);
  const Layout L = layout(s.num_points());
  auto patched = [&](std::size_t at, uint32_t v) {
    std::string b = bytes;
    put_u32(b, at, v);
    reseal(b);
    return binary_error(b);
  };
  auto patched_byte = [&](std::size_t at, uint8_t v) {
    std::string b = bytes;
    b[at] = static_cast<char>(v);
    reseal(b);
    return binary_error(b);
  };
  // Octahedron point 0's neighbours are 2, 4, 3, 5; point 1 is not one.
  ASSERT_EQ(s.find_in_ring(0, 1), -1);
  std::string msg = patched(ring_at(s, 0, 0), 1);
  EXPECT_HAS(msg, "asymmetric ring: point 0 lists 1");
  msg = patched(ring_at(s, 0, 1), 99);
  EXPECT_HAS(msg, "out-of-range index 99");
  msg = patched(ring_at(s, 3, 2), 3);
  EXPECT_HAS(msg, "lists the point itself");
  msg = patched(ring_at(s, 2, 0), static_cast<uint32_t>(s.ring(2)[1]));
  EXPECT_HAS(msg, "twice");
  msg = patched(L.pos + 12 * 3 + 4, 0x7fc00000u);
  EXPECT_HAS(msg, "point 3 has a non-finite position");
  msg = patched(L.uv + 8 * 9, 0x7f800000u);
  EXPECT_HAS(msg, "point 9 has a non-finite uv");
  msg = patched_byte(L.val + 0, 17);
  EXPECT_HAS(msg, "point 0 has valence 17");
  msg = patched_byte(L.bnd + 2, 2);
  EXPECT_HAS(msg, "boundary flag 2");
  // Flagging a closed fan as open contradicts its neighbours' rings.
  msg = patched_byte(L.bnd + 0, 1);
  EXPECT_HAS(msg, "boundary");
  msg = patched(kRMinAt, std::bit_cast<uint32_t>(-1.0f));
  EXPECT_HAS(msg, "invalid parameters");
  EXPECT_HAS(msg, "r_min");
  {
    std::string b = bytes;
    put_u64(b, kAppendedAt, static_cast<uint64_t>(-5));
    reseal(b);
    EXPECT_HAS(binary_error(b), "appended_since_reorder = -5");
  }
  msg = patched(kNumPointsAt, 2);
  EXPECT_NE(msg, "");
  // Reversing a closed ring keeps the edges but turns its triangles over.
  {
    std::string b = bytes;
    const int v = s.valence(4);
    for (int k = 0; k < v; ++k)
      put_u32(b, ring_at(s, 4, k), static_cast<uint32_t>(s.ring(4)[v - 1 - k]));
    reseal(b);
    EXPECT_HAS(binary_error(b), "inconsistent orientation");
  }
  // Rename channel "region" to "weight".
  {
    std::string b = bytes;
    const std::size_t at = b.find("region");
    ASSERT_NE(at, std::string::npos);
    b.replace(at, 6, "weight");
    reseal(b);
    EXPECT_HAS(binary_error(b), "duplicate channel name 'weight'");
  }
}

// --- sparse channels (version 3) ------------------------------------------------

namespace {
/// Offset of the encoding byte of the named channel (just after its name).
std::size_t encoding_at(const std::string &bytes, const std::string &name) {
  const std::string key =
      std::string(1, static_cast<char>(name.size())) + std::string(3, '\0') + name;
  const std::size_t at = bytes.find(key);
  EXPECT_NE(at, std::string::npos) << name;
  return at + key.size();
}

/// The test surface with channels that are mostly zero, mostly a coordinate
/// of the position, or mostly neither, with awkward values where they differ.
Surface make_sparse_surface() {
  Surface s = make_test_surface();
  auto &z = s.float_channel("zero_but_two");
  z[3] = -0.0f; // differs from +0 bit for bit
  z[8] = 1e-40f;
  auto &y = s.float_channel("y_but_one");
  for (int32_t i = 0; i < s.num_points(); ++i)
    y[i] = s.positions()[i].y;
  y[9] = 7.5f;
  auto &m = s.int_channel("members");
  m[0] = 1;
  m[9] = std::numeric_limits<int32_t>::min();
  return s;
}
} // namespace

TEST(SurfaceFile, SparseChannelsRoundTripBitExactAndSmaller) {
  const Surface s = make_sparse_surface();
  const std::string bytes = serialize_binary(s);
  expect_same_surface(s, deserialize_binary(bytes));
  EXPECT_EQ(bytes[encoding_at(bytes, "zero_but_two")], 1);
  EXPECT_EQ(bytes[encoding_at(bytes, "y_but_one")], 3);
  EXPECT_EQ(bytes[encoding_at(bytes, "members")], 1);
  EXPECT_EQ(bytes[encoding_at(bytes, "name with spaces %")], 1);
  EXPECT_EQ(bytes[encoding_at(bytes, "weight")], 0); // no value is 0 or a coordinate
  EXPECT_EQ(bytes[encoding_at(bytes, "region")], 0);
  // Sparse: encoding, count and 8 bytes an entry; dense: encoding and 4 a point.
  const std::size_t at = encoding_at(bytes, "y_but_one");
  EXPECT_EQ(bytes.substr(at + 1, 4), std::string("\x01\0\0\0", 4));
  EXPECT_EQ(bytes.substr(at + 5, 4), std::string("\x09\0\0\0", 4));
  // y_but_one's encoding, count, one entry; then zero_but_two's type, length, name.
  EXPECT_EQ(encoding_at(bytes, "zero_but_two"), at + 1 + 4 + 8 + 1 + 4 + 12);
  // A channel that is mostly a coordinate but has zeros too picks the base
  // that fewer values differ from.
  Surface t = s;
  auto &x = t.float_channel("zero_but_two");
  for (int32_t i = 0; i < 6; ++i)
    x[i] = t.positions()[i].x;
  const std::string tb = serialize_binary(t);
  EXPECT_EQ(tb[encoding_at(tb, "zero_but_two")], 2);
  expect_same_surface(t, deserialize_binary(tb));
}

TEST(SurfaceFile, VersionTwoFilesWithDenseChannelsStillLoad) {
  Surface s = make_test_surface();
  s.remove_channel("name with spaces %"); // all zero: written sparse
  std::string b = serialize_binary(s);
  // Version 2 had no encoding byte: drop the dense ones.
  for (const char *name : {"region", "weight"}) {
    const std::size_t at = encoding_at(b, name);
    ASSERT_EQ(b[at], 0) << name;
    b.erase(at, 1);
  }
  put_u32(b, kVersionAt, 2);
  reseal(b);
  expect_same_surface(s, deserialize_binary(b));
}

TEST(SurfaceFile, HostileSparseChannelsAreRejected) {
  const Surface s = make_sparse_surface();
  const std::string bytes = serialize_binary(s);
  const std::size_t y = encoding_at(bytes, "y_but_one");
  const std::size_t m = encoding_at(bytes, "members");
  auto patched = [&](std::size_t at, uint32_t v, int width) {
    std::string b = bytes;
    if (width == 1)
      b[at] = static_cast<char>(v);
    else
      put_u32(b, at, v);
    reseal(b);
    return binary_error(b);
  };
  EXPECT_HAS(patched(y, 5, 1), "channel 'y_but_one' has unknown encoding 5");
  EXPECT_HAS(patched(m, 2, 1), "channel 'members' has unknown encoding 2");
  EXPECT_HAS(patched(y + 1, 11, 4), "lists 11 sparse values");
  EXPECT_HAS(patched(y + 1, 0xffffffffu, 4), "lists 4294967295 sparse values");
  EXPECT_NE(patched(y + 1, 2, 4), ""); // its values run into the next channel
  EXPECT_HAS(patched(y + 5, 10, 4), "sparse entry 0 names point 10");
  // members: entries 0 and 9; make them 9 and 9, then 9 and 0.
  EXPECT_HAS(patched(m + 5, 9, 4), "sparse entry 1 names point 9");
  std::string b = bytes;
  put_u32(b, m + 5, 9);
  put_u32(b, m + 9, 0);
  reseal(b);
  EXPECT_HAS(binary_error(b), "in increasing order");
  // A sparse channel's values are checked like dense ones.
  EXPECT_HAS(patched(y + 9, 0x7fc00000u, 4), "non-finite");
}

TEST(SurfaceFile, TextErrorsNameTheLine) {
  const std::string text = serialize_text(make_test_surface());
  // Garble the velocity y of point 3.
  const std::size_t line_at = text.find("\npt 3 ") + 1;
  std::size_t at = line_at;
  for (int tok = 0; tok < 9; ++tok)
    at = text.find(' ', at) + 1;
  const std::size_t end = text.find(' ', at);
  std::string t = text;
  t.replace(at, end - at, "1.2.3");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + line_at, '\n'));
  std::string msg = text_error(t);
  EXPECT_HAS(msg, "test.vgt: line " + std::to_string(line) + ": ");
  EXPECT_HAS(msg, "bad number '1.2.3' for velocity y of point 3");
  t = text;
  t.replace(at, end - at, "nan");
  EXPECT_HAS(text_error(t), "non-finite value 'nan'");

  EXPECT_HAS(text_error("hello\n"), "line 1: bad header");
  EXPECT_HAS(text_error("velogrow-surface-text 7\n"), "unsupported format version 7");
  auto replaced = [&](const std::string &from, const std::string &to) {
    std::string r = text;
    const std::size_t k = r.find(from);
    EXPECT_NE(k, std::string::npos) << from;
    return r.replace(k, from.size(), to);
  };
  EXPECT_HAS(text_error(replaced("dt = ", "dtt = ")), "unknown key 'dtt'");
  EXPECT_HAS(text_error(replaced("relax = 0.1\n", "")), "missing key 'relax'");
  EXPECT_HAS(text_error(replaced("relax = 0.1\n", "relax = 0.1\nrelax = 0.2\n")),
             "duplicate key 'relax'");
  EXPECT_HAS(text_error(replaced("relax = 0.1\n", "relax = 0.9\n")), "Params.relax");
  EXPECT_HAS(text_error(replaced("\nend\n", "\n")), "missing the final 'end'");
  EXPECT_HAS(text_error(text + "pt 11\n"), "after 'end'");
  EXPECT_HAS(text_error(replaced("\npt 4 ", "\npt 5 ")), "index 5, expected 4");
  EXPECT_HAS(text_error(replaced("channel int region", "channel int region 7")),
             "has 11 values for 10 points");
  // Comments, blank lines and CRLF line ends are accepted.
  std::string crlf;
  for (char c : replaced("\npt 0 ", "\n# a comment\n\npt 0 "))
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  expect_same_surface(deserialize_text(text), deserialize_text(crlf));
}

// --- files ---------------------------------------------------------------------

TEST(SurfaceFile, MissingOrUnwritableFilesRaiseIoError) {
  TempDir dir;
  const std::string missing = dir / "missing.vgs";
  try {
    load_surface(missing);
    FAIL() << "loaded a missing file";
  } catch (const IoError &e) {
    EXPECT_HAS(std::string(e.what()), missing);
    EXPECT_HAS(std::string(e.what()), std::strerror(ENOENT));
  }
  const std::string unwritable = dir / "no_such_dir/x.vgs";
  try {
    save_surface(make_test_surface(), unwritable);
    FAIL() << "saved into a missing directory";
  } catch (const IoError &e) {
    EXPECT_HAS(std::string(e.what()), unwritable);
    EXPECT_HAS(std::string(e.what()), std::strerror(ENOENT));
  }
  EXPECT_THROW(load_surface(dir.path().string()), IoError); // a directory
}

TEST(SurfaceFile, FailedSaveKeepsThePreviousFile) {
  TempDir dir;
  const std::string path = dir / "keep.vgs";
  const Surface good = make_test_surface();
  save_surface(good, path);
  // An unsound surface is refused before anything is written.
  Surface bad = make_test_surface();
  bad.velocities()[2].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(save_surface(bad, path), InvalidInput);
  bad = make_test_surface();
  bad.ring_data(0)[0] = 1; // asymmetric
  EXPECT_THROW(save_surface(bad, path), InvalidInput);
  EXPECT_THROW(serialize_text(bad), InvalidInput);
  // A write that fails (the temporary cannot be created) leaves it intact.
  fs::create_directory(path + ".tmp");
  EXPECT_THROW(save_surface(good, path), IoError);
  fs::remove(path + ".tmp");
  expect_same_surface(good, load_surface(path));
}

TEST(SurfaceFile, TruncatedFileOnDiskNamesThePath) {
  TempDir dir;
  const std::string path = dir / "cut.vgs";
  const std::string bytes = serialize_binary(make_test_surface());
  {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  try {
    load_surface(path);
    FAIL() << "loaded a truncated file";
  } catch (const FormatError &e) {
    EXPECT_HAS(std::string(e.what()),
               path + ": truncated at byte " + std::to_string(bytes.size() / 2) + " while reading");
  }
}
