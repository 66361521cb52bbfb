#include "velogrow/ops/active.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"

namespace velogrow {

namespace {
const char *const kDv[3] = {".dvx", ".dvy", ".dvz"};

bool name_in_use(const Surface &s, const std::string &name) {
  for (const auto &op : s.active_operators())
    if (op->name() == name)
      return true;
  for (const auto &[ch, arr] : s.float_channels())
    if (ch == name || ch.rfind(name + ".", 0) == 0)
      return true;
  for (const auto &[ch, arr] : s.int_channels())
    if (ch == name || ch.rfind(name + ".", 0) == 0)
      return true;
  return false;
}

[[noreturn]] void throw_non_finite(const ActiveOperator &op, int32_t i) {
  throw InvalidInput("active operator '" + op.name() + "' (" + op.kind() +
                     ") made the velocity of point " + std::to_string(i) +
                     " non-finite; the step was not taken and the surface is as it was. "
                     "Lower its strength or detach it");
}

struct KindInfo {
  const char *kind;
  std::size_t state_size;
  std::shared_ptr<ActiveOperator> (*restore)(double, std::span<const double>);
};
constexpr KindInfo kKinds[] = {{"thorn", 6, detail::restore_thorn},
                               {"gravity", 10, detail::restore_gravity},
                               {"twist", 6, detail::restore_twist}};
} // namespace

void ActiveOperator::on_attach(Surface &, const std::string &name) {
  name_ = name;
}

void ActiveOperator::advance(Surface &s, float dt, std::span<const glm::vec3> base) {
  update(s, dt, base);
  elapsed_ += static_cast<double>(dt);
}

void ActiveOperator::finish(Surface &) {}

void FieldOperator::on_attach(Surface &s, const std::string &name) {
  ActiveOperator::on_attach(s, name);
  check_mask(s, members_);
  auto &m = s.int_channel(name);
  for (int32_t i = 0; i < s.num_points(); ++i)
    m[i] = in_mask(members_, i) ? 1 : 0;
  members_.clear();
  for (const char *suffix : kDv)
    s.float_channel(name + suffix);
}

std::vector<std::string> FieldOperator::float_channels() const {
  return {name() + kDv[0], name() + kDv[1], name() + kDv[2]};
}

void FieldOperator::update(Surface &s, float dt, std::span<const glm::vec3> base) {
  prepare(s, dt);
  auto &V = s.velocities();
  const auto &m = s.int_channel(members_channel());
  Array<float> *dv[3];
  for (int k = 0; k < 3; ++k)
    dv[k] = &s.float_channel(name() + kDv[k]);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 last((*dv[0])[i], (*dv[1])[i], (*dv[2])[i]);
    // The contribution sees the velocity without any operator's: given
    // V - last, which holds the other operators' shares where they overlap,
    // two thorns fed on each other's speed without bound (a thorn's share
    // grows with |base|).
    const glm::vec3 c =
        m[i] ? contribution(s, i, base[static_cast<std::size_t>(i)]) : glm::vec3(0.0f);
    V[i] = (V[i] - last) + c;
    if (!std::isfinite(V[i].x) || !std::isfinite(V[i].y) || !std::isfinite(V[i].z))
      throw_non_finite(*this, i);
    for (int k = 0; k < 3; ++k)
      (*dv[k])[i] = c[k];
  }
}

void FieldOperator::finish(Surface &s) {
  auto &V = s.velocities();
  for (int k = 0; k < 3; ++k) {
    const std::string ch = name() + kDv[k];
    if (!s.float_channels().count(ch))
      continue;
    const auto &dv = s.float_channel(ch);
    for (int32_t i = 0; i < s.num_points(); ++i)
      V[i][k] -= dv[i];
    s.remove_channel(ch);
  }
}

std::string attach_active(Surface &s, std::shared_ptr<ActiveOperator> op) {
  if (!op)
    throw InvalidInput("attach_active: no operator given");
  std::string name;
  for (int k = 1;; ++k) {
    name = op->kind() + std::to_string(k);
    if (!name_in_use(s, name))
      break;
  }
  op->on_attach(s, name);
  s.active_operators().push_back(std::move(op));
  return name;
}

void detach_active(Surface &s, const std::string &name) {
  auto &ops = s.active_operators();
  if (name.empty()) {
    for (auto &op : ops)
      op->finish(s);
    ops.clear();
    return;
  }
  auto it =
      std::find_if(ops.begin(), ops.end(), [&](const auto &op) { return op->name() == name; });
  if (it == ops.end())
    throw InvalidInput("no active operator named '" + name + "' is attached");
  (*it)->finish(s);
  ops.erase(it);
}

std::vector<std::string> active_names(const Surface &s) {
  std::vector<std::string> out;
  for (const auto &op : s.active_operators())
    out.push_back(op->name());
  return out;
}

std::shared_ptr<ActiveOperator> make_active_operator(const std::string &kind,
                                                     const std::string &name, double duration,
                                                     double elapsed,
                                                     std::span<const double> state) {
  const KindInfo *info = nullptr;
  for (const KindInfo &k : kKinds)
    if (kind == k.kind)
      info = &k;
  if (!info)
    throw InvalidInput("unknown active operator kind '" + kind +
                       "' (known: thorn, gravity, twist)");
  const std::string what = kind + " operator '" + name + "'";
  if (name.empty())
    throw InvalidInput(kind + " operator has an empty name");
  if (!std::isfinite(duration) || duration < 0.0)
    throw InvalidInput(what + ": duration " + exact_number(duration) +
                       " is not a finite value >= 0");
  if (!std::isfinite(elapsed) || elapsed < 0.0)
    throw InvalidInput(what + ": elapsed " + exact_number(elapsed) + " is not a finite value >= 0");
  if (state.size() != info->state_size)
    throw InvalidInput(what + ": state has " + std::to_string(state.size()) + " values, expected " +
                       std::to_string(info->state_size));
  constexpr double kMaxFloat = std::numeric_limits<float>::max();
  for (std::size_t k = 0; k < state.size(); ++k)
    if (!std::isfinite(state[k]) || std::abs(state[k]) > kMaxFloat)
      throw InvalidInput(what + ": state value " + std::to_string(k) + " = " +
                         exact_number(state[k]) + " is not a finite float");
  std::shared_ptr<ActiveOperator> op;
  try {
    op = info->restore(duration, state);
  } catch (const InvalidInput &e) {
    throw InvalidInput(what + ": " + e.what());
  }
  op->name_ = name;
  op->elapsed_ = elapsed;
  return op;
}

void Surface::run_active_operators(float dt) {
  auto &ops = active_;
  if (ops.empty())
    return;
  // Each point's velocity without any operator's share (an operator that
  // finishes below takes its own out of the velocities).
  std::vector<glm::vec3> base(vel_.begin(), vel_.end());
  for (const auto &op : ops) {
    const float *dv[3];
    int found = 0;
    for (int c = 0; c < 3; ++c) {
      const auto it = fch_.find(op->name() + kDv[c]);
      dv[c] = it == fch_.end() ? nullptr : it->second.data();
      found += dv[c] != nullptr;
    }
    if (found == 3) { // one pass for the three components
      for (std::size_t i = 0; i < base.size(); ++i)
        base[i] -= glm::vec3(dv[0][i], dv[1][i], dv[2][i]);
      continue;
    }
    for (int c = 0; c < 3; ++c)
      if (dv[c] != nullptr)
        for (std::size_t i = 0; i < base.size(); ++i)
          base[i][c] -= dv[c][i];
  }
  for (std::size_t k = 0; k < ops.size();) {
    // Hold a reference: finish() may not remove it, but erase below does.
    std::shared_ptr<ActiveOperator> op = ops[k];
    if (op->finished()) {
      op->finish(*this);
      ops.erase(ops.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    op->advance(*this, dt, base);
    // Name the operator whose velocities overflowed (a strength of 1e30,
    // say); step() then puts the surface back as it was. A FieldOperator
    // checks each velocity it writes (a pass of its own per operator cost 2%
    // of a step with ten live thorns).
    if (dynamic_cast<const FieldOperator *>(op.get()) == nullptr)
      for (int32_t i = 0; i < num_points(); ++i) {
        const glm::vec3 v = vel_[static_cast<std::size_t>(i)];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
          throw_non_finite(*op, i);
      }
    ++k;
  }
}

} // namespace velogrow
