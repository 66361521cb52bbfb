#pragma once
// How far one step may grow a surface, and how a step is told to stop.
//
// Resampling keeps the spacing, so the point count follows the area: a step
// that moves points far (a large dt or speed, up to kMaxSubsteps substeps)
// can multiply it many times over within one call. Surface::step judges the
// growth before anything moves and refuses a step that would pass
// StepLimits::max_points; a step that may come close is run on a kept copy,
// checked after every substep and undone if it passes the limit after all.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "velogrow/core/errors.hpp"
#include "velogrow/sim/parallel.hpp"

namespace velogrow {

class Surface;

/// Most points a surface may have (about 7 GB of state): constructors and
/// steps refuse to build more.
inline constexpr int64_t kMaxPoints = 50'000'000;

/// What one call of Surface::step may do.
struct StepLimits {
  /// A step that would leave more points than this is refused and leaves
  /// the surface as it was (PointLimitExceeded). At most kMaxPoints.
  int64_t max_points = kMaxPoints;
  /// Polled between steps and between the substeps of a long step (one of
  /// kStoppableSubsteps substeps or more); when it returns true the step
  /// under way is undone and step() returns the steps completed. May throw:
  /// the step is undone the same way and the exception passes on.
  std::function<bool()> stop;
};

/// A step with at least this many substeps is run on a kept copy, so a stop
/// request can undo it (a copy costs about a tenth of one substep).
inline constexpr int kStoppableSubsteps = 8;

/// A step would grow the surface past StepLimits::max_points.
class PointLimitExceeded : public InvalidInput {
public:
  using InvalidInput::InvalidInput;
};

/// StepLimits::stop asked a step to stop; it was undone.
class StepStopped : public std::runtime_error {
public:
  StepStopped() : std::runtime_error("the step was stopped and undone") {}
};

/// Throws InvalidInput unless 1 <= max_points <= kMaxPoints.
void validate(const StepLimits &limits);

/// A generous bound on the points after a step of n points that moves none
/// farther than `travel`: the area of a triangle whose corners move at most
/// `travel` grows at most to that of a triangle of sides l + 2 travel.
/// Four times that, for the density resampling settles at. Cheap: when it
/// is under the limit, the step needs no closer look.
double growth_bound(int64_t n, double travel, double r_max);

/// The area of the surface after its points move by velocity x dt, over its
/// area now (1 for a surface without area). Points follow the area, so this
/// times the point count estimates the count after the step. Float triangle
/// areas, double sums; the same result for any number of workers.
double area_growth(const Surface &s, double dt, Workers workers = 1);

/// Throws PointLimitExceeded unless resampling the listed edges longer than
/// r_max (lengths, per worker) and then growing the area `area_ratio` times
/// fits in max_points. Edges far longer than r_max come from a surface whose
/// positions or parameters were changed, or from a hand-edited file.
void check_long_edges_fit(const Surface &s, const std::vector<std::vector<double>> &long_edges,
                          double area_ratio, int64_t max_points);

/// The message of a step refused before it starts: from n to about
/// `estimate` points (or n itself over the limit).
[[noreturn]] void refuse_growth(int64_t n, double estimate, double travel, int64_t max_points);

} // namespace velogrow
