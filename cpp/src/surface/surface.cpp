#include "velogrow/surface/surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/utf8.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/step_workspace.hpp"

namespace velogrow {

namespace {
glm::vec3 safe_normalize(const glm::vec3 &v, const glm::vec3 &fallback) {
  const float l = glm::length(v);
  return l > 1e-20f && std::isfinite(l) ? v / l : fallback;
}
// Halves before adding: (a + b) / 2 overflows to inf for finite values past
// half of FLT_MAX (a uv of 3e38 read from a file made the surface
// unsavable). Halving is exact, so elsewhere the result is the same.
template <class T> T midpoint(const T &a, const T &b) {
  return 0.5f * a + 0.5f * b;
}
} // namespace

void Params::validate() const {
  auto bad = [](const char *what, double v, const char *need) {
    std::ostringstream s;
    s << "Params." << what << " = " << v << " is invalid: " << need;
    throw InvalidInput(s.str());
  };
  if (!(r_min > 0.0f) || !std::isfinite(r_min))
    bad("r_min", r_min, "it must be a positive finite length");
  if (!(r_max > 0.0f) || !std::isfinite(r_max))
    bad("r_max", r_max, "it must be a positive finite length");
  // Geometry squares lengths twice (a triangle's normal from the cross of
  // two edges, its length from their dot): outside these bounds float32
  // overflows or loses precision in the 4th power of an edge (normals came
  // out zero at r_max = 1e19 and of length 0.997 at 1e-22).
  if (r_min < kMinLength)
    bad("r_min", r_min, "it must be at least 1e-6 (float32 geometry); scale the scene up");
  if (r_max > kMaxLength)
    bad("r_max", r_max, "it must be at most 1e9 (float32 geometry); scale the scene down");
  // A split halves an edge just over r_max, so below r_max = 2 r_min its
  // halves are under r_min at once: growth at r_min / r_max = 0.6 failed
  // check() in 93 of 100 steps of an inflating sphere (5.3% short edges
  // already at 0.55). The thesis' 0.5 / 1.0 is the tightest ratio that holds.
  // A relative tolerance, so pairs computed in double as r_max / 2 pass.
  if (!(static_cast<double>(r_max) >= 2.0 * static_cast<double>(r_min) * (1.0 - 1e-6)))
    bad("r_max", r_max,
        "it must be at least 2 x r_min: a split halves an edge just over r_max, and the halves "
        "must not be shorter than r_min (the thesis uses r_min = 0.5, r_max = 1)");
  if (!(dt > 0.0f) || !std::isfinite(dt))
    bad("dt", dt, "it must be a positive finite time step");
  if (!(cell_size >= 0.0f) || !std::isfinite(cell_size))
    bad("cell_size", cell_size, "it must be 0 (use r_max) or a positive length");
  if (cell_size > 0.0f && cell_size < r_max)
    bad("cell_size", cell_size, "it must be 0 or at least r_max");
  if (!(substep_fraction > 0.0f && substep_fraction <= 1.0f))
    bad("substep_fraction", substep_fraction, "it must be in (0, 1]");
  if (!(relax >= 0.0f && relax <= 0.5f))
    bad("relax", relax, "it must be in [0, 0.5]");
  if (threads < 0 || threads > 256)
    bad("threads", threads, "it must be 0 (all cores) or 1..256");
  if (!(reorder_fraction >= 0.0f) || !std::isfinite(reorder_fraction))
    bad("reorder_fraction", reorder_fraction, "it must be >= 0");
}

StepStats &StepStats::operator+=(const StepStats &o) {
  steps += o.steps;
  substeps += o.substeps;
  spawned += o.spawned;
  fused += o.fused;
  flipped += o.flipped;
  held += o.held;
  for (int k = 0; k < 4; ++k)
    held_by[k] += o.held_by[k];
  refused_fuses += o.refused_fuses;
  deferred_splits += o.deferred_splits;
  reorders += o.reorders;
  max_speed = std::max(max_speed, o.max_speed);
  ms_move += o.ms_move;
  ms_resample += o.ms_resample;
  ms_relax += o.ms_relax;
  ms_normals += o.ms_normals;
  ms_reorder += o.ms_reorder;
  ms_total += o.ms_total;
  return *this;
}

Surface::Surface(const Params &params) : params_(params) {
  params_.validate();
}
Surface::~Surface() = default;
Surface::Surface(Surface &&) noexcept = default;
Surface &Surface::operator=(Surface &&) noexcept = default;
Surface::Surface(const Surface &o)
    : params_(o.params_), time_(o.time_), steps_(o.steps_),
      initial_components_(o.initial_components_), appended_(o.appended_), pos_(o.pos_),
      nrm_(o.nrm_), vel_(o.vel_), col_(o.col_), uv_(o.uv_), ring_(o.ring_), val_(o.val_),
      bnd_(o.bnd_), dead_(o.dead_), fch_(o.fch_), ich_(o.ich_) {
  // A copy runs its own operators: clones with the same state.
  for (const auto &op : o.active_)
    active_.push_back(op->clone());
}
Surface &Surface::operator=(const Surface &o) {
  if (this != &o) {
    Surface tmp(o);
    *this = std::move(tmp);
  }
  return *this;
}

void Surface::set_params(const Params &p) {
  p.validate();
  params_ = p;
}

void Surface::resize_points(std::size_t n) {
  pos_.resize(n, glm::vec3(0.0f));
  nrm_.resize(n, glm::vec3(0.0f, 0.0f, 1.0f));
  vel_.resize(n, glm::vec3(0.0f));
  col_.resize(n, glm::vec3(1.0f));
  uv_.resize(n, glm::vec2(0.0f));
  ring_.resize(n * kMaxValence, -1);
  val_.resize(n, 0);
  bnd_.resize(n, 0);
  dead_.resize(n, 0);
  for (auto &[name, ch] : fch_)
    ch.resize(n, 0.0f);
  for (auto &[name, ch] : ich_)
    ch.resize(n, 0);
}

int64_t Surface::num_edges() const {
  int64_t twice = 0;
  for (std::size_t i = 0; i < val_.size(); ++i)
    twice += val_[i];
  // Every edge appears in both rings.
  return twice / 2;
}

namespace {
// Names that every file format can store and Python can show.
void check_channel_name(const std::string &name) {
  if (name.empty())
    throw InvalidInput("a channel name must not be empty");
  if (name.size() > kMaxChannelNameLength)
    throw InvalidInput("a channel name of " + std::to_string(name.size()) +
                       " bytes is longer than " + std::to_string(kMaxChannelNameLength));
  if (!is_utf8(name))
    throw InvalidInput("a channel name must be UTF-8 text");
}
} // namespace

Array<float> &Surface::float_channel(const std::string &name) {
  if (!fch_.count(name))
    check_channel_name(name);
  if (ich_.count(name))
    throw InvalidInput("channel '" + name +
                       "' already exists as an integer channel; remove it first or use int32 data");
  auto it = fch_.find(name);
  if (it == fch_.end())
    it = fch_.emplace(name, Array<float>(pos_.size(), 0.0f)).first;
  return it->second;
}

Array<int32_t> &Surface::int_channel(const std::string &name) {
  if (!ich_.count(name))
    check_channel_name(name);
  if (fch_.count(name))
    throw InvalidInput("channel '" + name +
                       "' already exists as a float channel; remove it first or use float32 data");
  auto it = ich_.find(name);
  if (it == ich_.end())
    it = ich_.emplace(name, Array<int32_t>(pos_.size(), 0)).first;
  return it->second;
}

void Surface::remove_channel(const std::string &name) {
  if (!fch_.erase(name) && !ich_.erase(name))
    throw InvalidInput("no channel named '" + name + "'");
}

std::vector<std::array<int32_t, 2>> Surface::edge_list() const {
  std::vector<std::array<int32_t, 2>> out;
  out.reserve(static_cast<std::size_t>(num_edges()));
  for (int32_t i = 0; i < num_points(); ++i)
    for (int32_t j : ring(i))
      if (i < j)
        out.push_back({i, j});
  return out;
}

std::vector<std::array<int32_t, 3>> Surface::triangle_list() const {
  std::vector<std::array<int32_t, 3>> out;
  out.reserve(static_cast<std::size_t>(num_edges()) * 2 / 3 + 4);
  for (int32_t i = 0; i < num_points(); ++i) {
    const auto r = ring(i);
    const int n = static_cast<int>(r.size());
    const int faces = bnd_[i] ? n - 1 : n;
    for (int k = 0; k < faces; ++k) {
      const int32_t a = r[k], b = r[(k + 1) % n];
      // Emit each triangle once, from its smallest vertex.
      if (i < a && i < b)
        out.push_back({i, a, b});
    }
  }
  return out;
}

int Surface::count_components() const {
  const int32_t n = num_points();
  std::vector<int32_t> stack;
  std::vector<uint8_t> seen(static_cast<std::size_t>(n), 0);
  int comps = 0;
  for (int32_t s = 0; s < n; ++s) {
    if (seen[s])
      continue;
    ++comps;
    seen[s] = 1;
    stack.push_back(s);
    while (!stack.empty()) {
      const int32_t v = stack.back();
      stack.pop_back();
      for (int32_t w : ring(v))
        if (!seen[w]) {
          seen[w] = 1;
          stack.push_back(w);
        }
    }
  }
  return comps;
}

int32_t Surface::append_interpolated(int32_t a, int32_t b) {
  const auto m = static_cast<int32_t>(pos_.size());
  resize_points(pos_.size() + 1);
  pos_[m] = midpoint(pos_[a], pos_[b]);
  vel_[m] = midpoint(vel_[a], vel_[b]);
  col_[m] = midpoint(col_[a], col_[b]);
  uv_[m] = midpoint(uv_[a], uv_[b]);
  nrm_[m] = safe_normalize(nrm_[a] + nrm_[b], nrm_[a]);
  for (auto &[name, ch] : fch_)
    ch[m] = midpoint(ch[a], ch[b]);
  for (auto &[name, ch] : ich_)
    ch[m] = std::max(ch[a], ch[b]);
  ++appended_;
  return m;
}

void Surface::merge_attributes(int32_t keep, int32_t other) {
  vel_[keep] = midpoint(vel_[keep], vel_[other]);
  col_[keep] = midpoint(col_[keep], col_[other]);
  uv_[keep] = midpoint(uv_[keep], uv_[other]);
  nrm_[keep] = safe_normalize(nrm_[keep] + nrm_[other], nrm_[keep]);
  for (auto &[name, ch] : fch_)
    ch[keep] = midpoint(ch[keep], ch[other]);
  for (auto &[name, ch] : ich_)
    ch[keep] = std::max(ch[keep], ch[other]);
}

int32_t Surface::compact() {
  // Swap-remove: the last live point fills each hole, so the cost is
  // proportional to the dead points, not to the surface.
  const int32_t old = num_points();
  int32_t n = old, d = 0;
  while (true) {
    while (n > 0 && dead_[n - 1])
      --n;
    while (d < n && !dead_[d])
      ++d;
    if (d >= n)
      break;
    move_point(n - 1, d);
    --n;
  }
  if (n != old)
    resize_points(static_cast<std::size_t>(n));
  return old - n;
}

void Surface::move_point(int32_t src, int32_t dst) {
  pos_[dst] = pos_[src];
  nrm_[dst] = nrm_[src];
  vel_[dst] = vel_[src];
  col_[dst] = col_[src];
  uv_[dst] = uv_[src];
  val_[dst] = val_[src];
  bnd_[dst] = bnd_[src];
  dead_[dst] = 0;
  for (auto &[name, ch] : fch_)
    ch[dst] = ch[src];
  for (auto &[name, ch] : ich_)
    ch[dst] = ch[src];
  std::memcpy(ring_data(dst), ring_data(src), sizeof(int32_t) * kMaxValence);
  for (int32_t w : ring(dst)) {
    int32_t *r = ring_data(w);
    for (int k = 0; k < val_[w]; ++k)
      if (r[k] == src)
        r[k] = dst;
  }
}

void Surface::permute(std::span<const int32_t> order) {
  const std::size_t n_old = pos_.size();
  const std::size_t n = order.size();
  std::vector<int32_t> remap(n_old, -1);
  for (std::size_t k = 0; k < n; ++k)
    remap[static_cast<std::size_t>(order[k])] = static_cast<int32_t>(k);
  // A pure gather of every array (so its threads change nothing), rings
  // renumbered as they are copied.
  const int workers = resolve_threads(params_.threads);
  auto gather = [&](auto &arr) {
    std::decay_t<decltype(arr)> fresh(n);
    parallel_for(static_cast<int64_t>(n), workers, [&](int64_t b, int64_t e, int) {
      for (auto k = static_cast<std::size_t>(b); k < static_cast<std::size_t>(e); ++k)
        fresh[k] = arr[static_cast<std::size_t>(order[k])];
    });
    arr = std::move(fresh);
  };
  gather(pos_);
  gather(nrm_);
  gather(vel_);
  gather(col_);
  gather(uv_);
  gather(val_);
  gather(bnd_);
  for (auto &[name, ch] : fch_)
    gather(ch);
  for (auto &[name, ch] : ich_)
    gather(ch);
  Array<int32_t> rings(n * kMaxValence);
  parallel_for(static_cast<int64_t>(n), workers, [&](int64_t b, int64_t e, int) {
    for (auto k = static_cast<std::size_t>(b); k < static_cast<std::size_t>(e); ++k) {
      const int32_t *from = ring_.data() + static_cast<std::size_t>(order[k]) * kMaxValence;
      int32_t *to = rings.data() + k * kMaxValence;
      const int v = val_[k]; // already gathered
      for (int j = 0; j < v; ++j)
        to[j] = remap[static_cast<std::size_t>(from[j])];
      for (int j = v; j < kMaxValence; ++j)
        to[j] = from[j];
    }
  });
  ring_ = std::move(rings);
  dead_ = Array<uint8_t>(n, 0);
}

void Surface::recompute_normals() {
  const int32_t n = num_points();
  for (int32_t i = 0; i < n; ++i) {
    const auto r = ring(i);
    const int v = static_cast<int>(r.size());
    const int faces = bnd_[i] ? v - 1 : v;
    glm::vec3 acc(0.0f);
    const glm::vec3 p = pos_[i];
    for (int k = 0; k < faces; ++k)
      acc += glm::cross(pos_[r[k]] - p, pos_[r[(k + 1) % v]] - p);
    nrm_[i] = safe_normalize(acc, nrm_[i]);
  }
}

Surface Surface::from_triangles(std::span<const glm::vec3> positions,
                                std::span<const std::array<int32_t, 3>> triangles,
                                const Params &params) {
  Surface s(params);
  const auto n = static_cast<int32_t>(positions.size());
  if (n == 0 || triangles.empty())
    throw InvalidInput("cannot build a surface from an empty mesh (" + std::to_string(n) +
                       " vertices, " + std::to_string(triangles.size()) + " triangles)");
  s.resize_points(static_cast<std::size_t>(n));
  for (int32_t i = 0; i < n; ++i) {
    if (!std::isfinite(positions[i].x) || !std::isfinite(positions[i].y) ||
        !std::isfinite(positions[i].z))
      throw InvalidInput("vertex " + std::to_string(i) + " has a non-finite coordinate");
    s.pos_[i] = positions[i];
  }
  // Directed half-edges u->w around each vertex v, from triangles (v, u, w).
  std::vector<std::vector<std::pair<int32_t, int32_t>>> fans(static_cast<std::size_t>(n));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto &f = triangles[t];
    for (int c = 0; c < 3; ++c) {
      if (f[c] < 0 || f[c] >= n)
        throw InvalidInput("triangle " + std::to_string(t) + " references vertex " +
                           std::to_string(f[c]) + " but there are " + std::to_string(n));
    }
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
      throw InvalidInput("triangle " + std::to_string(t) + " repeats a vertex");
    for (int c = 0; c < 3; ++c)
      fans[static_cast<std::size_t>(f[c])].push_back({f[(c + 1) % 3], f[(c + 2) % 3]});
  }
  for (int32_t v = 0; v < n; ++v) {
    auto &fan = fans[static_cast<std::size_t>(v)];
    if (fan.empty())
      throw InvalidInput("vertex " + std::to_string(v) + " is used by no triangle");
    std::sort(fan.begin(), fan.end());
    for (std::size_t k = 1; k < fan.size(); ++k)
      if (fan[k].first == fan[k - 1].first)
        throw InvalidInput("vertex " + std::to_string(v) +
                           " is non-manifold or inconsistently oriented (edge to " +
                           std::to_string(fan[k].first) + " used twice in one direction)");
    // The start of an open fan is a u that is no triangle's w.
    std::vector<int32_t> targets;
    for (auto &e : fan)
      targets.push_back(e.second);
    std::sort(targets.begin(), targets.end());
    int32_t start = fan.front().first;
    int starts = 0;
    for (auto &e : fan)
      if (!std::binary_search(targets.begin(), targets.end(), e.first)) {
        if (starts++ == 0)
          start = e.first;
      }
    if (starts > 1)
      throw InvalidInput("vertex " + std::to_string(v) +
                         " joins two separate fans of triangles (a non-manifold vertex)");
    const bool open = starts == 1;
    const std::size_t ring_len = fan.size() + (open ? 1 : 0);
    if (ring_len > static_cast<std::size_t>(kMaxValence))
      throw InvalidInput("vertex " + std::to_string(v) + " has valence " +
                         std::to_string(ring_len) + ", more than " + std::to_string(kMaxValence));
    int32_t *r = s.ring_data(v);
    int len = 0;
    int32_t cur = start;
    r[len++] = cur;
    for (std::size_t step = 0; step < fan.size(); ++step) {
      auto it = std::lower_bound(fan.begin(), fan.end(), std::make_pair(cur, INT32_MIN));
      if (it == fan.end() || it->first != cur)
        throw InvalidInput("vertex " + std::to_string(v) + " has a broken triangle fan");
      cur = it->second;
      if (!open && step + 1 == fan.size()) {
        if (cur != start)
          throw InvalidInput("vertex " + std::to_string(v) + " has a broken triangle fan");
        break;
      }
      r[len++] = cur;
    }
    if (static_cast<std::size_t>(len) != ring_len)
      throw InvalidInput("vertex " + std::to_string(v) +
                         " joins two separate fans of triangles (a non-manifold vertex)");
    s.val_[v] = static_cast<uint8_t>(len);
    s.bnd_[v] = open ? 1 : 0;
  }
  // Both endpoints must agree that an edge exists.
  for (int32_t v = 0; v < n; ++v)
    for (int32_t w : s.ring(v))
      if (!s.has_edge(w, v))
        throw InvalidInput("edge " + std::to_string(v) + "-" + std::to_string(w) +
                           " is not manifold");
  s.recompute_normals();
  s.initial_components_ = s.count_components();
  s.appended_ = 0;
  return s;
}

} // namespace velogrow
