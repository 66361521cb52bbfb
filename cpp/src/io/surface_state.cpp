#include "velogrow/io/surface_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"
#include "velogrow/core/utf8.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/surface/check.hpp"

namespace velogrow {

namespace {

std::string pt(int32_t i) {
  return "point " + std::to_string(i);
}

template <int N> bool finite(const glm::vec<N, float> &v) {
  for (int c = 0; c < N; ++c)
    if (!std::isfinite(v[c]))
      return false;
  return true;
}

template <int N> std::string show(const glm::vec<N, float> &v) {
  std::string s = "(";
  for (int c = 0; c < N; ++c)
    s += (c ? ", " : "") + exact_number(v[c]);
  return s + ")";
}

template <class A> std::string check_attribute(const A &arr, std::size_t n, const char *what) {
  if (arr.size() != n)
    return std::string(what) + " array has " + std::to_string(arr.size()) + " entries for " +
           std::to_string(n) + " points";
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(arr[i]))
      return pt(static_cast<int32_t>(i)) + " has a non-finite " + what + " " + show(arr[i]);
  return {};
}

std::string check_name(const std::string &name, const char *kind) {
  if (name.empty())
    return std::string("a ") + kind + " channel has an empty name";
  if (name.size() > kMaxChannelNameLength)
    return std::string(kind) + " channel name of " + std::to_string(name.size()) +
           " bytes is longer than " + std::to_string(kMaxChannelNameLength);
  if (!is_utf8(name))
    return std::string("a ") + kind + " channel name is not UTF-8 text";
  return {};
}

} // namespace

std::string find_state_defect(const Surface &s) {
  try {
    s.params().validate();
  } catch (const InvalidInput &e) {
    return std::string("invalid parameters: ") + e.what();
  }
  if (!std::isfinite(s.time()))
    return "time = " + exact_number(s.time()) + " is not finite";
  if (s.steps_done() < 0)
    return "steps_done = " + std::to_string(s.steps_done()) + " is negative";
  // Far more than any growth takes, and room to count on (2^63 - 1 overflowed
  // on the next step).
  if (s.steps_done() > kMaxStepsDone)
    return "steps_done = " + std::to_string(s.steps_done()) + " is more than " +
           std::to_string(kMaxStepsDone);
  if (s.initial_components() < 0)
    return "initial_components = " + std::to_string(s.initial_components()) + " is negative";
  if (s.appended_since_reorder() < 0)
    return "appended_since_reorder = " + std::to_string(s.appended_since_reorder()) +
           " is negative";

  const int32_t n = s.num_points();
  const auto un = static_cast<std::size_t>(n);
  for (auto msg :
       {check_attribute(s.positions(), un, "position"), check_attribute(s.normals(), un, "normal"),
        check_attribute(s.velocities(), un, "velocity"), check_attribute(s.colors(), un, "color"),
        check_attribute(s.uvs(), un, "uv")})
    if (!msg.empty())
      return msg;
  // Relaxation projects onto the tangent plane with the normal, so a normal
  // far from unit length would move points without bound.
  for (int32_t i = 0; i < n; ++i)
    if (const float l = glm::length(s.normals()[i]); !(std::abs(l - 1.0f) <= kUnitNormalTolerance))
      return pt(i) + " has a normal of length " + exact_number(l) + " " + show(s.normals()[i]) +
             "; normals must be unit vectors";

  // Pass 1: everything about one ring that needs no other ring.
  for (int32_t i = 0; i < n; ++i) {
    if (s.is_dead(i))
      return pt(i) + " is marked dead (compact() the surface first)";
    const int v = s.valence(i);
    if (v > kMaxValence)
      return pt(i) + " has valence " + std::to_string(v) + ", more than the maximum " +
             std::to_string(kMaxValence);
    const int need = s.is_boundary(i) ? 2 : 3;
    if (v < need)
      return pt(i) + " has valence " + std::to_string(v) + ", less than the " +
             std::to_string(need) + " a" + (s.is_boundary(i) ? " boundary" : "n interior") +
             " point needs";
    const auto r = s.ring(i);
    for (int k = 0; k < v; ++k) {
      const int32_t j = r[k];
      if (j < 0 || j >= n)
        return "ring of " + pt(i) + " has out-of-range index " + std::to_string(j) +
               " (there are " + std::to_string(n) + " points)";
      if (j == i)
        return "ring of " + pt(i) + " lists the point itself";
      for (int m = 0; m < k; ++m)
        if (r[m] == j)
          return "ring of " + pt(i) + " lists point " + std::to_string(j) + " twice";
    }
  }
  // Pass 2: agreement between neighbouring rings.
  for (int32_t i = 0; i < n; ++i) {
    const auto r = s.ring(i);
    for (int32_t j : r)
      if (!s.has_edge(j, i))
        return "asymmetric ring: " + pt(i) + " lists " + std::to_string(j) +
               " as a neighbour but " + pt(j) + " does not list " + std::to_string(i);
  }
  for (int32_t i = 0; i < n; ++i) {
    const auto r = s.ring(i);
    const int v = static_cast<int>(r.size());
    const int faces = s.is_boundary(i) ? v - 1 : v;
    for (int k = 0; k < faces; ++k) {
      const int32_t a = r[k], b = r[(k + 1) % v];
      const bool at_a = s.left_of(a, b) == i;
      if (at_a && s.left_of(b, i) == a)
        continue;
      const int32_t o = at_a ? b : a; // the vertex whose ring disagrees
      const std::string rot =
          at_a ? std::to_string(b) + ", " + std::to_string(i) + ", " + std::to_string(a)
               : std::to_string(a) + ", " + std::to_string(b) + ", " + std::to_string(i);
      return "inconsistent orientation or boundary flags: triangle (" + std::to_string(i) + ", " +
             std::to_string(a) + ", " + std::to_string(b) + ") of the ring of " + pt(i) +
             " is not (" + rot + ") in the ring of " + pt(o);
    }
  }

  for (const auto &[name, ch] : s.float_channels()) {
    if (auto msg = check_name(name, "float"); !msg.empty())
      return msg;
    if (ch.size() != un)
      return "float channel '" + name + "' has " + std::to_string(ch.size()) + " values for " +
             std::to_string(n) + " points";
    for (std::size_t i = 0; i < un; ++i)
      if (!std::isfinite(ch[i]))
        return "float channel '" + name + "' has a non-finite value " + exact_number(ch[i]) +
               " at " + pt(static_cast<int32_t>(i));
  }
  for (const auto &[name, ch] : s.int_channels()) {
    if (auto msg = check_name(name, "int"); !msg.empty())
      return msg;
    if (s.float_channels().count(name))
      return "channel '" + name + "' exists both as a float and as an int channel";
    if (ch.size() != un)
      return "int channel '" + name + "' has " + std::to_string(ch.size()) + " values for " +
             std::to_string(n) + " points";
  }
  return find_active_defect(s);
}

std::string find_active_defect(const Surface &s) {
  const auto &ops = s.active_operators();
  for (std::size_t k = 0; k < ops.size(); ++k) {
    const std::string which = "active operator " + std::to_string(k);
    if (!ops[k])
      return which + " is missing";
    const ActiveOperator &op = *ops[k];
    const std::string kind = op.kind(), &name = op.name();
    if (kind.empty() || kind.size() > kMaxActiveKindLength)
      return which + " has a kind of " + std::to_string(kind.size()) + " bytes (must be 1 .. " +
             std::to_string(kMaxActiveKindLength) + ")";
    if (name.size() > kMaxChannelNameLength)
      return which + " has a name of " + std::to_string(name.size()) + " bytes, longer than " +
             std::to_string(kMaxChannelNameLength);
    if (!is_utf8(kind) || !is_utf8(name))
      return which + " has a kind or name that is not UTF-8 text";
    const std::vector<double> state = op.state();
    if (state.size() > kMaxActiveStateSize)
      return which + " has " + std::to_string(state.size()) + " state values, more than " +
             std::to_string(kMaxActiveStateSize);
    // The loaders rebuild operators through the factory, so what it rejects
    // could not be read back.
    try {
      make_active_operator(kind, name, op.duration(), op.elapsed(), state);
    } catch (const InvalidInput &e) {
      return which + ": " + e.what();
    }
    for (std::size_t j = 0; j < k; ++j)
      if (ops[j] && ops[j]->name() == name)
        return "two active operators are named '" + name + "' (" + std::to_string(j) + " and " +
               std::to_string(k) + ")";
    // A missing channel is recreated (as zeros) by the operator's next step,
    // in memory and after loading alike; one of the wrong type would stop
    // step() with an error.
    for (const std::string &ch : op.int_channels())
      if (s.float_channels().count(ch))
        return kind + " operator '" + name + "' keeps its state in int channel '" + ch +
               "', but that is a float channel";
    for (const std::string &ch : op.float_channels())
      if (s.int_channels().count(ch))
        return kind + " operator '" + name + "' keeps its state in float channel '" + ch +
               "', but that is an int channel";
  }
  return {};
}

Surface make_blank_surface(const Params &params, int32_t n, int64_t appended) {
  if (n == 0)
    return Surface(params);
  if (n < 3)
    throw InvalidInput("a surface has 0 or at least 3 points, not " + std::to_string(n));
  // Surface has no public resize: start from one triangle and append.
  const std::array<glm::vec3, 3> corners = {glm::vec3(0.0f), glm::vec3(1.0f, 0.0f, 0.0f),
                                            glm::vec3(0.0f, 1.0f, 0.0f)};
  const std::array<std::array<int32_t, 3>, 1> tri = {{{0, 1, 2}}};
  Surface s = Surface::from_triangles(corners, tri, params);
  while (s.num_points() < n)
    s.append_interpolated(0, 1);
  s.set_appended_since_reorder(appended);
  return s;
}

} // namespace velogrow
