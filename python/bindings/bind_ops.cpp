// velogrow._core._ops: the deformation operators (velogrow/ops/*.hpp). The
// Python facade velogrow.ops turns channel names and selections into masks
// and documents the keywords; these wrappers only convert arguments.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "claim.hpp"
#include "common.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/ops/crack.hpp"
#include "velogrow/ops/crater.hpp"
#include "velogrow/ops/gaussian.hpp"
#include "velogrow/ops/gravity.hpp"
#include "velogrow/ops/roughen.hpp"
#include "velogrow/ops/select.hpp"
#include "velogrow/ops/support.hpp"
#include "velogrow/ops/thorn.hpp"
#include "velogrow/ops/twist.hpp"
#include "velogrow/ops/velocity.hpp"
#include "velogrow/ops/voronoi.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {

glm::vec3 vec3_of(const py::handle &obj, const char *what) {
  auto f = float_rows(obj, what, 3, 0);
  return {f.data()[0], f.data()[1], f.data()[2]};
}

Center center_of(const py::handle &obj) {
  if (is_bool(obj))
    throw InvalidType("center must be a point index or an (x, y, z) position, got a bool");
  if (const auto v = integer_of(obj, "center index")) {
    if (*v < INT32_MIN || *v > INT32_MAX)
      throw InvalidInput("center index " + std::to_string(*v) + " is out of range");
    return static_cast<int32_t>(*v);
  }
  if (real_of(obj)) // 3.0 is neither; it read "must have shape (3,), got ()"
    throw InvalidType("center must be a point index (an int) or an (x, y, z) position, got " +
                      py::repr(obj).cast<std::string>());
  return vec3_of(obj, "center");
}

Mask mask_of(const Surface &s, const py::object &obj) {
  if (obj.is_none())
    return {};
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != s.num_points())
    throw InvalidInput("mask must be a (" + std::to_string(s.num_points()) +
                       ",) boolean array, got " + (a ? shape_of(a) : std::string("non-array")));
  auto b = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(
      a.attr("astype")("bool"));
  return Mask(b.data(), b.data() + b.size());
}

py::array_t<bool> bools(const Mask &m) {
  py::array_t<bool> out(static_cast<py::ssize_t>(m.size()));
  for (std::size_t i = 0; i < m.size(); ++i)
    out.mutable_data()[i] = m[i] != 0;
  return out;
}

template <class T> py::array_t<T> array_of(const std::vector<T> &v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  if (!v.empty())
    std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(T));
  return out;
}

py::array_t<float> points_of(const std::vector<glm::vec3> &v) {
  py::array_t<float> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  if (!v.empty())
    std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(glm::vec3));
  return out;
}

Falloff falloff_of(const std::string &shape, const py::object &origin, const py::object &axis,
                   float radius) {
  Falloff f;
  f.shape = falloff_from_string(shape);
  if (!origin.is_none())
    f.origin = vec3_of(origin, "falloff origin");
  if (!axis.is_none()) {
    f.axis = vec3_of(axis, "falloff axis");
    // Inside, a zero axis means a falloff around a point (axis=None here).
    if (f.axis == glm::vec3(0.0f))
      throw InvalidInput("falloff axis must not be zero; pass axis=None for a falloff around "
                         "the origin point");
  }
  f.radius = radius;
  return f;
}

} // namespace

void bind_ops(py::module_ &root) {
  py::module_ m = root.def_submodule("_ops", "Deformation operators (use velogrow.ops).");
  using py::arg;

  m.def("resolve_center", [](const Surface &s, const py::object &c) {
    SurfaceClaim claim(s);
    return resolve_center(s, center_of(c));
  });
  // --- selections ---------------------------------------------------------
  m.def("select_plane_radius",
        [](const Surface &s, const py::object &c, float radius, float depth, const py::object &w) {
          SurfaceClaim claim(s);
          return bools(select_plane_radius(s, center_of(c), {radius, depth}, mask_of(s, w)));
        });
  m.def("select_reach", [](const Surface &s, const py::object &c, float d, const py::object &w) {
    SurfaceClaim claim(s);
    return bools(select_reach(s, center_of(c), d, mask_of(s, w)));
  });
  m.def("select_half_space", [](const Surface &s, const py::object &o, const py::object &n,
                                const py::object &w) {
    SurfaceClaim claim(s);
    return bools(select_half_space(s, vec3_of(o, "origin"), vec3_of(n, "normal"), mask_of(s, w)));
  });
  m.def("select_height_band",
        [](const Surface &s, float lo, float hi, const py::object &axis, const py::object &w) {
          SurfaceClaim claim(s);
          return bools(select_height_band(s, lo, hi, vec3_of(axis, "axis"), mask_of(s, w)));
        });
  m.def("select_label",
        [](const Surface &s, const std::string &ch, int32_t label, const py::object &w) {
          SurfaceClaim claim(s);
          return bools(select_label(s, ch, label, mask_of(s, w)));
        });
  m.def("select_weight",
        [](const Surface &s, const std::string &ch, float lo, float hi, const py::object &w) {
          SurfaceClaim claim(s);
          return bools(select_weight(s, ch, lo, hi, mask_of(s, w)));
        });
  m.def("mask_from_channel", [](const Surface &s, const std::string &ch) {
    SurfaceClaim claim(s);
    return bools(mask_from_channel(s, ch));
  });
  m.def("write_mask", [](Surface &s, const std::string &ch, const py::object &mask) {
    SurfaceClaim claim(s);
    write_mask(s, ch, mask_of(s, mask));
  });

  // --- velocity operators -------------------------------------------------
  m.def("inflate", [](Surface &s, float speed, const py::object &mask, const std::string &blend) {
    SurfaceClaim claim(s);
    inflate(s, speed, mask_of(s, mask), blend_from_string(blend));
  });
  m.def("pull", [](Surface &s, const py::object &dir, float speed, const std::string &falloff,
                   const py::object &origin, const py::object &axis, float radius,
                   const py::object &mask, const std::string &blend) {
    SurfaceClaim claim(s);
    pull(s, vec3_of(dir, "direction"), speed, falloff_of(falloff, origin, axis, radius),
         mask_of(s, mask), blend_from_string(blend));
  });
  m.def("radial", [](Surface &s, const py::object &origin, const py::object &axis, float speed,
                     const std::string &falloff, float radius, const py::object &mask,
                     const std::string &blend) {
    SurfaceClaim claim(s);
    const glm::vec3 o = vec3_of(origin, "origin"), a = vec3_of(axis, "axis");
    Falloff f;
    f.shape = falloff_from_string(falloff);
    f.origin = o;
    f.axis = a;
    f.radius = radius;
    radial(s, o, a, speed, f, mask_of(s, mask), blend_from_string(blend));
  });
  m.def("erase", [](Surface &s, const py::object &mask) {
    SurfaceClaim claim(s);
    erase_velocities(s, mask_of(s, mask));
  });
  m.def("color_by_speed", [](Surface &s, float max_speed, const py::object &lo,
                             const py::object &hi, const py::object &mask) {
    SurfaceClaim claim(s);
    color_by_speed(s, max_speed, vec3_of(lo, "low"), vec3_of(hi, "high"), mask_of(s, mask));
  });
  m.def("paint_color", [](Surface &s, const py::object &color, const py::object &mask) {
    SurfaceClaim claim(s);
    paint_color(s, vec3_of(color, "color"), mask_of(s, mask));
  });
  m.def("paint_channel", [](Surface &s, const std::string &ch, float value, const py::object &mask,
                            const std::string &blend) {
    SurfaceClaim claim(s);
    paint_channel(s, ch, value, mask_of(s, mask), blend_from_string(blend));
  });
  m.def("gaussian", [](Surface &s, const py::object &c, float sigma, float distance, float scale,
                       const py::object &mask, const std::string &blend) {
    SurfaceClaim claim(s);
    GaussianParams p{sigma, distance, scale, blend_from_string(blend)};
    return array_of(scaled_unitary_gaussian(s, center_of(c), p, mask_of(s, mask)));
  });

  // --- active operators ---------------------------------------------------
  m.def("active_names", &active_names);
  m.def("detach", [](Surface &s, const std::string &name) {
    SurfaceClaim claim(s);
    detach_active(s, name);
  });
  m.def("gravity",
        [](Surface &s, const py::object &origin, const py::object &axis,
           const py::object &direction, float strength, float duration, const py::object &mask) {
          SurfaceClaim claim(s);
          GravityParams p;
          p.axis_origin = vec3_of(origin, "axis_origin");
          p.axis = vec3_of(axis, "axis");
          p.direction = vec3_of(direction, "direction");
          p.strength = strength;
          p.duration = duration;
          return gravity(s, p, mask_of(s, mask));
        });
  m.def("twist", [](Surface &s, const py::object &pivot, const py::object &axis,
                    float angular_speed, float angle, const py::object &mask) {
    SurfaceClaim claim(s);
    TwistParams p;
    p.pivot = vec3_of(pivot, "pivot");
    p.axis = vec3_of(axis, "axis");
    p.angular_speed = angular_speed;
    p.angle = angle;
    return twist(s, p, mask_of(s, mask));
  });

  // --- combined operators -------------------------------------------------
  m.def("thorn", [](Surface &s, const py::object &c, float radius, float thinness, float scale,
                    const py::object &trend, float trend_strength, float duration, bool stop_at_end,
                    const py::object &mask, const std::string &blend) {
    SurfaceClaim claim(s);
    ThornParams p;
    p.radius = radius;
    p.thinness = thinness;
    p.scale = scale;
    if (!trend.is_none()) {
      p.trend = vec3_of(trend, "trend");
      require_direction("trend", p.trend);
    }
    p.trend_strength = trend_strength;
    p.duration = duration;
    p.stop_at_end = stop_at_end;
    p.blend = blend_from_string(blend);
    const ThornResult r = thorn(s, center_of(c), p, mask_of(s, mask));
    return py::make_tuple(array_of(r.base), r.active);
  });
  m.def("crater", [](Surface &s, const py::object &c, float radius, float radius_variation,
                     int32_t base_segments, int32_t peaks, float peak_height, float peak_asymmetry,
                     float peak_radius, float depth, uint64_t seed, const py::object &mask,
                     const std::string &blend) {
    SurfaceClaim claim(s);
    CraterParams p{radius,      radius_variation,        base_segments, peaks,
                   peak_height, peak_asymmetry,          peak_radius,   depth,
                   seed,        blend_from_string(blend)};
    const CraterResult r = crater(s, center_of(c), p, mask_of(s, mask));
    return py::make_tuple(array_of(r.points), points_of(r.peak_centres), array_of(r.outline));
  });
  m.def("roughen",
        [](Surface &s, int32_t regions, int32_t multiplier, float height, int32_t octaves,
           int32_t iterations, uint64_t seed, const py::object &mask, const std::string &blend) {
          SurfaceClaim claim(s);
          RoughenParams p{
              regions, multiplier, height, octaves, iterations, seed, blend_from_string(blend)};
          const RoughenResult r = roughen(s, p, mask_of(s, mask));
          py::list oct, lab;
          for (const auto &o : r.octaves)
            oct.append(array_of(o));
          for (const auto &l : r.labels)
            lab.append(array_of(l));
          return py::make_tuple(oct, lab);
        });
  m.def("crack", [](Surface &s, const py::object &c, float threshold, float radius,
                    int32_t max_width, float speed, uint64_t seed, const py::object &mask,
                    const std::string &blend) {
    SurfaceClaim claim(s);
    CrackParams p{threshold, radius, max_width, speed, seed, blend_from_string(blend)};
    const CrackResult r = crack(s, center_of(c), p, mask_of(s, mask));
    return py::make_tuple(array_of(r.path), bools(r.selected), array_of(r.width), r.tree_points);
  });
  m.def("voronoi_regions",
        [](Surface &s, int32_t mm, int32_t iterations, uint64_t seed, const py::object &mask,
           const std::string &channel, const std::string &border_channel) {
          SurfaceClaim claim(s);
          VoronoiParams p{mm, iterations, seed};
          const VoronoiResult r = voronoi_regions(s, p, mask_of(s, mask), channel, border_channel);
          return py::make_tuple(array_of(r.labels), points_of(r.centroids),
                                array_of(r.center_points), array_of(r.shifts), bools(r.border));
        });
}

} // namespace velogrow::py_bind
