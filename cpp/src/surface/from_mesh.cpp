#include "velogrow/surface/from_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/precision.hpp"

namespace velogrow {

namespace {

using Tri = std::array<int32_t, 3>;
using dvec3 = glm::dvec3;

constexpr double kSqrt3 = 1.7320508075688772;
/// Vertices closer than this fraction of the bounding box diagonal are welded.
constexpr double kWeldTolerance = 1e-6;
/// Triangles with less area than this fraction of diagonal^2 are dropped.
constexpr double kDegenerateArea = 1e-14;
/// Valence a collapse may create (unless it lowers the larger valence).
constexpr int kCollapseValence = 12;
constexpr int kRemeshIterations = 40;
/// Rounds after which valence-polishing flips alone do not extend the remeshing.
constexpr int kPolishIterations = 6;
constexpr int kResampleRounds = 50;

using velogrow::six_digits; // beside this overload for points
std::string six_digits(const dvec3 &p) {
  return "(" + six_digits(p.x) + ", " + six_digits(p.y) + ", " + six_digits(p.z) + ")";
}

uint64_t edge_key(int32_t a, int32_t b) {
  const auto lo = static_cast<uint32_t>(std::min(a, b)), hi = static_cast<uint32_t>(std::max(a, b));
  return (static_cast<uint64_t>(lo) << 32) | hi;
}

// --- validation --------------------------------------------------------------------

void validate_input(std::span<const glm::vec3> vertices, std::span<const int32_t> face_indices,
                    std::span<const int32_t> face_sizes) {
  if (vertices.empty() || face_sizes.empty() || face_indices.empty())
    throw InvalidInput("cannot build a surface from an empty mesh (" +
                       std::to_string(vertices.size()) + " vertices, " +
                       std::to_string(face_sizes.size()) + " polygons, " +
                       std::to_string(face_indices.size()) + " polygon vertex indices)");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const glm::vec3 &p = vertices[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InvalidInput("vertex " + std::to_string(i) + " = " + six_digits(dvec3(p)) +
                         " has a non-finite coordinate");
  }
  int64_t total = 0;
  for (std::size_t f = 0; f < face_sizes.size(); ++f) {
    if (face_sizes[f] < 3)
      throw InvalidInput("polygon " + std::to_string(f) + " has " + std::to_string(face_sizes[f]) +
                         " vertices; a polygon needs at least 3");
    total += face_sizes[f];
  }
  if (total != static_cast<int64_t>(face_indices.size()))
    throw InvalidInput("the polygon sizes add up to " + std::to_string(total) +
                       " vertex indices but " + std::to_string(face_indices.size()) +
                       " were given");
  const auto n = static_cast<int64_t>(vertices.size());
  int64_t at = 0;
  for (std::size_t f = 0; f < face_sizes.size(); ++f)
    for (int32_t k = 0; k < face_sizes[f]; ++k, ++at) {
      const int32_t v = face_indices[static_cast<std::size_t>(at)];
      if (v < 0 || v >= n)
        throw InvalidInput("polygon " + std::to_string(f) + " references vertex " +
                           std::to_string(v) + " but the mesh has " + std::to_string(n) +
                           " vertices (valid indices are 0.." + std::to_string(n - 1) + ")");
    }
}

// --- welding and triangulation -----------------------------------------------------

/// The triangulated, welded mesh in double precision. `origin` is an input
/// vertex index per point, for messages.
struct Soup {
  std::vector<dvec3> pos;
  std::vector<int32_t> origin;
  std::vector<Tri> tris;
  double diagonal = 0.0;
};

struct CellHash {
  std::size_t operator()(const std::array<int64_t, 3> &c) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t v : c) {
      h ^= static_cast<uint64_t>(v);
      h *= 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

/// Maps each used input vertex to a welded point (-1 for unused vertices).
std::vector<int32_t> weld(std::span<const glm::vec3> vertices, std::span<const int32_t> indices,
                          Soup &soup) {
  std::vector<uint8_t> used(vertices.size(), 0);
  for (int32_t v : indices)
    used[static_cast<std::size_t>(v)] = 1;
  dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (used[i]) {
      lo = glm::min(lo, dvec3(vertices[i]));
      hi = glm::max(hi, dvec3(vertices[i]));
    }
  soup.diagonal = glm::length(hi - lo);
  if (!(soup.diagonal > 0.0))
    throw InvalidInput("all vertices of the mesh's polygons lie at one point " + six_digits(lo) +
                       "; the mesh has no area");
  const double tol = kWeldTolerance * soup.diagonal;
  std::unordered_map<std::array<int64_t, 3>, std::vector<int32_t>, CellHash> cells;
  std::vector<int32_t> map(vertices.size(), -1);
  auto cell_of = [&](const dvec3 &p) {
    return std::array<int64_t, 3>{static_cast<int64_t>(std::floor((p.x - lo.x) / tol)),
                                  static_cast<int64_t>(std::floor((p.y - lo.y) / tol)),
                                  static_cast<int64_t>(std::floor((p.z - lo.z) / tol))};
  };
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!used[i])
      continue;
    const dvec3 p(vertices[i]);
    const auto c = cell_of(p);
    int32_t found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end())
            continue;
          for (int32_t w : it->second)
            if (glm::length(soup.pos[static_cast<std::size_t>(w)] - p) <= tol) {
              found = w;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int32_t>(soup.pos.size());
      soup.pos.push_back(p);
      soup.origin.push_back(static_cast<int32_t>(i));
      cells[c].push_back(found);
    }
    map[i] = found;
  }
  return map;
}

/// Ear clipping in the polygon's best-fit plane; falls back to a fan for
/// what remains when no ear is found (self-intersecting polygons).
void triangulate_polygon(const std::vector<int32_t> &poly, const Soup &soup,
                         std::vector<Tri> &out) {
  const std::size_t n = poly.size();
  if (n == 3) {
    out.push_back({poly[0], poly[1], poly[2]});
    return;
  }
  dvec3 normal(0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const dvec3 &a = soup.pos[static_cast<std::size_t>(poly[k])];
    const dvec3 &b = soup.pos[static_cast<std::size_t>(poly[(k + 1) % n])];
    normal +=
        dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const double nl = glm::length(normal);
  std::vector<std::size_t> rest(n);
  std::iota(rest.begin(), rest.end(), std::size_t{0});
  if (nl > 0.0) {
    normal /= nl;
    const dvec3 axis = std::abs(normal.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
    const dvec3 u = glm::normalize(glm::cross(axis, normal));
    const dvec3 v = glm::cross(normal, u);
    std::vector<glm::dvec2> q(n);
    for (std::size_t k = 0; k < n; ++k) {
      const dvec3 &p = soup.pos[static_cast<std::size_t>(poly[k])];
      q[k] = {glm::dot(p, u), glm::dot(p, v)};
    }
    auto cross2 = [](const glm::dvec2 &a, const glm::dvec2 &b) { return a.x * b.y - a.y * b.x; };
    std::size_t at = 0, failures = 0;
    while (rest.size() > 3 && failures < rest.size()) {
      const std::size_t m = rest.size();
      const std::size_t ip = rest[(at + m - 1) % m], ic = rest[at % m], in = rest[(at + 1) % m];
      const glm::dvec2 a = q[ip], b = q[ic], c = q[in];
      bool ear = cross2(b - a, c - b) > 0.0;
      for (std::size_t k = 0; ear && k < m; ++k) {
        const std::size_t iw = rest[k];
        if (iw == ip || iw == ic || iw == in || poly[iw] == poly[ip] || poly[iw] == poly[ic] ||
            poly[iw] == poly[in])
          continue;
        const glm::dvec2 w = q[iw];
        if (cross2(b - a, w - a) >= 0.0 && cross2(c - b, w - b) >= 0.0 &&
            cross2(a - c, w - c) >= 0.0)
          ear = false;
      }
      if (ear) {
        out.push_back({poly[ip], poly[ic], poly[in]});
        const std::size_t pos = at % m;
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(pos));
        failures = 0;
        // Continue after the clipped corner so the triangles spread around
        // the polygon instead of fanning from one corner.
        at = pos + 1;
      } else {
        ++at;
        ++failures;
      }
    }
  }
  for (std::size_t k = 1; k + 1 < rest.size(); ++k)
    out.push_back({poly[rest[0]], poly[rest[k]], poly[rest[k + 1]]});
}

Soup triangulate(std::span<const glm::vec3> vertices, std::span<const int32_t> face_indices,
                 std::span<const int32_t> face_sizes) {
  Soup soup;
  const std::vector<int32_t> map = weld(vertices, face_indices, soup);
  std::vector<Tri> tris;
  std::vector<int32_t> poly;
  std::size_t at = 0;
  for (int32_t size : face_sizes) {
    poly.clear();
    for (int32_t k = 0; k < size; ++k) {
      const int32_t v =
          map[static_cast<std::size_t>(face_indices[at + static_cast<std::size_t>(k)])];
      if (poly.empty() || poly.back() != v)
        poly.push_back(v);
    }
    at += static_cast<std::size_t>(size);
    while (poly.size() > 1 && poly.front() == poly.back())
      poly.pop_back();
    if (poly.size() >= 3)
      triangulate_polygon(poly, soup, tris);
  }
  // Drop repeated-vertex and zero-area triangles, and duplicate faces.
  const double min_area2 = 4.0 * std::pow(kDegenerateArea * soup.diagonal * soup.diagonal, 2);
  std::unordered_map<uint64_t, std::vector<Tri>> seen;
  std::vector<uint8_t> point_used(soup.pos.size(), 0);
  for (const Tri &t : tris) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      continue;
    const dvec3 &a = soup.pos[static_cast<std::size_t>(t[0])];
    const dvec3 c = glm::cross(soup.pos[static_cast<std::size_t>(t[1])] - a,
                               soup.pos[static_cast<std::size_t>(t[2])] - a);
    if (glm::dot(c, c) <= min_area2)
      continue;
    Tri sorted = t;
    std::sort(sorted.begin(), sorted.end());
    auto &bucket = seen[edge_key(sorted[0], sorted[1])];
    if (std::find(bucket.begin(), bucket.end(), sorted) != bucket.end())
      continue;
    bucket.push_back(sorted);
    soup.tris.push_back(t);
    for (int32_t v : t)
      point_used[static_cast<std::size_t>(v)] = 1;
  }
  if (soup.tris.empty())
    throw InvalidInput("none of the mesh's " + std::to_string(face_sizes.size()) +
                       " polygons has a non-zero area");
  // Compact the points to those used by a triangle.
  std::vector<int32_t> renum(soup.pos.size(), -1);
  std::vector<dvec3> pos;
  std::vector<int32_t> origin;
  for (std::size_t i = 0; i < soup.pos.size(); ++i)
    if (point_used[i]) {
      renum[i] = static_cast<int32_t>(pos.size());
      pos.push_back(soup.pos[i]);
      origin.push_back(soup.origin[i]);
    }
  for (Tri &t : soup.tris)
    for (int32_t &v : t)
      v = renum[static_cast<std::size_t>(v)];
  soup.pos.swap(pos);
  soup.origin.swap(origin);
  return soup;
}

// --- orientation and manifoldness --------------------------------------------------

struct Part {
  bool closed = true;
  double area = 0.0;
  double volume = 0.0;
};

/// Orients the triangles consistently per connected part (closed parts
/// outward), checks manifoldness and returns the parts; `part_of` gets each
/// triangle's part.
std::vector<Part> orient(Soup &soup, std::vector<int32_t> &part_of) {
  const std::size_t nt = soup.tris.size();
  auto vdesc = [&](int32_t v) {
    return std::to_string(soup.origin[static_cast<std::size_t>(v)]) + " at " +
           six_digits(soup.pos[static_cast<std::size_t>(v)]);
  };
  // Undirected edge -> the (up to two) triangles using it.
  std::unordered_map<uint64_t, std::array<int32_t, 2>> edges;
  edges.reserve(nt * 2);
  for (std::size_t t = 0; t < nt; ++t)
    for (int c = 0; c < 3; ++c) {
      const int32_t a = soup.tris[t][c], b = soup.tris[t][(c + 1) % 3];
      auto [it, fresh] = edges.try_emplace(edge_key(a, b), std::array<int32_t, 2>{-1, -1});
      auto &slot = it->second;
      if (slot[0] < 0)
        slot[0] = static_cast<int32_t>(t);
      else if (slot[1] < 0)
        slot[1] = static_cast<int32_t>(t);
      else
        throw InvalidInput("the mesh is not manifold: the edge between vertices " + vdesc(a) +
                           " and " + vdesc(b) + " is shared by more than two polygons");
    }
  // Whether triangle t walks the edge from its smaller to its larger vertex.
  auto forward = [&](std::size_t t, int32_t a, int32_t b) {
    const Tri &f = soup.tris[t];
    const int32_t lo = std::min(a, b), hi = std::max(a, b);
    for (int c = 0; c < 3; ++c)
      if (f[c] == lo && f[(c + 1) % 3] == hi)
        return true;
    return false;
  };
  std::vector<int8_t> flip(nt, -1);
  part_of.assign(nt, -1);
  std::vector<Part> parts;
  std::vector<std::size_t> queue;
  for (std::size_t seed = 0; seed < nt; ++seed) {
    if (flip[seed] >= 0)
      continue;
    const auto part = static_cast<int32_t>(parts.size());
    parts.emplace_back();
    flip[seed] = 0;
    part_of[seed] = part;
    queue.assign(1, seed);
    std::size_t flipped = 0, members = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t t = queue[q];
      ++members;
      flipped += flip[t] == 1;
      for (int c = 0; c < 3; ++c) {
        const int32_t a = soup.tris[t][c], b = soup.tris[t][(c + 1) % 3];
        const auto &slot = edges[edge_key(a, b)];
        const int32_t other = slot[0] == static_cast<int32_t>(t) ? slot[1] : slot[0];
        if (other < 0) {
          parts[static_cast<std::size_t>(part)].closed = false;
          continue;
        }
        const auto u = static_cast<std::size_t>(other);
        // Oriented, the two triangles must walk the edge in opposite ways.
        const int8_t need =
            static_cast<int8_t>((forward(t, a, b) != forward(u, a, b)) ? flip[t] : 1 - flip[t]);
        if (flip[u] < 0) {
          flip[u] = need;
          part_of[u] = part;
          queue.push_back(u);
        } else if (flip[u] != need) {
          throw InvalidInput("the mesh is not orientable (like a Moebius strip): no consistent "
                             "orientation exists around the edge between vertices " +
                             vdesc(a) + " and " + vdesc(b));
        }
      }
    }
    // Keep the orientation most input polygons had (closed parts: fixed below).
    if (2 * flipped > members)
      for (std::size_t t : queue)
        flip[t] = static_cast<int8_t>(1 - flip[t]);
  }
  for (std::size_t t = 0; t < nt; ++t)
    if (flip[t] == 1)
      std::swap(soup.tris[t][1], soup.tris[t][2]);
  // Area and signed volume per part; closed parts face outward.
  for (std::size_t t = 0; t < nt; ++t) {
    const Tri &f = soup.tris[t];
    const dvec3 &a = soup.pos[static_cast<std::size_t>(f[0])];
    const dvec3 &b = soup.pos[static_cast<std::size_t>(f[1])];
    const dvec3 &c = soup.pos[static_cast<std::size_t>(f[2])];
    Part &p = parts[static_cast<std::size_t>(part_of[t])];
    p.area += 0.5 * glm::length(glm::cross(b - a, c - a));
    p.volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  for (std::size_t t = 0; t < nt; ++t)
    if (parts[static_cast<std::size_t>(part_of[t])].closed &&
        parts[static_cast<std::size_t>(part_of[t])].volume < 0.0)
      std::swap(soup.tris[t][1], soup.tris[t][2]);
  // Every vertex's triangles must form a single fan (disc or half-disc). A
  // vertex where several fans meet (parts touching at a point, or welded
  // duplicates, as in Blender's monkey) is split into one vertex per fan.
  const std::size_t np = soup.pos.size();
  std::vector<int32_t> start(np + 1, 0);
  for (const Tri &f : soup.tris)
    for (int32_t v : f)
      ++start[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < np; ++i)
    start[i + 1] += start[i];
  struct Arc {
    int32_t from, to, tri, corner;
  };
  std::vector<Arc> arcs(static_cast<std::size_t>(start[np]));
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < nt; ++t) {
    const Tri &f = soup.tris[t];
    for (int c = 0; c < 3; ++c)
      arcs[static_cast<std::size_t>(fill[static_cast<std::size_t>(f[c])]++)] = {
          f[(c + 1) % 3], f[(c + 2) % 3], static_cast<int32_t>(t), c};
  }
  std::vector<int32_t> root;
  auto find = [&root](int32_t i) {
    while (root[static_cast<std::size_t>(i)] != i)
      i = root[static_cast<std::size_t>(i)] =
          root[static_cast<std::size_t>(root[static_cast<std::size_t>(i)])];
    return i;
  };
  for (std::size_t v = 0; v < np; ++v) {
    const auto b = arcs.begin() + start[v], e = arcs.begin() + start[v + 1];
    const auto n = static_cast<int32_t>(e - b);
    if (n < 2)
      continue;
    std::sort(b, e, [](const Arc &x, const Arc &y) { return x.from < y.from; });
    root.resize(static_cast<std::size_t>(n));
    for (int32_t i = 0; i < n; ++i)
      root[static_cast<std::size_t>(i)] = i;
    // Arc (a, b) continues into the arc leaving from b: the same fan.
    for (int32_t i = 0; i < n; ++i) {
      const auto it =
          std::lower_bound(b, e, b[i].to, [](const Arc &x, int32_t key) { return x.from < key; });
      if (it != e && it->from == b[i].to) {
        const int32_t ri = find(i), rj = find(static_cast<int32_t>(it - b));
        if (ri != rj)
          root[static_cast<std::size_t>(std::max(ri, rj))] = std::min(ri, rj);
      }
    }
    std::vector<int32_t> copy_of(static_cast<std::size_t>(n), -1);
    for (int32_t i = 0; i < n; ++i) {
      const int32_t r = find(i);
      if (r == find(0))
        continue; // the first fan keeps the vertex
      auto &id = copy_of[static_cast<std::size_t>(r)];
      if (id < 0) {
        id = static_cast<int32_t>(soup.pos.size());
        soup.pos.push_back(soup.pos[v]);
        soup.origin.push_back(soup.origin[v]);
      }
      soup.tris[static_cast<std::size_t>(b[i].tri)][b[i].corner] = id;
    }
  }
  return parts;
}

// --- too small -----------------------------------------------------------------

[[noreturn]] void throw_too_small(std::size_t part, std::size_t parts, const Part &p,
                                  double fit_edge, const Params &params, const std::string &why) {
  const double ratio = static_cast<double>(params.r_max) / params.r_min;
  std::string which =
      parts > 1 ? "part " + std::to_string(part) + " of " + std::to_string(parts) + " of the mesh"
                : "the mesh";
  throw InvalidInput(
      which + " (" + (p.closed ? "closed" : "open") + ", area " + six_digits(p.area) +
      ") is too small to hold a surface at the spacing r_min = " + six_digits(params.r_min) +
      ", r_max = " + six_digits(params.r_max) + ": " + why +
      "; use r_max <= " + six_digits(fit_edge * ratio) + " (with r_min <= " + six_digits(fit_edge) +
      ") or scale the mesh up");
}

/// r_min at which a part of this area fits comfortably: about seven points
/// at the middle of the spacing when r_max = 2 r_min.
double fitting_edge(const Part &p) {
  return p.closed ? 0.5 * std::sqrt(p.area / (2.0 * kSqrt3))
                  : 0.5 * std::sqrt(p.area / (kSqrt3 / 2.0));
}

// --- remeshing -------------------------------------------------------------------

struct OmTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;
using OmPoint = OmMesh::Point;
using VH = OmMesh::VertexHandle;
using HH = OmMesh::HalfedgeHandle;
using EH = OmMesh::EdgeHandle;
using FH = OmMesh::FaceHandle;

/// Isotropic remeshing to [r_min, r_max] that never changes the topology:
/// splits, link-condition-checked collapses and flips only.
class Remesher {
public:
  Remesher(OmMesh &mesh, const Params &p) : m_(mesh), rmin_(p.r_min), rmax_(p.r_max) {}

  void run() {
    for (int it = 0; it < kRemeshIterations; ++it) {
      const int64_t sp = split_long();
      const int64_t co = collapse_short();
      const int64_t fl = flip_valence();
      relax();
      if (sp + co > 0)
        m_.garbage_collection();
      // Stop once nothing is out of range; a trickle of flips that only
      // polish valences is not worth more rounds.
      const bool trickle = co * 1000 < static_cast<int64_t>(m_.n_vertices());
      if (it > 0 && sp == 0 && (co == 0 || (trickle && it >= 2)) &&
          (fl == 0 || it >= kPolishIterations))
        break;
    }
    split_long();
    collapse_short();
    flip_valence();
    m_.garbage_collection();
  }

private:
  double length(EH e) const {
    const HH h = m_.halfedge_handle(e, 0);
    return (m_.point(m_.to_vertex_handle(h)) - m_.point(m_.from_vertex_handle(h))).norm();
  }

  OmPoint face_normal(const OmPoint &a, const OmPoint &b, const OmPoint &c) const {
    return OpenMesh::cross(b - a, c - a);
  }

  /// Splits every edge longer than r_max at its midpoint, longest first.
  int64_t split_long() {
    int64_t done = 0;
    std::vector<std::pair<double, EH>> work;
    for (int pass = 0; pass < 64; ++pass) {
      work.clear();
      for (EH e : m_.edges())
        if (!m_.status(e).deleted()) {
          const double l = length(e);
          if (l > rmax_)
            work.push_back({l, e});
        }
      if (work.empty())
        break;
      std::sort(work.begin(), work.end(), [](auto &x, auto &y) { return x.first > y.first; });
      for (auto &[l, e] : work) {
        // Midpoint splits, longest edge first, keep the triangles' shapes
        // (cutting off one k-th to get equal pieces makes slivers).
        const HH h = m_.halfedge_handle(e, 0);
        const OmPoint a = m_.point(m_.from_vertex_handle(h));
        const OmPoint b = m_.point(m_.to_vertex_handle(h));
        m_.split(e, 0.5 * (a + b));
        ++done;
      }
    }
    return done;
  }

  /// Whether collapsing h (its from-vertex into its to-vertex, which moves to
  /// p) keeps topology, valences, lengths and orientation acceptable.
  bool collapse_ok(HH h, const OmPoint &p) {
    if (!m_.is_collapse_ok(h))
      return false;
    const VH v0 = m_.from_vertex_handle(h), v1 = m_.to_vertex_handle(h);
    const HH o = m_.opposite_halfedge_handle(h);
    const bool boundary_edge = m_.is_boundary(h) || m_.is_boundary(o);
    for (HH side : {h, o}) {
      if (m_.is_boundary(side))
        continue;
      const VH w = m_.to_vertex_handle(m_.next_halfedge_handle(side));
      if (static_cast<int>(m_.valence(w)) - 1 < (m_.is_boundary(w) ? 2 : 3))
        return false;
    }
    const int val0 = static_cast<int>(m_.valence(v0)), val1 = static_cast<int>(m_.valence(v1));
    const int merged = val0 + val1 - (boundary_edge ? 3 : 4);
    const bool merged_boundary = m_.is_boundary(v0) || m_.is_boundary(v1);
    if (merged < (merged_boundary ? 2 : 3))
      return false;
    if (merged > kCollapseValence && merged >= std::max(val0, val1))
      return false;
    for (VH v : {v0, v1})
      for (VH w : m_.vv_range(v))
        if (w != v0 && w != v1 && (m_.point(w) - p).norm() > rmax_)
          return false;
    // No surviving triangle may turn over or degenerate.
    for (VH v : {v0, v1})
      for (FH f : m_.vf_range(v)) {
        std::array<OmPoint, 3> before, after;
        int k = 0;
        bool on_edge = false;
        for (VH w : m_.fv_range(f)) {
          before[k] = m_.point(w);
          after[k] = (w == v0 || w == v1) ? p : m_.point(w);
          on_edge = on_edge || (w == (v == v0 ? v1 : v0));
          ++k;
        }
        if (on_edge)
          continue;
        const OmPoint nb = face_normal(before[0], before[1], before[2]);
        const OmPoint na = face_normal(after[0], after[1], after[2]);
        const double lb = nb.norm(), la = na.norm();
        if (la <= 1e-6 * lb || OpenMesh::dot(na, nb) < 0.5 * la * lb)
          return false;
      }
    return true;
  }

  /// Collapses edges shorter than r_min, shortest first. A refused collapse
  /// is refused again until something within two edges of it changes, so
  /// passes after the first look only at the edges around the points kept
  /// by the previous pass's collapses (their 2-rings).
  int64_t collapse_short() {
    int64_t done = 0;
    std::vector<std::pair<double, EH>> work;
    std::vector<VH> kept, marked;
    std::vector<char> near(m_.n_vertices(), 0);
    auto consider = [&](EH e) {
      if (!m_.status(e).deleted()) {
        const double l = length(e);
        if (l < rmin_)
          work.push_back({l, e});
      }
    };
    for (int pass = 0; pass < 32; ++pass) {
      work.clear();
      if (pass == 0) {
        for (EH e : m_.edges())
          consider(e);
      } else {
        for (VH v : marked) // the previous pass's marks
          near[static_cast<std::size_t>(v.idx())] = 0;
        marked.clear();
        auto mark = [&](VH v) {
          if (!near[static_cast<std::size_t>(v.idx())]) {
            near[static_cast<std::size_t>(v.idx())] = 1;
            marked.push_back(v);
          }
        };
        for (VH k : kept)
          if (!m_.status(k).deleted()) {
            mark(k);
            for (VH w : m_.vv_range(k)) {
              mark(w);
              for (VH x : m_.vv_range(w))
                mark(x);
            }
          }
        for (VH v : marked)
          for (EH e : m_.ve_range(v)) {
            const HH h = m_.halfedge_handle(e, 0);
            const VH a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
            // Once per edge: from its lower marked end.
            const VH other = a == v ? b : a;
            if (near[static_cast<std::size_t>(other.idx())] && other.idx() < v.idx())
              continue;
            consider(e);
          }
      }
      // Ties (a regular grid has many) in edge order, so the result does not
      // depend on how the work was listed.
      std::sort(work.begin(), work.end(), [](auto &x, auto &y) {
        return x.first != y.first ? x.first < y.first : x.second.idx() < y.second.idx();
      });
      kept.clear();
      int64_t this_pass = 0;
      for (auto &[l, e] : work) {
        if (m_.status(e).deleted() || length(e) >= rmin_)
          continue;
        const HH h0 = m_.halfedge_handle(e, 0), h1 = m_.halfedge_handle(e, 1);
        const VH a = m_.from_vertex_handle(h0), b = m_.to_vertex_handle(h0);
        const bool ba = m_.is_boundary(a), bb = m_.is_boundary(b);
        std::array<HH, 2> tries = {h0, h1};
        int count = 2;
        if (ba != bb) {
          // Remove the interior point; the boundary point stays in place.
          tries[0] = ba ? h1 : h0;
          count = 1;
        } else if (m_.valence(b) < m_.valence(a)) {
          std::swap(tries[0], tries[1]); // remove the lower-valence point first
        }
        for (int k = 0; k < count; ++k) {
          const HH h = tries[k];
          const VH keep = m_.to_vertex_handle(h);
          const OmPoint p = ba != bb ? m_.point(keep) : 0.5 * (m_.point(a) + m_.point(b));
          if (collapse_ok(h, p)) {
            m_.set_point(keep, p);
            m_.collapse(h);
            kept.push_back(keep);
            ++this_pass;
            break;
          }
        }
      }
      done += this_pass;
      if (this_pass == 0)
        break;
    }
    return done;
  }

  int target_valence(VH v) const { return m_.is_boundary(v) ? 4 : 6; }

  /// Flips interior edges where that evens out the four valences.
  int64_t flip_valence() {
    int64_t done = 0;
    // Valences and targets cached per vertex (flips keep boundary status).
    std::vector<int> &val = valence_, &target = target_;
    val.assign(m_.n_vertices(), 0);
    target.assign(m_.n_vertices(), 6);
    for (VH v : m_.vertices()) {
      val[static_cast<std::size_t>(v.idx())] = static_cast<int>(m_.valence(v));
      target[static_cast<std::size_t>(v.idx())] = target_valence(v);
    }
    auto at = [](std::vector<int> &x, VH v) -> int & {
      return x[static_cast<std::size_t>(v.idx())];
    };
    for (int pass = 0; pass < 4; ++pass) {
      int64_t this_pass = 0;
      for (EH e : m_.edges()) {
        if (m_.status(e).deleted() || m_.is_boundary(e))
          continue;
        const HH h0 = m_.halfedge_handle(e, 0), h1 = m_.halfedge_handle(e, 1);
        const VH a = m_.from_vertex_handle(h0), b = m_.to_vertex_handle(h0);
        const VH c = m_.to_vertex_handle(m_.next_halfedge_handle(h0));
        const VH d = m_.to_vertex_handle(m_.next_halfedge_handle(h1));
        const int va = at(val, a), vb = at(val, b), vc = at(val, c), vd = at(val, d);
        auto sq = [](int x) { return x * x; };
        const int ta = at(target, a), tb = at(target, b), tc = at(target, c), td = at(target, d);
        const int before = sq(va - ta) + sq(vb - tb) + sq(vc - tc) + sq(vd - td);
        const int after = sq(va - 1 - ta) + sq(vb - 1 - tb) + sq(vc + 1 - tc) + sq(vd + 1 - td);
        if (after >= before || va <= 3 || vb <= 3 || vc + 1 > kMaxValence || vd + 1 > kMaxValence)
          continue;
        if (!m_.is_flip_ok(e))
          continue;
        const OmPoint &pa = m_.point(a), &pb = m_.point(b), &pc = m_.point(c), &pd = m_.point(d);
        if ((pc - pd).norm() > rmax_)
          continue;
        // Old faces (a, b, c) and (b, a, d); new faces (a, d, c) and (d, b, c).
        const OmPoint n1 = face_normal(pa, pb, pc), n2 = face_normal(pb, pa, pd);
        const OmPoint n3 = face_normal(pa, pd, pc), n4 = face_normal(pd, pb, pc);
        const double l1 = n1.norm(), l2 = n2.norm(), l3 = n3.norm(), l4 = n4.norm();
        if (l3 <= 1e-6 * (l1 + l2) || l4 <= 1e-6 * (l1 + l2))
          continue;
        // Do not flip across creases (keeps the shape) unless the valence is
        // over the limit.
        const double crease = std::max(va, vb) > kMaxValence ? 0.0 : 0.7;
        if (OpenMesh::dot(n1, n2) < crease * l1 * l2 || OpenMesh::dot(n3, n4) < crease * l3 * l4)
          continue;
        const OmPoint avg = n1 / l1 + n2 / l2;
        if (OpenMesh::dot(n3, avg) <= 0.0 || OpenMesh::dot(n4, avg) <= 0.0)
          continue;
        m_.flip(e);
        --at(val, a);
        --at(val, b);
        ++at(val, c);
        ++at(val, d);
        ++this_pass;
      }
      done += this_pass;
      if (this_pass == 0)
        break;
    }
    return done;
  }

  /// Moves interior points half way to their ring centroid in the tangent
  /// plane; points on creases and corners stay, and no triangle may turn.
  void relax() {
    for (VH v : m_.vertices()) {
      if (m_.status(v).deleted() || m_.is_boundary(v))
        continue;
      const OmPoint p = m_.point(v);
      OmPoint normal(0.0, 0.0, 0.0), centroid(0.0, 0.0, 0.0);
      std::vector<OmPoint> &normals = normals_;
      normals.clear();
      for (HH h : m_.voh_range(v)) {
        const OmPoint q = m_.point(m_.to_vertex_handle(h));
        centroid += q;
        const OmPoint r = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
        const OmPoint n = face_normal(p, q, r);
        normal += n;
        normals.push_back(n);
      }
      const double nl = normal.norm();
      if (normals.empty() || nl <= 0.0)
        continue;
      normal /= nl;
      bool crease = false;
      for (const OmPoint &n : normals)
        crease = crease || OpenMesh::dot(n, normal) < 0.77 * n.norm();
      if (crease)
        continue;
      centroid /= static_cast<double>(normals.size());
      // A little uniform Laplacian (regular shapes) plus springs towards the
      // middle of [r_min, r_max] (the Laplacian alone pulls the points next
      // to a boundary onto it), plus a push away from neighbours closer than
      // r_min.
      const double target = 0.5 * (rmin_ + rmax_), spread = 1.05 * rmin_;
      OmPoint d = 0.1 * (centroid - p), spring(0.0, 0.0, 0.0);
      for (VH w : m_.vv_range(v)) {
        const OmPoint e = m_.point(w) - p;
        const double l = e.norm();
        if (l <= 0.0)
          continue;
        spring += ((l - target) / l) * e;
        if (l < spread)
          d += (0.5 * (l - spread) / l) * e;
      }
      d += spring / static_cast<double>(normals.size());
      d -= OpenMesh::dot(d, normal) * normal;
      const OmPoint np = p + d;
      bool ok = true;
      std::size_t k = 0;
      for (HH h : m_.voh_range(v)) {
        const OmPoint q = m_.point(m_.to_vertex_handle(h));
        const OmPoint r = m_.point(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
        const OmPoint n = face_normal(np, q, r);
        const OmPoint &old = normals[k++];
        if (OpenMesh::dot(n, old) < 0.7 * n.norm() * old.norm() || (np - q).norm() > rmax_)
          ok = false;
      }
      if (ok)
        m_.set_point(v, np);
    }
  }

  OmMesh &m_;
  double rmin_, rmax_;
  std::vector<OmPoint> normals_;      ///< scratch for relax()
  std::vector<int> valence_, target_; ///< scratch for flip_valence()
};

} // namespace

Surface from_mesh(std::span<const glm::vec3> vertices, std::span<const int32_t> face_indices,
                  std::span<const int32_t> face_sizes, const Params &params) {
  params.validate();
  validate_input(vertices, face_indices, face_sizes);
  // Only the vertices that faces use become the surface.
  {
    float far = 0.0f;
    for (int32_t v : face_indices) {
      const glm::vec3 &p = vertices[static_cast<std::size_t>(v)];
      far = std::max({far, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    }
    require_float_precision(far, params.r_min, "the mesh");
  }
  Soup soup = triangulate(vertices, face_indices, face_sizes);
  std::vector<int32_t> part_of;
  const std::vector<Part> parts = orient(soup, part_of);

  // Refuse parts that cannot hold even the coarsest surface at this spacing,
  // and meshes that would need too many points.
  const double r_min = params.r_min;
  double total_area = 0.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Part &p = parts[k];
    total_area += p.area;
    const double coarsest = p.closed ? kSqrt3 * r_min * r_min : kSqrt3 / 4.0 * r_min * r_min;
    if (p.area < coarsest)
      throw_too_small(k, parts.size(), p, fitting_edge(p), params,
                      p.closed ? "even a tetrahedron with edges r_min has more area"
                               : "even one triangle with edges r_min has more area");
  }
  const double mean_edge = 0.5 * (params.r_min + params.r_max);
  const double est_points = total_area / (kSqrt3 / 2.0 * mean_edge * mean_edge);
  if (est_points > static_cast<double>(kMaxPoints))
    throw InvalidInput(
        "the mesh (area " + six_digits(total_area) + ") would need about " +
        six_digits(est_points) + " points at r_max = " + six_digits(params.r_max) +
        "; use r_max >= " +
        six_digits(params.r_max * std::sqrt(est_points / static_cast<double>(kMaxPoints))) +
        " or scale the mesh down");

  OmMesh mesh;
  std::vector<VH> handles;
  handles.reserve(soup.pos.size());
  for (const dvec3 &p : soup.pos)
    handles.push_back(mesh.add_vertex(OmPoint(p.x, p.y, p.z)));
  for (std::size_t t = 0; t < soup.tris.size(); ++t) {
    const Tri &f = soup.tris[t];
    const FH fh = mesh.add_face(handles[static_cast<std::size_t>(f[0])],
                                handles[static_cast<std::size_t>(f[1])],
                                handles[static_cast<std::size_t>(f[2])]);
    if (!fh.is_valid())
      throw InvalidInput("the mesh is not manifold around polygon vertex " +
                         std::to_string(soup.origin[static_cast<std::size_t>(f[0])]));
  }
  Remesher(mesh, params).run();

  std::vector<glm::vec3> positions;
  positions.reserve(mesh.n_vertices());
  for (VH v : mesh.vertices()) {
    const OmPoint &p = mesh.point(v);
    positions.push_back(
        glm::vec3(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])));
  }
  std::vector<Tri> tris;
  tris.reserve(mesh.n_faces());
  for (FH f : mesh.faces()) {
    Tri t{};
    int k = 0;
    for (VH v : mesh.fv_range(f))
      t[k++] = v.idx();
    tris.push_back(t);
  }
  for (VH v : mesh.vertices())
    if (static_cast<int>(mesh.valence(v)) > kMaxValence)
      throw InvalidInput("could not bring the valence of the point at " +
                         six_digits(dvec3(positions[static_cast<std::size_t>(v.idx())])) +
                         " to <= " + std::to_string(kMaxValence) + " (it has " +
                         std::to_string(mesh.valence(v)) + " neighbours)");
  Surface s = Surface::from_triangles(positions, tris, params);
  // resample_to_density relaxes every interior point at least once, which
  // rounds off creases and corners (and un-evens a mesh that is already at
  // density); call it only where the remeshing left an edge longer than
  // r_max, or more or shorter short edges than check() exempts, so a mesh at
  // density keeps its exact shape.
  int64_t short_edges = 0, edges = 0;
  bool in_range = true;
  for (const auto &e : s.edge_list()) {
    const float l = glm::length(s.positions()[e[0]] - s.positions()[e[1]]);
    ++edges;
    short_edges += l < params.r_min;
    in_range = in_range && l <= params.r_max && l >= kShortEdgeFloor * params.r_min;
  }
  in_range = in_range && static_cast<double>(short_edges) <=
                             0.5 * kShortEdgeFraction * static_cast<double>(edges);
  if (!in_range)
    resample_to_density(s, kResampleRounds);

  // A part whose short edges could not be fused (every collapse would change
  // its topology) is too small for this spacing.
  {
    const int32_t n = s.num_points();
    std::vector<int32_t> comp(static_cast<std::size_t>(n), -1), stack;
    int ncomp = 0;
    double worst_share = 0.0;
    std::function<void(const std::string &)> refuse_worst;
    for (int32_t seed = 0; seed < n; ++seed) {
      if (comp[static_cast<std::size_t>(seed)] >= 0)
        continue;
      comp[static_cast<std::size_t>(seed)] = ncomp;
      stack.assign(1, seed);
      double sum = 0.0, shortest = std::numeric_limits<double>::max();
      int64_t edges = 0, short_edges = 0;
      bool closed = true;
      while (!stack.empty()) {
        const int32_t v = stack.back();
        stack.pop_back();
        closed = closed && !s.is_boundary(v);
        for (int32_t w : s.ring(v)) {
          if (comp[static_cast<std::size_t>(w)] < 0) {
            comp[static_cast<std::size_t>(w)] = ncomp;
            stack.push_back(w);
          }
          if (v < w) {
            const double l = glm::length(s.positions()[v] - s.positions()[w]);
            sum += l;
            shortest = std::min(shortest, l);
            ++edges;
            short_edges += l < r_min;
          }
        }
      }
      const double short_share = edges > 0 ? static_cast<double>(short_edges) / edges : 0.0;
      auto refuse = [&, ncomp, closed, sum, edges, short_edges, shortest](const std::string &why) {
        Part p;
        p.closed = closed;
        p.area = 0.0;
        const auto all = s.triangle_list();
        for (const Tri &t : all)
          if (comp[static_cast<std::size_t>(t[0])] == ncomp) {
            const glm::vec3 &a = s.positions()[t[0]];
            p.area +=
                0.5 * glm::length(glm::cross(s.positions()[t[1]] - a, s.positions()[t[2]] - a));
          }
        // Where only check()'s share is exceeded, a finer spacing holds the
        // part: 0.8 of this one held the strip above.
        const double fit = std::min({fitting_edge(p), 0.95 * sum / static_cast<double>(edges),
                                     why.empty() ? r_min : 0.8 * r_min});
        throw_too_small(static_cast<std::size_t>(ncomp), parts.size(), p, fit, params,
                        std::to_string(short_edges) + " of its " + std::to_string(edges) +
                            " edges stay shorter than r_min (shortest " + six_digits(shortest) +
                            ") because fusing them would change its topology" + why);
      };
      if (edges > 0 && (shortest < 0.5 * r_min || short_edges * 4 > edges))
        refuse("");
      if (short_share > worst_share) {
        worst_share = short_share;
        refuse_worst = refuse;
      }
      ++ncomp;
    }
    // The rule above looks at one part; check() allows fewer short edges
    // over the whole surface. A surface it would refuse (a thin strip of two
    // triangles kept 5 of its 39 edges short) is refused here, naming the
    // part with the largest share of them.
    // A new surface is held to the 5% share at any size: check() exempts a
    // small one only because growth can squeeze a surface smaller than its
    // sampling, which a surface built from a mesh is not.
    s.set_initial_components(ncomp);
    if (const CheckReport r = measure(s); r.short_edges > 0 && refuse_worst) {
      if (!r.ok)
        refuse_worst(" (" + r.problem + ")");
      if (static_cast<double>(r.short_edges) >
          kShortEdgeFraction * static_cast<double>(r.num_edges))
        refuse_worst(" (" + std::to_string(r.short_edges) + " of " + std::to_string(r.num_edges) +
                     " edges are shorter than r_min = " + six_digits(r_min) + ", more than " +
                     std::to_string(static_cast<int>(100.0 * kShortEdgeFraction)) + "%)");
    }
    if (ncomp != static_cast<int>(parts.size()))
      throw InvalidInput(
          "remeshing changed the number of mesh parts from " + std::to_string(parts.size()) +
          " to " + std::to_string(ncomp) +
          "; the mesh is probably too small for r_max = " + six_digits(params.r_max));
  }

  // uv: xy over the bounding box.
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec3 &p : s.positions()) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 extent = hi - lo;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 &p = s.positions()[i];
    s.uvs()[i] = glm::vec2(extent.x > 0.0f ? (p.x - lo.x) / extent.x : 0.5f,
                           extent.y > 0.0f ? (p.y - lo.y) / extent.y : 0.5f);
  }
  s.set_initial_components(s.count_components());
  return s;
}

Surface from_mesh(std::span<const glm::vec3> vertices,
                  std::span<const std::array<int32_t, 3>> triangles, const Params &params) {
  std::vector<int32_t> indices;
  indices.reserve(triangles.size() * 3);
  for (const auto &t : triangles)
    indices.insert(indices.end(), t.begin(), t.end());
  const std::vector<int32_t> sizes(triangles.size(), 3);
  return from_mesh(vertices, indices, sizes, params);
}

} // namespace velogrow
