#include "velogrow/ops/twist.hpp"

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/active.hpp"

namespace velogrow {

namespace {
class Twist final : public FieldOperator {
public:
  Twist(const TwistParams &p, const glm::vec3 &axis, double duration, Mask members)
      : FieldOperator(duration, std::move(members)), pivot_(p.pivot),
        omega_(p.angular_speed * axis) {}
  /// An attached operator as saved (see make_active_operator).
  Twist(double duration, const glm::vec3 &pivot, const glm::vec3 &omega)
      : FieldOperator(duration, {}), pivot_(pivot), omega_(omega) {}
  std::string kind() const override { return "twist"; }
  std::shared_ptr<ActiveOperator> clone() const override { return std::make_shared<Twist>(*this); }
  std::vector<double> state() const override {
    return {pivot_.x, pivot_.y, pivot_.z, omega_.x, omega_.y, omega_.z};
  }
  void finish(Surface &s) override {
    FieldOperator::finish(s);
    s.remove_channel(name());
  }

protected:
  void prepare(Surface &, float dt) override {
    dt_ = dt;
    const float l = glm::length(omega_);
    axis_ = l > 0.0f ? omega_ / l : glm::vec3(0, 0, 1);
    c_ = std::cos(l * dt);
    sn_ = std::sin(l * dt);
  }
  // The chord of this step's rotation divided by dt, not omega x r: a step
  // then moves the point exactly along the circle (Rodrigues), where the
  // tangent velocity would spiral outwards by sqrt(1 + (omega dt)^2) a step.
  glm::vec3 contribution(const Surface &s, int32_t i, const glm::vec3 &) const override {
    const glm::vec3 r = s.positions()[i] - pivot_;
    const glm::vec3 rot =
        r * c_ + glm::cross(axis_, r) * sn_ + axis_ * glm::dot(axis_, r) * (1.0f - c_);
    return (rot - r) / dt_;
  }

private:
  glm::vec3 pivot_, omega_;
  glm::vec3 axis_{0, 0, 1};
  float dt_ = 1.0f, c_ = 1.0f, sn_ = 0.0f;
};
} // namespace

std::shared_ptr<ActiveOperator> detail::restore_twist(double duration, std::span<const double> st) {
  const auto v = [&](std::size_t k) {
    return glm::vec3(static_cast<float>(st[k]), static_cast<float>(st[k + 1]),
                     static_cast<float>(st[k + 2]));
  };
  return std::make_shared<Twist>(duration, v(0), v(3));
}

std::string twist(Surface &s, const TwistParams &p, const Mask &mask) {
  require_finite_point("pivot", p.pivot);
  const glm::vec3 a = require_direction("axis", p.axis);
  require_finite("angular_speed", p.angular_speed);
  require_non_negative("angle", p.angle);
  if (p.angle > 0.0f && p.angular_speed == 0.0f)
    throw InvalidInput("twist: angular_speed must not be 0 when an angle (" +
                       std::to_string(p.angle) + ") is given");
  check_mask(s, mask);
  const double duration =
      p.angle > 0.0f ? static_cast<double>(p.angle) / std::abs(static_cast<double>(p.angular_speed))
                     : 0.0;
  return attach_active(s, std::make_shared<Twist>(p, a, duration, mask));
}

} // namespace velogrow
