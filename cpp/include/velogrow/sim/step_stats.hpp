#pragma once
#include <cstdint>

namespace velogrow {

/// What one call of Surface::step did, summed over its steps and substeps.
struct StepStats {
  int64_t steps = 0;
  int64_t substeps = 0;
  int64_t spawned = 0; ///< points created by edge splits
  int64_t fused = 0;   ///< points removed by edge collapses and by the boundary remedies
  int64_t flipped = 0; ///< edges flipped to even out valences
  int64_t held = 0;    ///< point-substeps held by evolution control
  /// held, by reason: fold guard (a triangle turned over, a fan folded
  /// through itself, or, in the fix-up pass, two nearby triangles pushed
  /// through each other), reach of another part,
  /// linked floor, linked floor against a held neighbour.
  int64_t held_by[4] = {0, 0, 0, 0};
  int64_t refused_fuses = 0;   ///< short edges whose collapse a guard refused
  int64_t deferred_splits = 0; ///< long edges left for a later pass (valence cap)
  int64_t reorders = 0;        ///< Morton re-sorts of the point arrays
  double max_speed = 0.0;      ///< fastest point's speed seen
  // Wall time per phase, milliseconds.
  double ms_move = 0.0;     ///< grid build + evolution control + integrate
  double ms_resample = 0.0; ///< split, collapse, flip
  double ms_relax = 0.0;
  double ms_normals = 0.0;
  double ms_reorder = 0.0;
  double ms_total = 0.0;

  StepStats &operator+=(const StepStats &o);
};

} // namespace velogrow
