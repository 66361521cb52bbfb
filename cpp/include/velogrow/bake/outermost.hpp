#pragma once
// The thesis' conversion rule (6.1 and Appendix A): a spanning tree rooted at
// the top-most point, then closing-loop edges chosen by the outermost-triangle
// test. Candidate triangles of an edge are all 3-cycles of volatile edges
// through it (the two ring faces and any other common neighbour).
#include <array>
#include <cstdint>
#include <vector>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// The triangles the thesis' greedy rule labels Outermost, each oriented so
/// that its normal agrees with the average of its points' normals (A.1).
/// Not repaired: it may leave holes, overlaps and non-manifold spots (see
/// repair_selection). Each connected component is traversed from its own
/// top-most point (largest z; the lowest index on a tie).
std::vector<std::array<int32_t, 3>> select_outermost(const Surface &surface);

} // namespace velogrow
