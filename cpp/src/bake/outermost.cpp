#include "velogrow/bake/outermost.hpp"

#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace velogrow {

namespace {

using Tri = std::array<int32_t, 3>;

// An oriented triangle (A.1): vertex order counter-clockwise around `n`, the
// plane normal turned to the side the points' mean orientation is on.
struct Oriented {
  Tri v;
  glm::dvec3 n; // unit
  bool ok = false;
};

class Outermost {
public:
  explicit Outermost(const Surface &s) : s_(s), P_(s.positions()), N_(s.normals()) {
    const int32_t n = s.num_points();
    offs_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int32_t i = 0; i < n; ++i)
      offs_[i + 1] = offs_[i] + s.valence(i);
    slot_edge_.assign(static_cast<std::size_t>(offs_[n]), -1);
    int32_t edges = 0;
    for (int32_t i = 0; i < n; ++i) {
      const auto r = s.ring(i);
      for (int k = 0; k < static_cast<int>(r.size()); ++k)
        if (i < r[k]) {
          slot_edge_[offs_[i] + k] = edges;
          slot_edge_[offs_[r[k]] + s.find_in_ring(r[k], i)] = edges;
          ++edges;
        }
    }
    tree_.assign(static_cast<std::size_t>(edges), 0);
    done_.assign(static_cast<std::size_t>(edges), 0);
    count_.assign(static_cast<std::size_t>(edges), 0);
    third_.assign(static_cast<std::size_t>(edges), {-1, -1});
  }

  std::vector<Tri> run() {
    build_tree();
    // Phase 2 walks the tree from each root in the order phase 1 reached the
    // points, so every edge is judged next to triangles labeled before it
    // (the outermost triangles at the top come first).
    for (int32_t p : order_)
      for (int32_t x : s_.ring(p)) {
        const int32_t e = edge(p, x);
        if (tree_[e] || done_[e])
          continue;
        done_[e] = 1;
        close_loop(p, x);
      }
    return std::move(out_);
  }

private:
  int32_t edge(int32_t a, int32_t b) const { return slot_edge_[offs_[a] + s_.find_in_ring(a, b)]; }

  // Phase 1: a breadth-first spanning tree of each component from its
  // top-most point. The thesis' pseudocode says both "queue" and "push in
  // the front"; a FIFO queue is used so the labeled region grows as a
  // disc around the top, which is what makes "previously labeled" triangles
  // neighbours of the edge being judged.
  void build_tree() {
    const int32_t n = s_.num_points();
    std::vector<int32_t> comp(static_cast<std::size_t>(n), -1), stack;
    std::vector<int32_t> tops;
    for (int32_t i = 0; i < n; ++i) {
      if (comp[i] >= 0)
        continue;
      const auto c = static_cast<int32_t>(tops.size());
      int32_t top = i;
      comp[i] = c;
      stack.push_back(i);
      while (!stack.empty()) {
        const int32_t v = stack.back();
        stack.pop_back();
        if (P_[v].z > P_[top].z || (P_[v].z == P_[top].z && v < top))
          top = v;
        for (int32_t w : s_.ring(v))
          if (comp[w] < 0) {
            comp[w] = c;
            stack.push_back(w);
          }
      }
      tops.push_back(top);
    }
    std::vector<uint8_t> seen(static_cast<std::size_t>(n), 0);
    order_.reserve(static_cast<std::size_t>(n));
    for (int32_t root : tops) {
      std::size_t head = order_.size();
      order_.push_back(root);
      seen[root] = 1;
      while (head < order_.size()) {
        const int32_t p = order_[head++];
        for (int32_t x : s_.ring(p))
          if (!seen[x]) {
            seen[x] = 1;
            tree_[edge(p, x)] = 1;
            order_.push_back(x);
          }
      }
    }
  }

  Oriented orient(int32_t a, int32_t b, int32_t c) const {
    const glm::dvec3 pa(P_[a]), pb(P_[b]), pc(P_[c]);
    glm::dvec3 np = glm::cross(pb - pa, pc - pa);
    const double len = glm::length(np);
    Oriented t;
    const double scale = glm::dot(pb - pa, pb - pa) + glm::dot(pc - pa, pc - pa);
    if (!(len > 1e-12 * scale))
      return t; // degenerate: no plane, no orientation
    const glm::dvec3 avg = glm::dvec3(N_[a]) + glm::dvec3(N_[b]) + glm::dvec3(N_[c]);
    t.ok = true;
    if (glm::dot(np, avg) >= 0.0) {
      t.v = {a, b, c};
      t.n = np / len;
    } else {
      t.v = {a, c, b};
      t.n = -np / len;
    }
    return t;
  }

  // True when the oriented triangle runs along a -> b (not b -> a).
  static bool runs_forward(const Tri &t, int32_t a, int32_t b) {
    for (int k = 0; k < 3; ++k)
      if (t[k] == a)
        return t[(k + 1) % 3] == b;
    return false;
  }

  // "Behind" (Appendix A, definition 3). Written out, its four cases depend
  // only on the sign of the perpendicular-plane distance against the sign of
  // the normals' dot product, i.e. on whether the normals agree once one
  // triangle is rotated about the shared edge into the other's plane (the
  // prose under figure A.3). That is the same as the two oriented triangles
  // running along the shared edge in opposite directions, tested here
  // combinatorially so no rounding can flip it.
  static bool behind(const Oriented &A, const Oriented &B, int32_t a, int32_t b) {
    return runs_forward(A.v, a, b) == runs_forward(B.v, a, b);
  }

  // Angle between oriented triangles (definition 4), in [0, 2 pi): the
  // rotation about the shared edge from A to B, turning toward A's normal,
  // i.e. measured through the outside. The smallest is the outermost.
  double angle(const Oriented &A, int32_t a, int32_t b, int32_t c, int32_t d) const {
    const glm::dvec3 pa(P_[a]);
    const glm::dvec3 e = glm::normalize(glm::dvec3(P_[b]) - pa);
    glm::dvec3 ua = glm::dvec3(P_[c]) - pa;
    ua = glm::normalize(ua - glm::dot(ua, e) * e);
    glm::dvec3 ub = glm::dvec3(P_[d]) - pa;
    ub -= glm::dot(ub, e) * e;
    double t = std::atan2(glm::dot(ub, A.n), glm::dot(ub, ua));
    if (t < 0.0)
      t += 2.0 * M_PI;
    return t;
  }

  bool labeled(int32_t e, int32_t c) const {
    return count_[e] > 0 && (third_[e][0] == c || third_[e][1] == c);
  }

  void mark(int32_t u, int32_t v, int32_t w) {
    const int32_t e = edge(u, v);
    if (count_[e] < 2)
      third_[e][count_[e]] = w;
    if (count_[e] < 255)
      ++count_[e];
  }

  void label(const Oriented &t) {
    out_.push_back(t.v);
    mark(t.v[0], t.v[1], t.v[2]);
    mark(t.v[1], t.v[2], t.v[0]);
    mark(t.v[2], t.v[0], t.v[1]);
  }

  // Appendix A on edge a-b: label zero, one or two outermost triangles.
  void close_loop(int32_t a, int32_t b) {
    const int32_t e = edge(a, b);
    if (count_[e] >= 2)
      return;
    cand_.clear();
    tris_.clear();
    for (int32_t c : s_.ring(a))
      if (c != b && s_.has_edge(b, c)) {
        const Oriented t = orient(a, b, c);
        if (t.ok) {
          cand_.push_back(c);
          tris_.push_back(t);
        }
      }
    const int m = static_cast<int>(cand_.size());
    if (m == 0)
      return;
    int prev = -1;
    for (int k = 0; k < m; ++k)
      if (labeled(e, cand_[k]))
        prev = k;
    if (m == 1) {
      if (prev < 0)
        label(tris_[0]);
      return;
    }
    if (prev >= 0) {
      int best = -1;
      double best_angle = std::numeric_limits<double>::infinity();
      for (int k = 0; k < m; ++k) {
        if (k == prev || labeled(e, cand_[k]) || behind(tris_[prev], tris_[k], a, b))
          continue;
        const double t = angle(tris_[prev], a, b, cand_[prev], cand_[k]);
        if (t < best_angle) {
          best_angle = t;
          best = k;
        }
      }
      if (best >= 0)
        label(tris_[best]);
      return;
    }
    int bi = -1, bj = -1;
    double best_angle = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        if (behind(tris_[i], tris_[j], a, b))
          continue;
        const double t = angle(tris_[i], a, b, cand_[i], cand_[j]);
        if (t < best_angle) {
          best_angle = t;
          bi = i;
          bj = j;
        }
      }
    if (bi >= 0) {
      label(tris_[bi]);
      label(tris_[bj]);
    }
  }

  const Surface &s_;
  const Array<glm::vec3> &P_, &N_;
  std::vector<int64_t> offs_;
  std::vector<int32_t> slot_edge_, order_;
  std::vector<uint8_t> tree_, done_, count_;
  std::vector<std::array<int32_t, 2>> third_;
  std::vector<int32_t> cand_;
  std::vector<Oriented> tris_;
  std::vector<Tri> out_;
};

} // namespace

std::vector<std::array<int32_t, 3>> select_outermost(const Surface &surface) {
  return Outermost(surface).run();
}

} // namespace velogrow
