"""python -m velogrow: list, describe, grow, batch."""

import os
import pathlib
import subprocess
import sys

import velogrow as vg

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    return subprocess.run([sys.executable, "-m", "velogrow", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=120)


def test_list_and_describe():
    r = cli("list")
    assert r.returncode == 0 and "tomato" in r.stdout and "pear" in r.stdout
    r = cli("describe", "tomato")
    assert r.returncode == 0
    assert "sigma" in r.stdout and "2.25" in r.stdout and "range" in r.stdout


def test_grow_writes_a_state_that_loads(tmp_path):
    out = tmp_path / "t.vgs"
    r = cli("grow", "strawberry", "--seed", "2", "--set", "stage2=2", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "step" in r.stderr  # the progress bar
    s = vg.Surface.load(str(out))
    assert s.num_points > 1000 and s.check().ok


def test_grow_mesh_and_errors(tmp_path):
    out = tmp_path / "t.obj"
    assert cli("grow", "strawberry", "--out", str(out), "--no-progress").returncode == 0
    assert out.stat().st_size > 1000
    r = cli("grow", "strawberry", "--set", "nope=1", "--out", str(tmp_path / "x.vgs"))
    assert r.returncode == 2 and "nope" in r.stderr


def test_batch_writes_every_seed(tmp_path):
    r = cli("batch", "strawberry", "--seeds", "0-2", "--set", "stage2=1", "--out-dir",
            str(tmp_path), "--jobs", "2")
    assert r.returncode == 0, r.stderr
    files = sorted(p.name for p in tmp_path.glob("*.vgs"))
    assert files == ["strawberry_0000.vgs", "strawberry_0001.vgs", "strawberry_0002.vgs"]
