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
//
// The operator objects themselves are saved by the surface file formats as
// a record (kind, name, duration, elapsed, state()) and rebuilt by
// make_active_operator, so a loaded surface continues exactly as the saved
// one would have.
#include <cstddef>
#include <memory>
#include <span>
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
  /// The kind's parameters, in the order make_active_operator takes them
  /// (float fields widened to double, so they round-trip exactly).
  virtual std::vector<double> state() const = 0;
  /// Names of the channels holding the operator's per-point state.
  virtual std::vector<std::string> int_channels() const { return {}; }
  virtual std::vector<std::string> float_channels() const { return {}; }

  const std::string &name() const { return name_; }
  double elapsed() const { return elapsed_; }
  /// Seconds the operator runs; 0 means until detached.
  double duration() const { return duration_; }
  bool finished() const { return duration_ > 0.0 && elapsed_ >= duration_ - 1e-9; }

  /// Called once when attached under `name` (creates its channels).
  virtual void on_attach(Surface &s, const std::string &name);
  /// Updates velocities for one step of dt and advances the clock. `base`
  /// holds each point's velocity without any active operator's contribution,
  /// the same for every operator of the step (Surface::run_active_operators).
  void advance(Surface &s, float dt, std::span<const glm::vec3> base);
  /// Removes the operator's contribution and channels (when it ends or is
  /// detached).
  virtual void finish(Surface &s);
  /// Called after each step that completed, to tidy the per-point state
  /// (so a saved surface stores it compactly); must not change what later
  /// steps do.
  virtual void after_step(Surface &) {}

protected:
  explicit ActiveOperator(double duration) : duration_(duration) {}
  virtual void update(Surface &s, float dt, std::span<const glm::vec3> base) = 0;

private:
  friend std::shared_ptr<ActiveOperator> make_active_operator(const std::string &,
                                                              const std::string &, double, double,
                                                              std::span<const double>);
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
  /// The members channel (the operator's name).
  std::vector<std::string> int_channels() const override { return {name()}; }
  /// "<name>.dvx", "<name>.dvy", "<name>.dvz".
  std::vector<std::string> float_channels() const override;

protected:
  FieldOperator(double duration, Mask members)
      : ActiveOperator(duration), members_(std::move(members)) {}
  /// Called before the per-point pass of a step of dt.
  virtual void prepare(Surface &, float /*dt*/) {}
  /// The contribution of member i, given its velocity without any active
  /// operator's (so overlapping operators do not feed on each other).
  virtual glm::vec3 contribution(const Surface &s, int32_t i, const glm::vec3 &base) const = 0;
  void update(Surface &s, float dt, std::span<const glm::vec3> base) override;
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

/// Longest kind name and state the file formats accept.
inline constexpr std::size_t kMaxActiveKindLength = 64;
inline constexpr std::size_t kMaxActiveStateSize = 64;

/// Rebuilds an attached operator from its saved record (what a file loader
/// calls, after restoring the channels that hold its per-point state): kind,
/// name, duration, elapsed seconds and state() as returned by the saved
/// operator. The result is not attached anywhere (push it onto
/// Surface::active_operators()). Throws InvalidInput, naming the problem,
/// for an unknown kind, an empty name, a negative or non-finite duration or
/// elapsed time, a state of the wrong length, or a state value out of range.
///   thorn:   trend x y z, radius (> 0), trend_strength (>= 0), stop_at_end (0 or 1)
///   gravity: axis_origin x y z, axis x y z, direction x y z, strength
///   twist:   pivot x y z, omega x y z (angular_speed * axis)
std::shared_ptr<ActiveOperator> make_active_operator(const std::string &kind,
                                                     const std::string &name, double duration,
                                                     double elapsed, std::span<const double> state);

namespace detail {
/// Per-kind halves of make_active_operator (defined next to each kind); the
/// state's length is already checked and every value is a finite float.
std::shared_ptr<ActiveOperator> restore_thorn(double duration, std::span<const double> state);
std::shared_ptr<ActiveOperator> restore_gravity(double duration, std::span<const double> state);
std::shared_ptr<ActiveOperator> restore_twist(double duration, std::span<const double> state);
} // namespace detail

} // namespace velogrow
