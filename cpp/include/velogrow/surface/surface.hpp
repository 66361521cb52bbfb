#pragma once
// The Volipoc surface (thesis 3.1): oriented points with velocity, color, uv
// and named channels, linked by volatile edges. The edges are kept as an
// oriented triangulation: each point stores its neighbours in
// counter-clockwise order around its normal (its "ring"), so consecutive ring
// entries form a triangle with the point. Resampling changes links only by
// split, collapse and flip, which keeps the graph a 2-manifold and is why no
// resampling step can ever link two parts of the surface that were not
// already neighbours (the thesis' first principle, 4.2).
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "velogrow/core/array.hpp"
#include "velogrow/core/params.hpp"
#include "velogrow/core/use_lock.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/sim/step_stats.hpp"

namespace velogrow {

/// Largest number of neighbours a point may have (the invariant bound).
inline constexpr int kMaxValence = 16;

/// Longest channel name, in bytes (what the file formats store).
inline constexpr std::size_t kMaxChannelNameLength = 4096;

class StepWorkspace;
class ActiveOperator; // velogrow/ops/active.hpp

class Surface {
public:
  explicit Surface(const Params &params = {});
  ~Surface();
  Surface(const Surface &);
  Surface &operator=(const Surface &);
  Surface(Surface &&) noexcept;
  Surface &operator=(Surface &&) noexcept;

  /// Builds a surface from an oriented, manifold triangle list (every edge in
  /// one or two triangles, consistent orientation, every vertex's fan a single
  /// disc or half-disc). Normals are computed from the triangles. No
  /// resampling is done. Throws InvalidInput on a non-manifold input.
  static Surface from_triangles(std::span<const glm::vec3> positions,
                                std::span<const std::array<int32_t, 3>> triangles,
                                const Params &params);

  // --- sizes and parameters -------------------------------------------------
  int32_t num_points() const { return static_cast<int32_t>(pos_.size()); }
  int64_t num_edges() const;
  double time() const { return time_; }
  void set_time(double t) { time_ = t; }
  int64_t steps_done() const { return steps_; }
  void set_steps_done(int64_t n) { steps_ = n; }
  const Params &params() const { return params_; }
  /// Validates and replaces the parameters.
  void set_params(const Params &p);

  // --- per-point attributes (structure of arrays) --------------------------
  Array<glm::vec3> &positions() { return pos_; }
  Array<glm::vec3> &normals() { return nrm_; }
  Array<glm::vec3> &velocities() { return vel_; }
  Array<glm::vec3> &colors() { return col_; }
  Array<glm::vec2> &uvs() { return uv_; }
  const Array<glm::vec3> &positions() const { return pos_; }
  const Array<glm::vec3> &normals() const { return nrm_; }
  const Array<glm::vec3> &velocities() const { return vel_; }
  const Array<glm::vec3> &colors() const { return col_; }
  const Array<glm::vec2> &uvs() const { return uv_; }

  /// Named channels. Float channels interpolate linearly through
  /// resampling; integer channels (labels, masks) take the larger value of
  /// the two points that spawn or fuse, so a 0/1 membership mask keeps
  /// growing with its region.
  std::map<std::string, Array<float>> &float_channels() { return fch_; }
  std::map<std::string, Array<int32_t>> &int_channels() { return ich_; }
  const std::map<std::string, Array<float>> &float_channels() const { return fch_; }
  const std::map<std::string, Array<int32_t>> &int_channels() const { return ich_; }
  /// Creates (zero-filled) or returns the channel. Throws InvalidInput if
  /// the name is used by a channel of the other type, or a new name is
  /// empty, longer than kMaxChannelNameLength or not UTF-8.
  Array<float> &float_channel(const std::string &name);
  Array<int32_t> &int_channel(const std::string &name);
  void remove_channel(const std::string &name);

  // --- connectivity -------------------------------------------------------
  int valence(int32_t i) const { return val_[i]; }
  bool is_boundary(int32_t i) const { return bnd_[i] != 0; }
  /// Neighbours of i in counter-clockwise order. For a boundary point the
  /// first and last entries are its boundary neighbours and there is no
  /// triangle between them.
  std::span<const int32_t> ring(int32_t i) const {
    return {ring_.data() + static_cast<std::size_t>(i) * kMaxValence, val_[i]};
  }
  /// Index of j in i's ring, or -1.
  int find_in_ring(int32_t i, int32_t j) const {
    const int32_t *r = ring_.data() + static_cast<std::size_t>(i) * kMaxValence;
    const int n = val_[i];
    for (int k = 0; k < n; ++k)
      if (r[k] == j)
        return k;
    return -1;
  }
  bool has_edge(int32_t i, int32_t j) const { return find_in_ring(i, j) >= 0; }
  /// Third vertex of the triangle (i, j, k) to the left of the directed edge
  /// i->j, or -1 when i->j is on the boundary.
  int32_t left_of(int32_t i, int32_t j) const {
    // Triangle (i, ring[k], ring[k+1]) is counter-clockwise, so the vertex
    // after j in i's ring closes the triangle on the left of i->j.
    const int k = find_in_ring(i, j);
    if (k < 0)
      return -1;
    const int32_t *r = ring_.data() + static_cast<std::size_t>(i) * kMaxValence;
    if (k + 1 < val_[i])
      return r[k + 1];
    return bnd_[i] ? -1 : r[0];
  }
  /// Third vertex of the triangle (j, i, k) to the right of i->j, or -1.
  int32_t right_of(int32_t i, int32_t j) const { return left_of(j, i); }
  /// All edges (i < j), in point order.
  std::vector<std::array<int32_t, 2>> edge_list() const;
  /// All triangles (i, j, k), counter-clockwise seen from outside, each once.
  std::vector<std::array<int32_t, 3>> triangle_list() const;
  /// Number of connected components of the edge graph.
  int count_components() const;
  /// Components recorded when the surface was made; check() compares.
  int initial_components() const { return initial_components_; }
  void set_initial_components(int n) { initial_components_ = n; }

  // --- editing (used by resampling and constructors) ----------------------
  /// Appends a point whose attributes are the average of a and b (channels
  /// included); position, normal and ring are left for the caller to set.
  int32_t append_interpolated(int32_t a, int32_t b);
  /// Replaces point keep's attributes by the average of keep and other.
  void merge_attributes(int32_t keep, int32_t other);
  /// Mutable ring storage for topology operators; set_valence after editing.
  int32_t *ring_data(int32_t i) { return ring_.data() + static_cast<std::size_t>(i) * kMaxValence; }
  void set_valence(int32_t i, int v) { val_[i] = static_cast<uint8_t>(v); }
  void set_boundary(int32_t i, bool b) { bnd_[i] = b ? 1 : 0; }
  /// Marks i dead (after a collapse); compact() removes dead points.
  void kill(int32_t i) { dead_[i] = 1; }
  bool is_dead(int32_t i) const { return dead_[i] != 0; }
  /// Removes dead points, renumbering the rest in order. Returns the count.
  int32_t compact();
  /// Applies a permutation: new index k holds old point order[k].
  void permute(std::span<const int32_t> order);
  /// Points appended since the last reorder (drives Morton re-sorting).
  int64_t appended_since_reorder() const { return appended_; }
  void reset_appended() { appended_ = 0; }
  /// As read from a file. It may exceed the point count: points appended and
  /// then fused away, with re-sorting off or rare (reorder_fraction).
  void set_appended_since_reorder(int64_t n) { appended_ = n; }

  /// Recomputes all normals from the triangles (area weighted). Points with
  /// no triangle keep their normal.
  void recompute_normals();

  /// Advances n steps (thesis 3.3 + 4.1 + 4.2, with substeps). Deterministic.
  /// A step that would pass limits.max_points throws PointLimitExceeded and
  /// changes nothing; when limits.stop asks, the steps completed are
  /// returned and the one under way is undone or, if short, finished.
  StepStats step(int n = 1, const StepLimits &limits = {});

  // --- active operators (velogrow/ops/active.hpp) -------------------------
  /// Operators that stay attached and update velocities at the start of
  /// every step, in order; their per-point state lives in channels.
  std::vector<std::shared_ptr<ActiveOperator>> &active_operators() { return active_; }
  const std::vector<std::shared_ptr<ActiveOperator>> &active_operators() const { return active_; }
  /// Runs every active operator for one step of dt and removes those that
  /// finished (called by step(); defined in ops/active.cpp).
  void run_active_operators(float dt);

  /// For callers that share the surface between threads (core/use_lock.hpp).
  UseLock &use_lock() const { return use_lock_; }

private:
  void resize_points(std::size_t n);
  void move_point(int32_t src, int32_t dst);

  Params params_;
  double time_ = 0.0;
  int64_t steps_ = 0;
  int initial_components_ = 0;
  int64_t appended_ = 0;

  Array<glm::vec3> pos_, nrm_, vel_, col_;
  Array<glm::vec2> uv_;
  Array<int32_t> ring_;
  Array<uint8_t> val_, bnd_, dead_;
  std::map<std::string, Array<float>> fch_;
  std::map<std::string, Array<int32_t>> ich_;

  std::unique_ptr<StepWorkspace> work_;
  std::vector<std::shared_ptr<ActiveOperator>> active_;
  mutable UseLock use_lock_;
  friend class StepWorkspace;
};

} // namespace velogrow
