#pragma once
// The operator application manager of thesis 5.2: a Petri net whose places
// (states) carry operators and whose transitions fire on time or on
// geometric queries of the surface, evaluated at the end of every step. The
// net holds structure, marking and evaluation only; which operators a place
// applies is up to the caller (Python's velogrow.PetriNet), which applies
// them to the places advance() reports as entered.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace velogrow {

class Surface;

/// Soft: fires when any input place is marked. Timed: fires once an input
/// place has been marked for `delay_steps` steps. Conditional: fires when an
/// input place is marked and its query holds.
enum class TransitionKind { Soft, Timed, Conditional };

/// What a conditional transition measures. Selections are int channels
/// (non-zero = selected; empty name = every point).
enum class QueryKind {
  PointCount,       ///< number of points of the surface
  ElapsedTime,      ///< seconds since the input place was entered
  SurfaceTime,      ///< the surface's time
  MeanHeight,       ///< mean of dot(p, axis) over the selection
  MeanDisplacement, ///< distance moved by the selection's centroid since entry
  RegionSize,       ///< number of selected points
  ChannelMean,      ///< mean of a channel over the selection
};

enum class Compare { Less, LessEqual, Greater, GreaterEqual };

struct Query {
  QueryKind kind = QueryKind::PointCount;
  std::string selection; ///< int mask channel; empty: every point
  std::string channel;   ///< ChannelMean: the float or int channel
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  Compare compare = Compare::GreaterEqual;
  double threshold = 0.0;
};

struct Transition {
  std::string name;
  TransitionKind kind = TransitionKind::Soft;
  std::vector<int> inputs;  ///< place indices
  std::vector<int> outputs; ///< place indices
  int delay_steps = 0;      ///< Timed
  Query query;              ///< Conditional
};

/// PetriNet::analyze was stopped by its `stop` callback.
class AnalysisStopped : public std::runtime_error {
public:
  AnalysisStopped() : std::runtime_error("the analysis was stopped") {}
};

/// Result of PetriNet::analyze(). Conditions are assumed satisfiable (every
/// conditional and timed transition may fire once enabled), so reachability
/// is an over-approximation: an unreachable place is never entered. When the
/// exploration stops on an unbounded net, reachable/dead cover only the
/// markings explored.
struct NetAnalysis {
  std::vector<bool> reachable;  ///< per place
  std::vector<int> unreachable; ///< place indices never marked
  std::vector<int> dead;        ///< transition indices never enabled
  bool bounded = true;          ///< no place exceeds `bound` tokens
  int bound = 0;                ///< largest token count seen (-1 if unbounded)
  int64_t markings = 0;         ///< distinct reachable markings explored
};

/// What start() and advance() change: a running net's marking, ages, entry
/// times, fire counts and reference centroids (per place, per place, per
/// place, per transition, per transition). Empty before start().
struct NetState {
  bool started = false;
  std::vector<int> tokens;
  std::vector<int64_t> ages;
  std::vector<double> entered_time;
  std::vector<int64_t> fired;
  std::vector<glm::vec3> reference;
  std::vector<uint8_t> has_reference;
};

class PetriNet {
public:
  /// Adds a place. Throws InvalidInput on an empty or duplicate name.
  int add_place(const std::string &name, bool initial = false);
  /// Adds a transition. Throws InvalidInput on an empty or duplicate name, a
  /// dangling arc (place index out of range), no input, a negative delay or
  /// a ChannelMean query without a channel.
  int add_transition(const Transition &t);

  int num_places() const { return static_cast<int>(places_.size()); }
  int num_transitions() const { return static_cast<int>(transitions_.size()); }
  const std::string &place_name(int p) const;
  const Transition &transition(int t) const;
  /// Index of a place by name. Throws InvalidInput naming it if absent.
  int place_index(const std::string &name) const;

  /// Checks the net as a whole: at least one place, exactly one initial
  /// token (single-token semantics of the thesis). Throws InvalidInput.
  void validate() const;

  /// Puts the token on the initial place and returns it as entered (apply
  /// its operators before the first step); `time` is the surface's time
  /// then. Calls validate().
  std::vector<int> start(double time = 0.0);
  /// Evaluates every transition at the end of a step, against the marking
  /// from before this call (a token moves at most one arc per step; of two
  /// transitions sharing a marked input the first declared wins). Returns
  /// the places entered, in order, without duplicates.
  std::vector<int> advance(const Surface &s);
  /// Records the reference centroids of MeanDisplacement queries leaving the
  /// marked places (call once the entered places' operators have run, so
  /// their selections exist). advance() records any still unset.
  void capture_references(const Surface &s);

  /// Tokens per place.
  const std::vector<int> &marking() const { return st_.tokens; }
  /// Steps each place has been marked for (0 on entry).
  const std::vector<int64_t> &ages() const { return st_.ages; }
  bool started() const { return st_.started; }
  /// A place with no outgoing transition is marked and nothing can fire.
  bool finished() const;
  /// Times each transition has fired since start().
  const std::vector<int64_t> &fire_counts() const { return st_.fired; }

  /// The running state, to copy or store (a pickled net).
  NetState state() const;
  /// Puts a state taken from a net of the same places and transitions back.
  /// Throws InvalidInput (naming the field) when a size does not match, a
  /// count is negative, a time or centroid is not finite, or a net not
  /// started has any state.
  void restore(const NetState &state);

  /// Evaluates a query on a surface: false when the selection or channel
  /// does not exist or selects nothing. `elapsed` is for ElapsedTime,
  /// `reference` for MeanDisplacement.
  static bool evaluate(const Query &q, const Surface &s, double elapsed,
                       const glm::vec3 *reference);
  /// The measured value of a query (NaN when undefined, see evaluate()).
  static double measure(const Query &q, const Surface &s, double elapsed,
                        const glm::vec3 *reference);

  /// Reachability, dead transitions and boundedness from the initial
  /// marking, exploring at most `max_markings` markings and `cap` tokens per
  /// place (beyond either the net is reported unbounded). `stop`, when
  /// given, is polled every 4096 markings; when it returns true the search
  /// ends and AnalysisStopped is thrown.
  NetAnalysis analyze(int64_t max_markings = 100000, int cap = 64,
                      const std::function<bool()> &stop = {}) const;

private:
  struct Place {
    std::string name;
    bool initial = false;
  };
  bool enabled_structurally(const Transition &t, const std::vector<int> &tokens) const;

  std::vector<Place> places_;
  std::vector<Transition> transitions_;
  NetState st_; // what start() and advance() change
};

/// Parses "soft" | "timed" | "conditional"; throws InvalidInput naming it.
TransitionKind parse_transition_kind(const std::string &s);
/// Parses "point_count" | "elapsed_time" | "surface_time" | "mean_height" |
/// "mean_displacement" | "region_size" | "channel_mean".
QueryKind parse_query_kind(const std::string &s);
/// Parses "<" | "<=" | ">" | ">=".
Compare parse_compare(const std::string &s);

} // namespace velogrow
