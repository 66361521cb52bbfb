#include "velogrow/ops/gravity.hpp"

#include <glm/geometric.hpp>

#include "velogrow/ops/active.hpp"

namespace velogrow {

namespace {
class Gravity final : public FieldOperator {
public:
  Gravity(const GravityParams &p, const glm::vec3 &axis, const glm::vec3 &dir, Mask members)
      : FieldOperator(p.duration, std::move(members)), origin_(p.axis_origin), axis_(axis),
        dir_(dir), strength_(p.strength) {}
  /// An attached operator as saved (see make_active_operator).
  Gravity(double duration, const glm::vec3 &origin, const glm::vec3 &axis, const glm::vec3 &dir,
          float strength)
      : FieldOperator(duration, {}), origin_(origin), axis_(axis), dir_(dir), strength_(strength) {}
  std::string kind() const override { return "gravity"; }
  std::shared_ptr<ActiveOperator> clone() const override {
    return std::make_shared<Gravity>(*this);
  }
  std::vector<double> state() const override {
    return {origin_.x, origin_.y, origin_.z, axis_.x, axis_.y,
            axis_.z,   dir_.x,    dir_.y,    dir_.z,  strength_};
  }
  void finish(Surface &s) override {
    FieldOperator::finish(s);
    s.remove_channel(name());
  }

protected:
  glm::vec3 contribution(const Surface &s, int32_t i, const glm::vec3 &) const override {
    glm::vec3 e = s.positions()[i] - origin_;
    e -= glm::dot(e, axis_) * axis_;
    return strength_ * glm::length(e) * dir_;
  }

private:
  glm::vec3 origin_, axis_, dir_;
  float strength_;
};
} // namespace

std::shared_ptr<ActiveOperator> detail::restore_gravity(double duration,
                                                        std::span<const double> st) {
  const auto v = [&](std::size_t k) {
    return glm::vec3(static_cast<float>(st[k]), static_cast<float>(st[k + 1]),
                     static_cast<float>(st[k + 2]));
  };
  return std::make_shared<Gravity>(duration, v(0), v(3), v(6), static_cast<float>(st[9]));
}

std::string gravity(Surface &s, const GravityParams &p, const Mask &mask) {
  require_finite_point("axis_origin", p.axis_origin);
  const glm::vec3 a = require_direction("axis", p.axis);
  const glm::vec3 d = require_direction("direction", p.direction);
  require_finite("strength", p.strength);
  require_non_negative("duration", p.duration);
  check_mask(s, mask);
  return attach_active(s, std::make_shared<Gravity>(p, a, d, mask));
}

} // namespace velogrow
