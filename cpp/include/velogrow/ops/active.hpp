#pragma once
// Active operators (issue 3): operators that stay attached to a surface and
// update its velocities at the start of every step() until they end, by
// duration or when detached. They run in C++ inside step(); their per-point
// state lives in channels, so it follows the points through resampling,
// compaction and re-sorting: an int channel named after the operator marks
// its members (spawned points take the larger value, so a region keeps its
// membership as it grows), and float channels "<name>.dvx/.dvy/.dvz" hold
// the velocity the operator added last step. Each step the operator removes
// last step's contribution and adds the new one; since resampling averages
// velocities and float channels alike, the removal stays exact for spawned
// and fused points.
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

class ActiveOperator {
public:
  virtual ~ActiveOperator() = default;
  /// Kind of operator ("thorn", "gravity", "twist"); names are kind + number.
  virtual std::string kind() const = 0;
  /// A copy with the same state (for copying a surface's operators).
  virtual std::shared_ptr<ActiveOperator> clone() const = 0;

  const std::string &name() const { return name_; }
  double elapsed() const { return elapsed_; }
  /// Seconds the operator runs; 0 means until detached.
  double duration() const { return duration_; }
  bool finished() const { return duration_ > 0.0 && elapsed_ >= duration_ - 1e-9; }

  /// Called once when attached under `name` (creates its channels).
  virtual void on_attach(Surface &s, const std::string &name);
  /// Updates velocities for one step of dt and advances the clock.
  void advance(Surface &s, float dt);
  /// Removes the operator's contribution and channels (when it ends or is
  /// detached).
  virtual void finish(Surface &s);

protected:
  explicit ActiveOperator(double duration) : duration_(duration) {}
  virtual void update(Surface &s, float dt) = 0;

private:
  std::string name_;
  double duration_ = 0.0;
  double elapsed_ = 0.0;
};

/// An active operator whose contribution is a velocity per member point,
/// recomputed every step (the bookkeeping described at the top of the file).
class FieldOperator : public ActiveOperator {
public:
  void on_attach(Surface &s, const std::string &name) override;
  void finish(Surface &s) override;

protected:
  FieldOperator(double duration, Mask members)
      : ActiveOperator(duration), members_(std::move(members)) {}
  /// Called before the per-point pass of a step of dt.
  virtual void prepare(Surface &, float /*dt*/) {}
  /// The contribution of member i, given its velocity without the operator.
  virtual glm::vec3 contribution(const Surface &s, int32_t i, const glm::vec3 &base) const = 0;
  void update(Surface &s, float dt) override;
  /// Name of the members channel (the operator's name).
  const std::string &members_channel() const { return name(); }

private:
  Mask members_; // only until attached; then the channel holds membership
};

/// Attaches `op` to s under the name "<kind><k>" (the smallest k >= 1 not in
/// use by an operator or a channel) and returns that name.
std::string attach_active(Surface &s, std::shared_ptr<ActiveOperator> op);

/// Ends the named active operator now (its contribution is removed), or all
/// of them when name is empty. Throws InvalidInput for an unknown name.
void detach_active(Surface &s, const std::string &name = "");

/// Names of the attached active operators, in run order.
std::vector<std::string> active_names(const Surface &s);

} // namespace velogrow
