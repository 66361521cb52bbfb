#pragma once
// VoronoiRegionalization(m, t) (thesis 5.1.1, steps 1-7): labels every point
// with one of m regions grown over the edge graph from the points nearest to
// the region centres, then moves each centre to its region's centroid and
// repeats (a Lloyd variant). Each region is connected by construction.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Upper bound on VoronoiParams::iterations (Lloyd passes settle in tens).
inline constexpr int32_t kMaxVoronoiIterations = 1000;

struct VoronoiParams {
  int32_t m = 17;         ///< regions, 1..number of (masked) points
  int32_t iterations = 6; ///< passes t of steps 2-6, at most kMaxVoronoiIterations (fig. 5.7)
  uint64_t seed = 0;      ///< chooses the initial centres (step 1)
};

struct VoronoiResult {
  /// Region per point, 1..m (0 for points outside the mask).
  std::vector<int32_t> labels;
  /// Region centroids after the last pass (index j - 1 for region j).
  std::vector<glm::vec3> centroids;
  /// Point nearest to each centroid, in the region (for operators centred
  /// on the regions, e.g. a Gaussian per region as in figure 5.7).
  std::vector<int32_t> center_points;
  /// Largest centroid motion of each pass (pass 1 measures from the seeds).
  /// The passes stop early once no centroid moves (a fixed point: further
  /// passes would repeat the last), so there may be fewer than `iterations`.
  std::vector<double> shifts;
  /// 1 for points with a neighbour in another region.
  Mask border;
};

/// Runs the regionalization over the masked points (empty = all). Points
/// the growth cannot reach (a component holding no centre) join the region
/// of the nearest centroid. Throws InvalidInput for m < 1, m larger than the
/// number of points, or iterations outside [1, kMaxVoronoiIterations].
VoronoiResult voronoi_regions(const Surface &s, const VoronoiParams &p = {}, const Mask &mask = {});

/// Runs voronoi_regions and writes the labels to the int channel `channel`
/// and, unless border_channel is empty, the border flags to another.
VoronoiResult voronoi_regions(Surface &s, const VoronoiParams &p, const Mask &mask,
                              const std::string &channel, const std::string &border_channel);

} // namespace velogrow
