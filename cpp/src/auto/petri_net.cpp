#include "velogrow/auto/petri_net.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <set>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The selection as a per-point flag; nullptr means every point. Sets `ok`
// to false when the named channel does not exist.
const Array<int32_t> *selection_of(const Query &q, const Surface &s, bool &ok) {
  ok = true;
  if (q.selection.empty())
    return nullptr;
  const auto &ic = s.int_channels();
  auto it = ic.find(q.selection);
  if (it == ic.end()) {
    ok = false;
    return nullptr;
  }
  return &it->second;
}

bool selected(const Array<int32_t> *sel, int32_t i) {
  return !sel || (*sel)[i] != 0;
}

// Centroid of the selection; false when it selects nothing.
bool centroid(const Query &q, const Surface &s, glm::vec3 &out) {
  bool ok = false;
  const Array<int32_t> *sel = selection_of(q, s, ok);
  if (!ok)
    return false;
  glm::dvec3 sum(0.0);
  int64_t n = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (selected(sel, i)) {
      sum += glm::dvec3(s.positions()[i]);
      ++n;
    }
  if (n == 0)
    return false;
  out = glm::vec3(sum / static_cast<double>(n));
  return true;
}

} // namespace

TransitionKind parse_transition_kind(const std::string &s) {
  if (s == "soft")
    return TransitionKind::Soft;
  if (s == "timed")
    return TransitionKind::Timed;
  if (s == "conditional")
    return TransitionKind::Conditional;
  throw InvalidInput("unknown transition kind '" + s + "' (expected soft, timed or conditional)");
}

QueryKind parse_query_kind(const std::string &s) {
  if (s == "point_count")
    return QueryKind::PointCount;
  if (s == "elapsed_time")
    return QueryKind::ElapsedTime;
  if (s == "surface_time")
    return QueryKind::SurfaceTime;
  if (s == "mean_height")
    return QueryKind::MeanHeight;
  if (s == "mean_displacement")
    return QueryKind::MeanDisplacement;
  if (s == "region_size")
    return QueryKind::RegionSize;
  if (s == "channel_mean")
    return QueryKind::ChannelMean;
  throw InvalidInput("unknown query '" + s +
                     "' (expected point_count, elapsed_time, surface_time, mean_height, "
                     "mean_displacement, region_size or channel_mean)");
}

Compare parse_compare(const std::string &s) {
  if (s == "<")
    return Compare::Less;
  if (s == "<=")
    return Compare::LessEqual;
  if (s == ">")
    return Compare::Greater;
  if (s == ">=")
    return Compare::GreaterEqual;
  throw InvalidInput("unknown comparison '" + s + "' (expected <, <=, > or >=)");
}

int PetriNet::add_place(const std::string &name, bool initial) {
  if (name.empty())
    throw InvalidInput("place name must not be empty");
  for (const auto &p : places_)
    if (p.name == name)
      throw InvalidInput("duplicate place name '" + name + "'");
  places_.push_back({name, initial});
  st_.started = false;
  return num_places() - 1;
}

int PetriNet::add_transition(const Transition &t) {
  if (t.name.empty())
    throw InvalidInput("transition name must not be empty");
  for (const auto &o : transitions_)
    if (o.name == t.name)
      throw InvalidInput("duplicate transition name '" + t.name + "'");
  if (t.inputs.empty())
    throw InvalidInput("transition '" + t.name + "' has no input place");
  for (const auto *arcs : {&t.inputs, &t.outputs})
    for (int p : *arcs)
      if (p < 0 || p >= num_places())
        throw InvalidInput("transition '" + t.name + "' has a dangling arc to place index " +
                           std::to_string(p) + " (the net has " + std::to_string(num_places()) +
                           " places)");
  if (t.kind == TransitionKind::Timed && t.delay_steps < 0)
    throw InvalidInput("transition '" + t.name + "' has a negative delay " +
                       std::to_string(t.delay_steps));
  if (t.kind == TransitionKind::Conditional) {
    if (t.query.kind == QueryKind::ChannelMean && t.query.channel.empty())
      throw InvalidInput("transition '" + t.name + "': channel_mean needs a channel");
    if (!std::isfinite(t.query.threshold))
      throw InvalidInput("transition '" + t.name + "' has a non-finite threshold " +
                         std::to_string(t.query.threshold));
    if (t.query.kind == QueryKind::MeanHeight && !(glm::length(t.query.axis) > 1e-12f))
      throw InvalidInput("transition '" + t.name + "': mean_height needs a non-zero axis");
  }
  transitions_.push_back(t);
  if (t.kind == TransitionKind::Conditional && t.query.kind == QueryKind::MeanHeight)
    transitions_.back().query.axis = glm::normalize(t.query.axis);
  st_.started = false;
  return num_transitions() - 1;
}

const std::string &PetriNet::place_name(int p) const {
  if (p < 0 || p >= num_places())
    throw InvalidInput("place index " + std::to_string(p) + " is out of range");
  return places_[p].name;
}

const Transition &PetriNet::transition(int t) const {
  if (t < 0 || t >= num_transitions())
    throw InvalidInput("transition index " + std::to_string(t) + " is out of range");
  return transitions_[t];
}

int PetriNet::place_index(const std::string &name) const {
  for (int p = 0; p < num_places(); ++p)
    if (places_[p].name == name)
      return p;
  throw InvalidInput("unknown place '" + name + "'");
}

void PetriNet::validate() const {
  if (places_.empty())
    throw InvalidInput("the net has no places");
  int initial = 0;
  for (const auto &p : places_)
    initial += p.initial ? 1 : 0;
  if (initial == 0)
    throw InvalidInput("the net has no initial token (mark one place initial)");
  if (initial > 1)
    throw InvalidInput("the net has " + std::to_string(initial) +
                       " initial tokens; single-token nets take exactly one");
}

std::vector<int> PetriNet::start(double time) {
  validate();
  const std::size_t n = places_.size();
  st_.tokens.assign(n, 0);
  st_.ages.assign(n, 0);
  st_.entered_time.assign(n, time);
  st_.fired.assign(transitions_.size(), 0);
  st_.reference.assign(transitions_.size(), glm::vec3(0.0f));
  st_.has_reference.assign(transitions_.size(), 0);
  std::vector<int> entered;
  for (int p = 0; p < num_places(); ++p)
    if (places_[p].initial) {
      st_.tokens[p] = 1;
      entered.push_back(p);
    }
  st_.started = true;
  return entered;
}

namespace {
// The size a state's arrays must have: `n` once started, else 0.
std::size_t started_or(bool started, std::size_t n) {
  return started ? n : 0;
}
} // namespace

NetState PetriNet::state() const {
  return st_;
}

void PetriNet::restore(const NetState &st) {
  const std::size_t np = started_or(st.started, places_.size());
  const std::size_t nt = started_or(st.started, transitions_.size());
  const auto sized = [](const char *what, std::size_t got, std::size_t want) {
    if (got != want)
      throw InvalidInput(std::string("a net state's ") + what + " has " + std::to_string(got) +
                         " entries, the net needs " + std::to_string(want));
  };
  sized("tokens", st.tokens.size(), np);
  sized("ages", st.ages.size(), np);
  sized("entry times", st.entered_time.size(), np);
  sized("fire counts", st.fired.size(), nt);
  sized("references", st.reference.size(), nt);
  sized("reference flags", st.has_reference.size(), nt);
  for (std::size_t p = 0; p < np; ++p)
    if (st.tokens[p] < 0 || st.ages[p] < 0 || !std::isfinite(st.entered_time[p]))
      throw InvalidInput("a net state's place '" + places_[p].name +
                         "' has a negative count or a non-finite entry time");
  for (std::size_t k = 0; k < nt; ++k) {
    const glm::vec3 &c = st.reference[k];
    if (st.fired[k] < 0 || st.has_reference[k] > 1 || !std::isfinite(c.x) || !std::isfinite(c.y) ||
        !std::isfinite(c.z))
      throw InvalidInput("a net state's transition '" + transitions_[k].name +
                         "' has a negative fire count or a bad reference");
  }
  st_ = st;
}

void PetriNet::capture_references(const Surface &s) {
  if (!st_.started)
    return;
  for (std::size_t t = 0; t < transitions_.size(); ++t) {
    const Transition &tr = transitions_[t];
    if (st_.has_reference[t] || tr.kind != TransitionKind::Conditional ||
        tr.query.kind != QueryKind::MeanDisplacement)
      continue;
    const bool marked =
        std::any_of(tr.inputs.begin(), tr.inputs.end(), [&](int p) { return st_.tokens[p] > 0; });
    glm::vec3 c;
    if (marked && centroid(tr.query, s, c)) {
      st_.reference[t] = c;
      st_.has_reference[t] = 1;
    }
  }
}

std::vector<int> PetriNet::advance(const Surface &s) {
  if (!st_.started)
    start(s.time());
  capture_references(s);
  for (std::size_t p = 0; p < places_.size(); ++p)
    if (st_.tokens[p] > 0)
      ++st_.ages[p];
  // Transitions see the marking from before this step's firings, so a
  // token crosses one transition per step (thesis figure 5.25: S2 and S3
  // act on consecutive steps); `live` tracks what earlier firings consumed.
  const std::vector<int> before = st_.tokens;
  std::vector<int> live = st_.tokens;
  std::vector<int> produced(places_.size(), 0);
  std::vector<int> entered;
  for (std::size_t t = 0; t < transitions_.size(); ++t) {
    const Transition &tr = transitions_[t];
    std::vector<int> ready;
    for (int p : tr.inputs)
      if (before[p] > 0 && live[p] > 0 && std::find(ready.begin(), ready.end(), p) == ready.end())
        ready.push_back(p);
    if (ready.empty())
      continue;
    bool fire = false;
    switch (tr.kind) {
    case TransitionKind::Soft:
      fire = true;
      break;
    case TransitionKind::Timed:
      fire = std::any_of(ready.begin(), ready.end(),
                         [&](int p) { return st_.ages[p] >= tr.delay_steps; });
      break;
    case TransitionKind::Conditional: {
      double elapsed = 0.0;
      for (int p : ready)
        elapsed = std::max(elapsed, s.time() - st_.entered_time[p]);
      fire = evaluate(tr.query, s, elapsed, st_.has_reference[t] ? &st_.reference[t] : nullptr);
      break;
    }
    }
    if (!fire)
      continue;
    for (int p : ready)
      --live[p];
    for (int p : tr.outputs) {
      ++produced[p];
      if (std::find(entered.begin(), entered.end(), p) == entered.end())
        entered.push_back(p);
    }
    ++st_.fired[t];
    st_.has_reference[t] = 0;
  }
  for (std::size_t p = 0; p < places_.size(); ++p) {
    st_.tokens[p] = live[p] + produced[p];
    if (produced[p] > 0 || st_.tokens[p] == 0) {
      st_.ages[p] = 0;
      st_.entered_time[p] = s.time();
    }
  }
  // A transition whose input was re-entered measures displacement afresh.
  for (std::size_t t = 0; t < transitions_.size(); ++t)
    for (int p : transitions_[t].inputs)
      if (produced[p] > 0)
        st_.has_reference[t] = 0;
  return entered;
}

bool PetriNet::finished() const {
  if (!st_.started)
    return false;
  for (const auto &tr : transitions_)
    for (int p : tr.inputs)
      if (st_.tokens[p] > 0)
        return false;
  return true;
}

double PetriNet::measure(const Query &q, const Surface &s, double elapsed,
                         const glm::vec3 *reference) {
  switch (q.kind) {
  case QueryKind::PointCount:
    return s.num_points();
  case QueryKind::ElapsedTime:
    return elapsed;
  case QueryKind::SurfaceTime:
    return s.time();
  case QueryKind::MeanDisplacement: {
    glm::vec3 c;
    if (!reference || !centroid(q, s, c))
      return kNaN;
    return glm::length(c - *reference);
  }
  default:
    break;
  }
  bool ok = false;
  const Array<int32_t> *sel = selection_of(q, s, ok);
  if (!ok)
    return kNaN;
  const Array<float> *fch = nullptr;
  const Array<int32_t> *ich = nullptr;
  if (q.kind == QueryKind::ChannelMean) {
    if (auto it = s.float_channels().find(q.channel); it != s.float_channels().end())
      fch = &it->second;
    else if (auto jt = s.int_channels().find(q.channel); jt != s.int_channels().end())
      ich = &jt->second;
    else
      return kNaN;
  }
  double sum = 0.0;
  int64_t n = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (!selected(sel, i))
      continue;
    ++n;
    if (q.kind == QueryKind::MeanHeight)
      sum += glm::dot(s.positions()[i], q.axis);
    else if (fch)
      sum += (*fch)[i];
    else if (ich)
      sum += (*ich)[i];
  }
  if (q.kind == QueryKind::RegionSize)
    return static_cast<double>(n);
  return n > 0 ? sum / static_cast<double>(n) : kNaN;
}

bool PetriNet::evaluate(const Query &q, const Surface &s, double elapsed,
                        const glm::vec3 *reference) {
  const double v = measure(q, s, elapsed, reference);
  if (std::isnan(v))
    return false;
  switch (q.compare) {
  case Compare::Less:
    return v < q.threshold;
  case Compare::LessEqual:
    return v <= q.threshold;
  case Compare::Greater:
    return v > q.threshold;
  case Compare::GreaterEqual:
    return v >= q.threshold;
  }
  return false;
}

bool PetriNet::enabled_structurally(const Transition &t, const std::vector<int> &tokens) const {
  return std::any_of(t.inputs.begin(), t.inputs.end(), [&](int p) { return tokens[p] > 0; });
}

NetAnalysis PetriNet::analyze(int64_t max_markings, int cap,
                              const std::function<bool()> &stop) const {
  validate();
  if (max_markings < 1 || cap < 1)
    throw InvalidInput("analyze needs max_markings >= 1 and cap >= 1, got " +
                       std::to_string(max_markings) + " and " + std::to_string(cap));
  NetAnalysis a;
  a.reachable.assign(places_.size(), false);
  std::vector<bool> enabled(transitions_.size(), false);
  std::vector<int> init(places_.size(), 0);
  for (int p = 0; p < num_places(); ++p)
    init[p] = places_[p].initial ? 1 : 0;
  // Breadth-first over markings, firing one transition at a time (the
  // interleavings cover the step-wise firings of advance()).
  std::set<std::vector<int>> seen{init};
  std::deque<std::vector<int>> queue{init};
  int64_t visited = 0;
  while (!queue.empty()) {
    if (stop && ++visited % 4096 == 0 && stop())
      throw AnalysisStopped();
    std::vector<int> m = std::move(queue.front());
    queue.pop_front();
    for (int p = 0; p < num_places(); ++p) {
      if (m[p] > 0)
        a.reachable[p] = true;
      a.bound = std::max(a.bound, m[p]);
    }
    if (a.bound > cap) {
      a.bounded = false;
      break;
    }
    for (std::size_t t = 0; t < transitions_.size(); ++t) {
      const Transition &tr = transitions_[t];
      if (!enabled_structurally(tr, m))
        continue;
      enabled[t] = true;
      std::vector<int> next = m;
      std::vector<int> done;
      for (int p : tr.inputs)
        if (next[p] > 0 && std::find(done.begin(), done.end(), p) == done.end()) {
          --next[p];
          done.push_back(p);
        }
      for (int p : tr.outputs)
        ++next[p];
      if (seen.insert(next).second) {
        if (static_cast<int64_t>(seen.size()) > max_markings) {
          a.bounded = false;
          queue.clear();
          break;
        }
        queue.push_back(std::move(next));
      }
    }
  }
  if (!a.bounded)
    a.bound = -1;
  a.markings = static_cast<int64_t>(seen.size());
  for (int p = 0; p < num_places(); ++p)
    if (!a.reachable[p])
      a.unreachable.push_back(p);
  for (int t = 0; t < num_transitions(); ++t)
    if (!enabled[t])
      a.dead.push_back(t);
  return a;
}

} // namespace velogrow
