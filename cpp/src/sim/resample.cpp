#include "velogrow/sim/resample.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "velogrow/geom/fan.hpp"
#include "velogrow/sim/local_crossings.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/surface/neck.hpp"

namespace velogrow {

namespace {

// A fuse must push no triangle through one with a corner within this many
// edges of the fused edge's ends (fuse_crosses_nearby), a flip none through
// its new triangles within this many edges of its quad (flip_crosses_nearby).
// Under the stress sweep's strain, fuses with two rings still pushed
// triangles three edges away through the new fan, and flips with one ring
// left a crossing that two rings did not.
constexpr int kFuseRings = 3;
constexpr int kFlipRings = 2;
// How far past r_max a fuse may stretch an edge (the spawn pass that follows
// splits it). 1.5 keeps the halves of a split (0.75 r_max) clear of r_min.
constexpr float kFuseStretch = 1.5f;
// Extra resampling passes, each only for the edges below 0.5 r_min that the
// pass before left.
constexpr int kRepairPasses = 2;
// Rounds of a fuse pass: the first over all short edges, the others over
// edges below 0.5 r_min that the round before left.
constexpr int kFuseRounds = 4;

inline int min_valence(const Surface &s, int32_t v) {
  return s.is_boundary(v) ? 2 : 3;
}

void ring_insert_after(Surface &s, int32_t v, int pos, int32_t x) {
  int32_t *r = s.ring_data(v);
  const int n = s.valence(v);
  std::memmove(r + pos + 2, r + pos + 1, sizeof(int32_t) * static_cast<std::size_t>(n - pos - 1));
  r[pos + 1] = x;
  s.set_valence(v, n + 1);
}

void ring_remove_at(Surface &s, int32_t v, int pos) {
  int32_t *r = s.ring_data(v);
  const int n = s.valence(v);
  std::memmove(r + pos, r + pos + 1, sizeof(int32_t) * static_cast<std::size_t>(n - pos - 1));
  s.set_valence(v, n - 1);
}

void ring_replace(Surface &s, int32_t v, int32_t from, int32_t to) {
  const int k = s.find_in_ring(v, from);
  if (k >= 0)
    s.ring_data(v)[k] = to;
}

glm::vec3 tri_normal(const glm::vec3 &a, const glm::vec3 &b, const glm::vec3 &c) {
  return glm::cross(b - a, c - a);
}

float length2(const glm::vec3 &v) {
  return glm::dot(v, v);
}

// A triangle is degenerate when twice its area is below kSliver times its
// longest edge squared. The bound is relative so it means the same at any
// scale: rounding leaves a flat triangle a normal of about 1e-7 x L^2, which
// passed the absolute bound this replaces (|n|^2 > 1e-12) as soon as edges
// were a few units long -- a fuse could then lay a point exactly on the
// midpoint of an edge, and the next split of that edge put a point on it.
constexpr float kSliver = 1e-4f;

bool degenerate(const glm::vec3 &n, const glm::vec3 &a, const glm::vec3 &b, const glm::vec3 &c) {
  const float l2 = std::max({length2(b - a), length2(c - a), length2(c - b)});
  return !(length2(n) > kSliver * kSliver * l2 * l2);
}

// Whether the fan around o of the points ids[0..v) (at pos(id)) has two
// triangles sharing only o that meet; the cheap test over n first (fan.hpp).
template <class Pos>
bool fan_folds(glm::vec3 o, const int32_t *ids, int v, bool closed, glm::vec3 n, Pos pos) {
  glm::vec3 r[kMaxValence];
  for (int k = 0; k < v; ++k)
    r[k] = pos(ids[k]);
  return !fan_is_graph_over(o, r, v, closed, n) && fan_folds_through_itself(o, r, v, closed);
}

// Whether x's fan as it is now folds through itself. A fan that already
// does is not made to refuse the operations around it: they would be
// refused for good.
bool fan_folds_now(const Surface &s, int32_t x) {
  const auto r = s.ring(x);
  const auto &P = s.positions();
  return fan_folds(P[x], r.data(), static_cast<int>(r.size()), !s.is_boundary(x), s.normals()[x],
                   [&](int32_t y) { return P[y]; });
}

// Whether resampling would make x's fan fold through itself: with x's ring
// ids[0..v) and positions pos(), where x's present fan does not. (Motion is
// guarded against the same in evolution_control.hpp; a fuse, a flip or a
// centring moves triangles too, and under strong strain they made most of
// the folds that remained.)
template <class Pos>
bool would_fold(const Surface &s, int32_t x, glm::vec3 o, const int32_t *ids, int v, bool closed,
                glm::vec3 n, Pos pos) {
  return fan_folds(o, ids, v, closed, n, pos) && !fan_folds_now(s, x);
}

// Whether one of the triangles `made` (made_at: placed where they will be)
// meets one of `near` that shares no corner with it, has no corner in `gone`
// (points whose triangles the operation replaces) and met none of the
// triangles `old_fans()` lists (as they are now): a tangle already there is
// not made to refuse every operation around it.
template <class OldFans>
bool made_cross_nearby(const Surface &s, const TriangleIds *made, const PlacedTriangle *made_at,
                       int count, std::span<const int32_t> gone, const NearbyScratch &near,
                       OldFans old_fans) {
  const auto &P = s.positions();
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (int k = 0; k < count; ++k)
    lo = glm::min(lo, made_at[k].lo), hi = glm::max(hi, made_at[k].hi);
  for (const TriangleIds &u : near.triangles) {
    bool replaced = false;
    for (int32_t g : gone)
      replaced |= u[0] == g || u[1] == g || u[2] == g;
    if (replaced)
      continue;
    // Many lie clear of the made triangles' box.
    const glm::vec3 u0 = P[u[0]], u1 = P[u[1]], u2 = P[u[2]];
    const glm::vec3 ulo = glm::min(glm::min(u0, u1), u2), uhi = glm::max(glm::max(u0, u1), u2);
    if (!boxes_meet(lo, hi, ulo, uhi))
      continue;
    PlacedTriangle pu;
    bool placed = false, meets = false;
    for (int k = 0; k < count && !meets; ++k) {
      if (!boxes_meet(made_at[k].lo, made_at[k].hi, ulo, uhi) || share_a_corner(made[k], u))
        continue;
      if (!placed)
        pu.place(u0, u1, u2), placed = true;
      meets = triangles_cross(made_at[k], pu);
    }
    if (!meets)
      continue;
    bool met = false;
    old_fans([&](const TriangleIds &g) {
      if (met || share_a_corner(g, u))
        return;
      PlacedTriangle pg;
      pg.place(P[g[0]], P[g[1]], P[g[2]]);
      met = triangles_cross(pg, pu);
    });
    if (!met)
      return true;
  }
  return false;
}

// Whether fusing j into i, i going to t, makes a triangle of i's new fan --
// (i, chain[k], chain[k + 1]), `faces` of them -- meet one that shares no
// corner with it among those with a corner within kFuseRings edges of i or j,
// where that one met none of the old fans of i and j. (Fans folding through
// themselves are would_fold's; under strong strain a fuse also pushed
// triangles through those of a neighbouring fan.) `near` holds the
// triangles around i and j (kFuseRings) whose boxes meet that of i, j and
// the chain.
bool fuse_crosses_nearby(const Surface &s, int32_t i, int32_t j, glm::vec3 t, const int32_t *chain,
                         int len, int faces, const NearbyScratch &near) {
  const auto &P = s.positions();
  TriangleIds made[kMaxValence];
  PlacedTriangle made_at[kMaxValence];
  for (int k = 0; k < faces; ++k) {
    made[k] = {i, chain[k], chain[k + 1 == len ? 0 : k + 1]};
    made_at[k].place(t, P[made[k][1]], P[made[k][2]]);
  }
  const int32_t gone[2] = {i, j}; // their old fans go
  return made_cross_nearby(s, made, made_at, faces, gone, near, [&](auto &&visit) {
    for (int32_t c : {i, j}) {
      const auto r = s.ring(c);
      const int v = static_cast<int>(r.size());
      const int fc = s.is_boundary(c) ? v - 1 : v;
      for (int k = 0; k < fc; ++k)
        visit(TriangleIds{c, r[k], r[k + 1 == v ? 0 : k + 1]});
    }
  });
}

// Whether flipping (i, j) to (a, b) makes one of the new triangles (a, i, b)
// and (b, j, a) meet one sharing no corner with it among those with a corner
// within kFlipRings edges of the quad, where that one met neither of the old
// triangles (i, j, a) and (i, b, j). A flip moves no point, but its new
// triangles are the other half of the tetrahedron (i, j, a, b): under strong
// strain a sheet nearby passed through it.
bool flip_crosses_nearby(const Surface &s, int32_t i, int32_t j, int32_t a, int32_t b,
                         NearbyScratch &near) {
  const auto &P = s.positions();
  const int32_t quad[4] = {i, j, a, b};
  const glm::vec3 lo = glm::min(glm::min(P[i], P[j]), glm::min(P[a], P[b]));
  const glm::vec3 hi = glm::max(glm::max(P[i], P[j]), glm::max(P[a], P[b]));
  triangles_around(s, quad, kFlipRings, lo, hi, near);
  const TriangleIds made[2] = {{a, i, b}, {b, j, a}};
  PlacedTriangle made_at[2];
  made_at[0].place(P[a], P[i], P[b]);
  made_at[1].place(P[b], P[j], P[a]);
  return made_cross_nearby(s, made, made_at, 2, {}, near, [&](auto &&visit) {
    visit(TriangleIds{i, j, a});
    visit(TriangleIds{i, b, j});
  });
}

// A 3-cycle that bounds no triangle is flat when one of its points lies
// within 1% of the longest side from the line through the other two. Along
// a flat one the surface folds flat onto itself (a point was left on the
// segment between the other two by an earlier split of it), and the next
// split of that segment put a point on top of the old one. (A tenth refused
// fuses the stress sweep needed: two more runs ended a step with an edge
// below 0.5 r_min.)
constexpr float kFlatCycle = 0.01f;

bool flat_cycle(const glm::vec3 &a, const glm::vec3 &b, const glm::vec3 &c) {
  const float l2 = std::max({length2(b - a), length2(c - a), length2(c - b)});
  return !(length2(tri_normal(a, b, c)) > kFlatCycle * kFlatCycle * l2 * l2);
}

// The 3-cycles (i, x, y) that fusing j into i, i's new ring being
// chain[0..len), would make and that bound no triangle: x a neighbour from
// j's ring, y an old neighbour of i that is not one of x's two in the chain.
// (The link condition keeps the surface a manifold but lets such cycles
// come; a cycle among i's old neighbours, or j's, was there already.)
// Writes the pairs (x, y) to out, at most `room`; returns how many.
int new_cycles(const Surface &s, int32_t i, int32_t j, const int32_t *chain, int len, bool closed,
               int32_t (*out)[2], int room) {
  const auto ri = s.ring(i);
  auto old_of_i = [&](int32_t y) { return std::find(ri.begin(), ri.end(), y) != ri.end(); };
  int found = 0;
  for (int k = 0; k < len; ++k) {
    const int32_t x = chain[k];
    if (old_of_i(x))
      continue;
    const int32_t prev = k > 0 ? chain[k - 1] : closed ? chain[len - 1] : -1;
    const int32_t next = k + 1 < len ? chain[k + 1] : closed ? chain[0] : -1;
    for (int32_t y : s.ring(x))
      if (y != i && y != j && y != prev && y != next && old_of_i(y) && found < room) {
        out[found][0] = x, out[found][1] = y;
        ++found;
      }
  }
  return found;
}

} // namespace

int32_t split_edge(Surface &s, int32_t i, int32_t j) {
  const int32_t a = s.left_of(i, j);  // triangle (i, j, a)
  const int32_t b = s.right_of(i, j); // triangle (i, b, j)
  if (a < 0 && b < 0)
    return -1;
  if ((a >= 0 && s.valence(a) >= kMaxValence) || (b >= 0 && s.valence(b) >= kMaxValence))
    return -1;
  const int32_t m = s.append_interpolated(i, j);
  auto &P = s.positions();
  auto &N = s.normals();
  // Thesis 4.1.2: project the interpolated normal onto the plane midway
  // between the spawning points, perpendicular to their edge.
  const glm::vec3 d = P[j] - P[i];
  const float dl = glm::length(d);
  if (dl > 0.0f) {
    const glm::vec3 e = d / dl;
    const glm::vec3 n1e = N[m];
    const glm::vec3 proj = n1e - glm::dot(n1e, e) * e;
    const float pl = glm::length(proj);
    if (pl > 1e-6f)
      N[m] = proj / pl;
  }
  ring_replace(s, i, j, m);
  ring_replace(s, j, i, m);
  if (a >= 0)
    ring_insert_after(s, a, s.find_in_ring(a, i), m); // a: i, m, j
  if (b >= 0)
    ring_insert_after(s, b, s.find_in_ring(b, j), m); // b: j, m, i
  int32_t *r = s.ring_data(m);
  if (a >= 0 && b >= 0) {
    r[0] = a, r[1] = i, r[2] = b, r[3] = j;
    s.set_valence(m, 4);
    s.set_boundary(m, false);
  } else if (a >= 0) {
    r[0] = j, r[1] = a, r[2] = i;
    s.set_valence(m, 3);
    s.set_boundary(m, true);
  } else {
    r[0] = i, r[1] = b, r[2] = j;
    s.set_valence(m, 3);
    s.set_boundary(m, true);
  }
  return m;
}

CollapseVeto collapse_edge(Surface &s, int32_t i, int32_t j, float stretch, float floor2,
                           NearbyScratch *near) {
  if (i == j || !s.has_edge(i, j))
    return CollapseVeto::NotAnEdge;
  const int32_t a = s.left_of(i, j);
  const int32_t b = s.right_of(i, j);
  const bool bi = s.is_boundary(i), bj = s.is_boundary(j);
  const bool boundary_edge = a < 0 || b < 0;
  // An interior edge joining two boundary points would pinch the surface.
  if (bi && bj && !boundary_edge)
    return CollapseVeto::Boundary;
  // Link condition: the only common neighbours are the opposite vertices.
  for (int32_t x : s.ring(j))
    if (x != i && x != a && x != b && s.has_edge(i, x))
      return CollapseVeto::Link;
  for (int32_t v : {a, b})
    if (v >= 0 && s.valence(v) - 1 < min_valence(s, v))
      return CollapseVeto::Valence;

  auto &P = s.positions();
  // Candidate positions for the fused point: the midpoint (the thesis'
  // interpolation) first, then either endpoint, which often passes the
  // long-edge guard when the midpoint does not. A boundary point stays put.
  glm::vec3 candidates[3] = {0.5f * (P[i] + P[j]), P[i], P[j]};
  int num_candidates = 3;
  if (bi && !bj) {
    candidates[0] = P[i];
    num_candidates = 1;
  } else if (bj && !bi) {
    candidates[0] = P[j];
    num_candidates = 1;
  }

  // Oriented pairs (u -> w) of the surviving triangles around i and j,
  // with j renamed to i, chained into i's new ring.
  struct Pair {
    int32_t u, w;
    glm::vec3 old_normal;
  };
  Pair pairs[2 * kMaxValence];
  int np = 0;
  for (int32_t c : {i, j}) {
    const auto r = s.ring(c);
    const int n = static_cast<int>(r.size());
    const int faces = s.is_boundary(c) ? n - 1 : n;
    const int32_t other = c == i ? j : i;
    for (int k = 0; k < faces; ++k) {
      const int32_t u = r[k], w = r[(k + 1) % n];
      if (u == other || w == other)
        continue;
      pairs[np++] = {u, w, tri_normal(P[c], P[u], P[w])};
    }
  }
  const float r_max2 = stretch * stretch * s.params().r_max * s.params().r_max;
  // A fuse must not leave an edge shorter than the one it removes.
  const float short2 = floor2 >= 0.0f ? floor2 : length2(P[i] - P[j]);
  CollapseVeto geometric = CollapseVeto::LongEdge;
  bool fits[3] = {false, false, false};
  bool any_fits = false;
  for (int c = 0; c < num_candidates; ++c) {
    const glm::vec3 t = candidates[c];
    bool ok = true;
    for (int k = 0; k < np && ok; ++k) {
      const glm::vec3 nn = tri_normal(t, P[pairs[k].u], P[pairs[k].w]);
      if (glm::dot(nn, pairs[k].old_normal) <= 0.0f ||
          degenerate(nn, t, P[pairs[k].u], P[pairs[k].w])) {
        geometric = CollapseVeto::Fold;
        ok = false;
      } else {
        const float lu = length2(P[pairs[k].u] - t), lw = length2(P[pairs[k].w] - t);
        ok = lu <= r_max2 && lw <= r_max2 && lu > short2 && lw > short2;
      }
    }
    fits[c] = ok;
    any_fits |= ok;
  }
  if (!any_fits)
    return geometric;
  const bool new_boundary = bi || bj;
  int32_t chain[kMaxValence + 1];
  int len = 0;
  {
    // Start of an open chain: a u that is no pair's w.
    int start = 0;
    if (new_boundary) {
      start = -1;
      for (int k = 0; k < np && start < 0; ++k) {
        bool is_target = false;
        for (int q = 0; q < np; ++q)
          is_target |= pairs[q].w == pairs[k].u;
        if (!is_target)
          start = k;
      }
      if (start < 0)
        return CollapseVeto::Link;
    }
    if (np + (new_boundary ? 1 : 0) > kMaxValence)
      return CollapseVeto::Valence;
    int32_t cur = pairs[start].u;
    chain[len++] = cur;
    for (int step = 0; step < np; ++step) {
      int found = -1;
      for (int q = 0; q < np; ++q)
        if (pairs[q].u == cur) {
          if (found >= 0)
            return CollapseVeto::Link;
          found = q;
        }
      if (found < 0)
        return CollapseVeto::Link;
      cur = pairs[found].w;
      if (!new_boundary && step + 1 == np) {
        if (cur != chain[0])
          return CollapseVeto::Link;
        break;
      }
      chain[len++] = cur;
    }
    if (len != np + (new_boundary ? 1 : 0))
      return CollapseVeto::Link;
  }
  // Valence 3 inside is the invariant's floor (a capped neck fuses to one).
  if (len < (new_boundary ? 2 : 3))
    return CollapseVeto::Valence;
  // Nor may it close a flat 3-cycle that bounds no triangle (flat_cycle).
  int32_t cycles[2 * kMaxValence][2];
  const int num_cycles = new_cycles(s, i, j, chain, len, !new_boundary, cycles, 2 * kMaxValence);
  // The first candidate that fits, makes no fan the fuse changes -- the
  // fused point's and its neighbours' -- fold through itself, and pushes no
  // new triangle through one nearby.
  NearbyScratch local; // when the caller keeps none
  NearbyScratch &nearby = near ? *near : local;
  bool gathered = false; // the triangles near i and j, the same for every candidate
  glm::vec3 nt(0.0f);
  for (int k = 0; k < np; ++k)
    nt += pairs[k].old_normal;
  auto folds_a_fan = [&](glm::vec3 t) {
    for (int k = 0; k < num_cycles; ++k)
      if (flat_cycle(t, P[cycles[k][0]], P[cycles[k][1]]))
        return true;
    const auto at = [&](int32_t y) { return y == i || y == j ? t : P[y]; };
    if (fan_folds(t, chain, len, !new_boundary, nt, at) && !fan_folds_now(s, i) &&
        !fan_folds_now(s, j))
      return true;
    for (int k = 0; k < len; ++k) {
      const int32_t x = chain[k];
      int32_t ids[kMaxValence];
      int m = 0;
      for (int32_t y : s.ring(x)) {
        const int32_t z = y == j ? i : y; // a and b hold both: one goes
        if (m == 0 || ids[m - 1] != z)
          ids[m++] = z;
      }
      const bool closed = !s.is_boundary(x);
      if (closed && m > 1 && ids[m - 1] == ids[0])
        --m;
      if (would_fold(s, x, P[x], ids, m, closed, s.normals()[x], at))
        return true;
    }
    if (!gathered) {
      // Every candidate's new fan lies in the box of i, j and the chain.
      glm::vec3 lo = glm::min(P[i], P[j]), hi = glm::max(P[i], P[j]);
      for (int k = 0; k < len; ++k)
        lo = glm::min(lo, P[chain[k]]), hi = glm::max(hi, P[chain[k]]);
      const int32_t seeds[2] = {i, j};
      triangles_around(s, seeds, kFuseRings, lo, hi, nearby);
      gathered = true;
    }
    return fuse_crosses_nearby(s, i, j, t, chain, len, new_boundary ? len - 1 : len, nearby);
  };
  int pick = -1;
  for (int c = 0; c < num_candidates && pick < 0; ++c)
    if (fits[c] && !folds_a_fan(candidates[c]))
      pick = c;
  if (pick < 0)
    return CollapseVeto::Fold;
  const glm::vec3 target = candidates[pick];

  // Commit.
  s.merge_attributes(i, j);
  P[i] = target;
  for (int32_t x : s.ring(j))
    if (x != i && x != a && x != b)
      ring_replace(s, x, j, i);
  for (int32_t v : {a, b})
    if (v >= 0)
      ring_remove_at(s, v, s.find_in_ring(v, j));
  std::memcpy(s.ring_data(i), chain, sizeof(int32_t) * static_cast<std::size_t>(len));
  s.set_valence(i, len);
  s.set_boundary(i, new_boundary);
  s.set_valence(j, 0);
  s.kill(j);
  return CollapseVeto::None;
}

namespace {
// Whether flipping (i, j) brings the valences of i, j and the opposite
// vertices a, b closer to the regular ones.
bool improves_valence(const Surface &s, int32_t i, int32_t j, int32_t a, int32_t b) {
  if (a < 0 || b < 0)
    return false;
  auto dev = [&](int32_t v, int delta) {
    const int target = s.is_boundary(v) ? 4 : 6;
    return std::abs(s.valence(v) + delta - target);
  };
  const int before = dev(i, 0) + dev(j, 0) + dev(a, 0) + dev(b, 0);
  const int after = dev(i, -1) + dev(j, -1) + dev(a, 1) + dev(b, 1);
  return after < before;
}
} // namespace

bool flip_improves_valence(const Surface &s, int32_t i, int32_t j) {
  return improves_valence(s, i, j, s.left_of(i, j), s.right_of(i, j));
}

bool flip_edge(Surface &s, int32_t i, int32_t j, NearbyScratch *near) {
  const int32_t a = s.left_of(i, j), b = s.right_of(i, j);
  if (a < 0 || b < 0 || a == b || s.has_edge(a, b))
    return false;
  auto floor_of = [&](int32_t v) { return s.is_boundary(v) ? 3 : 4; };
  if (s.valence(i) - 1 < floor_of(i) || s.valence(j) - 1 < floor_of(j))
    return false;
  if (s.valence(a) >= kMaxValence || s.valence(b) >= kMaxValence)
    return false;
  const auto &P = s.positions();
  const float l2 = length2(P[a] - P[b]);
  const float rmin = s.params().r_min, rmax = s.params().r_max;
  if (l2 < rmin * rmin || l2 > rmax * rmax)
    return false;
  const glm::vec3 o1 = tri_normal(P[i], P[j], P[a]), o2 = tri_normal(P[i], P[b], P[j]);
  const glm::vec3 n1 = tri_normal(P[a], P[i], P[b]), n2 = tri_normal(P[b], P[j], P[a]);
  const float lo1 = glm::length(o1), lo2 = glm::length(o2);
  if (lo1 <= 0.0f || lo2 <= 0.0f || degenerate(n1, P[a], P[i], P[b]) ||
      degenerate(n2, P[b], P[j], P[a]))
    return false;
  // Only nearly flat quads: flipping across a crease would cut the shape.
  if (glm::dot(o1, o2) < 0.8f * lo1 * lo2)
    return false;
  const glm::vec3 avg = o1 / lo1 + o2 / lo2;
  if (glm::dot(n1, avg) <= 0.0f || glm::dot(n2, avg) <= 0.0f || glm::dot(n1, n2) <= 0.0f)
    return false;
  // Nor may it make the fan of one of the quad's corners fold through
  // itself: i and j lose an edge, a and b gain one.
  {
    const auto at = [&](int32_t y) { return P[y]; };
    for (int32_t x : {i, j, a, b}) {
      const int32_t drop = x == i ? j : x == j ? i : -1;
      const int32_t after = x == a ? i : x == b ? j : -1, add = x == a ? b : a;
      int32_t ids[kMaxValence];
      int m = 0;
      for (int32_t y : s.ring(x)) {
        if (y == drop)
          continue;
        ids[m++] = y;
        if (y == after)
          ids[m++] = add;
      }
      if (would_fold(s, x, P[x], ids, m, !s.is_boundary(x), s.normals()[x], at))
        return false;
    }
  }
  {
    NearbyScratch local; // when the caller keeps none
    if (flip_crosses_nearby(s, i, j, a, b, near ? *near : local))
      return false;
  }
  ring_remove_at(s, i, s.find_in_ring(i, j));       // i: b, j, a -> b, a
  ring_remove_at(s, j, s.find_in_ring(j, i));       // j: a, i, b -> a, b
  ring_insert_after(s, a, s.find_in_ring(a, i), b); // a: i, b, j
  ring_insert_after(s, b, s.find_in_ring(b, j), a); // b: j, a, i
  return true;
}

namespace {

struct EdgeLen {
  float len2;
  int32_t i, j;
};

// Appends every edge (i < j) shorter than r_min to `shorts` and longer than
// r_max to `longs`, scanning the points in parallel (or only those in
// `scan`); callers sort the results, so the order of the workers' parts does
// not matter.
void collect_edges(const Surface &s, std::vector<EdgeLen> &shorts, std::vector<EdgeLen> &longs,
                   Workers workers, const std::vector<int32_t> *scan) {
  const auto &P = s.positions();
  const float rmin2 = s.params().r_min * s.params().r_min;
  const float rmax2 = s.params().r_max * s.params().r_max;
  if (scan) {
    // Few points, seen from either end: an edge may come twice (the callers
    // drop repeats).
    const glm::vec3 *Pd = P.data();
    for (int32_t v : *scan) {
      const glm::vec3 pv = Pd[v];
      for (int32_t u : s.ring(v)) {
        const float l2 = length2(pv - Pd[u]);
        if (l2 < rmin2 || l2 > rmax2)
          (l2 < rmin2 ? shorts : longs).push_back({l2, std::min(u, v), std::max(u, v)});
      }
    }
    return;
  }
  std::vector<std::vector<EdgeLen>> parts(2 * static_cast<std::size_t>(workers));
  parallel_for(s.num_points(), workers, [&](int64_t b, int64_t e, int w) {
    auto &sp = parts[2 * static_cast<std::size_t>(w)];
    auto &lp = parts[2 * static_cast<std::size_t>(w) + 1];
    const glm::vec3 *Pd = P.data();
    for (auto v = static_cast<int32_t>(b); v < static_cast<int32_t>(e); ++v) {
      const glm::vec3 pv = Pd[v];
      // Every edge's length, then one rarely taken branch (testing v < u
      // first is a coin toss for the branch predictor).
      for (int32_t u : s.ring(v)) {
        const glm::vec3 pu = Pd[u];
        const float ex = pv.x - pu.x, ey = pv.y - pu.y, ez = pv.z - pu.z;
        const float l2 = ex * ex + ey * ey + ez * ez; // length2(P[v] - P[u])
        if ((l2 < rmin2 || l2 > rmax2) && v < u)
          (l2 < rmin2 ? sp : lp).push_back({l2, v, u});
      }
    }
  });
  for (std::size_t w = 0; w < parts.size(); ++w) {
    auto &out = w % 2 == 0 ? shorts : longs;
    out.insert(out.end(), parts[w].begin(), parts[w].end());
  }
}

// Sorts edges shortest first (or longest first), ties by (i, j), and drops
// repeats of an edge (equal edges have equal lengths, so they are adjacent).
void sort_unique(std::vector<EdgeLen> &edges, bool longest_first) {
  std::sort(edges.begin(), edges.end(), [longest_first](const EdgeLen &x, const EdgeLen &y) {
    return longest_first ? std::tie(y.len2, x.i, x.j) < std::tie(x.len2, y.i, y.j)
                         : std::tie(x.len2, x.i, x.j) < std::tie(y.len2, y.i, y.j);
  });
  edges.erase(
      std::unique(edges.begin(), edges.end(),
                  [](const EdgeLen &x, const EdgeLen &y) { return x.i == y.i && x.j == y.j; }),
      edges.end());
}

void flip_around(Surface &s, std::vector<int32_t> &touched, StepStats &stats, NearbyScratch &near) {
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  // The second sweep visits only the points next to a flip. Whether an edge
  // flips depends on its quad (its ends and opposite points), their
  // valences and the edge between the opposite points, and only a flip among
  // those points changes them; every edge whose quad holds a flipped quad's
  // point x has an end that is x or next to x. So the other edges would be
  // judged as before, and refused again: skipping them changes nothing.
  std::vector<uint8_t> near_flip(static_cast<std::size_t>(s.num_points()), 0);
  auto mark = [&](int32_t x) {
    near_flip[static_cast<std::size_t>(x)] = 1;
    for (int32_t y : s.ring(x))
      near_flip[static_cast<std::size_t>(y)] = 1;
  };
  for (int sweep = 0; sweep < 2; ++sweep) {
    int64_t flips = 0;
    for (int32_t v : touched) {
      if (s.is_dead(v) || (sweep > 0 && !near_flip[static_cast<std::size_t>(v)]))
        continue;
      // The ring changes under a flip; walk a copy.
      // The whole slot, a fixed size: a copy of the ring's length compiles
      // to a string move, slow to start.
      int32_t copy[kMaxValence];
      const auto r = s.ring(v);
      const int n = static_cast<int>(r.size());
      std::memcpy(copy, r.data(), sizeof copy);
      for (int k = 0; k < n; ++k) {
        // The opposite vertices from v's own ring (it is consistently
        // oriented: the vertex before w closes the triangle on the right of
        // v->w), instead of searching both rings.
        const int32_t w = copy[k];
        const auto rv = s.ring(v);
        const int m = static_cast<int>(rv.size());
        // Where it was, unless a flip took an edge out of v's ring.
        const int at = k < m && rv[k] == w ? k : s.find_in_ring(v, w);
        if (at < 0)
          continue;
        const bool bnd = s.is_boundary(v);
        const int32_t a = at + 1 < m ? rv[at + 1] : bnd ? -1 : rv[0];
        const int32_t b = at > 0 ? rv[at - 1] : bnd ? -1 : rv[m - 1];
        if (improves_valence(s, v, w, a, b) && flip_edge(s, v, w, &near)) {
          ++flips;
          for (int32_t x : {v, w, a, b})
            mark(x);
        }
      }
    }
    stats.flipped += flips;
    if (flips == 0)
      break;
  }
}

// Whether the midpoint of (i, j) would lie within r_min of a corner opposite
// the edge.
bool split_lands_near_a_corner(const Surface &s, int32_t i, int32_t j) {
  const auto &P = s.positions();
  const glm::vec3 mid = 0.5f * (P[i] + P[j]);
  const float rmin2 = s.params().r_min * s.params().r_min;
  for (int32_t c : {s.left_of(i, j), s.right_of(i, j)})
    if (c >= 0 && length2(P[c] - mid) < rmin2)
      return true;
  return false;
}

void centre_spawned_point(Surface &s, int32_t m) {
  if (s.is_dead(m) || s.is_boundary(m))
    return;
  auto &P = s.positions();
  const glm::vec3 n = s.normals()[m];
  const float rmin2 = s.params().r_min * s.params().r_min;
  const float rmax2 = s.params().r_max * s.params().r_max;
  const auto r = s.ring(m);
  const int v = static_cast<int>(r.size());
  glm::vec3 c(0.0f);
  float shortest = rmax2;
  for (int32_t w : r) {
    c += P[w];
    shortest = std::min(shortest, length2(P[w] - P[m]));
  }
  if (shortest >= rmin2)
    return;
  glm::vec3 d = c / static_cast<float>(v) - P[m];
  d -= glm::dot(d, n) * n;
  const glm::vec3 q = P[m] + d;
  for (int k = 0; k < v; ++k) {
    const glm::vec3 a = P[r[k]], b = P[r[(k + 1) % v]];
    const float l2 = length2(a - q);
    // Accept only a move that keeps edges within r_max, lengthens m's
    // shortest edge, and turns no triangle over.
    if (l2 > rmax2 || l2 <= shortest ||
        glm::dot(tri_normal(P[m], a, b), tri_normal(q, a, b)) <= 0.0f)
      return;
  }
  // Nor make m's fan, or a neighbour's, fold through itself.
  const auto at = [&](int32_t y) { return y == m ? q : P[y]; };
  if (would_fold(s, m, q, r.data(), v, true, n, at))
    return;
  for (int32_t x : r) {
    const auto rx = s.ring(x);
    if (would_fold(s, x, P[x], rx.data(), static_cast<int>(rx.size()), !s.is_boundary(x),
                   s.normals()[x], at))
      return;
  }
  P[m] = q;
}

// At a sharp corner of a boundary the two neighbours of a corner point of
// valence 2 (an "ear": one triangle, two boundary edges) can come closer than
// r_min, joined by an interior edge that no fuse may take (it joins two
// boundary points, so fusing would pinch the surface) and no flip can remove.
// Removes ear e of edge (i, j) -- the corner point cut off, its triangle
// with it -- so that (i, j) becomes a boundary edge, which fuses like any
// other. Both i and j keep at least two neighbours. Returns true if an ear
// was removed.
bool remove_ear(Surface &s, int32_t i, int32_t j) {
  if (!s.is_boundary(i) || !s.is_boundary(j) || s.valence(i) < 3 || s.valence(j) < 3)
    return false;
  for (int32_t e : {s.left_of(i, j), s.right_of(i, j)}) {
    if (e < 0 || !s.is_boundary(e) || s.valence(e) != 2)
      continue;
    // The ear's boundary edges are the first and last of i's and j's rings.
    for (int32_t v : {i, j})
      ring_remove_at(s, v, s.find_in_ring(v, e));
    s.set_valence(e, 0);
    s.kill(e);
    return true;
  }
  return false;
}

// An interior edge (i, j) joining two boundary points across a strip one
// triangle wide: fusing it would pinch the strip. Fuses i or j instead into
// a neighbour along the boundary, which narrows the strip by a point; the
// new edges may be as short as (i, j), no shorter, so repeating this ends.
// Returns true if a point was fused.
bool fuse_along_boundary(Surface &s, int32_t i, int32_t j, float stretch, NearbyScratch &near) {
  const float floor2 = length2(s.positions()[i] - s.positions()[j]);
  for (const auto &[v, other] : {std::pair{i, j}, std::pair{j, i}}) {
    const auto r = s.ring(v);
    for (int32_t nb : {r.front(), r.back()})
      if (nb != other && collapse_edge(s, nb, v, stretch, floor2, &near) == CollapseVeto::None)
        return true;
  }
  return false;
}

// A split of a boundary edge in an obtuse triangle puts the new boundary
// point b next to the triangle's interior corner x; the fuse of (b, x) must
// keep b where it is (on the boundary), which stretches x's other edges past
// r_max, so it is refused. When b has valence 3 (its ring i, x, j: two
// triangles on x), b is removed with its two triangles instead and the
// boundary runs i - x - j: x stays where it is, no edge is made, and the
// boundary moves in by x's distance from it (below r_min). Returns true if
// the boundary was rerouted.
bool reroute_boundary(Surface &s, int32_t u, int32_t v) {
  const float rmax2 = s.params().r_max * s.params().r_max;
  const auto &P = s.positions();
  for (const auto &[b, x] : {std::pair{u, v}, std::pair{v, u}}) {
    if (!s.is_boundary(b) || s.is_boundary(x) || s.valence(b) != 3 || s.ring(b)[1] != x)
      continue;
    const int32_t i = s.ring(b)[0], j = s.ring(b)[2];
    if (s.valence(i) < 3 || s.valence(j) < 3 || length2(P[i] - P[x]) > rmax2 ||
        length2(P[j] - P[x]) > rmax2)
      continue;
    // x's ring holds j, b, i in a row (triangles (x, j, b), (x, b, i)); it
    // becomes a boundary ring from i round to j.
    const int n = s.valence(x);
    const int at = s.find_in_ring(x, b);
    int32_t rot[kMaxValence];
    for (int k = 0; k < n - 1; ++k)
      rot[k] = s.ring(x)[static_cast<std::size_t>((at + 1 + k) % n)];
    std::memcpy(s.ring_data(x), rot, sizeof(int32_t) * static_cast<std::size_t>(n - 1));
    s.set_valence(x, n - 1);
    s.set_boundary(x, true);
    // b ends i's ring (triangle (i, x, b)) and starts j's (triangle (j, b, x)).
    ring_remove_at(s, i, s.find_in_ring(i, b));
    ring_remove_at(s, j, s.find_in_ring(j, b));
    s.set_valence(b, 0);
    s.kill(b);
    return true;
  }
  return false;
}

// Caps a neck too thin for the sampling. For an edge (i, j) shorter than
// 0.5 r_min, a common neighbour x not opposite the edge closes a 3-cycle that
// bounds no triangle, so the link condition refuses the fuse for good. When
// one side of that cycle is a small disc (a tip of at most kMaxNeckTip points),
// its points are removed and the cycle becomes a triangle; the fuse can then
// go on. Returns true if the neck was capped.
bool cap_thin_neck(Surface &s, int32_t i, int32_t j, std::vector<int32_t> &touched,
                   StepStats &stats) {
  const auto &P = s.positions();
  const float rmin2 = s.params().r_min * s.params().r_min;
  if (s.is_boundary(i) || s.is_boundary(j) || length2(P[i] - P[j]) >= 0.25f * rmin2)
    return false;
  const int32_t a = s.left_of(i, j), b = s.right_of(i, j);
  int32_t x = -1;
  for (int32_t y : s.ring(j))
    if (y != i && y != a && y != b && s.has_edge(i, y) && !s.is_boundary(y)) {
      x = y;
      break;
    }
  if (x < 0)
    return false;
  // The two sides: from i's ring, the points between j and x, and between
  // x and j. Each side is cut off by (p, q, r) = (i, j, x) or (i, x, j),
  // and becomes triangle (p, q, r).
  struct Side {
    int32_t p, q, r;
    std::vector<int32_t> pts;
  };
  auto grow = [&](int32_t p, int32_t q, int32_t r, Side &side) {
    side = {p, q, r, {}};
    return neck_side(s, p, q, r, kMaxNeckTip, side.pts);
  };
  Side sides[2];
  const bool ok0 = grow(i, j, x, sides[0]), ok1 = grow(i, x, j, sides[1]);
  if (!ok0 && !ok1)
    return false;
  Side &side = ok0 && (!ok1 || sides[0].pts.size() <= sides[1].pts.size()) ? sides[0] : sides[1];
  auto in_side = [&](int32_t v) {
    return std::find(side.pts.begin(), side.pts.end(), v) != side.pts.end();
  };
  // The other side must keep a point (the cycle separates), and the cut-off
  // side with its cap must be a sphere (V - E + F = 2): a disc, no handle.
  for (const Side &o : sides)
    if (&o != &side && !o.pts.empty() && in_side(o.pts[0]))
      return false;
  int64_t V = static_cast<int64_t>(side.pts.size()) + 3, E = 3, F = 1;
  for (int32_t v : side.pts) {
    const auto r = s.ring(v);
    const int n = static_cast<int>(r.size());
    for (int k = 0; k < n; ++k) {
      const int32_t w = r[k], u = r[(k + 1) % n];
      if (!in_side(w) || v < w)
        ++E;
      // Count each face once, from its smallest corner in the side.
      const bool first = (!in_side(w) || v < w) && (!in_side(u) || v < u);
      if (first)
        ++F;
    }
  }
  if (V - E + F != 2)
    return false;
  // The removed disc and its cap span the same vector area (it depends on
  // the boundary alone), so the cap turns nothing over; it must not be
  // degenerate.
  if (degenerate(tri_normal(P[side.p], P[side.q], P[side.r]), P[side.p], P[side.q], P[side.r]))
    return false;
  // In each cycle point's ring the side's points must form one run, right
  // after the cycle's previous point: p: q [side] r, q: r [side] p, r: p
  // [side] q.
  const int32_t cyc[3] = {side.p, side.q, side.r};
  for (int c = 0; c < 3; ++c) {
    const int32_t v = cyc[c], from = cyc[(c + 1) % 3], to = cyc[(c + 2) % 3];
    const auto r = s.ring(v);
    const int n = static_cast<int>(r.size());
    const int k0 = s.find_in_ring(v, from);
    int run = 0, k = (k0 + 1) % n;
    while (r[k] != to && in_side(r[k]))
      ++run, k = (k + 1) % n;
    int total = 0;
    for (int32_t w : r)
      total += in_side(w) ? 1 : 0;
    if (r[k] != to || run != total || run == 0 || n - run < 3)
      return false;
  }
  for (int c = 0; c < 3; ++c) {
    const int32_t v = cyc[c];
    int32_t *r = s.ring_data(v);
    int n = s.valence(v), m = 0;
    for (int k = 0; k < n; ++k)
      if (!in_side(r[k]))
        r[m++] = r[k];
    s.set_valence(v, m);
    touched.push_back(v);
  }
  for (int32_t v : side.pts) {
    s.set_valence(v, 0);
    s.kill(v);
  }
  stats.fused += static_cast<int64_t>(side.pts.size());
  return true;
}

// Fuses short edges, shortest first: those touching the listed points
// (`around`), or else the given short edges of the whole surface.
// Appends to `left` (if given) the edges below 0.5 r_min it could not take.
void fuse_pass(Surface &s, NearbyScratch &near, float stretch, std::vector<int32_t> &touched,
               StepStats &stats, bool count_refused, const std::vector<int32_t> *around,
               std::vector<EdgeLen> *shorts = nullptr, std::vector<EdgeLen> *left = nullptr) {
  const float rmin2 = s.params().r_min * s.params().r_min;
  const auto &P = s.positions();
  std::vector<EdgeLen> edges;
  // A fuse may leave an edge shorter than 0.5 r_min (only longer than the
  // one it removed); later rounds fuse those, around the points it touched.
  float limit2 = rmin2;
  std::vector<int32_t> again;
  for (int round = 0; round < kFuseRounds; ++round) {
    edges.clear();
    auto consider = [&](int32_t v, bool both_ways) {
      for (int32_t w : s.ring(v))
        if (both_ways || v < w) {
          const float l2 = length2(P[v] - P[w]);
          if (l2 < limit2)
            edges.push_back({l2, std::min(v, w), std::max(v, w)});
        }
    };
    if (round > 0) {
      for (int32_t v : again)
        if (!s.is_dead(v))
          consider(v, true);
    } else if (around) {
      for (int32_t v : *around)
        if (!s.is_dead(v))
          consider(v, true);
    } else {
      edges.swap(*shorts); // the short edges of the whole surface
    }
    if (edges.empty())
      break;
    sort_unique(edges, false);
    const std::size_t mark = touched.size();
    for (const auto &e : edges) {
      if (s.is_dead(e.i) || s.is_dead(e.j) || !s.has_edge(e.i, e.j))
        continue;
      if (length2(P[e.i] - P[e.j]) >= limit2)
        continue;
      // Keep the boundary point so the boundary keeps its shape.
      int32_t keep = e.i, drop = e.j;
      if (s.is_boundary(drop) && !s.is_boundary(keep))
        std::swap(keep, drop);
      auto fused = [&] {
        ++stats.fused;
        touched.push_back(keep);
        for (int32_t w : s.ring(keep))
          touched.push_back(w);
      };
      const CollapseVeto veto = collapse_edge(s, keep, drop, stretch, -1.0f, &near);
      if (veto == CollapseVeto::None) {
        fused();
        continue;
      }
      // Remedies for a refused fuse. A valence-3 point opposite the edge (a
      // thin tip, where the link condition fails) is removed into `keep`
      // first. Below 0.5 r_min (what check() rejects), the tip may also go
      // into `drop` or its third neighbour, and its removal may leave edges
      // as short as (keep, drop), which is fused right after; above, a tip
      // is kept rather than cut for an edge check() accepts (it may be the
      // apex of a thorn).
      auto remove_tip = [&] {
        const float l2 = length2(P[keep] - P[drop]);
        const bool rejected = l2 < 0.25f * rmin2;
        // (keep, drop) itself must pass the guard when the tip goes into an
        // end of it that stays put.
        const float floor2 = rejected ? 0.98f * l2 : -1.0f;
        for (int32_t v : {s.left_of(keep, drop), s.right_of(keep, drop)}) {
          if (v < 0 || s.is_boundary(v) || s.valence(v) != 3)
            continue;
          int32_t third = -1;
          if (rejected)
            for (int32_t x : s.ring(v))
              if (x != keep && x != drop)
                third = x;
          for (int32_t x : {keep, rejected ? drop : -1, third})
            if (x >= 0 && collapse_edge(s, x, v, stretch, floor2, &near) == CollapseVeto::None) {
              ++stats.fused;
              touched.push_back(keep);
              touched.push_back(drop);
              return true;
            }
        }
        return false;
      };
      if (remove_tip()) {
        if (s.has_edge(keep, drop) && length2(P[keep] - P[drop]) < limit2 &&
            collapse_edge(s, keep, drop, stretch, -1.0f, &near) == CollapseVeto::None)
          fused();
        continue;
      }
      // The boundary remedies below each remove a point near (keep, drop).
      auto removed = [&] {
        ++stats.fused;
        touched.push_back(keep);
        touched.push_back(drop);
      };
      if ((veto == CollapseVeto::LongEdge || veto == CollapseVeto::Fold) &&
          reroute_boundary(s, keep, drop)) {
        removed();
        continue;
      }
      if (veto == CollapseVeto::Boundary && remove_ear(s, keep, drop)) {
        removed();
        if (collapse_edge(s, keep, drop, stretch, -1.0f, &near) == CollapseVeto::None)
          fused();
        continue;
      }
      if (veto == CollapseVeto::Boundary) {
        // Either end may go, into a neighbour along the boundary: all are touched.
        const auto rk = s.ring(keep), rd = s.ring(drop);
        const int32_t around[4] = {rk.front(), rk.back(), rd.front(), rd.back()};
        if (fuse_along_boundary(s, keep, drop, stretch, near)) {
          removed();
          for (int32_t v : around)
            touched.push_back(v);
          continue;
        }
      }
      // An edge below 0.5 r_min whose fuse the link condition refuses lies on
      // a neck: a point linked to both ends closes a 3-cycle that bounds no
      // triangle, and no flip or fuse near it can pass the guards (the tube
      // beyond is thinner than the sampling holds). When the neck cuts off a
      // small tip, the tip is removed and the neck capped, then fused.
      if (veto == CollapseVeto::Link && cap_thin_neck(s, keep, drop, touched, stats)) {
        if (collapse_edge(s, keep, drop, stretch, -1.0f, &near) == CollapseVeto::None) {
          fused();
          continue;
        }
        if (remove_tip())
          continue;
      }
      // Else flip the short edge away when the flip is acceptable; otherwise
      // relaxation lengthens it over the next steps.
      if (s.has_edge(keep, drop) && s.left_of(e.i, e.j) >= 0 && s.right_of(e.i, e.j) >= 0 &&
          flip_edge(s, e.i, e.j, &near)) {
        ++stats.flipped;
        touched.push_back(e.i);
        touched.push_back(e.j);
        continue;
      }
      if (count_refused && round == 0)
        ++stats.refused_fuses;
      if (left && length2(P[e.i] - P[e.j]) < 0.25f * rmin2)
        left->push_back(e);
    }
    again.assign(touched.begin() + static_cast<std::ptrdiff_t>(mark), touched.end());
    std::sort(again.begin(), again.end());
    again.erase(std::unique(again.begin(), again.end()), again.end());
    limit2 = 0.25f * rmin2;
  }
}

// Spawns (or flips) every edge longer than r_max, longest first: those of
// `longs` still there and long, and those of the touched points; new edges
// all touch new points, so later rounds rescan only those. Appends the
// spawned points to `spawned` (they and their neighbours to `touched`) and
// the splits the valence cap refused to `deferred`.
void spawn_pass(Surface &s, StepStats &stats, const std::vector<EdgeLen> &longs,
                std::vector<int32_t> &touched, std::vector<int32_t> &spawned,
                std::vector<EdgeLen> &deferred, NearbyScratch &near) {
  const float rmax2 = s.params().r_max * s.params().r_max;
  const auto &P = s.positions();
  std::vector<EdgeLen> edges;
  std::vector<int32_t> scan;
  bool full = true;
  for (int round = 0; round < 32; ++round) {
    edges.clear();
    // The long edges of v (both ways; duplicates go after sorting).
    auto consider = [&](int32_t v) {
      for (int32_t w : s.ring(v)) {
        const float l2 = length2(P[v] - P[w]);
        if (l2 > rmax2)
          edges.push_back({l2, std::min(v, w), std::max(v, w)});
      }
    };
    if (full) {
      for (const auto &e : longs)
        if (!s.is_dead(e.i) && !s.is_dead(e.j) && s.has_edge(e.i, e.j)) {
          const float l2 = length2(P[e.i] - P[e.j]);
          if (l2 > rmax2)
            edges.push_back({l2, e.i, e.j});
        }
      for (int32_t v : touched)
        if (!s.is_dead(v))
          consider(v);
    } else {
      for (int32_t v : scan)
        consider(v);
    }
    if (edges.empty())
      break;
    sort_unique(edges, true);
    scan.clear();
    for (const auto &e : edges) {
      if (!s.has_edge(e.i, e.j))
        continue;
      // A midpoint spawned in a triangle obtuse at its opposite corner lands
      // within r_min of that corner (inside the edge's diametral circle);
      // when the quad allows it, flip the edge to the two opposite corners
      // instead (the Delaunay choice; flip_edge keeps the new edge within
      // [r_min, r_max] and the quad flat). Not in the thesis, which always
      // splits.
      if (split_lands_near_a_corner(s, e.i, e.j) && flip_edge(s, e.i, e.j, &near)) {
        ++stats.flipped;
        for (int32_t v : {e.i, e.j})
          touched.push_back(v);
        continue;
      }
      const int32_t m = split_edge(s, e.i, e.j);
      if (m < 0) {
        ++stats.deferred_splits;
        deferred.push_back(e);
        continue;
      }
      ++stats.spawned;
      scan.push_back(m);
      spawned.push_back(m);
      touched.push_back(m);
      for (int32_t w : s.ring(m))
        touched.push_back(w);
    }
    full = false;
    if (scan.empty())
      break;
  }
}

} // namespace

void resample(Surface &s, StepStats &stats) {
  resample(s, stats, resolve_threads(s.params().threads));
}

void resample(Surface &s, StepStats &stats, Workers workers, const std::vector<int32_t> *to_scan,
              NearbyScratch *scratch) {
  const float rmax2 = s.params().r_max * s.params().r_max;
  const float rmin2 = s.params().r_min * s.params().r_min;
  const auto &P = s.positions();
  std::vector<int32_t> touched;
  NearbyScratch local; // the guards' look at triangles nearby
  NearbyScratch &near = scratch ? *scratch : local;

  // Fuse first, letting a fuse stretch edges up to kFuseStretch x r_max so a
  // compressed region can always fuse; the spawn pass then splits what was
  // stretched, and a second, strict fuse pass removes the short edges those
  // splits made where it can without stretching anything.
  // One scan of all edges finds the short ones for the fuse pass and the
  // long ones; after the fuse pass, the long edges are those of that list
  // still there and still long, plus those of the points it touched (the
  // only points that moved or gained links), the same set a second scan
  // would find.
  std::vector<EdgeLen> shorts, longs;
  collect_edges(s, shorts, longs, workers, to_scan);
  std::vector<EdgeLen> deferred; // splits the valence cap refused
  // Edges below 0.5 r_min (which check() rejects) that a pass's fuses
  // refused.
  std::vector<EdgeLen> left;
  for (int pass = 0; pass <= kRepairPasses; ++pass) {
    if (pass > 0) {
      // Another pass for those: typically a fuse of the strict pass joined
      // two corners of a thin quad, which only a stretching fuse (and the
      // splits after it) can take. Its long edges are among the points it
      // touches.
      shorts.clear();
      longs.clear();
      for (const auto &e : left)
        if (!s.is_dead(e.i) && !s.is_dead(e.j) && s.has_edge(e.i, e.j) &&
            length2(P[e.i] - P[e.j]) < 0.25f * rmin2)
          shorts.push_back({length2(P[e.i] - P[e.j]), e.i, e.j});
      if (shorts.empty())
        break;
      left.clear();
      touched.clear();
    }
    fuse_pass(s, near, kFuseStretch, touched, stats, false, nullptr, &shorts, &left);
    std::vector<int32_t> spawned;
    spawn_pass(s, stats, longs, touched, spawned, deferred, near);

    // A midpoint spawned in an obtuse triangle lands next to the opposite
    // corner; slide such points tangentially to their ring's centre (when that
    // keeps every edge within r_max and no triangle turns over) before the
    // strict fuse pass.
    for (int32_t m : spawned)
      centre_spawned_point(s, m);
    fuse_pass(s, near, 1.0f, touched, stats, true, &spawned, nullptr, &left);
    flip_around(s, touched, stats, near);
  }
  // The fuses and flips since may have lowered the valence that refused a
  // split; one more try, so the edge is not left long until the next step.
  for (const auto &e : deferred)
    if (!s.is_dead(e.i) && !s.is_dead(e.j) && s.has_edge(e.i, e.j) &&
        length2(P[e.i] - P[e.j]) > rmax2) {
      const int32_t m = split_edge(s, e.i, e.j);
      if (m >= 0) {
        ++stats.spawned;
        centre_spawned_point(s, m);
      }
    }
  s.compact();
}

void relax_tangential(Surface &s, float weight) {
  const int32_t n = s.num_points();
  auto &P = s.positions();
  const auto &N = s.normals();
  std::vector<glm::vec3> next(P.begin(), P.end());
  for (int32_t i = 0; i < n; ++i) {
    if (s.is_boundary(i) || s.valence(i) == 0)
      continue;
    glm::vec3 c(0.0f);
    for (int32_t w : s.ring(i))
      c += P[w];
    c /= static_cast<float>(s.valence(i));
    glm::vec3 d = c - P[i];
    d -= glm::dot(d, N[i]) * N[i];
    next[i] = P[i] + weight * d;
  }
  std::copy(next.begin(), next.end(), P.begin());
}

void resample_to_density(Surface &s, int max_rounds) {
  const float rmin = s.params().r_min, rmax = s.params().r_max;
  // The rounds need not converge: they may trade splits for fuses while the
  // edges out of range grow (a sphere resampled from 0.5 / 1.0 to 0.3 / 0.6:
  // 55, 339, 172, 492, ... after successive rounds). So the round with the
  // fewest such edges is kept, and the rounds stop once kStallRounds pass
  // without a new best.
  constexpr int kStallRounds = 4;
  int64_t best_bad = std::numeric_limits<int64_t>::max();
  std::optional<Surface> best;
  int64_t last_bad = 0;
  int since_best = 0;
  for (int round = 0; round < max_rounds; ++round) {
    StepStats st;
    resample(s, st);
    s.recompute_normals();
    relax_tangential(s, 0.3f);
    int64_t bad = 0;
    const auto &P = s.positions();
    for (int32_t v = 0; v < s.num_points(); ++v)
      for (int32_t w : s.ring(v))
        if (v < w) {
          const float l = glm::length(P[v] - P[w]);
          bad += l > rmax || l < rmin;
        }
    if (bad == 0 && st.spawned == 0 && st.fused == 0) {
      best.reset();
      break;
    }
    last_bad = bad;
    if (bad < best_bad) {
      best_bad = bad;
      since_best = 0;
      best = s;
    } else if (++since_best >= kStallRounds) {
      break;
    }
  }
  // Stalled, or out of rounds after a worse one: go back to the best.
  if (best && last_bad > best_bad)
    s = std::move(*best);
  // Relaxation may have stretched an edge past r_max; one last split pass.
  StepStats st;
  resample(s, st);
  s.recompute_normals();
}

} // namespace velogrow
