"""velogrow.petri: operator-applying Petri nets (thesis 5.2)."""

import json

import numpy as np
import pytest

import velogrow as vg
from velogrow.petri import PetriNet, run


def tower(steps=3):
    return {
        "name": "tower",
        "places": [
            {"name": "S1", "initial": True},
            {"name": "S2", "on_enter": [{"op": "select_plane_radius",
                                         "params": {"center": [0, 0, 6], "radius": 2.0, "depth": 1.0,
                                                    "channel": "tower"}}]},
            {"name": "S3", "on_enter": [{"op": "inflate", "params": {"mask": "tower"}}]},
            {"name": "S4", "on_enter": [{"op": "erase"}]},
        ],
        "transitions": [
            {"name": "T1", "from": "S1", "to": "S2"},
            {"name": "T2", "from": "S2", "to": "S3"},
            {"name": "T3", "kind": "timed", "steps": steps, "from": "S3", "to": "S4"},
        ],
    }


def test_tower_net_applies_operators_on_entry_and_times_out():
    s = vg.Surface.sphere(6.0)
    net = PetriNet(tower(3))
    marked = []
    for _ in range(6):
        run(s, net, 1)
        marked.append(net.marked[0])
    # S3 entered after step 2, left exactly 3 steps later.
    assert marked == ["S2", "S3", "S3", "S3", "S4", "S4"]
    assert np.abs(s.velocities).max() == 0.0
    assert net.finished
    tops = s.positions[s.channel("tower") > 0, 2]
    assert tops.mean() > 6.0  # the cap (mean ~5.8 when selected) moved up 0.3 in S3
    assert s.check().ok


def test_conditional_fires_when_height_threshold_crossed():
    spec = tower()
    spec["transitions"][2] = {"name": "T3", "kind": "conditional", "query": "mean_height",
                              "selection": "tower", "compare": ">", "threshold": 7.0,
                              "from": "S3", "to": "S4"}
    s = vg.Surface.sphere(6.0)
    net = PetriNet(spec)
    crossed_at = fired_at = None
    for k in range(40):
        run(s, net, 1)
        if "tower" in s.channels and crossed_at is None:
            h = s.positions[s.channel("tower") > 0, 2].mean()
            if h > 7.0:
                crossed_at = k
        if net.marked == ["S4"] and fired_at is None:
            fired_at = k
    assert crossed_at is not None and fired_at == crossed_at


def test_analyze_finds_unreachable_place_and_dead_transition():
    spec = tower()
    spec["places"].append({"name": "island"})
    spec["transitions"].append({"name": "T9", "from": "island", "to": "S1"})
    a = PetriNet(spec).analyze()
    assert a["unreachable"] == ["island"]
    assert a["dead_transitions"] == ["T9"]
    assert a["bounded"] and a["bound"] == 1


@pytest.mark.parametrize("mutate, words", [
    (lambda d: d["places"][2]["on_enter"][0].update(op="inflat"), ["unknown operator", "inflat"]),
    (lambda d: d["places"][2]["on_enter"][0]["params"].update(sped=1.0), ["no parameter", "sped"]),
    (lambda d: d["transitions"][0].update(to="nowhere"), ["dangling arc", "nowhere"]),
    (lambda d: d["places"][0].update(initial=False), ["no initial token"]),
    (lambda d: d["transitions"][2].update(kind="sometimes"), ["transition kind", "sometimes"]),
    (lambda d: d["transitions"][2].update(steps="3"), ["steps", "integer"]),
    (lambda d: d["places"][2]["on_enter"][0]["params"].update(speed="fast"), ["speed", "number"]),
    # These used to reach the binding and come back as its signature dump.
    (lambda d: d["transitions"][2].update(steps=10**20), ["steps", "[0, 2147483647]"]),
    (lambda d: d["transitions"][2].update(steps=-1), ["steps", "got -1"]),
    (lambda d: d["transitions"][2].update(name=["x"]), ["'name' must be a string"]),
    (lambda d: d["transitions"][2].update(kind=["x"]), ["'kind' must be a string"]),
    (lambda d: d["transitions"][2].update(kind="conditional", query=["x"], threshold=1),
     ["unknown query"]),
    (lambda d: d["transitions"][2].update(kind="conditional", query="mean_height", threshold=1,
                                          axis=5), ["'axis' must be three numbers"]),
    # Silently ignored before: a query on a transition that is not conditional.
    (lambda d: d["transitions"][2].update(query="mean_height", threshold=1),
     ["'query'", "'threshold'", "only apply to a conditional"]),
])
def test_validation_errors_name_the_problem(mutate, words):
    d = tower()
    mutate(d)
    with pytest.raises(vg.VelogrowError) as e:
        PetriNet(d)
    for w in words:
        assert w in str(e.value)


def test_loads_from_json_file(tmp_path):
    p = tmp_path / "net.json"
    p.write_text(json.dumps(tower()))
    net = PetriNet(p)
    assert net.places == ["S1", "S2", "S3", "S4"]
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(vg.FileFormatError):
        PetriNet(bad)
    # Nested past Python's recursion limit (a RecursionError leaked), or not
    # an object at all (a TypeError about iterating None leaked).
    for text, words in (("[" * 100000, "nested too deeply"), ("null", "got NoneType"),
                        ("5", "got int"), ("[1, 2]", "got list")):
        bad.write_text(text)
        with pytest.raises(vg.FileFormatError, match=words):
            PetriNet(bad)
    # Not UTF-8 (a UnicodeDecodeError leaked).
    bad.write_bytes(json.dumps(tower()).encode().replace(b'"S1"', b'"S\xff1"'))
    with pytest.raises(vg.FileFormatError, match="not UTF-8"):
        PetriNet(bad)


def test_loads_from_json_text():
    # It was read as a file name: "cannot read net file {"name": ...".
    net = PetriNet(json.dumps(tower()))
    assert net.places == ["S1", "S2", "S3", "S4"]
    with pytest.raises(vg.FileFormatError, match="JSON text is not valid"):
        PetriNet('{"name": "tower", ')


def test_an_operator_failing_in_a_running_net_names_the_net_place_and_call():
    # Values are checked when the operator runs; the message was the operator's alone
    # ("radius must be a finite number >= 0, got -2").
    spec = tower()
    spec["places"][1]["on_enter"][0]["params"]["radius"] = -2.0
    s = vg.Surface.sphere(6.0)
    with pytest.raises(vg.InvalidInputError, match=r"^net 'tower', place 'S2', on_enter\[0\] "
                       r"\('select_plane_radius'\): radius must be .* got -2"):
        run(s, PetriNet(spec), steps=5)


def test_two_nets_run_on_one_surface():
    a, b = tower(2), tower(5)
    b["name"] = "other"
    b["places"][1]["on_enter"][0]["params"].update(center=[0, 0, -6], channel="low")
    b["places"][2]["on_enter"][0]["params"]["mask"] = "low"
    b["places"][3]["on_enter"] = [{"op": "erase", "params": {"mask": "low"}}]
    a["places"][3]["on_enter"] = [{"op": "erase", "params": {"mask": "tower"}}]
    s = vg.Surface.sphere(6.0)
    na, nb = PetriNet(a), PetriNet(b)
    run(s, [na, nb], 5)
    assert na.marked == ["S4"] and nb.marked == ["S3"]
    run(s, [na, nb], 3)
    assert na.finished and nb.finished


def test_ctrl_c_ends_a_long_analysis():
    # Six places each feeding the next: with a large cap and max_markings the
    # search has billions of markings to go through.
    import subprocess
    import sys
    import textwrap
    code = textwrap.dedent("""
        import os, time
        from velogrow import PetriNet
        places = [{"name": f"P{i}", "initial": i == 0} for i in range(6)]
        arcs = [{"name": f"g{i}", "from": f"P{i}", "to": [f"P{i}", f"P{i + 1}"]}
                for i in range(5)]
        net = PetriNet({"name": "flood", "places": places, "transitions": arcs})
        # From another process: the search holds the GIL, so a Python
        # thread could not send it.
        import subprocess
        subprocess.Popen(["sh", "-c", f"sleep 0.5; kill -INT {os.getpid()}"])
        t0 = time.perf_counter()
        try:
            net.analyze(max_markings=10**12, cap=10**6)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", round(time.perf_counter() - t0))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    word, seconds = proc.stdout.split()
    assert word == "interrupted" and int(seconds) < 30


def test_a_condition_on_a_misspelt_channel_is_refused_when_the_net_starts():
    spec = tower()
    spec["transitions"][2] = {"name": "T3", "kind": "conditional", "query": "region_size",
                              "selection": "towr", "threshold": 10, "from": "S3", "to": "S4"}
    s = vg.Surface.sphere(6.0)
    with pytest.raises(vg.InvalidInputError, match=r"transition 'T3': its selection 'towr' is "
                                                   r"not on the surface .* \(channels known: "
                                                   r".*tower.*\)"):
        PetriNet(spec).start(s)
    assert s.channels == {}  # refused before the first place's operators ran
    # Named by an operator of the net (S2 makes "tower"): fine.
    spec["transitions"][2]["selection"] = "tower"
    PetriNet(spec).start(s)
    # On the surface already: fine too.
    spec["transitions"][2]["selection"] = "painted"
    s.set_channel("painted", np.ones(s.num_points, np.float32))
    PetriNet(spec).start(s)


def test_a_running_net_pickles_and_goes_on_the_same():
    import pickle
    s = vg.Surface.sphere(6.0)
    net = PetriNet(tower(3))
    run(s, net, 2)
    assert net.marked == ["S3"]
    copy_s, copy_net = s.copy(), pickle.loads(pickle.dumps(net))
    assert copy_net.marked == net.marked and copy_net.fire_counts == net.fire_counts
    assert copy_net._net._state() == net._net._state()
    run(s, net, 4)
    run(copy_s, copy_net, 4)
    assert copy_net.marked == net.marked == ["S4"]
    assert copy_net.fire_counts == net.fire_counts
    assert copy_s.to_bytes() == s.to_bytes()
    # A net not yet started comes back not started.
    fresh = pickle.loads(pickle.dumps(PetriNet(tower(3))))
    assert fresh.marked == [] and not fresh._net.started


@pytest.mark.parametrize("field, value, words", [
    (1, [1, -1, 0, 0], "negative count"),
    (1, [1, 0], "tokens has 2 entries, the net needs 4"),
    (3, [0.0, float("nan"), 0.0, 0.0], "non-finite entry time"),
    (6, [0, 2, 0], "0 or 1"),
    (2, ["old", 0, 0, 0], "wrong type"),
])
def test_a_tampered_net_state_is_refused(field, value, words):
    s = vg.Surface.sphere(6.0)
    net = PetriNet(tower(3))
    run(s, net, 1)
    state = list(net._net._state())
    state[field] = value
    with pytest.raises(vg.InvalidInputError, match=words):
        PetriNet(tower(3))._net._restore(tuple(state))


def test_a_failing_on_enter_puts_the_net_and_the_surface_back():
    # The token stayed in B with T counted and B's operators never applied, for good; an
    # earlier call of B had already changed the surface.
    s = vg.Surface.sphere(3.0)
    spec = {"places": [{"name": "A", "initial": True},
                       {"name": "B", "on_enter": [{"op": "inflate", "params": {"speed": 2.0}},
                                                  {"op": "thorn", "params": {"center": 10 ** 5}}]}],
            "transitions": [{"name": "T", "from": "A", "to": "B"}]}
    net = vg.PetriNet(spec)
    net.start(s)
    before = s.to_bytes()
    s.step()
    stepped = s.to_bytes()
    with pytest.raises(vg.InvalidInputError, match=r"place 'B', on_enter\[1\] \('thorn'\).*"
                       r"center index 100000 is out of range"):
        net.advance(s)
    assert net.marked == ["A"] and net.fire_counts == {"T": 0}
    assert s.to_bytes() == stepped != before  # the inflate of on_enter[0] is undone
    assert not vg.ops.active(s)


def test_run_names_what_is_not_a_net():
    s = vg.Surface.sphere(3.0)
    with pytest.raises(vg.FileFormatError, match="JSON text must hold an object, got list"):
        vg.PetriNet('[{"name": "A"}]')
    with pytest.raises(vg.InvalidTypeError, match=r"nets\[1\] must be a PetriNet, got int"):
        vg.petri.run(s, [vg.PetriNet(tower()), 5], 1)
    net = vg.PetriNet(tower())
    with pytest.raises(vg.InvalidInputError, match="is given twice"):
        vg.petri.run(s, [net, net], 1)
    assert net.marked == []  # nothing ran


def test_crack_refuses_a_float_channel_before_it_moves_anything():
    # crack set its velocities, then refused its channel: in a net's on_enter, the net was put
    # back and the surface was not.
    s = vg.Surface.sphere(3.0)
    s.set_channel("cr", np.zeros(s.num_points, np.float32))
    with pytest.raises(vg.InvalidInputError, match="already exists as a float channel"):
        vg.ops.crack(s, 0, channel="cr")
    assert not np.any(s.velocities)
