#pragma once
// A fan: the triangles (o, ring[k], ring[k + 1]) around a centre o, the last
// closing on ring[0] when the fan is closed (v triangles) and not when it is
// open (v - 1 triangles, a boundary point's). Whether two of its triangles
// that share only o fold through each other.
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace velogrow {

/// The test of fan_is_graph_over, fed one triangle at a time by a loop that
/// already has the corners relative to o and each triangle's cross product:
///   FanGraphTest t(n, ring[0] - o, |ring[0] - o|^2);
///   for each triangle k: t.add(cross(a, c), c, |c|^2, k + 1 == v)
///   t.holds(closed)
/// The ring's turns around n are counted as the edges that cross, upwards,
/// the half-plane through n and the first corner (which lies in it).
class FanGraphTest {
public:
  FanGraphTest(const glm::vec3 &n, const glm::vec3 &first, float first_l2)
      : n_(n), side_(glm::cross(n, first)), la_(first_l2) {}
  /// The next triangle: the cross product of its corners (relative to o),
  /// its second corner c and |c|^2; `closing` when c is the first corner.
  void add(const glm::vec3 &cross, const glm::vec3 &c, float lc, bool closing) {
    // Without branches: the crossing comes at any corner.
    graph_ &= static_cast<int>(glm::dot(cross, n_) > 1e-4f * (la_ + lc));
    const float wc = closing ? 0.0f : glm::dot(c, side_);
    crossings_ += static_cast<int>(wa_ < 0.0f) & static_cast<int>(wc >= 0.0f);
    la_ = lc, wa_ = wc;
  }
  bool holds(bool closed) const { return graph_ != 0 && crossings_ == (closed ? 1 : 0); }

private:
  glm::vec3 n_, side_;
  float la_, wa_ = 0.0f;
  int crossings_ = 0;
  int graph_ = 1;
};

/// Whether the fan's projection along n is certainly one to one: every
/// triangle faces n's side (by a margin for rounding) and the ring goes once
/// around n (open: not all the way). Then no two triangles meet. Cheap, in
/// float; false says nothing.
bool fan_is_graph_over(const glm::vec3 &o, const glm::vec3 *ring, int v, bool closed,
                       const glm::vec3 &n);

/// Whether two triangles of the fan that share only o meet (exact signs,
/// triangle_contact.hpp). With `o_before` and `ring_before` (the same fan
/// elsewhere), a pair that met there too is not counted.
bool fan_folds_through_itself(const glm::vec3 &o, const glm::vec3 *ring, int v, bool closed,
                              const glm::vec3 *o_before = nullptr,
                              const glm::vec3 *ring_before = nullptr);

} // namespace velogrow
