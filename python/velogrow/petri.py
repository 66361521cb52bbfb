"""Petri nets that apply operators (thesis 5.2): :class:`PetriNet`.

The net's structure, marking and transition evaluation live in C++
(``velogrow/auto/petri_net.hpp``); this module binds operator calls to places
and drives the net alongside ``Surface.step()``. A net is a dict (or JSON text, or a JSON /
TOML file holding the same)::

    {
      "name": "tower",
      "places": [
        {"name": "S1", "initial": true},
        {"name": "S2", "on_enter": [{"op": "select_plane_radius",
                                      "params": {"center": [0, 0, 6], "radius": 2,
                                                 "channel": "tower"}}]},
        {"name": "S3", "on_enter": [{"op": "inflate", "params": {"mask": "tower"}}]},
        {"name": "S4", "on_enter": [{"op": "erase"}]}
      ],
      "transitions": [
        {"name": "T1", "kind": "soft", "from": ["S1"], "to": ["S2"]},
        {"name": "T2", "kind": "soft", "from": ["S2"], "to": ["S3"]},
        {"name": "T3", "kind": "timed", "steps": 3, "from": ["S3"], "to": ["S4"]}
      ]
    }

Places run ``on_enter`` operators when the token arrives and ``while_marked``
operators before every step while it stays. Transitions are ``soft`` (fire
when an input is marked), ``timed`` (``steps`` steps after the input was
entered) or ``conditional`` (``query`` compared with ``threshold`` by
``compare``: ``point_count``, ``elapsed_time``, ``surface_time``,
``mean_height`` (of ``selection`` along ``axis``), ``mean_displacement`` (of
the ``selection``'s centroid since entry), ``region_size``, ``channel_mean``
(of ``channel`` over ``selection``)). Transitions are evaluated at the end of
every step; a token crosses at most one transition per step.

Operators are the functions of :mod:`velogrow.ops`; parameters are checked
against their signatures when the net is built. Several nets may run on one
surface: :func:`run` steps a surface and advances them all.
"""

from __future__ import annotations

import copy
import inspect
import json
import pathlib
import tomllib
from typing import Any, Iterable, Mapping, Optional, Union

from . import _core, ops

__all__ = ["PetriNet", "OPERATORS", "run"]

# vg.ops functions that are not operators on a surface's state.
_NOT_OPERATORS = {"as_mask", "snap", "active"}
OPERATORS = {
    name: getattr(ops, name)
    for name in ops.__all__
    if callable(getattr(ops, name)) and not isinstance(getattr(ops, name), type)
    and name not in _NOT_OPERATORS
}

_PLACE_KEYS = {"name", "initial", "on_enter", "while_marked"}
_TRANSITION_KEYS = {"name", "kind", "from", "to", "steps", "query", "compare", "threshold",
                    "selection", "channel", "axis"}
#: Largest 'steps' of a timed transition (the core counts steps in int32).
_MAX_STEPS = 2**31 - 1
_QUERIES = {"point_count", "elapsed_time", "surface_time", "mean_height", "mean_displacement",
            "region_size", "channel_mean"}

Spec = Union[Mapping[str, Any], str, pathlib.Path]


def _bad(msg: str) -> Exception:
    return _core.InvalidInputError(msg)


def _bad_type(msg: str) -> Exception:
    return _core.InvalidTypeError(msg)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_value(where: str, pname: str, value, default) -> None:
    # Type checks against the default's type: the operators' annotations are
    # loose unions, the defaults say what a plain value must be.
    if default is inspect.Parameter.empty or default is None:
        return
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise _bad_type(f"{where}: parameter '{pname}' must be a bool, got {value!r}")
    elif isinstance(default, int):
        if not (isinstance(value, int) and not isinstance(value, bool)):
            raise _bad_type(f"{where}: parameter '{pname}' must be an integer, got {value!r}")
    elif isinstance(default, float):
        if not _is_number(value):
            raise _bad_type(f"{where}: parameter '{pname}' must be a number, got {value!r}")
    elif isinstance(default, str) and pname not in ("trend",):
        if not isinstance(value, str):
            raise _bad_type(f"{where}: parameter '{pname}' must be a string, got {value!r}")
    elif isinstance(default, tuple):
        if not (isinstance(value, (list, tuple)) and all(_is_number(x) for x in value)):
            raise _bad_type(f"{where}: parameter '{pname}' must be a list of numbers, got {value!r}")


def _operator(where: str, call) -> tuple:
    if not isinstance(call, Mapping):
        raise _bad_type(f"{where}: an operator must be a dict like {{'op': 'thorn', "
                        f"'params': {{...}}}}, got {call!r}")
    extra = set(call) - {"op", "params"}
    if extra:
        raise _bad(f"{where}: unknown key(s) {sorted(extra)} (expected 'op', 'params')")
    name = call.get("op")
    if not isinstance(name, str):
        raise _bad_type(f"{where}: 'op' must be an operator name, got {name!r}")
    if name not in OPERATORS:
        raise _bad(f"{where}: unknown operator '{name}' (known: {', '.join(sorted(OPERATORS))})")
    params = call.get("params", {})
    if not isinstance(params, Mapping):
        raise _bad_type(f"{where}: 'params' of '{name}' must be a dict, got {params!r}")
    fn = OPERATORS[name]
    sig = inspect.signature(fn)
    accepted = list(sig.parameters)[1:]  # the first is the surface
    for k, v in params.items():
        if k not in accepted:
            raise _bad(f"{where}: operator '{name}' has no parameter '{k}' "
                       f"(parameters: {', '.join(accepted)})")
        _check_value(f"{where} ('{name}')", k, v, sig.parameters[k].default)
    for k in accepted:
        p = sig.parameters[k]
        if p.default is inspect.Parameter.empty and k not in params:
            raise _bad(f"{where}: operator '{name}' needs parameter '{k}'")
    return fn, dict(params)


def _load(spec: Spec) -> dict:
    if isinstance(spec, str) and spec.lstrip().startswith(("{", "[")):
        # JSON text (it was read as a file name: "cannot read net file {"name": ...").
        try:
            d = json.loads(spec)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise _core.FileFormatError(f"the net's JSON text is not valid: {exc}") from None
        if not isinstance(d, dict):
            raise _core.FileFormatError(f"a net's JSON text must hold an object, got "
                                        f"{type(d).__name__}")
        return d
    if isinstance(spec, (str, pathlib.Path)):
        path = pathlib.Path(spec)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise _core.FileIOError(f"cannot read net file {path}: {exc}") from exc
        except UnicodeDecodeError as exc:
            raise _core.FileFormatError(f"{path}: not a valid net file: not UTF-8 text ({exc})") from exc
        try:
            d = tomllib.loads(text) if path.suffix.lower() == ".toml" else json.loads(text)
        except (json.JSONDecodeError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise _core.FileFormatError(f"{path}: not a valid net file: {exc}") from exc
        except RecursionError:
            raise _core.FileFormatError(f"{path}: not a valid net file: nested too deeply") from None
        if not isinstance(d, dict):
            raise _core.FileFormatError(
                f"{path}: a net file must hold an object with 'places' (and 'transitions'), "
                f"got {type(d).__name__}")
        return d
    if not isinstance(spec, Mapping):
        raise _bad_type(f"a net must be a dict or a file path, got {type(spec).__name__}")
    return dict(spec)


def _names(where: str, v) -> list:
    if isinstance(v, str):
        return [v]
    if not isinstance(v, (list, tuple)) or not all(isinstance(x, str) for x in v):
        raise _bad_type(f"{where} must be a place name or a list of them, got {v!r}")
    return list(v)


class PetriNet:
    """A single-token Petri net whose places apply :mod:`velogrow.ops` operators.

    ``spec`` is a dict or the path of a JSON/TOML file (see the module doc).
    Raises InvalidInputError / InvalidTypeError naming the place, transition or
    parameter at fault."""

    def __init__(self, spec: Spec, name: Optional[str] = None):
        d = _load(spec)
        try:  # what pickling rebuilds the net from
            self._spec = copy.deepcopy(dict(d))
        except Exception:  # an exotic parameter object: pickling will say so
            self._spec = d
        extra = set(d) - {"name", "places", "transitions"}
        if extra:
            raise _bad(f"net: unknown key(s) {sorted(extra)} (expected name, places, transitions)")
        self.name = name or d.get("name") or "net"
        if not isinstance(self.name, str):
            raise _bad_type(f"net name must be a string, got {self.name!r}")
        places = d.get("places")
        if not isinstance(places, list) or not places:
            raise _bad("net: 'places' must be a non-empty list of place dicts")
        self._net = _core._PetriNet()
        self._enter: dict = {}
        self._while: dict = {}
        self._measured: list = []  # (transition, "selection" / "channel", name)
        for i, p in enumerate(places):
            if not isinstance(p, Mapping):
                raise _bad_type(f"place {i}: must be a dict, got {p!r}")
            pname = p.get("name")
            if not isinstance(pname, str):
                raise _bad_type(f"place {i}: 'name' must be a string, got {pname!r}")
            where = f"place '{pname}'"
            extra = set(p) - _PLACE_KEYS
            if extra:
                raise _bad(f"{where}: unknown key(s) {sorted(extra)}")
            initial = p.get("initial", False)
            if not isinstance(initial, bool):
                raise _bad_type(f"{where}: 'initial' must be true or false, got {initial!r}")
            self._net.add_place(pname, initial)
            for key, store in (("on_enter", self._enter), ("while_marked", self._while)):
                calls = p.get(key, [])
                if not isinstance(calls, list):
                    raise _bad_type(f"{where}: '{key}' must be a list of operators")
                store[pname] = [_operator(f"{where}, {key}[{k}]", c) for k, c in enumerate(calls)]
        for i, t in enumerate(d.get("transitions", [])):
            if not isinstance(t, Mapping):
                raise _bad_type(f"transition {i}: must be a dict, got {t!r}")
            tname = t.get("name", f"T{i + 1}")
            if not isinstance(tname, str):
                raise _bad_type(f"transition {i}: 'name' must be a string, got {tname!r}")
            where = f"transition '{tname}'"
            extra = set(t) - _TRANSITION_KEYS
            if extra:
                raise _bad(f"{where}: unknown key(s) {sorted(extra)}")
            kind = t.get("kind", "soft")
            if not isinstance(kind, str):
                raise _bad_type(f"{where}: 'kind' must be a string, got {kind!r}")
            inputs = _names(f"{where}: 'from'", t.get("from", []))
            outputs = _names(f"{where}: 'to'", t.get("to", []))
            known = set(self._net.places)
            for pn in inputs + outputs:
                if pn not in known:
                    raise _bad(f"{where}: dangling arc to unknown place '{pn}'")
            steps = t.get("steps", 0)
            if not (isinstance(steps, int) and not isinstance(steps, bool)):
                raise _bad_type(f"{where}: 'steps' must be an integer, got {steps!r}")
            if not 0 <= steps <= _MAX_STEPS:
                raise _bad(f"{where}: 'steps' must be in [0, {_MAX_STEPS}], got {steps}")
            if kind == "timed" and "steps" not in t:
                raise _bad(f"{where}: a timed transition needs 'steps'")
            kw = {}
            stray = sorted(k for k in ("query", "compare", "threshold", "selection", "channel",
                                       "axis") if k in t)
            if kind != "conditional" and stray:
                raise _bad(f"{where}: {', '.join(map(repr, stray))} only apply to a conditional "
                           f"transition, not a {kind} one (it would be ignored)")
            if kind == "conditional":
                q = t.get("query")
                if not isinstance(q, str) or q not in _QUERIES:
                    raise _bad(f"{where}: unknown query {q!r} (known: {', '.join(sorted(_QUERIES))})")
                thr = t.get("threshold")
                if not _is_number(thr):
                    raise _bad_type(f"{where}: 'threshold' must be a number, got {thr!r}")
                axis = t.get("axis", (0.0, 0.0, 1.0))
                if not (isinstance(axis, (list, tuple)) and len(axis) == 3
                        and all(_is_number(a) for a in axis)):
                    raise _bad_type(f"{where}: 'axis' must be three numbers, got {axis!r}")
                kw = dict(query=q, compare=t.get("compare", ">="), threshold=float(thr),
                          selection=t.get("selection", ""), channel=t.get("channel", ""),
                          axis=tuple(float(a) for a in axis))
                for k in ("compare", "selection", "channel"):
                    if not isinstance(kw[k], str):
                        raise _bad_type(f"{where}: '{k}' must be a string, got {kw[k]!r}")
                self._measured += [(tname, k, kw[k]) for k in ("selection", "channel") if kw[k]]
            try:
                self._net.add_transition(tname, kind, inputs, outputs, steps, **kw)
            except _core.InvalidInputError as exc:
                raise _bad(f"{where}: {exc}") from None
        self._net.validate()

    # --- structure ---------------------------------------------------------
    @property
    def places(self) -> list:
        return list(self._net.places)

    @property
    def transitions(self) -> list:
        return list(self._net.transitions)

    @property
    def marked(self) -> list:
        """Names of the marked places (empty before :meth:`start`)."""
        return list(self._net.marked)

    @property
    def finished(self) -> bool:
        """The token sits on a place no transition leaves."""
        return bool(self._net.finished)

    @property
    def fire_counts(self) -> dict:
        return dict(self._net.fire_counts)

    def analyze(self, max_markings: int = 100000, cap: int = 64) -> dict:
        """Reachability of every place, dead transitions and boundedness from the
        initial marking (conditions assumed satisfiable). Ctrl-C ends a long
        search (KeyboardInterrupt)."""
        return self._net.analyze(max_markings, cap)

    # --- running -------------------------------------------------------------
    def _apply(self, s, pn: str, kind: str, calls) -> None:
        # An operator's own message ("radius must be a finite number >= 0, got -2") did not
        # say which net, place and call gave it; values are only checked when they are used.
        for k, (fn, params) in enumerate(calls):
            try:
                fn(s, **params)
            except _core.VelogrowError as exc:
                raise type(exc)(f"net '{self.name}', place '{pn}', {kind}[{k}] "
                                f"('{fn.__name__}'): {exc}") from exc

    def _enter_places(self, s, names: Iterable[str], before) -> list:
        # A failing operator left the token in the place with its transition counted and its
        # operators never applied, for good: the net and the surface are put back as they were
        # before the transitions fired.
        names = list(names)
        # Any call may change the surface before it fails, so a copy is kept whenever there is
        # one; a transition fires rarely.
        kept = s.copy() if any(self._enter[pn] for pn in names) else None
        try:
            for pn in names:
                self._apply(s, pn, "on_enter", self._enter[pn])
        except BaseException:
            self._net._restore(before)
            if kept is not None:
                s._assign(kept)
            raise
        self._net.capture_references(s)
        return names

    def _written_names(self) -> set:
        """Every string an operator of this net is given: the channels it may write."""
        names = set()

        def collect(v):
            if isinstance(v, str):
                names.add(v)
            elif isinstance(v, Mapping):
                for x in v.values():
                    collect(x)
            elif isinstance(v, (list, tuple)):
                for x in v:
                    collect(x)

        for calls in list(self._enter.values()) + list(self._while.values()):
            for _fn, params in calls:
                collect(params)
        return names

    def _check_measured(self, s) -> None:
        # A condition on a channel that is neither on the surface nor named by
        # any of the net's operators is a misspelt name: it would measure
        # NaN and never fire.
        have = set(s.channels)
        written = self._written_names()
        for tname, what, name in self._measured:
            if name not in have and name not in written:
                known = ", ".join(sorted(have | written)) or "none"
                raise _bad(f"transition '{tname}': its {what} '{name}' is not on the surface and "
                           f"no operator of net '{self.name}' writes it, so it would never fire "
                           f"(channels known: {known})")

    def start(self, s) -> list:
        """Puts the token on the initial place and applies its operators. Raises
        InvalidInputError if a conditional transition measures a channel that
        neither the surface has nor any of the net's operators names."""
        self._check_measured(s)
        before = self._net._state()
        return self._enter_places(s, self._net.start(s.time), before)

    def before_step(self, s) -> None:
        """Applies the ``while_marked`` operators of the marked places."""
        if not self._net.started:
            self.start(s)
        for pn in self._net.marked:
            self._apply(s, pn, "while_marked", self._while[pn])

    def advance(self, s) -> list:
        """Evaluates the transitions after a step and applies the operators of the
        places entered; returns their names."""
        if not self._net.started:
            return self.start(s)
        before = self._net._state()
        return self._enter_places(s, self._net.advance(s), before)

    def __reduce__(self):
        # Rebuilt from its (validated) spec, then its running state put back.
        return (_net_from_pickle, (self._spec, self.name, self._net._state()))

    def __repr__(self) -> str:
        return (f"PetriNet({self.name!r}, places={self.places}, "
                f"transitions={self.transitions}, marked={self.marked})")


def _net_from_pickle(spec, name, state) -> PetriNet:
    net = PetriNet(spec, name)
    net._net._restore(state)
    return net


def run(s, nets: Union[PetriNet, Iterable[PetriNet]], steps: int, until_finished: bool = False,
        callback=None) -> int:
    """Steps ``s`` ``steps`` times, advancing every net after each step (nets not
    yet started are started first). With ``until_finished`` stops early once every
    net is finished. ``callback(step_index)`` runs after each step. Returns the
    steps done."""
    nets = [nets] if isinstance(nets, PetriNet) else list(nets)
    for k, n in enumerate(nets):
        if not isinstance(n, PetriNet):
            raise _bad_type(f"nets[{k}] must be a PetriNet, got {type(n).__name__}")
        if any(m is n for m in nets[:k]):
            raise _bad(f"net '{n.name}' is given twice (it would advance twice per step)")
    if not (isinstance(steps, int) and steps >= 0):
        raise _bad(f"steps must be a non-negative integer, got {steps!r}")
    for n in nets:
        if not n._net.started:
            n.start(s)
    done = 0
    for k in range(steps):
        if until_finished and all(n.finished for n in nets):
            break
        for n in nets:
            n.before_step(s)
        s.step()
        for n in nets:
            n.advance(s)
        done += 1
        if callback is not None:
            callback(k)
    return done
