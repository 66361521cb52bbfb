// Bake time at ~10k, ~100k and ~1M points (one core: the bake is serial),
// both methods, with the repair counts of the thesis' rule on grown surfaces
// and a decimation figure, and the time of check(s) with and without its look
// for crossings. Not a test: it prints.
//
//   build/bench_bake [--quick]      (--quick: skip the 1M sphere)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include <glm/geometric.hpp>

#include "velogrow/bake/bake.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {

Surface grown_sphere(int32_t target) {
  Params p;
  p.threads = 0; // growing is not what is measured
  Surface s = make_sphere(6.0f, p);
  while (s.num_points() < target) {
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::vec3 d = glm::normalize(s.positions()[i]);
      const float speed = 2.0f + std::sin(3.0f * d.x) * std::cos(2.0f * d.y);
      s.velocities()[i] = s.normals()[i] * speed;
    }
    s.step();
  }
  return s;
}

Surface big_sphere(int32_t target) {
  // make_sphere lays about 2.07 points per unit area at the default spacing.
  const auto r = static_cast<float>(std::sqrt(target / (4.0 * std::numbers::pi * 2.07)));
  return make_sphere(r, Params{});
}

void report(const char *what, const Surface &s, const BakeOptions &o) {
  const BakedMesh b = bake(s, o);
  const BakeStats &st = b.stats;
  std::printf("%-16s %8d pts  %-13s %8.1f ms (select+check %7.1f, build %6.1f, decimate %7.1f)  "
              "faces %8lld  euler %lld  loops %lld  repairs %lld (removed %lld, flipped %lld, "
              "filled %lld)  non-edge %lld",
              what, s.num_points(), st.method.c_str(), st.ms_total, st.ms_select, st.ms_build,
              st.ms_decimate, static_cast<long long>(st.topology.faces),
              static_cast<long long>(st.topology.euler),
              static_cast<long long>(st.topology.boundary_loops),
              static_cast<long long>(st.repairs), static_cast<long long>(st.removed_faces),
              static_cast<long long>(st.flipped_faces), static_cast<long long>(st.filled_faces),
              static_cast<long long>(st.non_edge_faces));
  if (st.faces_before_decimation > 0)
    std::printf("  decimated from %lld (rounds %d, locked %lld%s)",
                static_cast<long long>(st.faces_before_decimation), st.decimation_rounds,
                static_cast<long long>(st.locked_points), st.decimation_undone ? ", UNDONE" : "");
  if (st.self_intersections >= 0)
    std::printf("  self-intersections %lld", static_cast<long long>(st.self_intersections));
  std::printf("\n");
  std::fflush(stdout);
}

double ms_of_check(const Surface &s, bool crossings) {
  const auto t0 = std::chrono::steady_clock::now();
  const CheckReport r = measure(s, crossings);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok)
    std::printf("  check failed: %s\n", r.problem.c_str());
  return ms;
}

} // namespace

int main(int argc, char **argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  BakeOptions tri, out;
  out.method = BakeMethod::Outermost;
  for (int32_t n : {10000, 100000}) {
    const Surface g = grown_sphere(n);
    const double plain = ms_of_check(g, false), crossings = ms_of_check(g, true);
    std::printf("(check of %d points: %.1f ms, with crossings %.1f ms)\n", g.num_points(), plain,
                crossings);
    report("grown sphere", g, tri);
    report("grown sphere", g, out);
    BakeOptions dec;
    dec.target_faces = static_cast<int64_t>(g.triangle_list().size()) / 10;
    report("grown sphere", g, dec);
  }
  for (int32_t n : {10000, 100000, 1000000}) {
    if (quick && n > 100000)
      continue;
    const auto t0 = std::chrono::steady_clock::now();
    const Surface s = big_sphere(n);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("(make_sphere: %d points in %.0f ms)\n", s.num_points(), ms);
    report("sphere", s, tri);
    report("sphere", s, out);
    BakeOptions chk = tri;
    chk.check_self_intersections = true;
    report("sphere +check", s, chk);
  }
  return 0;
}
