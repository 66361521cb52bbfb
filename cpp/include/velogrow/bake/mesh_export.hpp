#pragma once
// Writing a baked mesh with OpenMesh IO.
#include <string>

#include "velogrow/bake/baked_mesh.hpp"

namespace velogrow {

/// Writes the mesh; the format follows the extension (case-insensitive):
/// .obj (normals, uvs; ASCII), .ply (normals, colors as bytes, uvs; binary),
/// .off (normals, colors, uvs; ASCII), .stl (geometry only; binary).
/// Throws InvalidInput for another extension (naming it), IoError when the
/// file cannot be written (naming the path).
void save_mesh(const BakedMesh &baked, const std::string &path);

} // namespace velogrow
