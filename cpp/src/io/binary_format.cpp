#include "velogrow/io/binary_format.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/utf8.hpp"
#include "velogrow/io/surface_state.hpp"
#include "velogrow/ops/active.hpp"

namespace velogrow {

namespace {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::vec2) == 8, "glm vectors must be packed");

constexpr uint32_t kEndianMarker = 0x01020304u;
constexpr std::size_t kParamsAt = 16;
constexpr std::size_t kTimeAt = 49;
constexpr std::size_t kStepsAt = 57;
constexpr std::size_t kComponentsAt = 65;
constexpr std::size_t kAppendedAt = 69;
constexpr std::size_t kNumPointsAt = 77;
constexpr std::size_t kArraysAt = 85;
/// Bytes a point takes at least: 4 vec3, 1 vec2, valence and boundary.
constexpr std::size_t kMinPointBytes = 4 * 12 + 8 + 2;
constexpr uint8_t kFloatChannel = 0;
constexpr uint8_t kIntChannel = 1;
// Channel encodings (version 3 on; binary_format.hpp).
constexpr uint8_t kDense = 0;
constexpr uint8_t kSparseZero = 1;
constexpr uint8_t kSparsePosition = 2; // + axis: 2 x, 3 y, 4 z
constexpr uint8_t kLastEncoding = kSparsePosition + 2;

/// Bits of the value the encoding leaves out at point i (zero, or a
/// coordinate of its position).
uint32_t base_bits(uint8_t encoding, const glm::vec3 *P, std::size_t i) {
  return encoding == kSparseZero ? 0u : std::bit_cast<uint32_t>(P[i][encoding - kSparsePosition]);
}

class Writer {
public:
  void bytes(std::string_view b) { out_.append(b); }
  void u8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(uint32_t v) {
    for (int k = 0; k < 4; ++k)
      u8(static_cast<uint8_t>(v >> (8 * k)));
  }
  void u64(uint64_t v) {
    for (int k = 0; k < 8; ++k)
      u8(static_cast<uint8_t>(v >> (8 * k)));
  }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void i64(int64_t v) { u64(static_cast<uint64_t>(v)); }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
  /// Appends an array of 4-byte scalars or of glm vectors of floats.
  template <class T> void array(const T *data, std::size_t count) {
    if constexpr (std::endian::native == std::endian::little) {
      if (count)
        out_.append(reinterpret_cast<const char *>(data), count * sizeof(T));
    } else {
      for (std::size_t i = 0; i < count; ++i) {
        if constexpr (sizeof(T) == 4) {
          u32(std::bit_cast<uint32_t>(data[i]));
        } else {
          for (int c = 0; c < data[i].length(); ++c)
            f32(data[i][c]);
        }
      }
    }
  }
  std::string &str() { return out_; }

private:
  std::string out_;
};

/// Writes a channel's encoding and values: sparse against the base (zero,
/// or for a float channel one coordinate of the position) that the fewest
/// values differ from, when fewer than half do; dense otherwise. Lossless:
/// values are compared bit by bit. Thorn membership and velocity shares
/// are zero off the thorn, and its origins equal the positions there
/// (ops/thorn.cpp), so a live thorn stores little more than its members.
template <class T>
void write_channel(Writer &w, const Array<T> &ch, const glm::vec3 *P, bool is_float) {
  const std::size_t n = ch.size();
  const auto *bits = reinterpret_cast<const uint32_t *>(ch.data());
  static_assert(sizeof(T) == 4);
  uint8_t best = kDense;
  std::size_t best_count = n / 2; // sparse must differ at fewer than half
  const uint8_t last = is_float ? kLastEncoding : kSparseZero;
  for (uint8_t e = kSparseZero; e <= last; ++e) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < n && count < best_count; ++i)
      count += bits[i] != base_bits(e, P, i);
    if (count < best_count) {
      best = e;
      best_count = count;
    }
  }
  w.u8(best);
  if (best == kDense) {
    w.array(ch.data(), n);
    return;
  }
  std::vector<int32_t> index;
  std::vector<T> value;
  index.reserve(best_count);
  value.reserve(best_count);
  for (std::size_t i = 0; i < n; ++i)
    if (bits[i] != base_bits(best, P, i)) {
      index.push_back(static_cast<int32_t>(i));
      value.push_back(ch[i]);
    }
  w.u32(static_cast<uint32_t>(index.size()));
  w.array(index.data(), index.size());
  w.array(value.data(), value.size());
}

/// Reads little-endian fields at absolute offsets of a buffer whose bounds
/// the caller has checked (the scan below checks every section first).
class Bytes {
public:
  explicit Bytes(std::string_view d) : d_(d) {}
  uint8_t u8(std::size_t at) const { return static_cast<uint8_t>(d_[at]); }
  uint32_t u32(std::size_t at) const {
    uint32_t v = 0;
    for (int k = 3; k >= 0; --k)
      v = (v << 8) | u8(at + static_cast<std::size_t>(k));
    return v;
  }
  uint64_t u64(std::size_t at) const {
    uint64_t v = 0;
    for (int k = 7; k >= 0; --k)
      v = (v << 8) | u8(at + static_cast<std::size_t>(k));
    return v;
  }
  int32_t i32(std::size_t at) const { return static_cast<int32_t>(u32(at)); }
  /// Copies count 4-byte scalars or glm float vectors starting at `at`.
  template <class T> void array(std::size_t at, T *dst, std::size_t count) const {
    if constexpr (std::endian::native == std::endian::little) {
      if (count)
        std::memcpy(static_cast<void *>(dst), d_.data() + at, count * sizeof(T));
    } else {
      for (std::size_t i = 0; i < count; ++i, at += sizeof(T)) {
        if constexpr (sizeof(T) == 4) {
          dst[i] = std::bit_cast<T>(u32(at));
        } else {
          for (int c = 0; c < dst[i].length(); ++c)
            dst[i][c] = f32(at + 4u * static_cast<std::size_t>(c));
        }
      }
    }
  }
  int64_t i64(std::size_t at) const { return static_cast<int64_t>(u64(at)); }
  float f32(std::size_t at) const { return std::bit_cast<float>(u32(at)); }
  double f64(std::size_t at) const { return std::bit_cast<double>(u64(at)); }

private:
  std::string_view d_;
};

struct ChannelSection {
  uint8_t type;
  uint8_t encoding = kDense;
  std::string_view name;
  std::size_t values;      // offset of the N values, or of the K sparse values
  std::size_t indices = 0; // offset of the K sparse indices
  std::size_t count = 0;   // K
};

struct OperatorSection {
  std::string_view kind, name;
  std::size_t clock;       // offset of duration and elapsed (f64 each)
  std::size_t state;       // offset of the state values (f64 each)
  std::size_t state_count; // number of state values
};

/// Where each section of a file lies, found without allocating per count.
struct Layout {
  uint32_t version = 0;
  uint64_t n = 0;
  std::size_t pos = 0, nrm = 0, vel = 0, col = 0, uv = 0, val = 0, bnd = 0, ring = 0;
  std::vector<ChannelSection> channels;
  std::vector<OperatorSection> operators;
  std::size_t checksum = 0;
};

class Scanner {
public:
  Scanner(std::string_view d, std::string_view source) : d_(d), b_(d), src_(source) {}

  [[noreturn]] void fail(const std::string &msg) const {
    throw FormatError(std::string(src_) + ": " + msg);
  }
  [[noreturn]] void truncated(const std::string &what) const {
    fail("truncated at byte " + std::to_string(d_.size()) + " while reading " + what);
  }
  std::size_t remaining() const { return d_.size() - at_; }
  /// Claims `count` items of `size` bytes; reports the item it runs out in.
  std::size_t take(uint64_t count, std::size_t size, const char *what, const char *item = "point") {
    if (remaining() / size < count) {
      if (count == 1)
        truncated(what);
      truncated(std::string(what) + " of " + item + " " + std::to_string(remaining() / size));
    }
    const std::size_t start = at_;
    at_ += static_cast<std::size_t>(count * size);
    return start;
  }

  Layout scan() {
    Layout L;
    const std::size_t m = std::min(d_.size(), kBinaryMagic.size());
    if (d_.substr(0, m) != kBinaryMagic.substr(0, m))
      fail("bad magic: not a velogrow surface file");
    take(1, kBinaryMagic.size(), "the magic");
    const uint32_t version = b_.u32(take(1, 4, "the format version"));
    if (version < 1 || version > kBinaryFormatVersion)
      fail("unsupported format version " + std::to_string(version) + " (this build reads 1 to " +
           std::to_string(kBinaryFormatVersion) + ")");
    L.version = version;
    const uint32_t marker = b_.u32(take(1, 4, "the endianness marker"));
    if (marker == 0x04030201u)
      fail("the file is big-endian; this build reads little-endian files only");
    if (marker != kEndianMarker)
      fail("bad endianness marker 0x" + hex(marker) + " at byte 12");
    take(1, kNumPointsAt - kParamsAt, "the parameters and time");
    L.n = b_.u64(take(1, 8, "num_points"));
    if (L.n > static_cast<uint64_t>(std::numeric_limits<int32_t>::max()))
      fail("num_points = " + std::to_string(L.n) + " at byte " + std::to_string(kNumPointsAt) +
           " exceeds the limit of " + std::to_string(std::numeric_limits<int32_t>::max()));
    L.pos = take(L.n, 12, "positions");
    L.nrm = take(L.n, 12, "normals");
    L.vel = take(L.n, 12, "velocities");
    L.col = take(L.n, 12, "colors");
    L.uv = take(L.n, 8, "uvs");
    L.val = take(L.n, 1, "valences");
    L.bnd = take(L.n, 1, "boundary flags");
    L.ring = at_;
    for (uint64_t i = 0; i < L.n; ++i) {
      const uint8_t v = b_.u8(L.val + i);
      if (v > kMaxValence)
        fail("point " + std::to_string(i) + " has valence " + std::to_string(v) + " (byte " +
             std::to_string(L.val + i) + "), more than the maximum " + std::to_string(kMaxValence));
      if (remaining() / 4 < v)
        truncated("the ring of point " + std::to_string(i));
      at_ += 4u * v;
    }
    const uint32_t count = b_.u32(take(1, 4, "the channel count"));
    for (uint32_t c = 0; c < count; ++c) {
      const std::string which = "channel " + std::to_string(c);
      ChannelSection ch;
      ch.type = b_.u8(take(1, 1, ("the type of " + which).c_str()));
      if (ch.type != kFloatChannel && ch.type != kIntChannel)
        fail(which + " has unknown type " + std::to_string(ch.type) + " at byte " +
             std::to_string(at_ - 1) + " (0 = float, 1 = int)");
      const uint32_t len = b_.u32(take(1, 4, ("the name length of " + which).c_str()));
      if (len == 0 || len > kMaxChannelNameLength)
        fail(which + " has name length " + std::to_string(len) + " at byte " +
             std::to_string(at_ - 4) + " (must be 1 .. " + std::to_string(kMaxChannelNameLength) +
             ")");
      ch.name = d_.substr(take(1, len, ("the name of " + which).c_str()), len);
      const std::string named = "channel '" + std::string(ch.name) + "'";
      if (version >= 3) {
        const std::size_t enc_at = take(1, 1, ("the encoding of " + named).c_str());
        ch.encoding = b_.u8(enc_at);
        if (ch.encoding > kLastEncoding || (ch.type == kIntChannel && ch.encoding > kSparseZero))
          fail(named + " has unknown encoding " + std::to_string(ch.encoding) + " at byte " +
               std::to_string(enc_at) + " for its type (0 dense, 1 sparse" +
               (ch.type == kFloatChannel ? ", 2-4 sparse against x, y, z)" : ")"));
      }
      if (ch.encoding == kDense) {
        ch.values = take(L.n, 4, ("the values of " + named).c_str());
      } else {
        const std::size_t count_at = take(1, 4, ("the sparse count of " + named).c_str());
        ch.count = b_.u32(count_at);
        if (ch.count > L.n)
          fail(named + " lists " + std::to_string(ch.count) + " sparse values at byte " +
               std::to_string(count_at) + ", more than the " + std::to_string(L.n) + " points");
        ch.indices = take(ch.count, 4, ("the sparse indices of " + named).c_str(), "entry");
        ch.values = take(ch.count, 4, ("the sparse values of " + named).c_str(), "entry");
      }
      L.channels.push_back(ch);
    }
    if (version >= 2)
      scan_operators(L);
    L.checksum = take(1, 8, "the checksum");
    if (at_ != d_.size())
      fail(std::to_string(d_.size() - at_) +
           " bytes of trailing garbage after the checksum at byte " + std::to_string(L.checksum));
    return L;
  }

  /// The active operator section (version 2 on).
  void scan_operators(Layout &L) {
    const std::size_t count_at = take(1, 4, "the active operator count");
    const uint32_t count = b_.u32(count_at);
    // Each record takes at least 30 bytes: bound the count before reserving.
    if (count > remaining() / 30)
      fail("active operator count " + std::to_string(count) + " at byte " +
           std::to_string(count_at) + " needs at least " + std::to_string(30ull * count) +
           " bytes, but only " + std::to_string(remaining()) +
           " are left (truncated or corrupted)");
    L.operators.reserve(count);
    for (uint32_t k = 0; k < count; ++k) {
      const std::string which = "active operator " + std::to_string(k);
      OperatorSection op;
      op.kind = counted_bytes(which, "kind", kMaxActiveKindLength);
      op.name =
          counted_bytes(which + " (" + std::string(op.kind) + ")", "name", kMaxChannelNameLength);
      const std::string named =
          std::string(op.kind) + " operator '" + std::string(op.name) + "' (" + which + ")";
      op.clock = take(1, 16, ("the duration and elapsed time of " + named).c_str());
      const std::size_t size_at = take(1, 4, ("the state size of " + named).c_str());
      op.state_count = b_.u32(size_at);
      if (op.state_count > kMaxActiveStateSize)
        fail(named + " has " + std::to_string(op.state_count) + " state values at byte " +
             std::to_string(size_at) + " (at most " + std::to_string(kMaxActiveStateSize) + ")");
      op.state = take(op.state_count, 8, ("the state of " + named).c_str(), "value");
      L.operators.push_back(op);
    }
  }
  /// A u32 length (1 .. max) and that many bytes.
  std::string_view counted_bytes(const std::string &which, const char *field, std::size_t max) {
    const std::size_t at =
        take(1, 4, ("the " + std::string(field) + " length of " + which).c_str());
    const uint32_t len = b_.u32(at);
    if (len == 0 || len > max)
      fail(which + " has " + field + " length " + std::to_string(len) + " at byte " +
           std::to_string(at) + " (must be 1 .. " + std::to_string(max) + ")");
    return d_.substr(take(1, len, ("the " + std::string(field) + " of " + which).c_str()), len);
  }

  static std::string hex(uint64_t v) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string s;
    do {
      s.insert(s.begin(), digits[v & 15]);
      v >>= 4;
    } while (v);
    return s;
  }

private:
  std::string_view d_;
  Bytes b_;
  std::string_view src_;
  std::size_t at_ = 0;
};

} // namespace

uint64_t surface_checksum(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (char c : bytes) {
    h ^= static_cast<uint8_t>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string serialize_binary(const Surface &s) {
  if (const std::string defect = find_state_defect(s); !defect.empty())
    throw InvalidInput("cannot save surface: " + defect);
  const Params &p = s.params();
  const auto n = static_cast<std::size_t>(s.num_points());
  Writer w;
  w.str().reserve(kArraysAt + n * (kMinPointBytes + 6 * 4) + 16);
  w.bytes(kBinaryMagic);
  w.u32(kBinaryFormatVersion);
  w.u32(kEndianMarker);
  for (float f : {p.r_min, p.r_max, p.dt, p.cell_size, p.substep_fraction, p.relax})
    w.f32(f);
  w.u8(p.face_normals ? 1 : 0);
  w.i32(p.threads);
  w.f32(p.reorder_fraction);
  w.f64(s.time());
  w.i64(s.steps_done());
  w.i32(s.initial_components());
  w.i64(s.appended_since_reorder());
  w.u64(n);
  w.array(s.positions().data(), n);
  w.array(s.normals().data(), n);
  w.array(s.velocities().data(), n);
  w.array(s.colors().data(), n);
  w.array(s.uvs().data(), n);
  for (std::size_t i = 0; i < n; ++i)
    w.u8(static_cast<uint8_t>(s.valence(static_cast<int32_t>(i))));
  for (std::size_t i = 0; i < n; ++i)
    w.u8(s.is_boundary(static_cast<int32_t>(i)) ? 1 : 0);
  for (std::size_t i = 0; i < n; ++i)
    w.array(s.ring(static_cast<int32_t>(i)).data(), s.ring(static_cast<int32_t>(i)).size());
  w.u32(static_cast<uint32_t>(s.float_channels().size() + s.int_channels().size()));
  for (const auto &[name, ch] : s.float_channels()) {
    w.u8(kFloatChannel);
    w.u32(static_cast<uint32_t>(name.size()));
    w.bytes(name);
    write_channel(w, ch, s.positions().data(), true);
  }
  for (const auto &[name, ch] : s.int_channels()) {
    w.u8(kIntChannel);
    w.u32(static_cast<uint32_t>(name.size()));
    w.bytes(name);
    write_channel(w, ch, s.positions().data(), false);
  }
  w.u32(static_cast<uint32_t>(s.active_operators().size()));
  for (const auto &op : s.active_operators()) {
    const std::string kind = op->kind();
    w.u32(static_cast<uint32_t>(kind.size()));
    w.bytes(kind);
    w.u32(static_cast<uint32_t>(op->name().size()));
    w.bytes(op->name());
    w.f64(op->duration());
    w.f64(op->elapsed());
    const std::vector<double> state = op->state();
    w.u32(static_cast<uint32_t>(state.size()));
    for (double v : state)
      w.f64(v);
  }
  w.u64(surface_checksum(w.str()));
  return std::move(w.str());
}

Surface deserialize_binary(std::string_view bytes, std::string_view source) {
  Scanner sc(bytes, source);
  const Layout L = sc.scan();
  const Bytes b(bytes);
  const uint64_t stored = b.u64(L.checksum);
  const uint64_t computed = surface_checksum(bytes.substr(0, L.checksum));
  if (stored != computed)
    sc.fail("checksum mismatch: file corrupted (stored 0x" + Scanner::hex(stored) +
            ", computed 0x" + Scanner::hex(computed) + ")");

  Params p;
  std::size_t at = kParamsAt;
  for (float *f : {&p.r_min, &p.r_max, &p.dt, &p.cell_size, &p.substep_fraction, &p.relax}) {
    *f = b.f32(at);
    at += 4;
  }
  const uint8_t face_normals = b.u8(at);
  if (face_normals > 1)
    sc.fail("Params.face_normals byte at " + std::to_string(at) + " is " +
            std::to_string(face_normals) + " (must be 0 or 1)");
  p.face_normals = face_normals != 0;
  p.threads = b.i32(at + 1);
  p.reorder_fraction = b.f32(at + 5);
  try {
    p.validate();
  } catch (const InvalidInput &e) {
    sc.fail(std::string("invalid parameters: ") + e.what());
  }
  const auto n = static_cast<int32_t>(L.n);
  if (n == 1 || n == 2)
    sc.fail("num_points = " + std::to_string(n) + ": a surface has 0 or at least 3 points");
  const int64_t appended = b.i64(kAppendedAt);
  if (appended < 0)
    sc.fail("appended_since_reorder = " + std::to_string(appended) + " at byte " +
            std::to_string(kAppendedAt) + " is negative");
  Surface s = make_blank_surface(p, n, appended);
  s.set_time(b.f64(kTimeAt));
  s.set_steps_done(b.i64(kStepsAt));
  s.set_initial_components(b.i32(kComponentsAt));

  const auto un = static_cast<std::size_t>(n);
  b.array(L.pos, s.positions().data(), un);
  b.array(L.nrm, s.normals().data(), un);
  b.array(L.vel, s.velocities().data(), un);
  b.array(L.col, s.colors().data(), un);
  b.array(L.uv, s.uvs().data(), un);
  std::size_t r = L.ring;
  for (int32_t i = 0; i < n; ++i) {
    const uint8_t flag = b.u8(L.bnd + i);
    if (flag > 1)
      sc.fail("point " + std::to_string(i) + " has boundary flag " + std::to_string(flag) +
              " (byte " + std::to_string(L.bnd + i) + "; must be 0 or 1)");
    s.set_boundary(i, flag != 0);
    const int v = b.u8(L.val + i);
    s.set_valence(i, v);
    b.array(r, s.ring_data(i), static_cast<std::size_t>(v));
    r += 4u * static_cast<std::size_t>(v);
  }
  for (const ChannelSection &ch : L.channels) {
    const std::string name(ch.name);
    if (!is_utf8(name))
      sc.fail("a channel name is not UTF-8 text");
    if (s.float_channels().count(name) || s.int_channels().count(name))
      sc.fail("duplicate channel name '" + name + "'");
    uint32_t *dst = ch.type == kFloatChannel
                        ? reinterpret_cast<uint32_t *>(s.float_channel(name).data())
                        : reinterpret_cast<uint32_t *>(s.int_channel(name).data());
    if (ch.encoding == kDense) {
      b.array(ch.values, dst, un);
      continue;
    }
    if (ch.encoding != kSparseZero)
      for (std::size_t i = 0; i < un; ++i)
        dst[i] = base_bits(ch.encoding, s.positions().data(), i);
    int64_t last = -1;
    for (std::size_t k = 0; k < ch.count; ++k) {
      const uint32_t i = b.u32(ch.indices + 4 * k);
      if (i >= un || static_cast<int64_t>(i) <= last)
        sc.fail("channel '" + name + "' sparse entry " + std::to_string(k) + " names point " +
                std::to_string(i) + " (byte " + std::to_string(ch.indices + 4 * k) +
                "); entries must name points 0 .. " + std::to_string(un - 1) +
                " in increasing order");
      last = i;
      dst[i] = b.u32(ch.values + 4 * k);
    }
  }
  for (std::size_t k = 0; k < L.operators.size(); ++k) {
    const OperatorSection &op = L.operators[k];
    std::vector<double> state(op.state_count);
    for (std::size_t j = 0; j < op.state_count; ++j)
      state[j] = b.f64(op.state + 8 * j);
    try {
      s.active_operators().push_back(make_active_operator(
          std::string(op.kind), std::string(op.name), b.f64(op.clock), b.f64(op.clock + 8), state));
    } catch (const InvalidInput &e) {
      sc.fail("active operator " + std::to_string(k) + ": " + e.what());
    }
  }
  if (const std::string defect = find_state_defect(s); !defect.empty())
    sc.fail(defect);
  return s;
}

} // namespace velogrow
