#include "velogrow/ops/thorn.hpp"

#include <charconv>
#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/active.hpp"

namespace velogrow {

namespace {
const char *const kOrigin[3] = {".ox", ".oy", ".oz"};

// The trend pull: each member's velocity is its base velocity b plus
// strength * |b| * d / (d + R) along the trend, d being the distance from
// where the point started. Scaling by |b| keeps the base rim (b ~ 0) in
// place, so the thorn bends from the tip instead of shearing as a whole,
// and bounds the speed by (1 + strength) |b|.
class ThornTrend final : public FieldOperator {
public:
  ThornTrend(const ThornParams &p, const glm::vec3 &trend, Mask members)
      : FieldOperator(p.duration, std::move(members)), trend_(trend), radius_(p.radius),
        strength_(p.trend_strength), stop_(p.stop_at_end) {}
  /// An attached trend as saved (see make_active_operator).
  ThornTrend(double duration, const glm::vec3 &trend, float radius, float strength, bool stop)
      : FieldOperator(duration, {}), trend_(trend), radius_(radius), strength_(strength),
        stop_(stop) {}
  std::string kind() const override { return "thorn"; }
  std::shared_ptr<ActiveOperator> clone() const override {
    return std::make_shared<ThornTrend>(*this);
  }
  std::vector<double> state() const override {
    return {trend_.x, trend_.y, trend_.z, radius_, strength_, stop_ ? 1.0 : 0.0};
  }
  std::vector<std::string> float_channels() const override {
    std::vector<std::string> out = FieldOperator::float_channels();
    for (const char *suffix : kOrigin)
      out.push_back(name() + suffix);
    return out;
  }
  void on_attach(Surface &s, const std::string &name) override {
    FieldOperator::on_attach(s, name);
    for (int k = 0; k < 3; ++k) {
      auto &o = s.float_channel(name + kOrigin[k]);
      for (int32_t i = 0; i < s.num_points(); ++i)
        o[i] = s.positions()[i][k];
    }
  }
  void finish(Surface &s) override {
    FieldOperator::finish(s);
    if (stop_ && s.int_channels().count(name())) {
      const auto &m = s.int_channel(name());
      for (int32_t i = 0; i < s.num_points(); ++i)
        if (m[i])
          s.velocities()[i] = glm::vec3(0.0f);
    }
    for (const char *suffix : kOrigin)
      s.remove_channel(name() + suffix);
    s.remove_channel(name());
  }

  // Non-members' origins are set again before they are used (prepare), so
  // this changes no step; it lets the file formats store the origins sparsely
  // (binary_format.hpp), as they differ from the positions only on the thorn.
  void after_step(Surface &s) override { origins_at_positions(s); }

protected:
  void prepare(Surface &s, float) override {
    // Non-members keep their origin where they are, so a point spawned
    // between a member and a non-member starts near its own position.
    origins_at_positions(s);
    for (int k = 0; k < 3; ++k)
      origin_[k] = &s.float_channel(name() + kOrigin[k]);
  }
  glm::vec3 contribution(const Surface &s, int32_t i, const glm::vec3 &base) const override {
    const glm::vec3 o((*origin_[0])[i], (*origin_[1])[i], (*origin_[2])[i]);
    const float d = glm::length(s.positions()[i] - o);
    return strength_ * glm::length(base) * (d / (d + radius_)) * trend_;
  }

private:
  void origins_at_positions(Surface &s) const {
    const int32_t *m = s.int_channel(name()).data();
    float *o[3];
    for (int k = 0; k < 3; ++k)
      o[k] = s.float_channel(name() + kOrigin[k]).data();
    const glm::vec3 *P = s.positions().data();
    for (int32_t i = 0; i < s.num_points(); ++i)
      if (!m[i])
        for (int k = 0; k < 3; ++k)
          o[k][i] = P[i][k];
  }

  glm::vec3 trend_;
  float radius_, strength_;
  bool stop_;
  Array<float> *origin_[3] = {nullptr, nullptr, nullptr}; // valid during one update
};
} // namespace

std::shared_ptr<ActiveOperator> detail::restore_thorn(double duration, std::span<const double> st) {
  const auto f = [&](std::size_t k) { return static_cast<float>(st[k]); };
  const auto show = [&](std::size_t k) {
    char buf[64];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, st[k]).ptr);
  };
  if (!(f(3) > 0.0f))
    throw InvalidInput("radius " + show(3) + " (state value 3) must be > 0");
  if (f(4) < 0.0f)
    throw InvalidInput("trend_strength " + show(4) + " (state value 4) must be >= 0");
  if (st[5] != 0.0 && st[5] != 1.0)
    throw InvalidInput("stop_at_end " + show(5) + " (state value 5) must be 0 or 1");
  return std::make_shared<ThornTrend>(duration, glm::vec3(f(0), f(1), f(2)), f(3), f(4),
                                      st[5] != 0.0);
}

ThornResult thorn(Surface &s, const Center &center, const ThornParams &p, const Mask &mask) {
  require_positive("radius", p.radius);
  require_non_negative("thinness", p.thinness);
  require_finite("scale", p.scale);
  require_non_negative("trend_strength", p.trend_strength);
  require_non_negative("duration", p.duration);
  require_finite_point("trend", p.trend);
  check_mask(s, mask);
  const int32_t c = resolve_center(s, center);
  const bool use_normal = p.trend.x == 0.0f && p.trend.y == 0.0f && p.trend.z == 0.0f;
  const glm::vec3 trend = use_normal ? s.normals()[c] : require_direction("trend", p.trend);

  ThornResult r;
  r.base = surface_reach(s, c, p.radius, mask);
  // Eq. 5.1 "is used in a domain between 0 and 1 while its range is between
  // 0 and the region's radius": read as r = dist / R, so v falls from 1 at
  // the centre to 0 on the rim for every thinness.
  const glm::vec3 o = s.positions()[c];
  Mask members(static_cast<std::size_t>(s.num_points()), 0);
  for (int32_t i : r.base) {
    const float rr = std::min(1.0f, glm::length(s.positions()[i] - o) / p.radius);
    const float v = (1.0f - rr) * std::exp(-rr * p.thinness);
    blend_velocity(s.velocities()[i], s.normals()[i], v, p.scale, p.blend);
    members[i] = 1;
  }
  r.active = attach_active(s, std::make_shared<ThornTrend>(p, trend, std::move(members)));
  return r;
}

} // namespace velogrow
