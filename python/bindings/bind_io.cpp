#include <pybind11/pybind11.h>

#include "claim.hpp"
#include "common.hpp"

#include "velogrow/io/binary_format.hpp"
#include "velogrow/io/surface_file.hpp"
#include "velogrow/io/text_format.hpp"
#include "velogrow/surface/surface.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

void bind_io(py::module_ &m) {
  auto cls = py::reinterpret_borrow<py::object>(m.attr("Surface"));
  cls.attr("save") = py::cpp_function(
      [](const Surface &s, const py::handle &path) {
        SurfaceClaim claim(s);
        const std::string p = path_of(path);
        py::gil_scoped_release release;
        save_surface(s, p);
      },
      py::is_method(cls), py::arg("path"),
      "Saves the surface state: binary by default, text for a .txt or .vgt suffix. Written to a "
      "temporary file and renamed, so a failed save keeps the previous file.");
  cls.attr("load") = py::staticmethod(py::cpp_function(
      [](const py::handle &path) {
        const std::string p = path_of(path);
        py::gil_scoped_release release;
        return load_surface(p);
      },
      py::arg("path"), "Loads a surface saved by Surface.save (binary or text)."));
  cls.attr("to_bytes") = py::cpp_function(
      [](const Surface &s) {
        SurfaceClaim claim(s);
        return py::bytes(serialize_binary(s));
      },
      py::is_method(cls), "The binary file format as bytes.");
  cls.attr("from_bytes") = py::staticmethod(py::cpp_function(
      [](const py::bytes &b) {
        std::string_view v = b;
        return deserialize_binary(v, "bytes");
      },
      py::arg("data"), "A surface from Surface.to_bytes() output."));
}

} // namespace velogrow::py_bind
