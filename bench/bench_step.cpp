// Point-steps per second of an inflating sphere (velocity = normal x 1..3)
// at ~10k, ~100k and ~1M points, single thread and all cores, with the share
// of each phase and the invariants' tolerated sets. Not a test: it prints.
//
//   ./dev bench            (or build/bench_step [--quick] [--direct] [--sorted])
//
// --sorted Morton-sorts a --direct seed first, as growth does every time the
// points appended since the last sort pass Params::reorder_fraction.
//
// For A/B comparisons of the step (same input, one phase at a time):
//   build/bench_step --grow N --save FILE     grow a sphere to N points, save it
//   build/bench_step --load FILE [--steps K] [--threads T] [--max-points M]
// steps the saved surface K times (20) with the inflation velocities and
// prints each step's ms, the minimum and the median, and a hash of the final
// positions and edges: two builds whose hashes agree stepped bit-identically.
// --max-points passes that limit to every step (sim/growth_limit.hpp): near
// the surface's size it measures the growth estimate and the kept copy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/io/surface_file.hpp"
#include "velogrow/sim/growth_limit.hpp"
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

// FNV-1a over the bytes of the positions and the sorted edge list.
uint64_t fingerprint(const Surface &s) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void *data, size_t n) {
    const auto *b = static_cast<const unsigned char *>(data);
    for (size_t k = 0; k < n; ++k)
      h = (h ^ b[k]) * 1099511628211ull;
  };
  mix(s.positions().data(), sizeof(glm::vec3) * static_cast<size_t>(s.num_points()));
  for (const auto &e : s.edge_list())
    mix(e.data(), sizeof(e));
  return h;
}

int step_saved(const std::string &path, int steps, int threads, int64_t max_points) {
  Surface s = load_surface(path);
  Params p = s.params();
  p.threads = threads;
  s.set_params(p);
  std::vector<double> ms;
  std::printf("%s: %d points, %d threads\n  ms/step:", path.c_str(), s.num_points(),
              resolve_threads(threads));
  StepLimits limits;
  limits.max_points = max_points;
  for (int k = 0; k < steps; ++k) {
    set_inflation(s);
    ms.push_back(s.step(1, limits).ms_total);
    std::printf(" %.2f", ms.back());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("\n  min %.2f  median %.2f ms/step  -> %d points  hash %016llx\n", ms.front(),
              ms[ms.size() / 2], s.num_points(), static_cast<unsigned long long>(fingerprint(s)));
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  bool quick = false, direct = false, sorted = false;
  std::string load, save;
  int grow = 0, steps = 20, threads = 1;
  int64_t max_points = kMaxPoints;
  for (int a = 1; a < argc; ++a) {
    quick |= std::strcmp(argv[a], "--quick") == 0;
    direct |= std::strcmp(argv[a], "--direct") == 0;
    sorted |= std::strcmp(argv[a], "--sorted") == 0;
    const bool has_value = a + 1 < argc;
    if (has_value && std::strcmp(argv[a], "--load") == 0)
      load = argv[++a];
    else if (has_value && std::strcmp(argv[a], "--save") == 0)
      save = argv[++a];
    else if (has_value && std::strcmp(argv[a], "--grow") == 0)
      grow = std::atoi(argv[++a]);
    else if (has_value && std::strcmp(argv[a], "--steps") == 0)
      steps = std::max(1, std::atoi(argv[++a]));
    else if (has_value && std::strcmp(argv[a], "--threads") == 0)
      threads = std::atoi(argv[++a]);
    else if (has_value && std::strcmp(argv[a], "--max-points") == 0)
      max_points = std::atoll(argv[++a]);
  }
  try {
    if (grow > 0 && !save.empty()) {
      Params p;
      p.threads = threads;
      save_surface(grow_to(grow, p, false, false), save);
      return 0;
    }
    if (!load.empty())
      return step_saved(load, steps, threads, max_points);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_step: %s\n", e.what());
    return 2;
  }
  std::vector<int32_t> sizes = {10'000, 100'000};
  if (!quick)
    sizes.push_back(1'000'000);
  for (int32_t n : sizes)
    for (int threads : {1, 2})
      measure_at(n, threads, n >= 1'000'000 ? 5 : 20, direct, sorted);
  return 0;
}
