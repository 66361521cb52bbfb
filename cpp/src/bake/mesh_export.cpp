// MeshIO.hh comes before any mesh header, as OpenMesh's IO requires.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "velogrow/bake/mesh_export.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "velogrow/core/errors.hpp"

namespace velogrow {

void save_mesh(const BakedMesh &baked, const std::string &path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  namespace IO = OpenMesh::IO;
  IO::Options opt;
  if (ext == ".obj") {
    opt += IO::Options::VertexNormal;
    opt += IO::Options::VertexTexCoord;
  } else if (ext == ".ply") {
    opt += IO::Options::Binary;
    opt += IO::Options::VertexNormal;
    opt += IO::Options::VertexColor;
    opt += IO::Options::VertexTexCoord;
  } else if (ext == ".off") {
    opt += IO::Options::VertexNormal;
    opt += IO::Options::VertexColor;
    opt += IO::Options::VertexTexCoord;
  } else if (ext == ".stl") {
    opt += IO::Options::Binary;
  } else {
    throw InvalidInput("cannot save a mesh as '" + path + "': unknown extension '" + ext +
                       "' (use .obj, .ply, .off or .stl)");
  }
  bool ok = false;
  // OpenMesh's writers log "[OBJWriter] : write file" and the like to its
  // log stream on every save (into Blender's console): ours says nothing.
  omlog().disable();
  try {
    // Text precision 9: OFF writes 9 significant digits (every float32 comes
    // back exactly), OBJ 9 decimals (within 5e-10). OpenMesh's 6 moved points
    // by up to half of a small spacing and welded neighbours.
    ok = IO::write_mesh(baked.mesh, path, opt, 9);
  } catch (const std::exception &e) {
    throw IoError("could not write mesh to '" + path + "': " + e.what());
  }
  if (!ok)
    throw IoError("could not write mesh to '" + path + "'");
}

} // namespace velogrow
