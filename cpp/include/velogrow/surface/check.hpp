#pragma once
// The surface invariants (Surface::check in Python).
#include <cstdint>
#include <string>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Measured state of a surface; `ok` with `problem` empty when every
/// invariant holds.
struct CheckReport {
  int32_t num_points = 0;
  int64_t num_edges = 0;
  double min_edge = 0.0, max_edge = 0.0, mean_edge = 0.0;
  int64_t short_edges = 0; ///< shorter than r_min (tolerated up to the limits below)
  int64_t long_edges = 0;  ///< longer than r_max * (1 + kLongTolerance)
  /// Shorter than kShortEdgeFloor x r_min on a waist (neck.hpp): exempt from
  /// that floor, since no fuse can remove them without cutting the surface
  /// in two.
  int64_t waist_edges = 0;
  int max_valence = 0, min_valence = 0;
  double mean_valence = 0.0;
  int64_t boundary_points = 0;
  int components = 0;
  /// Pairs of triangles that cross each other (geom/self_intersections.hpp):
  /// -1 when not looked for (measure(s, false)).
  int64_t crossing_pairs = -1;
  bool ok = true;
  std::string problem;
};

/// Short edges are a tolerated set: with r_min = r_max / 2, splitting two
/// edges of one triangle joins their midpoints by an edge of half the third
/// side, just under r_min when that side is just under r_max. A fuse the
/// guards refuse (it would make an edge longer than r_max, fold a triangle or
/// pinch the boundary) leaves it until relaxation lengthens it. Measured:
/// at most ~4.5% of edges in a burst (a symmetric seed sphere crossing r_max
/// everywhere at once); shortest 0.51 r_min (inflation with a 1..3 speed
/// field to 100k points), 0.55 r_min (a sphere squashed from both poles).
/// At most this fraction of edges may be short ...
inline constexpr double kShortEdgeFraction = 0.05;
/// ... on a surface of at least this many edges. A smaller one (about 35
/// points or fewer) is a surface squeezed to a few spacings across: a
/// shrinking sphere, a disc drawn in, a sphere crushed by a crater wider than
/// itself. It cannot keep its edges at r_min (each fuse left would change its
/// topology or stretch an edge past r_max), and 5% of it is under five edges.
/// Seen: 2 of 24 edges short (a disc at 13 points), 3 of 36 (a sphere at
/// 14), 1 of 3 (a plane drawn into one triangle), 4 of 66 (a crushed crater).
/// Its short edges are still counted, and still held to the floor below.
inline constexpr int64_t kSmallSurfaceEdges = 100;
/// ... and none shorter than this fraction of r_min, except on a waist: a
/// 3-cycle bounding no triangle, with more than kMaxNeckTip points on each
/// side, where the surface is pinched thinner than its sampling (a sphere
/// squeezed into two lobes). Seen only under strain of 0.3 per step
/// (bench/stress_fields.py), down to 0.24 r_min.
inline constexpr double kShortEdgeFloor = 0.5;
/// Relative tolerance on r_max (float rounding of midpoints).
inline constexpr double kLongTolerance = 1e-4;
/// How far a normal's length may be from 1 (here and in loaded files).
inline constexpr float kUnitNormalTolerance = 1e-3f;

/// Measures the surface and checks: finite attributes, unit normals, colors in
/// [0, 1], rings without self-loops or duplicates, symmetric edges,
/// consistently oriented triangles, valence <= kMaxValence, valence >= 3 for
/// points not on a boundary, edge lengths in [r_min, r_max] (short edges as
/// an exempt set, above, and edges on a waist below its floor), and as many
/// components as the surface started with. With `crossings`, when those
/// hold, also that no two triangles cross: evolution control keeps separate
/// parts of the surface apart, but under strong strain a fan can still fold
/// through a neighbouring one (README, Status). That look costs about six steps
/// (220 ms at 100k points, the rest of the check 20 ms), so it is off by
/// default.
CheckReport measure(const Surface &s, bool crossings = false);

/// measure(), throwing InvariantError with the first problem found.
CheckReport check(const Surface &s, bool crossings = false);

} // namespace velogrow
