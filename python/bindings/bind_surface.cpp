#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "claim.hpp"
#include "common.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/from_mesh.hpp"
#include "velogrow/surface/primitives.hpp"
#include "velogrow/surface/surface.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {

Params params_or_default(const std::optional<Params> &p) {
  Params out = p.value_or(Params{});
  out.validate();
  return out;
}

template <class Elem>
void copy_rows(Array<Elem> &dst, const py::array_t<float, py::array::c_style> &src) {
  std::memcpy(dst.data(), src.data(), sizeof(float) * static_cast<std::size_t>(src.size()));
}

py::array edges_array(const Surface &s) {
  SurfaceClaim claim(s);
  const auto edges = s.edge_list();
  py::array_t<int32_t> out({static_cast<py::ssize_t>(edges.size()), py::ssize_t{2}});
  if (!edges.empty())
    std::memcpy(out.mutable_data(), edges.data(), edges.size() * sizeof(edges[0]));
  return out;
}

py::array triangles_array(const Surface &s) {
  SurfaceClaim claim(s);
  const auto tris = s.triangle_list();
  py::array_t<int32_t> out({static_cast<py::ssize_t>(tris.size()), py::ssize_t{3}});
  if (!tris.empty())
    std::memcpy(out.mutable_data(), tris.data(), tris.size() * sizeof(tris[0]));
  return out;
}

Surface surface_from_mesh(const py::handle &vertices, const py::handle &faces,
                          const std::optional<Params> &params) {
  auto v = float_rows(vertices, "vertices", -1, 3);
  std::vector<glm::vec3> verts(static_cast<std::size_t>(v.shape(0)));
  if (!verts.empty())
    std::memcpy(verts.data(), v.data(), sizeof(float) * static_cast<std::size_t>(v.size()));
  std::vector<int32_t> loops, sizes;
  if (py::isinstance<py::array>(faces)) {
    // An array is either (F, k) or, for n-gons, 1-D of objects (index lists).
    const auto a = py::reinterpret_borrow<py::array>(faces);
    const bool objects = a.dtype().kind() == 'O';
    if (objects ? a.ndim() != 1 : a.ndim() != 2)
      throw InvalidInput(
          "faces must be an (F, k) integer array or a sequence of index lists, got an array of "
          "shape " +
          shape_of(a) + (a.ndim() == 1 && !objects ? " (one face? wrap it: [face])" : ""));
  }
  py::array fa = py::array::ensure(faces);
  if (fa && fa.ndim() == 2 && fa.dtype().kind() != 'O') {
    // Equal-sized polygons: (F, k) array.
    auto f = int_rows(fa, "faces", fa.shape(1));
    loops.assign(f.data(), f.data() + f.size());
    sizes.assign(static_cast<std::size_t>(f.shape(0)), static_cast<int32_t>(f.shape(1)));
  } else if (py::isinstance<py::sequence>(faces) && !py::isinstance<py::str>(faces)) {
    // A sequence of polygons of any size (n-gons).
    for (py::handle poly : faces.cast<py::sequence>()) {
      auto p = int_rows(poly, "each face", 0);
      loops.insert(loops.end(), p.data(), p.data() + p.size());
      sizes.push_back(static_cast<int32_t>(p.size()));
    }
  } else {
    throw InvalidType("faces must be an (F, k) integer array or a sequence of index lists, got " +
                      py::str(py::type::of(faces)).cast<std::string>());
  }
  const Params prm = params_or_default(params);
  py::gil_scoped_release release;
  return from_mesh(verts, loops, sizes, prm);
}

} // namespace

void bind_surface(py::module_ &m) {
  // The largest max_points a step takes (and most points any surface has).
  m.attr("MAX_POINTS") = kMaxPoints;
  py::class_<Surface> cls(m, "Surface", R"doc(
A Volipoc surface: oriented points with velocity, color, uv and named
channels, linked by volatile edges, evolving by its velocities.

Array properties are read-only zero-copy views of the core's buffers; assign
a new array to change them (assignment validates and copies). A view taken
before step() keeps showing the old state safely; read it again after.
)doc");
  cls.def_static(
         "sphere",
         [](float radius, const std::optional<Params> &params) {
           return make_sphere(radius, params_or_default(params));
         },
         py::arg("radius") = 6.0f, py::arg("params") = py::none(), "A closed sphere at the origin.")
      .def_static(
          "disc",
          [](float radius, const std::optional<Params> &params) {
            return make_disc(radius, params_or_default(params));
          },
          py::arg("radius") = 10.0f, py::arg("params") = py::none(),
          "An open disc in the z = 0 plane, normals +z, one boundary loop.")
      .def_static(
          "plane",
          [](float size_x, float size_y, const std::optional<Params> &params) {
            return make_plane(size_x, size_y, params_or_default(params));
          },
          py::arg("size_x") = 20.0f, py::arg("size_y") = 20.0f, py::arg("params") = py::none(),
          "An open rectangle in the z = 0 plane centred at the origin, normals +z.")
      .def_static("from_mesh", &surface_from_mesh, py::arg("vertices"), py::arg("faces"),
                  py::arg("params") = py::none(),
                  R"doc(A surface from a polygon mesh: vertices (V, 3) and faces as an (F, k)
integer array or a sequence of index lists (n-gons allowed). Duplicate
vertices are welded, n-gons triangulated, the result resampled to the
surface density keeping its topology (closed stays closed, boundary loops and
loose parts are kept).)doc")
      .def("copy",
           [](const Surface &s) {
             SurfaceClaim claim(s);
             return Surface(s);
           })
      .def("__copy__",
           [](const Surface &s) {
             SurfaceClaim claim(s);
             return Surface(s);
           })
      .def(
          "_assign",
          [](Surface &s, const Surface &other) {
            SurfaceClaim claim(s), claim_other(other);
            s = other;
          },
          py::arg("other"),
          "Makes this surface a copy of other (puts back a kept copy, as a failed Petri net "
          "transition does).")
      .def("__deepcopy__",
           [](const Surface &s, py::dict) {
             SurfaceClaim claim(s);
             return Surface(s);
           })
      .def_property_readonly("num_points",
                             [](const Surface &s) {
                               SurfaceClaim claim(s);
                               return s.num_points();
                             })
      .def_property_readonly("num_edges",
                             [](const Surface &s) {
                               SurfaceClaim claim(s);
                               return s.num_edges();
                             })
      .def_property_readonly("time",
                             [](const Surface &s) {
                               SurfaceClaim claim(s);
                               return s.time();
                             })
      .def_property_readonly("steps_done",
                             [](const Surface &s) {
                               SurfaceClaim claim(s);
                               return s.steps_done();
                             })
      .def_property(
          "positions",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            return view_of<glm::vec3, float>(s.positions(), s.num_points(), 3);
          },
          [](Surface &s, const py::handle &a) {
            SurfaceClaim claim(s);
            copy_rows(s.positions(), float_rows(a, "positions", s.num_points(), 3));
          },
          "(N, 3) float32 point positions.")
      .def_property(
          "normals",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            return view_of<glm::vec3, float>(s.normals(), s.num_points(), 3);
          },
          [](Surface &s, const py::handle &a) {
            SurfaceClaim claim(s);
            auto f = float_rows(a, "normals", s.num_points(), 3);
            const float *p = f.data();
            // In double: the squared length of a float32 vector may overflow
            // or underflow float.
            std::vector<glm::vec3> unit(static_cast<std::size_t>(s.num_points()));
            for (int32_t i = 0; i < s.num_points(); ++i) {
              const double x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
              const double l = std::sqrt(x * x + y * y + z * z);
              if (!(l > 0.0))
                throw InvalidInput("normals row " + std::to_string(i) + " has zero length");
              unit[static_cast<std::size_t>(i)] = glm::vec3(x / l, y / l, z / l);
            }
            if (!unit.empty())
              std::memcpy(s.normals().data(), unit.data(), unit.size() * sizeof(glm::vec3));
          },
          "(N, 3) float32 unit normals (assigned normals are normalized).")
      .def_property(
          "velocities",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            return view_of<glm::vec3, float>(s.velocities(), s.num_points(), 3);
          },
          [](Surface &s, const py::handle &a) {
            SurfaceClaim claim(s);
            copy_rows(s.velocities(), float_rows(a, "velocities", s.num_points(), 3));
          },
          "(N, 3) float32 velocities, units per second.")
      .def_property(
          "colors",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            return view_of<glm::vec3, float>(s.colors(), s.num_points(), 3);
          },
          [](Surface &s, const py::handle &a) {
            SurfaceClaim claim(s);
            auto f = float_rows(a, "colors", s.num_points(), 3);
            for (py::ssize_t k = 0; k < f.size(); ++k)
              if (f.data()[k] < 0.0f || f.data()[k] > 1.0f)
                throw InvalidInput("colors must be in [0, 1]; row " + std::to_string(k / 3) +
                                   " has " + std::to_string(f.data()[k]));
            copy_rows(s.colors(), f);
          },
          "(N, 3) float32 RGB colors in [0, 1].")
      .def_property(
          "uvs",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            return view_of<glm::vec2, float>(s.uvs(), s.num_points(), 2);
          },
          [](Surface &s, const py::handle &a) {
            SurfaceClaim claim(s);
            copy_rows(s.uvs(), float_rows(a, "uvs", s.num_points(), 2));
          },
          "(N, 2) float32 texture coordinates.")
      .def_property_readonly("edges", &edges_array, "(E, 2) int32 volatile edges (a copy), i < j.")
      .def_property_readonly("triangles", &triangles_array,
                             "(F, 3) int32 triangles of the edge graph, counter-clockwise seen "
                             "from outside (a copy).")
      .def_property_readonly(
          "valences",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            py::array_t<int32_t> out(s.num_points());
            for (int32_t i = 0; i < s.num_points(); ++i)
              out.mutable_data()[i] = s.valence(i);
            return out;
          },
          "(N,) int32 number of edges at each point.")
      .def_property_readonly(
          "boundary",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            py::array_t<bool> out(s.num_points());
            for (int32_t i = 0; i < s.num_points(); ++i)
              out.mutable_data()[i] = s.is_boundary(i);
            return out;
          },
          "(N,) bool: the point lies on a boundary loop.")
      .def(
          "channel",
          [](Surface &s, const std::string &name) -> py::array {
            SurfaceClaim claim(s);
            const auto &f = s.float_channels();
            if (auto it = f.find(name); it != f.end())
              return view_of<float, float>(it->second, s.num_points(), 1);
            const auto &ic = s.int_channels();
            if (auto it = ic.find(name); it != ic.end())
              return view_of<int32_t, int32_t>(it->second, s.num_points(), 1);
            throw InvalidInput("no channel named '" + name + "'; set it first with set_channel");
          },
          py::arg("name"), "A read-only (N,) view of a channel (float32 or int32).")
      .def(
          "set_channel",
          [](Surface &s, const std::string &name, const py::handle &values) {
            SurfaceClaim claim(s);
            py::array a = py::array::ensure(values);
            if (!a)
              throw InvalidType("channel values must be an array, got " +
                                py::str(py::type::of(values)).cast<std::string>());
            const char kind = a.dtype().kind();
            if (a.ndim() != 1 || a.shape(0) != s.num_points())
              throw InvalidInput("channel '" + name + "' must have shape (" +
                                 std::to_string(s.num_points()) + ",), got " + shape_of(a));
            if (kind == 'f') {
              auto f = float_rows(a, "channel values", s.num_points(), 0);
              auto &ch = s.float_channel(name);
              std::memcpy(ch.data(), f.data(), sizeof(float) * static_cast<std::size_t>(f.size()));
            } else if (kind == 'i' || kind == 'u' || kind == 'b') {
              auto iv = int_rows(kind == 'b' ? a.attr("astype")("int32") : a, "channel values", 0);
              auto &ch = s.int_channel(name);
              std::memcpy(ch.data(), iv.data(),
                          sizeof(int32_t) * static_cast<std::size_t>(iv.size()));
            } else {
              throw InvalidType("channel values must be float (float channel) or integer/bool "
                                "(int channel), got " +
                                dtype_of(a));
            }
          },
          py::arg("name"), py::arg("values"),
          "Sets a channel, creating it if missing: float dtypes make a float channel "
          "(interpolated by resampling), integer/bool dtypes an int32 channel (spawned and fused "
          "points take the larger value).")
      .def(
          "remove_channel",
          [](Surface &s, const std::string &name) {
            SurfaceClaim claim(s);
            s.remove_channel(name);
          },
          py::arg("name"))
      .def_property_readonly(
          "channels",
          [](const Surface &s) {
            SurfaceClaim claim(s);
            py::dict d;
            for (const auto &[name, ch] : s.float_channels())
              d[py::str(name)] = "float32";
            for (const auto &[name, ch] : s.int_channels())
              d[py::str(name)] = "int32";
            return d;
          },
          "{name: dtype} of the named channels.")
      .def(
          "step",
          [](Surface &s, int64_t n, int64_t max_points, py::object stop) {
            SurfaceClaim claim(s);
            if (n < 0)
              throw InvalidInput("step(n): n must be >= 0, got " + std::to_string(n));
            if (n > std::numeric_limits<int>::max())
              throw InvalidInput("step(n): n = " + std::to_string(n) + " is more than " +
                                 std::to_string(std::numeric_limits<int>::max()) +
                                 " steps; step in parts");
            if (!stop.is_none() && !PyCallable_Check(stop.ptr()))
              throw InvalidType("step(stop=...): stop must be a callable returning a bool "
                                "(e.g. threading.Event().is_set), got " +
                                std::string(py::str(py::type::of(stop).attr("__name__"))));
            StepLimits limits;
            limits.max_points = max_points;
            validate(limits);
            // Polled (with the GIL) between the substeps of a long step, so
            // Ctrl-C or `stop` undoes it rather than waiting for its end.
            bool interrupted = false;
            limits.stop = [&]() {
              py::gil_scoped_acquire gil;
              if (PyErr_CheckSignals() != 0) {
                interrupted = true;
                return true;
              }
              if (!stop.is_none() && py::bool_(stop()))
                return true;
              return false;
            };
            // One step at a time, so Ctrl-C stops a long call between steps
            // (the steps taken are kept).
            StepStats total;
            for (int64_t k = 0; k < n; ++k) {
              StepStats one; // step(1) polls `stop` first
              {
                py::gil_scoped_release release;
                one = s.step(1, limits);
              }
              total += one;
              if (one.steps == 0)
                break; // stopped and undone
            }
            if (interrupted)
              throw py::error_already_set();
            return total;
          },
          py::arg("n") = 1, py::arg("max_points") = kMaxPoints, py::arg("stop") = py::none(),
          "Advances n steps of dt (integrate with substeps, evolution control, resampling). "
          "Returns StepStats (its `steps` counts the steps taken).\n\n"
          "max_points: a step that would leave more points is refused with PointLimitError "
          "and changes nothing (estimated before it starts; a step that may come close is "
          "checked as it runs and undone).\n"
          "stop: a callable polled between steps and between the substeps of a long step "
          "(8 substeps or more); when it returns True, step() returns the steps completed "
          "and undoes the one under way.\n"
          "Ctrl-C (KeyboardInterrupt) stops the same way, keeping the steps completed.")
      .def(
          "check",
          [](const Surface &s, bool crossings) {
            SurfaceClaim claim(s);
            py::gil_scoped_release release;
            return check(s, crossings);
          },
          py::arg("crossings") = false,
          "Checks every invariant; raises InvariantError naming the first that fails, else "
          "returns a CheckReport. crossings=True also looks for triangles crossing each other "
          "(slower: about six steps' time).")
      .def(
          "measure",
          [](const Surface &s, bool crossings) {
            SurfaceClaim claim(s);
            py::gil_scoped_release release;
            return measure(s, crossings);
          },
          py::arg("crossings") = false, "The CheckReport without raising.")
      .def("__repr__", [](const Surface &s) {
        SurfaceClaim claim(s);
        return "<velogrow.Surface points=" + std::to_string(s.num_points()) +
               " edges=" + std::to_string(s.num_edges()) + " time=" + std::to_string(s.time()) +
               ">";
      });
}

} // namespace velogrow::py_bind
