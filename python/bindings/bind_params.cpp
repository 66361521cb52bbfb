#include <pybind11/pybind11.h>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/params.hpp"
#include "velogrow/sim/step_stats.hpp"
#include "velogrow/surface/check.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {

py::dict held_by_of(const StepStats &s) {
  py::dict d;
  d["fold"] = s.held_by[0];
  d["reach"] = s.held_by[1];
  d["linked"] = s.held_by[2];
  d["linked_held"] = s.held_by[3];
  return d;
}

py::dict as_dict(const StepStats &s) {
  py::dict d;
  d["steps"] = s.steps;
  d["substeps"] = s.substeps;
  d["spawned"] = s.spawned;
  d["fused"] = s.fused;
  d["flipped"] = s.flipped;
  d["held"] = s.held;
  d["held_by"] = held_by_of(s);
  d["refused_fuses"] = s.refused_fuses;
  d["deferred_splits"] = s.deferred_splits;
  d["reorders"] = s.reorders;
  d["max_speed"] = s.max_speed;
  d["ms_move"] = s.ms_move;
  d["ms_resample"] = s.ms_resample;
  d["ms_relax"] = s.ms_relax;
  d["ms_normals"] = s.ms_normals;
  d["ms_reorder"] = s.ms_reorder;
  d["ms_total"] = s.ms_total;
  return d;
}

} // namespace

void bind_params(py::module_ &m) {
  py::class_<Params>(m, "Params", "Density and evolution parameters of a surface.")
      .def(py::init([](float r_min, float r_max, float dt, float cell_size, float substep_fraction,
                       float relax, bool face_normals, int threads, float reorder_fraction) {
             Params p{r_min, r_max,        dt,      cell_size,       substep_fraction,
                      relax, face_normals, threads, reorder_fraction};
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("r_min") = 0.5f, py::arg("r_max") = 1.0f, py::arg("dt") = 0.1f,
           py::arg("cell_size") = 0.0f, py::arg("substep_fraction") = 0.6f, py::arg("relax") = 0.2f,
           py::arg("face_normals") = true, py::arg("threads") = 0,
           py::arg("reorder_fraction") = 0.1f)
      .def_static(
          "for_spacing",
          [](float spacing) {
            Params p;
            p.r_max = spacing;
            p.r_min = 0.5f * spacing;
            p.validate();
            return p;
          },
          py::arg("spacing"),
          "Parameters for a point spacing (r_max = spacing, r_min = spacing / 2).")
      .def_readwrite("r_min", &Params::r_min)
      .def_readwrite("r_max", &Params::r_max)
      .def_readwrite("dt", &Params::dt)
      .def_readwrite("cell_size", &Params::cell_size)
      .def_readwrite("substep_fraction", &Params::substep_fraction)
      .def_readwrite("relax", &Params::relax)
      .def_readwrite("face_normals", &Params::face_normals)
      .def_readwrite("threads", &Params::threads)
      .def_readwrite("reorder_fraction", &Params::reorder_fraction)
      .def("validate", &Params::validate)
      .def(py::pickle(
          [](const Params &p) {
            return py::make_tuple(p.r_min, p.r_max, p.dt, p.cell_size, p.substep_fraction, p.relax,
                                  p.face_normals, p.threads, p.reorder_fraction);
          },
          [](const py::tuple &t) {
            if (t.size() != 9)
              throw InvalidInput("a pickled Params has 9 fields, got " + std::to_string(t.size()));
            Params p{t[0].cast<float>(), t[1].cast<float>(), t[2].cast<float>(),
                     t[3].cast<float>(), t[4].cast<float>(), t[5].cast<float>(),
                     t[6].cast<bool>(),  t[7].cast<int>(),   t[8].cast<float>()};
            p.validate();
            return p;
          }))
      .def("__copy__", [](const Params &p) { return p; })
      .def(
          "__deepcopy__", [](const Params &p, const py::dict &) { return p; }, py::arg("memo"))
      .def("__eq__",
           [](const Params &a, const Params &b) {
             return a.r_min == b.r_min && a.r_max == b.r_max && a.dt == b.dt &&
                    a.cell_size == b.cell_size && a.substep_fraction == b.substep_fraction &&
                    a.relax == b.relax && a.face_normals == b.face_normals &&
                    a.threads == b.threads && a.reorder_fraction == b.reorder_fraction;
           })
      .def("__repr__", [](const Params &p) {
        return "Params(r_min=" + std::to_string(p.r_min) + ", r_max=" + std::to_string(p.r_max) +
               ", dt=" + std::to_string(p.dt) + ", cell_size=" + std::to_string(p.cell_size) +
               ", threads=" + std::to_string(p.threads) + ")";
      });

  py::class_<StepStats>(m, "StepStats", "What a call of Surface.step did.")
      .def_readonly("steps", &StepStats::steps)
      .def_readonly("substeps", &StepStats::substeps)
      .def_readonly("spawned", &StepStats::spawned)
      .def_readonly("fused", &StepStats::fused)
      .def_readonly("flipped", &StepStats::flipped)
      .def_readonly("held", &StepStats::held)
      .def_property_readonly("held_by", &held_by_of)
      .def_readonly("refused_fuses", &StepStats::refused_fuses)
      .def_readonly("deferred_splits", &StepStats::deferred_splits)
      .def_readonly("reorders", &StepStats::reorders)
      .def_readonly("max_speed", &StepStats::max_speed)
      .def_readonly("ms_move", &StepStats::ms_move)
      .def_readonly("ms_resample", &StepStats::ms_resample)
      .def_readonly("ms_relax", &StepStats::ms_relax)
      .def_readonly("ms_normals", &StepStats::ms_normals)
      .def_readonly("ms_reorder", &StepStats::ms_reorder)
      .def_readonly("ms_total", &StepStats::ms_total)
      .def("as_dict", &as_dict)
      .def("__getitem__",
           [](const StepStats &s, const std::string &k) {
             // An object, not the accessor: that would outlive the dict it reads.
             const py::dict d = as_dict(s);
             return py::object(d[py::str(k)]);
           })
      .def("__repr__", [](const StepStats &s) {
        return "StepStats(steps=" + std::to_string(s.steps) +
               ", substeps=" + std::to_string(s.substeps) +
               ", spawned=" + std::to_string(s.spawned) + ", fused=" + std::to_string(s.fused) +
               ", held=" + std::to_string(s.held) + ", ms_total=" + std::to_string(s.ms_total) +
               ")";
      });

  py::class_<CheckReport>(m, "CheckReport", "Measured invariants of a surface (Surface.check).")
      .def_readonly("num_points", &CheckReport::num_points)
      .def_readonly("num_edges", &CheckReport::num_edges)
      .def_readonly("min_edge", &CheckReport::min_edge)
      .def_readonly("max_edge", &CheckReport::max_edge)
      .def_readonly("mean_edge", &CheckReport::mean_edge)
      .def_readonly("short_edges", &CheckReport::short_edges)
      .def_readonly("waist_edges", &CheckReport::waist_edges,
                    "Edges below 0.5 r_min on a waist (a neck with big sides), tolerated.")
      .def_readonly("long_edges", &CheckReport::long_edges)
      .def_readonly("max_valence", &CheckReport::max_valence)
      .def_readonly("min_valence", &CheckReport::min_valence)
      .def_readonly("mean_valence", &CheckReport::mean_valence)
      .def_readonly("boundary_points", &CheckReport::boundary_points)
      .def_readonly("components", &CheckReport::components)
      .def_readonly("crossing_pairs", &CheckReport::crossing_pairs,
                    "Pairs of triangles crossing each other; -1 unless check(crossings=True).")
      .def_readonly("ok", &CheckReport::ok)
      .def_readonly("problem", &CheckReport::problem)
      .def("__repr__", [](const CheckReport &r) {
        return "CheckReport(points=" + std::to_string(r.num_points) +
               ", edges=" + std::to_string(r.num_edges) + ", edge=[" + std::to_string(r.min_edge) +
               ", " + std::to_string(r.max_edge) + "], short=" + std::to_string(r.short_edges) +
               (r.waist_edges ? " (on a waist " + std::to_string(r.waist_edges) + ")" : "") +
               ", valence max=" + std::to_string(r.max_valence) +
               " mean=" + std::to_string(r.mean_valence) +
               ", components=" + std::to_string(r.components) +
               (r.crossing_pairs >= 0 ? ", crossing pairs=" + std::to_string(r.crossing_pairs)
                                      : std::string()) +
               (r.ok ? ", ok)" : ", FAILED: " + r.problem + ")");
      });
}

} // namespace velogrow::py_bind
