#pragma once
// The text surface file (.vgt, .txt): the same state as the binary file in a
// form a person can read and diff. Floats are written as the shortest
// decimal that reads back to the same bits, so the round trip is exact.
//
//     velogrow-surface-text 2
//     r_min = 0.5                     (key = value: every Params field,
//     ...                              time, steps_done, initial_components,
//     num_points = 6                   appended_since_reorder, num_points;
//                                      any order, each exactly once)
//     pt <i> <px py pz> <nx ny nz> <vx vy vz> <r g b> <u v> <boundary> <valence> <ring...>
//     channel <float|int> <name> <one value per point>
//     active <kind> <name> <duration> <elapsed> <state...>
//     end
//
// One pt line per point, in index order. One active line per active
// operator, in run order (version 2 on; ops/active.hpp,
// make_active_operator), with its duration, elapsed time and state as
// shortest round-trip doubles; version 1 files have none and load with no
// active operators. Channel and operator names are percent-encoded (bytes
// <= 0x20, >= 0x7f and '%' as %XX). Blank lines and lines starting with '#'
// are ignored; nothing but those may follow "end".
#include <string>
#include <string_view>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

inline constexpr std::string_view kTextHeader = "velogrow-surface-text";
/// The version written; every version from 1 up to it is read.
inline constexpr int kTextFormatVersion = 2;

/// Encodes s. Throws InvalidInput if s's state is not sound.
std::string serialize_text(const Surface &s);

/// Decodes a text surface; `source` names it in error messages, which give
/// the line number, the field and the offending token.
Surface deserialize_text(std::string_view text, std::string_view source = "surface text");

} // namespace velogrow
