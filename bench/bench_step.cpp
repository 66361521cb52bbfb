// Point-steps per second of an inflating sphere (velocity = normal x 1..3)
// at ~10k, ~100k and ~1M points, single thread and all cores, with the share
// of each phase and the invariants' tolerated sets. Not a test: it prints.
//
//   ./dev bench            (or build/bench_step [--quick] [--direct] [--sorted])
//
// --sorted Morton-sorts a --direct seed first, as growth does every time the
// points appended since the last sort pass Params::reorder_fraction.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/reorder.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {

void set_inflation(Surface &s) {
  // Speed varies 1..3 over the sphere so the growth is not symmetric.
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = glm::normalize(s.positions()[i]);
    const float speed = 2.0f + std::sin(3.0f * p.x) * std::cos(2.0f * p.y);
    s.velocities()[i] = s.normals()[i] * speed;
  }
}

Surface grow_to(int32_t target, const Params &p, bool direct, bool sorted) {
  // --direct: a seed sphere of the target size (seconds instead of minutes
  // of growth; its points are in construction order, not Morton order,
  // unless --sorted).
  if (direct) {
    Surface s = make_sphere(std::sqrt(static_cast<float>(target) / 26.0f), p);
    if (sorted)
      morton_reorder(s, p.effective_cell_size());
    return s;
  }
  Surface s = make_sphere(6.0f, p);
  while (s.num_points() < target) {
    set_inflation(s);
    s.step();
  }
  return s;
}

void measure_at(int32_t target, int threads, int steps, bool direct, bool sorted) {
  Params p;
  p.threads = threads;
  Surface s = grow_to(target, p, direct, sorted);
  StepStats total;
  int64_t point_steps = 0;
  for (int k = 0; k < steps; ++k) {
    set_inflation(s);
    point_steps += s.num_points();
    total += s.step();
  }
  const auto rep = measure(s);
  const double sec = total.ms_total / 1000.0;
  const double per = 100.0 / total.ms_total;
  std::printf("%8d pts  threads=%d  %7.2f ms/step  %6.2f M point-steps/s  "
              "[move %4.1f%% resample %4.1f%% normals %4.1f%% reorder %4.1f%%]  "
              "held/step %.1f  short edges %.3f%% (min %.3f, on a waist %lld)  valence max %d mean "
              "%.2f  %s\n",
              s.num_points(), resolve_threads(threads), total.ms_total / steps,
              point_steps / sec / 1e6, total.ms_move * per, total.ms_resample * per,
              total.ms_normals * per, total.ms_reorder * per,
              static_cast<double>(total.held) / steps,
              100.0 * static_cast<double>(rep.short_edges) / static_cast<double>(rep.num_edges),
              rep.min_edge, static_cast<long long>(rep.waist_edges), rep.max_valence,
              rep.mean_valence, rep.ok ? "ok" : rep.problem.c_str());
  std::fflush(stdout);
}

} // namespace

int main(int argc, char **argv) {
  bool quick = false, direct = false, sorted = false;
  for (int a = 1; a < argc; ++a) {
    quick |= std::strcmp(argv[a], "--quick") == 0;
    direct |= std::strcmp(argv[a], "--direct") == 0;
    sorted |= std::strcmp(argv[a], "--sorted") == 0;
  }
  std::vector<int32_t> sizes = {10'000, 100'000};
  if (!quick)
    sizes.push_back(1'000'000);
  for (int32_t n : sizes)
    for (int threads : {1, 2})
      measure_at(n, threads, n >= 1'000'000 ? 5 : 20, direct, sorted);
  return 0;
}
