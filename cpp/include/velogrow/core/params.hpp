#pragma once
#include <cstdint>

namespace velogrow {

/// Parameters of a surface's density and evolution. Lengths are in scene
/// units; scale r_min, r_max and cell_size together to grow at another
/// spacing (r_min = 0.01, r_max = 0.02 grows at a 2 cm spacing in metres).
struct Params {
  float r_min = 0.5f; ///< edges shorter than this are fused (thesis 4.1)
  float r_max = 1.0f; ///< edges longer than this spawn a midpoint
  float dt = 0.1f;    ///< seconds per step (thesis 3.3)
  /// Side of a hash-grid cell; 0 (default) sizes cells per substep at 1.5x
  /// the evolution-control query radius (fastest measured).
  /// A set value is used as a lower bound (and as the Morton sort cell).
  float cell_size = 0.0f;
  /// Largest displacement of any point in one substep, as a fraction of
  /// r_min. A step whose fastest point would move further is split into
  /// ceil(max_move / (fraction * r_min)) substeps.
  float substep_fraction = 0.6f;
  /// Tangential relaxation weight per substep (0 disables).
  float relax = 0.2f;
  /// Recompute every point's normal from its triangles after each step.
  /// Off: points keep their normals and only spawned points get the thesis'
  /// normal rule (4.1.2), as in the thesis.
  bool face_normals = true;
  /// Worker threads for the parallel phases; 0 means all cores.
  int threads = 0;
  /// Re-sort the point arrays in Morton order once the points appended since
  /// the last sort exceed this fraction of the surface (0 disables).
  float reorder_fraction = 0.1f;

  /// The range of r_min and r_max float32 geometry holds.
  static constexpr float kMinLength = 1e-6f, kMaxLength = 1e9f;

  float effective_cell_size() const { return cell_size > 0.0f ? cell_size : r_max; }
  /// Throws InvalidInput naming the bad field.
  void validate() const;
};

} // namespace velogrow
