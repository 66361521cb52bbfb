#pragma once
// Saving and loading the state of a growing surface: positions, normals,
// velocities, colors, uvs, rings, boundary flags, channels, parameters, time
// and step counters, all restored exactly. Binary files (binary_format.hpp)
// by default; text files (text_format.hpp) for paths ending in .txt or .vgt.
#include <string>
#include <string_view>

#include "velogrow/io/binary_format.hpp"
#include "velogrow/io/text_format.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Whether path ends in .txt or .vgt (any case): the text format is used.
bool is_text_surface_path(std::string_view path);

/// Writes s to path, atomically: the data goes to path + ".tmp", which then
/// replaces path, so a failed save leaves the previous file intact. Throws
/// InvalidInput if s's state is not sound, IoError (with the path and the
/// system's reason) if the file cannot be written.
void save_surface(const Surface &s, const std::string &path);

/// Reads a surface saved by save_surface. The format is recognised by its
/// first bytes, whatever the extension. Throws IoError if the file cannot
/// be read, FormatError (naming the path, offset or line, and the field) if
/// it is truncated, corrupted or not a velogrow surface file.
Surface load_surface(const std::string &path);

} // namespace velogrow
