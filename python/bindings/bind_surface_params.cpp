// Surface.params as a live view, so `s.params.dt = 0.05` changes the surface.
//
// Returning a Params by value made that line change a temporary copy and
// nothing else: the surface went on stepping at the old dt, silently. The
// view reads and writes the surface's own parameters, one field at a time,
// validated like `s.params = p` (an invalid field raises and changes nothing).
// A view converts to a Params wherever one is expected (Surface.sphere(...,
// params=s.params), vg.Params(s.params)), and copies and pickles as one.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>

#include <pybind11/pybind11.h>

#include "claim.hpp"
#include "velogrow/core/errors.hpp"
#include "velogrow/core/params.hpp"
#include "velogrow/surface/surface.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {

/// The parameters of one Python Surface object (kept alive by the view).
struct SurfaceParamsView {
  py::object surface;

  Params get() const {
    const Surface &s = surface.cast<const Surface &>();
    SurfaceClaim claim(s);
    return s.params();
  }
};

template <typename T, T Params::*Field>
void add_field(py::class_<SurfaceParamsView> &c, const char *name) {
  // An int field takes any int64 and names itself when it does not fit (a
  // value past int32 got pybind11's list of signatures).
  using Arg = std::conditional_t<std::is_same_v<T, int>, int64_t, T>;
  c.def_property(
      name, [](const SurfaceParamsView &v) { return v.get().*Field; },
      [name](const SurfaceParamsView &v, Arg value) {
        if constexpr (std::is_same_v<T, int>) {
          if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
            throw InvalidInput("Params." + std::string(name) + " = " + std::to_string(value) +
                               " is out of range");
        }
        Surface &s = v.surface.cast<Surface &>();
        SurfaceClaim claim(s);
        Params p = s.params();
        p.*Field = static_cast<T>(value);
        try {
          s.set_params(p);
        } catch (const InvalidInput &e) {
          // r_min and r_max are validated against each other.
          const std::string_view field(name);
          if (field != "r_min" && field != "r_max")
            throw;
          throw InvalidInput(std::string(e.what()) +
                             "; to change r_min and r_max together, assign a whole Params: "
                             "s.params = vg.Params(r_min=..., r_max=...) or "
                             "vg.Params.for_spacing(...)");
        }
      });
}

} // namespace

void bind_surface_params(py::module_ &m) {
  py::class_<SurfaceParamsView> c(
      m, "SurfaceParams",
      "A surface's parameters, live: reading a field reads the surface's, setting one changes the "
      "surface's at once (validated). copy() gives a detached Params.");
  add_field<float, &Params::r_min>(c, "r_min");
  add_field<float, &Params::r_max>(c, "r_max");
  add_field<float, &Params::dt>(c, "dt");
  add_field<float, &Params::cell_size>(c, "cell_size");
  add_field<float, &Params::substep_fraction>(c, "substep_fraction");
  add_field<float, &Params::relax>(c, "relax");
  add_field<bool, &Params::face_normals>(c, "face_normals");
  add_field<int, &Params::threads>(c, "threads");
  add_field<float, &Params::reorder_fraction>(c, "reorder_fraction");
  c.def("copy", &SurfaceParamsView::get, "The current values as a detached Params.")
      .def("__copy__", &SurfaceParamsView::get)
      .def(
          "__deepcopy__", [](const SurfaceParamsView &v, const py::dict &) { return v.get(); },
          py::arg("memo"))
      // Pickles as the Params it holds now: a view of a surface in another
      // process would mean nothing.
      .def("__reduce__",
           [](const SurfaceParamsView &v) {
             return py::make_tuple(py::module_::import("copy").attr("copy"),
                                   py::make_tuple(py::cast(v.get())));
           })
      .def("__eq__", [](const SurfaceParamsView &v,
                        const py::object &o) { return py::cast(v.get()).equal(o); })
      .def("__repr__", [](const SurfaceParamsView &v) {
        return "SurfaceParams" + py::repr(py::cast(v.get())).cast<std::string>().substr(6);
      });

  // Wherever a Params is taken (Surface.params = ..., Surface.sphere(params=...)).
  py::class_<Params> params = py::reinterpret_borrow<py::class_<Params>>(m.attr("Params"));
  params.def(py::init([](const SurfaceParamsView &v) { return v.get(); }), py::arg("params"),
             "A detached copy of a surface's parameters.");
  py::implicitly_convertible<SurfaceParamsView, Params>();

  py::class_<Surface> surface = py::reinterpret_borrow<py::class_<Surface>>(m.attr("Surface"));
  surface.def_property(
      "params", [](py::object self) { return SurfaceParamsView{std::move(self)}; },
      [](Surface &s, const Params &p) {
        SurfaceClaim claim(s);
        s.set_params(p);
      },
      "The surface's parameters as a live SurfaceParams: s.params.dt = 0.05 changes them (one "
      "field, validated); s.params = vg.Params(...) sets them all.");
}

} // namespace velogrow::py_bind
