#pragma once
// The binary surface file (.vgs): the exact state of a growing surface,
// little-endian, floats bit-exact, protected by a checksum.
//
// Layout, version 3 (offsets in bytes; all integers little-endian):
//     0  char[8]  magic "VELOGROW"
//     8  u32      format version (3; 1 and 2 are read too)
//    12  u32      endianness marker 0x01020304 (bytes 04 03 02 01)
//    16  f32 x 6  Params r_min, r_max, dt, cell_size, substep_fraction, relax
//    40  u8       Params face_normals (0 or 1)
//    41  i32      Params threads
//    45  f32      Params reorder_fraction
//    49  f64      time
//    57  i64      steps_done
//    65  i32      initial_components
//    69  i64      appended_since_reorder
//    77  u64      num_points N (0 or 3 .. 2^31-1)
//    85  f32[N*3] positions, then normals, velocities, colors (each N*3)
//        f32[N*2] uvs
//        u8[N]    valences (<= 16), then u8[N] boundary flags (0 or 1)
//        i32[..]  rings: the first valence entries of each point, in order
//        u32      channel count C, then per channel:
//                   u8 type (0 float32, 1 int32), u32 name length L
//                   (1 .. 4096), L bytes of name, then (version 3 on) u8
//                   encoding and the values:
//                     0 dense: N x 4 bytes;
//                     1 sparse: u32 K (<= N), i32[K] point indices in
//                       increasing order, K x 4 bytes of their values;
//                       every other point holds 0;
//                     2, 3, 4 sparse against x, y, z (float channels
//                       only): as 1, but every other point holds its
//                       position's x, y or z coordinate, bit for bit.
//                   Versions 1 and 2 have no encoding byte: values are dense.
//        u32      active operator count A (version 2 on), then per operator,
//                 in run order (ops/active.hpp, make_active_operator):
//                   u32 kind length (1 .. 64), kind bytes ("thorn", ...),
//                   u32 name length (1 .. 4096), name bytes,
//                   f64 duration, f64 elapsed,
//                   u32 state size S (0 .. 64), f64[S] state()
//        u64      FNV-1a 64 checksum of every byte before it
// Nothing may follow the checksum. A version 1 file has no operator section
// and loads with no active operators.
#include <cstdint>
#include <string>
#include <string_view>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

inline constexpr std::string_view kBinaryMagic = "VELOGROW";
/// The version written; every version from 1 up to it is read.
inline constexpr uint32_t kBinaryFormatVersion = 3;

/// Encodes s. Throws InvalidInput if s's state is not sound (see
/// find_state_defect), so every file written can be read back.
std::string serialize_binary(const Surface &s);

/// Decodes a surface; `source` names the data in error messages (a path).
/// Throws FormatError naming the offset, field and value of the first
/// problem. Never allocates more than a small multiple of bytes.size().
Surface deserialize_binary(std::string_view bytes, std::string_view source = "surface data");

/// The FNV-1a 64 hash the format uses as its checksum.
uint64_t surface_checksum(std::string_view bytes);

} // namespace velogrow
