"""Tests of the Python package (run by `make test` through scripts/test.sh, after the package is
built into third_party/pyenv): the bindings against the command line on tiny synthetic
sequences, and the Dask batch runs against `dynatrack bench --json`.

The command line is $DYNATRACK_BIN (scripts/test.sh: target/release/dynatrack, built with the
same profile as the extension)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import dynatrack

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("DYNATRACK_BIN", str(ROOT / "target" / "release" / "dynatrack"))
FIXTURES = ROOT / "fixtures" / "mocap" / "cmu-asfamc" / "02"
METHODS = ["physics", "pf-smooth"]
PARTICLES = 30


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([BIN, *args], capture_output=True, text=True)


def cli_json(*args: str) -> dict:
    done = cli(*args, "--json")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> dict[str, Path]:
    """A training walk (CMU 02_02) and two 1 s sequences of CMU 02_03 rendered in 4 views
    (silhouettes of different noise seeds), made by the command line."""
    tmp = tmp_path_factory.mktemp("data")
    train = tmp / "walk.motion.json"
    cli_json("import", str(FIXTURES / "02_02.amc"), "--fps", "30", "--out", str(train))
    test = tmp / "test.motion.json"
    cli_json("import", str(FIXTURES / "02_03.amc"), "--fps", "30", "--out", str(test))
    sequences = []
    for seed in (1, 2):
        sequence = tmp / f"walk{seed}"
        cli_json("synth", "--motion", str(test), "--rig", "ring4", "--noise", "low", "--seed", str(seed), "--out", str(sequence))
        sequences.append(sequence)
    return {"train": train, "test": test, "a": sequences[0], "b": sequences[1], "tmp": tmp}


def without_speed(methods: dict) -> dict:
    """The bench's results but for the measured speed (which no two runs share)."""
    return {name: {k: v for k, v in result.items() if k != "frames_per_s"} for name, result in methods.items()}


def test_import_motion_gives_the_command_lines_motion(data):
    motion = dynatrack.import_motion(FIXTURES / "02_03.amc", fps=30)
    assert motion.frames.dtype == np.float64 and motion.frames.shape == (len(motion.times), 31)
    assert motion.markers().shape == (len(motion.times), 15, 3)
    assert motion.fps == 30 and motion.dof_names == dynatrack.DOF_NAMES and len(motion.dof_names) == 31
    assert set(motion.figure) == {"dimensions", "limits"}
    written = dynatrack.load_motion(data["test"])
    np.testing.assert_array_equal(written.frames, motion.frames)
    np.testing.assert_array_equal(written.markers(), motion.markers())
    assert motion.summary["fit_error_mm"]["mean"] < 30


def test_errors_are_the_command_lines_one_line_messages(tmp_path):
    missing = tmp_path / "none.motion.json"
    with pytest.raises(dynatrack.DynatrackError) as raised:
        dynatrack.evaluate(missing, truth=missing)
    done = cli("eval", str(missing), "--truth", str(missing))
    assert done.returncode == 1
    assert done.stderr.strip() == f"error: {raised.value}"
    with pytest.raises(dynatrack.DynatrackError, match="--units `parsec` is not one of m, cm, mm, in, cmu"):
        dynatrack.import_motion(FIXTURES / "02_03.amc", units="parsec")
    with pytest.raises(dynatrack.DynatrackError, match="filter `kalman` is not pf, apf or apf<layers>"):
        dynatrack.track(tmp_path, filter="kalman")
    with pytest.raises(dynatrack.DynatrackError, match="filter: layers"):
        dynatrack.track(tmp_path, filter="apf0")
    with pytest.raises(dynatrack.DynatrackError, match="--methods: `pf-kalman` is not physics"):
        dynatrack.bench([tmp_path], [missing], ["pf-kalman"], seeds=1)


def test_track_gives_the_command_lines_track(data, tmp_path):
    out = tmp_path / "track"
    track = dynatrack.track(data["a"], prior="smooth", filter="pf", particles=PARTICLES, seed=3, out=out)
    n = len(track.times)
    assert track.frames.shape == (n, 31) and track.markers().shape == (n, 15, 3)
    assert set(track.plausibility) == {"penetration_mm", "float_mm", "flight_s", "skate_m_per_s", "own_skate_m_per_s", "own_stance_share", "jitter_m_per_s3"}
    assert track.config["seed"] == 3 and track.config["particles"] == PARTICLES
    summary = cli_json("track", str(data["a"]), "--prior", "smooth", "--filter", "pf", "--particles", str(PARTICLES), "--seed", "3", "--out", str(tmp_path / "cli"))
    assert track.metrics["abs_mm"] == summary["abs_mm"] and track.plausibility == summary["plausibility"]
    np.testing.assert_array_equal(track.frames, dynatrack.load_motion(out / "track.motion.json").frames)
    evaluated = dynatrack.evaluate(track, truth=data["test"])
    assert evaluated == cli_json("eval", str(out), "--truth", str(data["test"]))
    assert evaluated["frames"] == n


def test_track_options_match_the_command_line(data, tmp_path):
    """The simulated estimate, a figure file, a subset of the views and a start pose, as `track
    --estimate simulated --figure --views --init` give them."""
    figure = tmp_path / "figure.json"
    figure.write_text(json.dumps(json.loads(data["test"].read_text())["figure"]))
    options = dict(estimate="simulated", figure=figure, views=["C1", "C3"], init=f"{data['test']}:2")
    track = dynatrack.track(data["a"], prior="physics", particles=PARTICLES, train=[data["train"]], **options)
    summary = cli_json(
        "track", str(data["a"]), "--prior", "physics", "--filter", "pf", "--particles", str(PARTICLES), "--train", str(data["train"]), "--seed", "1",
        "--estimate", "simulated", "--figure", str(figure), "--views", "C1,C3", "--init", options["init"], "--out", str(tmp_path / "cli"),
    )
    assert track.metrics["abs_mm"] == summary["abs_mm"] and track.plausibility == summary["plausibility"]
    assert track.reanchors == summary["reanchors"] and track.kinetics == summary["kinetics"]
    assert track.jumps == summary["jumps"] and track.jumps["proposed"] > 0
    assert track.figure == json.loads(figure.read_text()) | {"limits": track.figure["limits"]}
    with pytest.raises(dynatrack.DynatrackError, match="estimate `best` is not mean or simulated"):
        dynatrack.track(data["a"], estimate="best")


def test_bench_on_a_local_cluster_gives_the_command_lines_numbers(data, tmp_path):
    distributed = pytest.importorskip("distributed")
    sequences, train = [data["a"], data["b"]], [data["train"]]
    args = [str(s) for s in sequences] + ["--train", str(train[0]), "--methods", ",".join(METHODS), "--seeds", "2", "--particles", str(PARTICLES)]
    expected = cli_json("bench", *args, "--out", str(tmp_path / "bench"))["methods"]
    # One process, one task after the other on one thread: the time the cluster is measured against.
    started = time.perf_counter()
    runs = [json.loads(dynatrack._native.bench_one(str(s), [str(train[0])], m, seed, PARTICLES, 1)) for m in METHODS for s in sequences for seed in (1, 2)]
    sequential_s = time.perf_counter() - started
    assert without_speed(json.loads(dynatrack._native.bench_aggregate(json.dumps(runs)))["methods"]) == without_speed(expected)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        client.run(__import__, "dynatrack")  # each worker loads the extension (and MuJoCo) first
        started = time.perf_counter()
        result = dynatrack.bench(sequences, train, METHODS, seeds=2, particles=PARTICLES, client=client)
        cluster_s = time.perf_counter() - started
    assert result["failures"] == []
    assert without_speed(result["methods"]) == without_speed(expected)
    assert without_speed(dynatrack.bench(sequences, train, METHODS, seeds=2, particles=PARTICLES)["methods"]) == without_speed(expected)
    print(f"\nbench of 2 sequences x 2 methods x 2 seeds: one process, task after task: {sequential_s:.1f} s; LocalCluster of 2 single-threaded workers: {cluster_s:.1f} s", file=sys.stderr)


def test_a_failing_task_is_reported_and_the_others_kept(data, tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    broken = tmp_path / "broken"
    broken.mkdir()
    train = [data["train"]]
    expected = cli_json("bench", str(data["a"]), "--train", str(train[0]), "--methods", "pf-smooth", "--seeds", "1", "--particles", str(PARTICLES), "--out", str(tmp_path / "bench"))
    # No retry of a task whose worker died (the scheduler reads this when it starts).
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        result = dynatrack.bench([data["a"], broken], train, ["pf-smooth"], seeds=1, particles=PARTICLES, client=client, progress=False)
        assert without_speed(result["methods"]) == without_speed(expected["methods"])
        [failure] = result["failures"]
        assert failure["sequence"] == str(broken) and failure["method"] == "pf-smooth" and failure["seed"] == 1
        assert str(broken / "sequence.json") in failure["error"]
        tracks = dynatrack.track_many([broken, data["a"]], client=client, prior="smooth", particles=PARTICLES, progress=False)
        assert isinstance(tracks[0], dynatrack.TaskFailure) and isinstance(tracks[1], dynatrack.Track)
        assert str(broken / "sequence.json") in tracks[0].error
        # The same track in a worker on one thread as here on every core.
        np.testing.assert_array_equal(tracks[1].frames, dynatrack.track(data["a"], prior="smooth", particles=PARTICLES).frames)
        # A worker that dies: its task is reported (KilledWorker), the other task's result kept.
        results, failures = dynatrack._batch._gather(client, lambda t: client.submit(t["call"], t["arg"], pure=False), [{"call": abs, "arg": -1}, {"call": os._exit, "arg": 1}], False, "test")
        assert results == {0: 1} and len(failures) == 1 and "KilledWorker" in failures[0].error



def test_python_m_dynatrack_bench_writes_the_command_lines_folder(data, tmp_path):
    pytest.importorskip("distributed")
    args = [str(data["a"]), "--train", str(data["train"]), "--methods", "pf-smooth", "--seeds", "1", "--particles", str(PARTICLES)]
    cli_json("bench", *args, "--out", str(tmp_path / "cli"))
    done = subprocess.run([sys.executable, "-m", "dynatrack", "bench", *args, "--out", str(tmp_path / "dask"), "--local", "2", "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    read = lambda folder: json.loads((tmp_path / folder / "results.json").read_text())["methods"]  # noqa: E731
    assert without_speed(read("dask")) == without_speed(read("cli")) == without_speed(json.loads(done.stdout)["methods"])
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())
