// velogrow.Mesh and Surface.to_mesh: mirrors velogrow/bake/bake.hpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstring>
#include <memory>
#include <vector>

#include "claim.hpp"
#include "common.hpp"
#include "velogrow/bake/bake.hpp"
#include "velogrow/bake/mesh_export.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {

using MeshPtr = std::shared_ptr<BakedMesh>;

// A read-only (rows, cols) view into memory owned by the Mesh `owner`.
template <class Scalar>
py::array view(const Scalar *data, std::size_t rows, py::ssize_t cols, py::handle owner) {
  static Scalar dummy{};
  std::vector<py::ssize_t> shape = {static_cast<py::ssize_t>(rows)};
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(sizeof(Scalar) * cols)};
  if (cols > 1) {
    shape.push_back(cols);
    strides.push_back(sizeof(Scalar));
  }
  py::array out(py::dtype::of<Scalar>(), shape, strides, data ? data : &dummy, owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

py::dict stats_dict(const BakeStats &s) {
  py::dict d;
  d["method"] = s.method;
  d["vertices"] = s.topology.vertices;
  d["edges"] = s.topology.edges;
  d["faces"] = s.topology.faces;
  d["boundary_loops"] = s.topology.boundary_loops;
  d["components"] = s.topology.components;
  d["euler_characteristic"] = s.topology.euler;
  d["signed_volume"] = s.topology.signed_volume;
  d["selected_faces"] = s.selected_faces;
  d["repairs"] = s.repairs;
  d["removed_faces"] = s.removed_faces;
  d["flipped_faces"] = s.flipped_faces;
  d["filled_faces"] = s.filled_faces;
  d["non_edge_faces"] = s.non_edge_faces;
  d["faces_before_decimation"] = s.faces_before_decimation;
  d["decimation_rounds"] = s.decimation_rounds;
  d["locked_points"] = s.locked_points;
  d["decimation_undone"] = s.decimation_undone;
  d["self_intersections"] = s.self_intersections;
  d["time_ms"] = s.ms_total;
  d["select_ms"] = s.ms_select;
  d["build_ms"] = s.ms_build;
  d["decimate_ms"] = s.ms_decimate;
  return d;
}

// Pickling: the arrays of the mesh and its stats, rebuilt (and checked) by
// baked_mesh_from_arrays.
constexpr int kMeshStateVersion = 1;

template <class T, std::size_t K>
std::vector<std::array<T, K>> rows_of(const py::handle &obj, const char *what) {
  auto a = py::array::ensure(obj);
  const py::dtype want = py::dtype::of<T>();
  if (!a || a.dtype().kind() != want.kind() || a.dtype().itemsize() != want.itemsize() ||
      a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(K))
    throw InvalidInput(std::string("a pickled Mesh's ") + what + " must be an (n, " +
                       std::to_string(K) + ") " + py::str(py::dtype::of<T>()).cast<std::string>() +
                       " array");
  auto c = py::array_t<T, py::array::c_style>::ensure(a);
  std::vector<std::array<T, K>> out(static_cast<std::size_t>(c.shape(0)));
  if (!out.empty())
    std::memcpy(out.data(), c.data(), out.size() * sizeof(out[0]));
  return out;
}

BakeStats stats_from(const py::dict &d) {
  BakeStats s;
  const auto get = [&d](const char *key) {
    if (!d.contains(key))
      throw InvalidInput(std::string("a pickled Mesh's stats lack '") + key + "'");
    return d[key];
  };
  s.method = get("method").cast<std::string>();
  s.selected_faces = get("selected_faces").cast<int64_t>();
  s.repairs = get("repairs").cast<int64_t>();
  s.removed_faces = get("removed_faces").cast<int64_t>();
  s.flipped_faces = get("flipped_faces").cast<int64_t>();
  s.filled_faces = get("filled_faces").cast<int64_t>();
  s.non_edge_faces = get("non_edge_faces").cast<int64_t>();
  s.faces_before_decimation = get("faces_before_decimation").cast<int64_t>();
  s.decimation_rounds = get("decimation_rounds").cast<int>();
  s.locked_points = get("locked_points").cast<int64_t>();
  s.decimation_undone = get("decimation_undone").cast<bool>();
  s.self_intersections = get("self_intersections").cast<int64_t>();
  s.ms_total = get("time_ms").cast<double>();
  s.ms_select = get("select_ms").cast<double>();
  s.ms_build = get("build_ms").cast<double>();
  s.ms_decimate = get("decimate_ms").cast<double>();
  return s;
}

py::tuple mesh_state(py::object self) {
  const auto &b = self.cast<const BakedMesh &>();
  py::array_t<uint8_t> colors({static_cast<py::ssize_t>(b.mesh.n_vertices()), py::ssize_t{3}});
  uint8_t *dst = colors.mutable_data();
  for (auto v : b.mesh.vertices())
    for (int c = 0; c < 3; ++c)
      dst[3 * v.idx() + c] = b.mesh.color(v)[c];
  const auto copy = [&self](const char *name) {
    return py::array::ensure(self.attr(name)).attr("copy")();
  };
  return py::make_tuple(kMeshStateVersion, copy("vertices"), copy("normals"), copy("uvs"), colors,
                        self.attr("faces"), copy("point_indices"), stats_dict(b.stats));
}

MeshPtr mesh_from_state(const py::tuple &t) {
  if (t.size() != 8 || !py::isinstance<py::int_>(t[0]) || t[0].cast<int>() != kMeshStateVersion)
    throw InvalidInput("not a pickled velogrow.Mesh of this version (state version " +
                       std::to_string(kMeshStateVersion) + ", 8 fields)");
  const auto points = rows_of<float, 3>(t[1], "vertices");
  const auto normals = rows_of<float, 3>(t[2], "normals");
  const auto uvs = rows_of<float, 2>(t[3], "uvs");
  const auto colors = rows_of<uint8_t, 3>(t[4], "colors");
  const auto faces = rows_of<int32_t, 3>(t[5], "faces");
  const auto index =
      rows_of<int32_t, 1>(py::array::ensure(t[6]).attr("reshape")(-1, 1), "point_indices");
  std::vector<int32_t> point_index(index.size());
  for (std::size_t i = 0; i < index.size(); ++i)
    point_index[i] = index[i][0];
  if (!py::isinstance<py::dict>(t[7]))
    throw InvalidInput("a pickled Mesh's stats must be a dict");
  BakeStats stats;
  try {
    stats = stats_from(t[7].cast<py::dict>());
  } catch (const py::cast_error &) {
    throw InvalidInput("a pickled Mesh's stats hold a value of the wrong type");
  }
  return std::make_shared<BakedMesh>(
      baked_mesh_from_arrays(points, normals, uvs, colors, faces, point_index, stats));
}

MeshPtr to_mesh(const Surface &s, const std::string &method, const py::object &decimate,
                const std::string &normals, bool check_intersections) {
  SurfaceClaim claim(s);
  BakeOptions o;
  o.method = parse_bake_method(method);
  o.normals = parse_bake_normals(normals);
  o.check_self_intersections = check_intersections;
  if (!decimate.is_none()) {
    if (is_bool(decimate))
      throw InvalidType("decimate must be None, an int (target faces) or a float (max error), "
                        "got bool");
    if (const auto faces = integer_of(decimate, "decimate target faces")) {
      if (*faces <= 0)
        throw InvalidInput("decimate target faces must be > 0, got " + std::to_string(*faces));
      o.target_faces = *faces;
    } else if (const auto err = real_of(decimate)) {
      if (!(*err > 0.0))
        throw InvalidInput("decimate max error must be > 0, got " + std::to_string(*err));
      o.max_error = *err;
    } else {
      throw InvalidType("decimate must be None, an int (target faces) or a float (max error), "
                        "got " +
                        py::str(py::type::of(decimate)).cast<std::string>());
    }
  }
  py::gil_scoped_release release;
  return std::make_shared<BakedMesh>(bake(s, o));
}

} // namespace

void bind_bake(py::module_ &m) {
  py::class_<BakedMesh, MeshPtr>(m, "Mesh", R"doc(
A baked triangle mesh (Surface.to_mesh). Vertices are surface points
(point_indices says which; the identity unless decimated); faces are
counter-clockwise seen from outside. Array attributes are read-only views
or copies of the mesh and stay valid while any of them is alive.
)doc")
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            const auto &b = self.cast<const BakedMesh &>();
            return view(reinterpret_cast<const float *>(b.mesh.points()), b.mesh.n_vertices(), 3,
                        self);
          },
          "(V, 3) float32 positions (read-only view).")
      .def_property_readonly(
          "normals",
          [](py::object self) {
            const auto &b = self.cast<const BakedMesh &>();
            return view(reinterpret_cast<const float *>(b.mesh.vertex_normals()),
                        b.mesh.n_vertices(), 3, self);
          },
          "(V, 3) float32 unit normals (read-only view).")
      .def_property_readonly(
          "uvs",
          [](py::object self) {
            const auto &b = self.cast<const BakedMesh &>();
            return view(reinterpret_cast<const float *>(b.mesh.texcoords2D()), b.mesh.n_vertices(),
                        2, self);
          },
          "(V, 2) float32 texture coordinates (read-only view).")
      .def_property_readonly(
          "colors",
          [](const BakedMesh &b) {
            py::array_t<float> out({static_cast<py::ssize_t>(b.mesh.n_vertices()), py::ssize_t{3}});
            float *dst = out.mutable_data();
            for (auto v : b.mesh.vertices())
              for (int c = 0; c < 3; ++c)
                dst[3 * v.idx() + c] = b.mesh.color(v)[c] / 255.0f;
            return out;
          },
          "(V, 3) float32 colors in [0, 1] (a copy; stored as bytes, as files hold them).")
      .def_property_readonly(
          "faces",
          [](const BakedMesh &b) {
            const auto f = b.face_list();
            py::array_t<int32_t> out({static_cast<py::ssize_t>(f.size()), py::ssize_t{3}});
            if (!f.empty())
              std::memcpy(out.mutable_data(), f.data(), f.size() * sizeof(f[0]));
            return out;
          },
          "(F, 3) int32 vertex indices (a copy).")
      .def_property_readonly(
          "point_indices",
          [](py::object self) {
            const auto &b = self.cast<const BakedMesh &>();
            return view(b.point_index.data(), b.point_index.size(), 1, self);
          },
          "(V,) int32 surface point of each vertex (read-only view).")
      .def_property_readonly(
          "stats", [](const BakedMesh &b) { return stats_dict(b.stats); },
          "Figures of the bake: faces, boundary_loops, euler_characteristic, repairs (and their "
          "kinds), non_edge_faces, decimation fields, time_ms, ...")
      .def(
          "save",
          [](const BakedMesh &b, const py::handle &path) {
            const std::string p = path_of(path);
            py::gil_scoped_release release;
            save_mesh(b, p);
          },
          py::arg("path"),
          "Writes .obj, .ply, .off or .stl (by extension), with normals, colors and uvs where the "
          "format holds them. Raises InvalidInputError for another extension, FileIOError when "
          "the file cannot be written.")
      .def(py::pickle(&mesh_state, &mesh_from_state))
      .def("__repr__", [](const BakedMesh &b) {
        return "<velogrow.Mesh vertices=" + std::to_string(b.mesh.n_vertices()) +
               " faces=" + std::to_string(b.mesh.n_faces()) + " method=" + b.stats.method + ">";
      });

  auto cls = py::reinterpret_borrow<py::object>(m.attr("Surface"));
  cls.attr("to_mesh") =
      py::cpp_function(&to_mesh, py::is_method(cls), py::arg("method") = "triangulation",
                       py::arg("decimate") = py::none(), py::arg("normals") = "points",
                       py::arg("check_intersections") = false,
                       R"doc(Bakes the surface into a watertight triangle mesh (velogrow.Mesh).

method: "triangulation" (the surface's own triangles, default) or "outermost"
(the thesis' rule, repaired; stats count the repairs).
decimate: None, an int (target face count) or a float (largest distance a
removed point may be from the result). Decimation keeps the mesh manifold,
its topology, and free of self-intersections.
normals: "points" (the points' normals) or "faces" (recomputed).
check_intersections: also count self-intersecting face pairs into stats.
Raises InvalidInputError for an empty surface or one whose invariants fail.)doc");
}

} // namespace velogrow::py_bind
