// Bindings of velogrow/auto/petri_net.hpp as velogrow._core._PetriNet (the
// structure and evaluation; velogrow.PetriNet binds operators to places).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <vector>

#include "claim.hpp"
#include "common.hpp"
#include "velogrow/auto/petri_net.hpp"
#include "velogrow/surface/surface.hpp"

namespace py = pybind11;

namespace velogrow::py_bind {

namespace {
std::vector<std::string> names_of(const PetriNet &net, const std::vector<int> &idx) {
  std::vector<std::string> out;
  for (int p : idx)
    out.push_back(net.place_name(p));
  return out;
}

Query query_of(const std::string &query, const std::string &compare, double threshold,
               const std::string &selection, const std::string &channel, const py::handle &axis) {
  Query q;
  q.kind = parse_query_kind(query);
  q.compare = parse_compare(compare);
  q.threshold = threshold;
  q.selection = selection;
  q.channel = channel;
  auto a = float_rows(axis, "axis", 3, 0);
  q.axis = {a.data()[0], a.data()[1], a.data()[2]};
  return q;
}
} // namespace

void bind_petri(py::module_ &m) {
  py::class_<PetriNet>(m, "_PetriNet")
      .def(py::init<>())
      .def("add_place", &PetriNet::add_place, py::arg("name"), py::arg("initial") = false)
      .def(
          "add_transition",
          [](PetriNet &net, const std::string &name, const std::string &kind,
             const std::vector<std::string> &inputs, const std::vector<std::string> &outputs,
             int delay, const std::string &query, const std::string &compare, double threshold,
             const std::string &selection, const std::string &channel, const py::object &axis) {
            Transition t;
            t.name = name;
            t.kind = parse_transition_kind(kind);
            for (const auto &n : inputs)
              t.inputs.push_back(net.place_index(n));
            for (const auto &n : outputs)
              t.outputs.push_back(net.place_index(n));
            t.delay_steps = delay;
            if (t.kind == TransitionKind::Conditional)
              t.query = query_of(query, compare, threshold, selection, channel, axis);
            return net.add_transition(t);
          },
          py::arg("name"), py::arg("kind"), py::arg("inputs"), py::arg("outputs"),
          py::arg("delay") = 0, py::arg("query") = "point_count",
          py::arg("compare") = ">=", py::arg("threshold") = 0.0, py::arg("selection") = "",
          py::arg("channel") = "", py::arg("axis") = py::make_tuple(0.0, 0.0, 1.0))
      .def_property_readonly("num_places", &PetriNet::num_places)
      .def_property_readonly("num_transitions", &PetriNet::num_transitions)
      .def_property_readonly("places",
                             [](const PetriNet &n) {
                               std::vector<std::string> out;
                               for (int p = 0; p < n.num_places(); ++p)
                                 out.push_back(n.place_name(p));
                               return out;
                             })
      .def_property_readonly("transitions",
                             [](const PetriNet &n) {
                               std::vector<std::string> out;
                               for (int t = 0; t < n.num_transitions(); ++t)
                                 out.push_back(n.transition(t).name);
                               return out;
                             })
      .def("validate", &PetriNet::validate)
      .def(
          "start", [](PetriNet &n, double time) { return names_of(n, n.start(time)); },
          py::arg("time") = 0.0)
      .def(
          "advance",
          [](PetriNet &n, const Surface &s) {
            SurfaceClaim claim(s);
            return names_of(n, n.advance(s));
          },
          py::arg("surface"))
      .def("capture_references", &PetriNet::capture_references, py::arg("surface"))
      .def_property_readonly("started", &PetriNet::started)
      .def_property_readonly("finished", &PetriNet::finished)
      .def_property_readonly("marking",
                             [](const PetriNet &n) {
                               py::dict d;
                               for (int p = 0; p < n.num_places(); ++p)
                                 if (n.started())
                                   d[py::str(n.place_name(p))] = n.marking()[p];
                               return d;
                             })
      .def_property_readonly("marked",
                             [](const PetriNet &n) {
                               std::vector<std::string> out;
                               if (n.started())
                                 for (int p = 0; p < n.num_places(); ++p)
                                   if (n.marking()[p] > 0)
                                     out.push_back(n.place_name(p));
                               return out;
                             })
      .def_property_readonly("fire_counts",
                             [](const PetriNet &n) {
                               py::dict d;
                               if (n.started())
                                 for (int t = 0; t < n.num_transitions(); ++t)
                                   d[py::str(n.transition(t).name)] = n.fire_counts()[t];
                               return d;
                             })
      .def(
          "_state",
          [](const PetriNet &n) {
            const NetState st = n.state();
            std::vector<std::array<float, 3>> refs;
            for (const glm::vec3 &c : st.reference)
              refs.push_back({c.x, c.y, c.z});
            return py::make_tuple(
                st.started, st.tokens, st.ages, st.entered_time, st.fired, refs,
                std::vector<int>(st.has_reference.begin(), st.has_reference.end()));
          },
          "The running state as a tuple of lists (for pickling).")
      .def(
          "_restore",
          [](PetriNet &n, const py::tuple &t) {
            if (t.size() != 7)
              throw InvalidInput("a net state has 7 fields, got " + std::to_string(t.size()));
            NetState st;
            try {
              st.started = t[0].cast<bool>();
              st.tokens = t[1].cast<std::vector<int>>();
              st.ages = t[2].cast<std::vector<int64_t>>();
              st.entered_time = t[3].cast<std::vector<double>>();
              st.fired = t[4].cast<std::vector<int64_t>>();
              for (const auto &c : t[5].cast<std::vector<std::array<float, 3>>>())
                st.reference.push_back({c[0], c[1], c[2]});
              for (int f : t[6].cast<std::vector<int>>()) {
                if (f != 0 && f != 1)
                  throw InvalidInput("a net state's reference flags must be 0 or 1");
                st.has_reference.push_back(static_cast<uint8_t>(f));
              }
            } catch (const py::cast_error &) {
              throw InvalidInput("a net state holds a value of the wrong type");
            }
            n.restore(st);
          },
          "Puts back a state from _state() of a net of the same structure.")
      .def(
          "analyze",
          [](const PetriNet &n, int64_t max_markings, int cap) {
            // Ctrl-C ends a long search (KeyboardInterrupt).
            NetAnalysis a;
            try {
              a = n.analyze(max_markings, cap, [] { return PyErr_CheckSignals() != 0; });
            } catch (const AnalysisStopped &) {
              throw py::error_already_set();
            }
            py::dict d;
            py::dict reach;
            for (int p = 0; p < n.num_places(); ++p)
              reach[py::str(n.place_name(p))] = static_cast<bool>(a.reachable[p]);
            d["reachable"] = reach;
            d["unreachable"] = names_of(n, a.unreachable);
            std::vector<std::string> dead;
            for (int t : a.dead)
              dead.push_back(n.transition(t).name);
            d["dead_transitions"] = dead;
            d["bounded"] = a.bounded;
            d["bound"] = a.bound;
            d["markings"] = a.markings;
            return d;
          },
          py::arg("max_markings") = 100000, py::arg("cap") = 64);
  m.def(
      "_measure_query",
      [](const Surface &s, const std::string &query, const std::string &selection,
         const std::string &channel, const py::object &axis) {
        SurfaceClaim claim(s);
        return PetriNet::measure(query_of(query, ">=", 0.0, selection, channel, axis), s, 0.0,
                                 nullptr);
      },
      py::arg("surface"), py::arg("query"), py::arg("selection") = "", py::arg("channel") = "",
      py::arg("axis") = py::make_tuple(0.0, 0.0, 1.0));
}

} // namespace velogrow::py_bind
