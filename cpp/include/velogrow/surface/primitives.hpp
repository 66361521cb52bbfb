#pragma once
// Ready-made starting surfaces. Each is laid out directly at the surface
// density (every edge length in [r_min, r_max], near-regular valences); when
// no regular layout fits the size and spacing (e.g. r_max close to
// 1.5 r_min) the layout is remeshed by from_mesh. Either way it satisfies the
// surface invariants as returned: edge lengths in range, valence <=
// kMaxValence, one connected component, consistent orientation. Colors are
// white, velocities zero, channels empty. Deterministic.
#include "velogrow/core/params.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// A closed sphere of `radius` centred at the origin (a geodesic icosphere,
/// or an octahedron when the sphere is tiny), normals pointing outward, uv =
/// (longitude, latitude) in [0, 1]. Throws InvalidInput if the radius is not a
/// positive finite number or too small to hold a closed surface at this
/// spacing (the message says which r_max would fit).
Surface make_sphere(float radius, const Params &params);

/// An open disc of `radius` in the z = 0 plane centred at the origin
/// (concentric rings of points), one boundary loop on the circle, normals +z,
/// uv = xy mapped from [-radius, radius] to [0, 1]. Throws InvalidInput if the
/// radius is unusable or smaller than r_min.
Surface make_disc(float radius, const Params &params);

/// An open rectangle of size_x by size_y in the z = 0 plane centred at the
/// origin (rows of a triangular lattice with straight sides), one boundary
/// loop, normals +z, uv = xy mapped to [0, 1]. Throws InvalidInput if a size
/// is unusable or smaller than r_min.
Surface make_plane(float size_x, float size_y, const Params &params);

} // namespace velogrow
