#pragma once
// Array conversion shared by the binding files: zero-copy read-only views of
// core buffers, and validated copies of incoming numpy arrays.
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "velogrow/core/array.hpp"
#include "velogrow/core/errors.hpp"

namespace velogrow::py_bind {

namespace py = pybind11;

inline std::string shape_of(const py::array &a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d)
    s << (d ? ", " : "") << a.shape(d);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

inline std::string dtype_of(const py::array &a) {
  return py::str(a.dtype()).cast<std::string>();
}

/// A file path from a str, bytes or os.PathLike, as the bytes the OS gets
/// (os.fsencode). Throws InvalidInput for an embedded NUL, where the OS
/// would cut the name short (and write to another file).
inline std::string path_of(const py::handle &path) {
  const std::string p = py::module_::import("os").attr("fsencode")(path).cast<py::bytes>();
  if (p.find('\0') != std::string::npos)
    throw InvalidInput("the path " + py::repr(path).cast<std::string>() +
                       " contains a NUL character");
  return p;
}

/// Whether obj is a bool: Python's or NumPy's (a 0-d bool array too).
inline bool is_bool(const py::handle &obj) {
  if (py::isinstance<py::bool_>(obj))
    return true;
  if (py::isinstance<py::int_>(obj) || py::isinstance<py::float_>(obj))
    return false;
  py::array a = py::array::ensure(obj);
  return a && a.ndim() == 0 && a.dtype().kind() == 'b';
}

/// obj as an integer when it is one -- a Python int, a NumPy integer
/// scalar or a 0-d integer array, not a bool -- else nullopt. Throws
/// InvalidInput naming `what` for a value outside int64.
inline std::optional<int64_t> integer_of(const py::handle &obj, const char *what) {
  if (is_bool(obj) || py::isinstance<py::float_>(obj))
    return std::nullopt;
  py::object value;
  if (py::isinstance<py::int_>(obj)) {
    value = py::reinterpret_borrow<py::object>(obj);
  } else {
    py::array a = py::array::ensure(obj);
    if (!a) {
      PyErr_Clear();
      return std::nullopt;
    }
    if (a.ndim() != 0 || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
      return std::nullopt;
    value = a.attr("item")();
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (overflow)
    throw InvalidInput(std::string(what) + " " + py::str(value).cast<std::string>() +
                       " is out of range");
  return static_cast<int64_t>(v);
}

/// As integer_of, for a real number (a Python or NumPy float or integer, or
/// a 0-d real array).
inline std::optional<double> real_of(const py::handle &obj) {
  if (is_bool(obj))
    return std::nullopt;
  if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj))
    return obj.cast<double>();
  py::array a = py::array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    return std::nullopt;
  }
  const char kind = a.dtype().kind();
  if (a.ndim() != 0 || (kind != 'f' && kind != 'i' && kind != 'u'))
    return std::nullopt;
  return a.attr("item")().cast<double>();
}

/// A read-only numpy view of `n` rows of `cols` scalars, sharing the core
/// block (kept alive by the view, so it stays valid after the surface grows).
template <class Elem, class Scalar>
py::array view_of(const Array<Elem> &arr, std::size_t n, py::ssize_t cols) {
  auto *keep = new std::shared_ptr<Elem[]>(arr.storage());
  py::capsule owner(keep, [](void *p) { delete static_cast<std::shared_ptr<Elem[]> *>(p); });
  std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(n)};
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(sizeof(Scalar) * cols)};
  if (cols > 1) {
    shape.push_back(cols);
    strides.push_back(sizeof(Scalar));
  }
  static Scalar dummy{};
  const Scalar *ptr = arr.data() ? reinterpret_cast<const Scalar *>(arr.data()) : &dummy;
  py::array out(py::dtype::of<Scalar>(), shape, strides, ptr, owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

/// Validates `obj` as a real-valued array of shape (rows, cols) (or (rows,)
/// when cols == 0) and returns it as C-contiguous float32. Throws
/// InvalidType for non-numeric dtypes, InvalidInput for a wrong shape or
/// non-finite values; messages name the shape or index received.
inline py::array_t<float, py::array::c_style> float_rows(const py::handle &obj, const char *what,
                                                         py::ssize_t rows, py::ssize_t cols) {
  py::array a = py::array::ensure(obj);
  if (!a)
    throw InvalidType(std::string(what) +
                      " must be a numpy array (or array-like) of numbers, got " +
                      py::str(py::type::of(obj)).cast<std::string>());
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw InvalidType(std::string(what) +
                      " must have a real numeric dtype (float32 preferred), got " + dtype_of(a));
  const bool shape_ok =
      cols == 0 ? (a.ndim() == 1 && (rows < 0 || a.shape(0) == rows))
                : (a.ndim() == 2 && a.shape(1) == cols && (rows < 0 || a.shape(0) == rows));
  if (!shape_ok) {
    std::ostringstream s;
    s << what << " must have shape (";
    if (rows < 0)
      s << "N";
    else
      s << rows;
    if (cols)
      s << ", " << cols << ")";
    else
      s << ",)";
    s << ", got " << shape_of(a);
    if (cols && a.ndim() == 1 && a.shape(0) % cols == 0)
      s << " (reshape a flat array with .reshape(-1, " << cols << "))";
    throw InvalidInput(s.str());
  }
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  const float *p = f.data();
  const py::ssize_t total = f.size();
  for (py::ssize_t k = 0; k < total; ++k)
    if (!std::isfinite(p[k])) {
      std::ostringstream s;
      s << what << " contains a non-finite value (" << p[k] << ") at row " << (cols ? k / cols : k);
      throw InvalidInput(s.str());
    }
  return f;
}

/// As float_rows, for integer index arrays (int32 result).
inline py::array_t<int32_t, py::array::c_style> int_rows(const py::handle &obj, const char *what,
                                                         py::ssize_t cols) {
  py::array a = py::array::ensure(obj);
  if (!a)
    throw InvalidType(std::string(what) + " must be an integer array, got " +
                      py::str(py::type::of(obj)).cast<std::string>());
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw InvalidType(std::string(what) + " must have an integer dtype, got " + dtype_of(a));
  if ((cols == 0 && a.ndim() != 1) || (cols > 0 && (a.ndim() != 2 || a.shape(1) != cols)))
    throw InvalidInput(std::string(what) + " must have shape " +
                       (cols ? "(N, " + std::to_string(cols) + ")" : std::string("(N,)")) +
                       ", got " + shape_of(a));
  if (kind == 'u') {
    // Unsigned 64-bit values past INT64_MAX would wrap negative below.
    auto u = py::array_t<uint64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    for (py::ssize_t k = 0; k < u.size(); ++k)
      if (u.data()[k] > static_cast<uint64_t>(INT32_MAX))
        throw InvalidInput(std::string(what) + " value " + std::to_string(u.data()[k]) +
                           " does not fit in int32");
  }
  auto wide = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  py::array_t<int32_t, py::array::c_style> out(wide.request().shape);
  const int64_t *src = wide.data();
  int32_t *dst = out.mutable_data();
  for (py::ssize_t k = 0; k < wide.size(); ++k) {
    if (src[k] < INT32_MIN || src[k] > INT32_MAX)
      throw InvalidInput(std::string(what) + " value " + std::to_string(src[k]) +
                         " does not fit in int32");
    dst[k] = static_cast<int32_t>(src[k]);
  }
  return out;
}

} // namespace velogrow::py_bind
