#include <pybind11/pybind11.h>

#include <cstring>

#include "velogrow/core/errors.hpp"
#include "velogrow/sim/growth_limit.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {
py::object make_error(py::module_ &m, const char *name, py::handle base, py::handle builtin,
                      const char *doc) {
  py::tuple bases = py::make_tuple(base, builtin);
  std::string qual = std::string("velogrow.") + name;
  py::object t = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc(qual.c_str(), doc, bases.ptr(), nullptr));
  m.attr(name) = t;
  return t;
}

// The translator cannot capture; it finds the classes on the module, held
// here (pybind11's idiom for translators) because the module's import name
// differs where it is bundled (the Blender add-on: <addon>.velogrow._core).
PYBIND11_CONSTINIT py::gil_safe_call_once_and_store<py::object> module_storage;

// Messages may quote bytes of a damaged file: bytes that are not UTF-8 are
// shown as \x escapes (PyErr_SetString would raise UnicodeDecodeError).
void raise(const char *type_name, const char *what) {
  py::object t = module_storage.get_stored().attr(type_name);
  py::object msg = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "backslashreplace"));
  if (!msg)
    return; // the decoder's own error (out of memory) stands
  PyErr_SetObject(t.ptr(), msg.ptr());
}
} // namespace

void bind_errors(py::module_ &m) {
  module_storage.call_once_and_store_result(
      [&m]() { return py::reinterpret_borrow<py::object>(m); });
  py::object base = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "velogrow.VelogrowError", "Base class of every error velogrow raises.", PyExc_Exception,
      nullptr));
  m.attr("VelogrowError") = base;
  make_error(m, "InvalidInputError", base, PyExc_ValueError,
             "A parameter, array or mesh is unusable (wrong shape, NaN, negative radius).");
  make_error(m, "PointLimitError", m.attr("InvalidInputError"), PyExc_ValueError,
             "A step would grow the surface past its max_points; nothing was changed.");
  make_error(m, "InvalidTypeError", base, PyExc_TypeError, "An array has the wrong dtype.");
  make_error(m, "FileFormatError", base, PyExc_ValueError,
             "A file is truncated, corrupted or not a velogrow file.");
  make_error(m, "FileIOError", base, PyExc_OSError, "A file could not be read or written.");
  make_error(m, "InvariantError", base, PyExc_RuntimeError,
             "A surface invariant does not hold (Surface.check).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const PointLimitExceeded &e) {
      raise("PointLimitError", e.what());
    } catch (const InvalidType &e) {
      raise("InvalidTypeError", e.what());
    } catch (const InvalidInput &e) {
      raise("InvalidInputError", e.what());
    } catch (const FormatError &e) {
      raise("FileFormatError", e.what());
    } catch (const IoError &e) {
      raise("FileIOError", e.what());
    } catch (const InvariantError &e) {
      raise("InvariantError", e.what());
    }
  });
}

} // namespace velogrow::py_bind
