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
    assert "variant fig7.12-upper: --set sigma=0.5" in r.stdout  # table 7.1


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
    # An output location that cannot be made: a message, not a traceback.
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    for args in (["grow", "strawberry", "--no-progress", "--out", str(blocker / "t.obj")],
                 ["batch", "banana", "--seeds", "0", "--jobs", "1", "--out-dir", str(blocker)]):
        r = cli(*args)
        assert r.returncode == 2, r.stderr
        assert "velogrow: error:" in r.stderr and "Traceback" not in r.stderr


def test_batch_writes_every_seed(tmp_path):
    r = cli("batch", "strawberry", "--seeds", "0-2", "--set", "stage2=1", "--out-dir",
            str(tmp_path), "--jobs", "2")
    assert r.returncode == 0, r.stderr
    files = sorted(p.name for p in tmp_path.glob("*.vgs"))
    assert files == ["strawberry_0000.vgs", "strawberry_0001.vgs", "strawberry_0002.vgs"]


def test_batch_on_a_local_dask_cluster_matches_in_process(tmp_path):
    # Two worker processes started for the batch; same seed -> same surface bytes.
    dask_dir, local_dir = tmp_path / "dask", tmp_path / "local"
    args = ["batch", "strawberry", "--seeds", "0-3", "--set", "stage2=1"]
    r = cli(*args, "--out-dir", str(dask_dir), "--scheduler", "local:2")
    assert r.returncode == 0, r.stderr
    assert "wrote 4 models" in r.stdout
    r = cli(*args, "--out-dir", str(local_dir), "--jobs", "2")
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in dask_dir.glob("*.vgs"))
    assert names == [f"strawberry_{k:04d}.vgs" for k in range(4)]
    assert not list(dask_dir.glob("*.part*"))
    for n in names:
        assert (dask_dir / n).read_bytes() == (local_dir / n).read_bytes()
    # ... and equal to a build in this process.
    s = vg.recipes.build("strawberry", seed=2, stage2=1)
    assert vg.Surface.load(str(dask_dir / "strawberry_0002.vgs")).to_bytes() == s.to_bytes()
    # Distinct seeds, distinct surfaces.
    assert (dask_dir / names[0]).read_bytes() != (dask_dir / names[1]).read_bytes()


def test_batch_scheduler_errors(tmp_path):
    r = cli("batch", "strawberry", "--seeds", "0", "--out-dir", str(tmp_path),
            "--scheduler", "nonsense")
    assert r.returncode != 0 and "local:N or tcp://" in r.stderr
    r = cli("batch", "strawberry", "--seeds", "0", "--out-dir", str(tmp_path),
            "--scheduler", "local:2", "--set", "nope=1")
    assert r.returncode == 2 and "nope" in r.stderr  # checked before any cluster starts


def flaky_job(name, seed, params):
    """Seed 1 always fails; seed 2 fails on its first attempt only."""
    import pathlib

    from velogrow.__main__ import dask_job

    if seed == 1:
        raise RuntimeError("worker lost its disk")
    params = dict(params)  # in-process workers share the caller's dict
    marker = pathlib.Path(params.pop("_marker"))
    if seed == 2 and not marker.exists():
        marker.write_text("tried")
        raise RuntimeError("transient")
    return dask_job(name, seed, params)


def test_batch_in_processes_reports_a_failed_seed_and_finishes_the_others(tmp_path):
    # Its first failing seed ended the batch (exit 2) without naming the seed; on Dask each
    # failed seed was reported and the others finished, as now here.
    (tmp_path / "strawberry_0001.vgs").mkdir()  # seed 1 cannot be written
    r = cli("batch", "strawberry", "--seeds", "0-2", "--set", "stage2=1", "--out-dir",
            str(tmp_path), "--jobs", "2")
    assert r.returncode == 1, r.stderr
    assert "velogrow: seed 1 failed: IsADirectoryError" in r.stderr
    assert "wrote 2 models" in r.stdout and "(1 failed)" in r.stdout
    for sd in (0, 2):
        assert vg.Surface.load(str(tmp_path / f"strawberry_000{sd}.vgs")).check().ok


def test_grow_writes_text_state_as_surface_save_does(tmp_path):
    out = tmp_path / "t.txt"
    r = cli("grow", "strawberry", "--set", "stage2=1", "--no-progress", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert out.read_text().startswith("velogrow-surface-text")


def test_dask_failed_task_is_reported_and_the_others_finish(tmp_path):
    from dask.distributed import Client, LocalCluster

    from velogrow.__main__ import run_dask

    marker = str(tmp_path / "marker")
    jobs = [("strawberry", sd, {"stage2": 1, "_marker": marker}, str(tmp_path / f"s{sd}.vgs"))
            for sd in range(4)]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        done, failed = run_dask(client, jobs, retries=1, job=flaky_job)
    assert sorted(failed) == [1] and "worker lost its disk" in failed[1]
    assert sorted(p.name for p in done) == ["s0.vgs", "s2.vgs", "s3.vgs"]  # seed 2 retried
    assert not (tmp_path / "s1.vgs").exists()
    for p in done:
        assert vg.Surface.load(str(p)).check().ok


def test_demo_grows_a_gallery_model_and_bakes_it(tmp_path):
    out = tmp_path / "m.obj"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    r = subprocess.run([sys.executable, "-m", "velogrow.demo", "--recipe", "strawberry",
                        "--set", "stage2=1", "--out", str(out)], capture_output=True, text=True,
                       env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "check() held after every step" in r.stdout and "baked:" in r.stdout
    assert out.stat().st_size > 1000
    assert vg.Surface.load(str(out.with_suffix(".vgs"))).check().ok


def test_bad_numbers_and_seed_lists_get_a_message_not_a_traceback(tmp_path):
    out = str(tmp_path / "x.vgs")
    cases = [
        (["grow", "asteroid", "--set", "regions=inf", "--out", out], "not a finite number"),
        (["grow", "asteroid", "--set", "regions=nan", "--out", out], "not a finite number"),
        (["batch", "banana", "--seeds", "0-99999999999", "--out-dir", str(tmp_path)],
         "more than 1000000 seeds"),
        (["batch", "banana", "--seeds", "-1", "--out-dir", str(tmp_path)],
         "'-1' in '-1' is not a non-negative integer"),
        (["batch", "banana", "--seeds", "5-2", "--out-dir", str(tmp_path)], "ends before"),
    ]
    for args, words in cases:
        r = cli(*args)
        assert r.returncode != 0, (args, r.stderr)
        assert words in r.stderr and "Traceback" not in r.stderr, (args, r.stderr)
    # An unknown recipe is refused before the progress bar starts.
    r = cli("grow", "nope", "--out", out)
    assert r.returncode == 2 and "nope" in r.stderr and "step" not in r.stderr, r.stderr
    # So is a negative seed (the bar showed "0step" first).
    r = cli("grow", "tomato", "--seed", "-1", "--out", out)
    assert r.returncode == 2 and "non-negative" in r.stderr and "step" not in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_dask_output_that_cannot_be_written_fails_its_seed_only(tmp_path):
    # Writing one seed's file ended the whole batch (exit 2, no seed named), as --jobs did.
    from dask.distributed import Client, LocalCluster

    from velogrow.__main__ import run_dask

    (tmp_path / "s1.vgs").mkdir()
    jobs = [("strawberry", sd, {"stage2": 1}, str(tmp_path / f"s{sd}.vgs")) for sd in range(3)]
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        done, failed = run_dask(client, jobs, retries=0)
    assert sorted(failed) == [1] and "IsADirectoryError" in failed[1]
    assert sorted(p.name for p in done) == ["s0.vgs", "s2.vgs"]
