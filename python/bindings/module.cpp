// velogrow._core: the module only wires the binding files together.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace velogrow::py_bind {
void bind_errors(py::module_ &m);
void bind_params(py::module_ &m);
void bind_surface(py::module_ &m);
void bind_surface_params(py::module_ &m);
void bind_io(py::module_ &m);
void bind_ops(py::module_ &m);
void bind_bake(py::module_ &m);
void bind_petri(py::module_ &m);
} // namespace velogrow::py_bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "velogrow native core";
  m.attr("__version__") = VELOGROW_VERSION;
  velogrow::py_bind::bind_errors(m);
  velogrow::py_bind::bind_params(m);
  velogrow::py_bind::bind_surface(m);
  velogrow::py_bind::bind_surface_params(m);
  velogrow::py_bind::bind_io(m);
  velogrow::py_bind::bind_ops(m);
  velogrow::py_bind::bind_bake(m);
  velogrow::py_bind::bind_petri(m);
}
