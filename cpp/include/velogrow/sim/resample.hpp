#pragma once
// Resampling (thesis 4.1) on the ring triangulation: spawn by edge split, fuse
// by edge collapse, and edge flips that even out valences. The thesis links a
// spawned point to every point within r_max of it; that explodes valences and
// ping-pongs (shared/notes). Here a spawned point links only to the two
// spawning points and the vertices opposite their edge -- exactly the common
// neighbours, so it never links to another part of the surface.
#include <cstdint>
#include <vector>

#include "velogrow/sim/local_crossings.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/step_stats.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Splits edge (i, j) at its midpoint. The new point's attributes are the
/// average of i and j; its normal is the thesis' rule (4.1.2): the averaged
/// normal projected onto the plane perpendicular to the edge, normalized.
/// Returns the new index, or -1 if an opposite vertex is at kMaxValence.
int32_t split_edge(Surface &s, int32_t i, int32_t j);

/// Why a collapse was refused (or None).
enum class CollapseVeto { None, NotAnEdge, Link, Boundary, Valence, LongEdge, Fold };

/// Fuses j into i (thesis "fuse"): i moves to the midpoint (or stays, when
/// it alone is on the boundary), takes the average attributes, inherits j's
/// links; j is marked dead. Guards: the link condition (the edge's only
/// common neighbours are its opposite vertices), valences stay >= 3 inside
/// (>= 2 on the boundary) and <= kMaxValence, no new edge longer than
/// stretch x r_max nor shorter than the fused edge (or than sqrt(floor2) when
/// floor2 >= 0), no triangle turns over, no fan it changes folds through
/// itself, no triangle of the new fan meets one within three edges that
/// shares no corner with it (unless that one met the old fans already), and
/// no new 3-cycle that bounds no triangle is flat (one point within 1% of
/// the longest side from the line of the others). The
/// first of midpoint, i, j that passes is taken. `near` (may be null) is
/// scratch kept by a caller that fuses repeatedly. Returns the veto, None
/// when the collapse happened.
CollapseVeto collapse_edge(Surface &s, int32_t i, int32_t j, float stretch = 1.0f,
                           float floor2 = -1.0f, NearbyScratch *near = nullptr);

/// Flips interior edge (i, j) to the edge between its opposite vertices, if
/// guards pass (no such edge yet, valences stay >= 4, new length in
/// [r_min, r_max], both new triangles keep the orientation, no fan of the
/// quad's corners folds through itself, and neither new triangle meets one
/// within two edges of the quad that shares no corner with it, unless that
/// one met the old two already). `near` (may be null) is scratch kept by a
/// caller that flips repeatedly. Returns true if flipped.
bool flip_edge(Surface &s, int32_t i, int32_t j, NearbyScratch *near = nullptr);

/// Whether flipping (i, j) brings the four valences closer to the regular
/// 6 (4 on the boundary).
bool flip_improves_valence(const Surface &s, int32_t i, int32_t j);

/// One resampling round: collapse edges shorter than r_min (shortest first),
/// split every edge longer than r_max (longest first, repeated until none is
/// left), then flip edges around the points these touched. Dead points are
/// compacted at the end. Adds to stats. An edge below 0.5 r_min that a fuse
/// left is fused in a further round; one on a neck (a 3-cycle bounding no
/// triangle, which the link condition never lets fuse) that cuts off a small
/// tip has the tip removed (its points count as fused) and the neck capped.
/// An edge below 0.5 r_min that the fuses could not take gets up to two
/// more such rounds, for those edges only.
void resample(Surface &s, StepStats &stats);
/// The same, its parallel edge scan on these workers (the step passes its
/// pool). Given `to_scan`, the scan for short and long edges looks only at the
/// edges of those points (repeats allowed): the caller knows that every other
/// edge is within [r_min, r_max].
/// `scratch` (may be null) is kept by a caller that resamples repeatedly.
void resample(Surface &s, StepStats &stats, Workers workers,
              const std::vector<int32_t> *to_scan = nullptr, NearbyScratch *scratch = nullptr);

/// Resamples until no edge is out of [r_min, r_max] or max_rounds pass,
/// with tangential relaxation between rounds; used by constructors.
void resample_to_density(Surface &s, int max_rounds = 50);

/// Moves every interior point by `weight` x (ring centroid - point),
/// projected onto the point's tangent plane. Boundary points stay.
void relax_tangential(Surface &s, float weight);

} // namespace velogrow
