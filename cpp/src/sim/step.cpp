#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/reorder.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/sim/step_workspace.hpp"
#include "velogrow/surface/precision.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

namespace {
using Clock = std::chrono::steady_clock;
// Linked points stop approaching at this fraction of r_min (see
// evolution_control.hpp); above check.hpp's floor for short edges.
constexpr float kLinkedFloor = 0.8f;
constexpr float kReachFraction = 0.75f;
// A fan is creased where two consecutive triangles' normals are more than
// acos(kCreaseCos) apart; relaxation there also acts along the normal, at
// kCreaseSmoothing x relax (0.3 at the default relax). The bound is past the
// -0.5 of a thin thorn's tip of valence 3 (consecutive normals 120 degrees
// apart around it), which must stay sharp.
constexpr float kCreaseCos = -0.55f;
constexpr float kCreaseSmoothing = 1.5f;
// Below this normal offset of the ring's centroid (x r_min) the smoothing
// would move a point by less than 0.015 r_min, and the fan is not looked at.
constexpr float kCreaseMinOffset = 0.05f;

// Whether the closed fan of the point at p with ring r (at least 3 points)
// is creased (see kCreaseCos). Out of line: inlined into the displacement
// loop, it cost 1.5 ms per step at 115k points though it almost never runs.
[[gnu::noinline]] bool creased_fan(const glm::vec3 *P, std::span<const int32_t> r, glm::vec3 p) {
  const auto v = r.size();
  glm::vec3 prev = glm::cross(P[r[v - 1]] - p, P[r[0]] - p);
  for (std::size_t k = 0; k < v; ++k) {
    const glm::vec3 cur = glm::cross(P[r[k]] - p, P[r[k + 1 == v ? 0 : k + 1]] - p);
    const float d = glm::dot(prev, cur);
    if (d < 0.0f && d * d > kCreaseCos * kCreaseCos * glm::dot(prev, prev) * glm::dot(cur, cur))
      return true;
    prev = cur;
  }
  return false;
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
} // namespace

StepStats Surface::step(int n, const StepLimits &limits) {
  if (n < 0)
    throw InvalidInput("step(n): n must be >= 0, got " + std::to_string(n));
  validate(limits);
  if (!work_)
    work_ = std::make_unique<StepWorkspace>();
  StepStats total;
  for (int k = 0; k < n; ++k) {
    if (limits.stop && limits.stop())
      break;
    if (steps_ == std::numeric_limits<int64_t>::max())
      throw InvalidInput("the surface has done " + std::to_string(steps_) +
                         " steps, the most it can count");
    try {
      total += work_->advance(*this, limits);
    } catch (const StepStopped &) {
      break;
    }
  }
  return total;
}

void StepWorkspace::recompute_normals(Surface &s, Workers workers) {
  const auto &P = s.positions();
  auto &N = s.normals();
  parallel_for(s.num_points(), workers, [&](int64_t b, int64_t e, int) {
    for (int64_t ii = b; ii < e; ++ii) {
      const auto i = static_cast<int32_t>(ii);
      const auto r = s.ring(i);
      const int v = static_cast<int>(r.size());
      const int faces = s.is_boundary(i) ? v - 1 : v;
      glm::vec3 acc(0.0f);
      const glm::vec3 p = P[i];
      // The second corner of one triangle is the first of the next.
      glm::vec3 a = faces > 0 ? P[r[0]] - p : glm::vec3(0.0f);
      for (int f = 0; f < faces; ++f) {
        const glm::vec3 c = P[r[f + 1 == v ? 0 : f + 1]] - p;
        acc += glm::cross(a, c);
        a = c;
      }
      const float l = glm::length(acc);
      if (l > 1e-20f)
        N[i] = acc / l;
    }
  });
}

StepStats StepWorkspace::advance(Surface &s, const StepLimits &limits) {
  bool moving = false;
  if (s.active_operators().empty())
    return advance_unguarded(s, limits, moving);
  // The active operators change velocities, channels and their own clocks
  // before the step's checks: keep those to put back if it is refused.
  const Array<glm::vec3> velocities = s.velocities();
  const auto float_channels = s.float_channels();
  const auto int_channels = s.int_channels();
  std::vector<std::shared_ptr<ActiveOperator>> ops;
  for (const auto &op : s.active_operators())
    ops.push_back(op->clone());
  try {
    const StepStats st = advance_unguarded(s, limits, moving);
    for (const auto &op : s.active_operators())
      op->after_step(s);
    return st;
  } catch (...) {
    if (!moving) {
      s.velocities() = velocities;
      s.float_channels() = float_channels;
      s.int_channels() = int_channels;
      s.active_operators() = std::move(ops);
    }
    throw;
  }
}

StepStats StepWorkspace::advance_unguarded(Surface &s, const StepLimits &limits, bool &moving) {
  s.run_active_operators(s.params().dt);
  const auto t0 = Clock::now();
  StepStats st;
  st.steps = 1;
  const Params &prm = s.params();
  const int threads = resolve_threads(prm.threads);
  if (threads > 1 && (!pool_ || pool_->size() != threads))
    pool_ = std::make_unique<ThreadPool>(threads);
  const Workers workers{threads, threads > 1 ? pool_.get() : nullptr};
  const int32_t n0 = s.num_points();

  double max_speed2 = 0.0;
  {
    const auto &V = s.velocities();
    const auto &P = s.positions();
    std::vector<double> fastest(static_cast<std::size_t>(workers), 0.0);
    std::vector<float> farthest(static_cast<std::size_t>(workers), 0.0f);
    std::vector<int32_t> bad(static_cast<std::size_t>(workers), n0);
    parallel_for(n0, workers, [&](int64_t b, int64_t e, int w) {
      double m2 = 0.0;
      float far = 0.0f;
      for (auto i = static_cast<int32_t>(b); i < static_cast<int32_t>(e); ++i) {
        const glm::vec3 v = V[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
          bad[static_cast<std::size_t>(w)] = i;
          break;
        }
        // In double: above ~1.8e19 the square overflows float; such a
        // speed is refused below as needing too many substeps.
        m2 = std::max(m2, static_cast<double>(v.x) * v.x + static_cast<double>(v.y) * v.y +
                              static_cast<double>(v.z) * v.z);
        far = std::max({far, std::abs(P[i].x), std::abs(P[i].y), std::abs(P[i].z)});
      }
      fastest[static_cast<std::size_t>(w)] = m2;
      farthest[static_cast<std::size_t>(w)] = far;
    });
    const int32_t first_bad = *std::min_element(bad.begin(), bad.end());
    if (first_bad < n0)
      throw InvalidInput("point " + std::to_string(first_bad) +
                         " has a non-finite velocity; set finite velocities before step()");
    for (double m2 : fastest)
      max_speed2 = std::max(max_speed2, m2);
    // Before anything moves: a surface too far out for float32 positions
    // (precision.hpp) is refused, not resampled without bound.
    require_float_precision(*std::max_element(farthest.begin(), farthest.end()), prm.r_min,
                            "the surface");
  }
  const double max_speed = std::sqrt(max_speed2);
  st.max_speed = max_speed;
  const double max_move = prm.substep_fraction * prm.r_min;
  const double need = std::ceil(max_speed * prm.dt / max_move);
  if (need > kMaxSubsteps)
    throw InvalidInput("the fastest point moves " + short_number(max_speed * prm.dt) +
                       " per step, which needs " + short_number(need) + " substeps (limit " +
                       std::to_string(kMaxSubsteps) + "); lower the velocities or dt");
  const int nsub = std::max(1, static_cast<int>(need));
  const float h = prm.dt / static_cast<float>(nsub);
  // Reach of evolution control. r_max itself catches 3-ring points of a
  // finely sampled patch (three edges near r_min can span less than r_max)
  // and holds them for nothing; a shorter reach stays clear of them and still
  // keeps unrelated parts of the surface apart.
  const float reach = kReachFraction * prm.r_max;

  // Growth (growth_limit.hpp). The cheap bound clears an ordinary step; a
  // step that could pass the limit has its area after the move estimated
  // and is refused if that passes it. One that comes within 2x of the limit,
  // or is long enough to be worth stopping, runs on a kept copy.
  const double travel = max_speed * prm.dt;
  const auto limit = static_cast<double>(limits.max_points);
  double area_ratio = 1.0;
  double estimate = static_cast<double>(n0);
  bool keep_copy = limits.stop && nsub >= kStoppableSubsteps;
  if (growth_bound(n0, travel, prm.r_max) > limit) {
    area_ratio = area_growth(s, prm.dt, workers);
    estimate *= area_ratio;
    if (!(estimate <= limit))
      refuse_growth(n0, estimate, travel, limits.max_points);
    keep_copy = keep_copy || 2.0 * estimate > limit;
  }
  std::optional<Surface> kept;
  if (keep_copy)
    kept.emplace(s); // without the workspace
  // Puts the kept copy back; the caller then throws, and advance() puts back
  // what the active operators did.
  const auto undo = [&] {
    auto self = std::move(s.work_);
    s = std::move(*kept);
    s.work_ = std::move(self);
    moving = false;
  };

  for (int sub = 0; sub < nsub; ++sub) {
    auto t = Clock::now();
    const int32_t n = s.num_points();
    const auto &P = s.positions();
    const auto &N = s.normals();
    const auto &Vs = s.velocities();
    disp_.resize(static_cast<std::size_t>(n));
    vel_disp_.resize(static_cast<std::size_t>(n));
    const float relax = prm.relax;
    const float rmin2 = prm.r_min * prm.r_min;
    const float crease_offset2 = kCreaseMinOffset * kCreaseMinOffset * rmin2;
    worker_max_.assign(static_cast<std::size_t>(workers), 0.0f);
    // The first substep also lists the edges longer than r_max (only those
    // near it need the square root; the margin keeps the test exact).
    const bool first = sub == 0;
    const double rmax = prm.r_max;
    const float pre2 = static_cast<float>(0.999 * rmax * rmax);
    if (first)
      long_edges_.assign(static_cast<std::size_t>(workers), {});
    parallel_for(n, workers, [&](int64_t b, int64_t e, int w) {
      float wmax = 0.0f; // a local: workers' slots share a cache line
      std::vector<double> *longs = first ? &long_edges_[static_cast<std::size_t>(w)] : nullptr;
      for (int64_t ii = b; ii < e; ++ii) {
        const auto i = static_cast<int32_t>(ii);
        glm::vec3 d = Vs[i] * h;
        const auto r = s.ring(i);
        const glm::vec3 pi = P[i];
        // Scalar components: the compiler's packing of vec3 costs shuffles.
        float cx = 0.0f, cy = 0.0f, cz = 0.0f;
        float shortest2 = rmin2, longest2 = 0.0f;
        const glm::vec3 *Pd = P.data();
        for (int32_t w : r) {
          const float x = Pd[w].x, y = Pd[w].y, z = Pd[w].z;
          cx += x, cy += y, cz += z;
          const float ex = x - pi.x, ey = y - pi.y, ez = z - pi.z;
          const float l2 = ex * ex + ey * ey + ez * ez;
          shortest2 = std::min(shortest2, l2);
          longest2 = std::max(longest2, l2);
        }
        glm::vec3 c(cx, cy, cz);
        // Rare: list the long edges in a second look at the ring, so the
        // loop above makes no call.
        if (longs && longest2 > pre2)
          for (int32_t w : r) {
            const glm::vec3 e = P[w] - pi;
            const float l2 = glm::dot(e, e);
            if (l2 > pre2 && i < w) {
              const double l = std::sqrt(static_cast<double>(l2));
              if (l > rmax)
                longs->push_back(l);
            }
          }
        // Tangential relaxation rides along with motion, so it is checked by
        // evolution control like any other displacement. It acts where the
        // surface moves and where a refused fuse left a short edge.
        //
        // On a creased fan it also acts along the normal. Under strong
        // tangential strain a patch crumples at the sampling scale: its fans
        // zig-zag, and moves that turn no triangle over and bring no point
        // within reach of another part then fold non-adjacent triangles of
        // one fan through each other (the rule in evolution_control.hpp
        // sees points, not triangles). Smoothing the crease out before it
        // folds takes most crumples away (README: How a step works); a fan
        // without a crease moves exactly as before.
        if (relax > 0.0f && !s.is_boundary(i)) {
          const bool moving = d.x != 0.0f || d.y != 0.0f || d.z != 0.0f;
          if (moving || shortest2 < rmin2) {
            c = c / static_cast<float>(r.size()) - pi;
            const float along = glm::dot(c, N[i]);
            c -= along * N[i];
            d += relax * c;
            if (along * along > crease_offset2 && r.size() >= 3 && creased_fan(Pd, r, pi))
              d += (kCreaseSmoothing * relax * along) * N[i];
          }
        }
        vel_disp_[static_cast<std::size_t>(i)] = Vs[i] * h;
        disp_[static_cast<std::size_t>(i)] = d;
        wmax = std::max(wmax, glm::dot(d, d));
      }
      worker_max_[static_cast<std::size_t>(w)] = wmax;
    });
    if (first)
      check_long_edges_fit(s, long_edges_, area_ratio, limits.max_points);
    moving = true;
    float max_move_sub = 0.0f;
    for (float m2 : worker_max_)
      max_move_sub = std::max(max_move_sub, std::sqrt(m2));
    // Cells of 3.4 x the query radius. Evolution control gathers the
    // candidates once per cell and keeps those within reach of the cell's
    // destinations, so larger cells share the gather among more points at
    // the price of more candidates per point. Measured (ms per step, whole
    // step, grown sphere): at 115k points 1.8x 33.0, 2.0x 31.5, 2.3x 29.8,
    // 2.7x 28.5, 3.0x 28.0, 3.4x 27.4, 3.8x 27.9, 4.6x 28.1; at 1M, 2.3x 372,
    // 3.0x 358, 3.4x 346, 4.0x 359. (Before the gather culled single
    // points, 2.3x was best.)
    const float query = reach + max_move_sub;
    grid_.build({P.data(), static_cast<std::size_t>(n)}, disp_,
                prm.cell_size > 0.0f ? std::max(prm.cell_size, query) : 3.4f * query, workers);
    st.held += controlled_move(s, disp_, vel_disp_.data(), grid_, reach, kLinkedFloor * prm.r_min,
                               max_move_sub, workers, scratch_, held_, &scan_);
    for (uint8_t why : held_)
      if (why)
        ++st.held_by[why - 1];
    st.ms_move += ms_since(t);

    t = Clock::now();
    // Evolution control lists the points that may have an edge out of
    // [r_min, r_max]; when that is most of them (a surface mostly at rest),
    // the parallel scan of every edge is quicker.
    const bool few = scan_.size() < static_cast<std::size_t>(n) / 8;
    resample(s, st, workers, few ? &scan_ : nullptr, &scratch_.nearby);
    st.ms_resample += ms_since(t);

    t = Clock::now();
    if (prm.face_normals)
      recompute_normals(s, workers);
    st.ms_normals += ms_since(t);
    ++st.substeps;
    if (kept) {
      if (s.num_points() > limits.max_points) {
        const int32_t reached = s.num_points();
        undo();
        throw PointLimitExceeded(
            "this step grew the surface from " + std::to_string(n0) + " to " +
            std::to_string(reached) + " points by its substep " + std::to_string(sub + 1) + " of " +
            std::to_string(nsub) + ", more than max_points (" + std::to_string(limits.max_points) +
            "), and was undone; lower dt or the velocities, or raise max_points");
      }
      bool stop = false;
      try {
        stop = limits.stop && sub + 1 < nsub && limits.stop();
      } catch (...) {
        undo();
        throw;
      }
      if (stop) {
        undo();
        throw StepStopped();
      }
    }
  }
  s.set_time(s.time() + static_cast<double>(prm.dt));
  s.set_steps_done(s.steps_done() + 1);

  if (prm.reorder_fraction > 0.0f &&
      static_cast<double>(s.appended_since_reorder()) >
          prm.reorder_fraction * static_cast<double>(s.num_points())) {
    const auto t = Clock::now();
    morton_reorder(s, prm.effective_cell_size());
    ++st.reorders;
    st.ms_reorder += ms_since(t);
  }
  st.ms_total = ms_since(t0);
  return st;
}

} // namespace velogrow
