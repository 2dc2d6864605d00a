"""Sweeps: resume after a kill without loss or duplicates, Dask gives the local numbers."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from bento_gym.experiment import TIMING_COLUMNS, expand, load_config, run_experiment

TINY = """
[experiment]
name = "tiny"

[streams]
seeds = [0, 1]
trials = 7

[sensors]
subsets = ["2d", "12d"]

[tile_coding]
tiles = [4]
tilings = [4, 8]
memory = [256, 4096]

[selective_kanerva]
prototypes = [200, 400]
seeds = [0, 1]

[run]
timing_steps = 50
timing_warmup = 5
trace_seconds = 5.0
log_predictions = true
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny config, its stream cache, and one uninterrupted local run as the reference."""
    root = tmp_path_factory.mktemp("runner")
    path = root / "tiny.toml"
    path.write_text(TINY)
    config = load_config(path)
    streams = root / "streams"
    reference = run_experiment(
        config, root / "reference", jobs=2, progress=False, streams_dir=streams
    )
    return {"root": root, "path": path, "config": config, "streams": streams, "ref": reference}


def numbers(results):
    """Everything but the wall-clock columns, which differ between any two runs."""
    return results.drop(columns=list(TIMING_COLUMNS)).reset_index(drop=True)


def test_reference_run_is_complete(tiny):
    ref = tiny["ref"]
    specs = expand(tiny["config"])
    assert list(ref["run_id"]) == [s.run_id for s in specs]
    assert not ref["diverged"].any()
    assert set(ref["representation"]) == {"tc", "skc"}
    out = tiny["root"] / "reference"
    assert pd.read_parquet(out / "results.parquet").equals(ref)
    assert len(list((out / "runs").glob("*.parquet"))) == len(specs)
    for spec in specs:  # the optional per-step logs: one row per step of the stream
        log = pd.read_parquet(out / "logs" / f"{spec.run_id}.parquet")
        assert len(log) == ref.set_index("run_id").loc[spec.run_id, "n_steps"]
    assert not list(out.rglob("*.tmp"))


def test_killed_sweep_resumes_without_loss_or_duplicates(tiny):
    out = tiny["root"] / "killed"
    cmd = [sys.executable, "-m", "bento_gym.cli", "run", str(tiny["path"]), "--out", str(out)]
    cmd += ["--jobs", "1", "--quiet", "--no-figures", "--streams-dir", str(tiny["streams"])]
    env = os.environ | {"NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stderr=subprocess.PIPE)
    runs = out / "runs"
    deadline = time.monotonic() + 120
    try:
        while not (runs.exists() and len(list(runs.glob("*.parquet"))) >= 2):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no run finished in 120 s"
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the group of the process this test started
        proc.wait()
        proc.stderr.close()
    finished = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.parquet")}
    total = len(expand(tiny["config"]))
    assert 2 <= len(finished) < total, "the kill did not land mid-sweep"
    assert not (out / "results.parquet").exists()

    resumed = run_experiment(
        tiny["config"], out, jobs=1, progress=False, streams_dir=tiny["streams"]
    )
    # finished runs were kept, not redone; every run is there exactly once
    assert {
        p.name: p.stat().st_mtime_ns for p in runs.glob("*.parquet") if p.name in finished
    } == finished
    assert len(resumed) == total and resumed["run_id"].is_unique
    pd.testing.assert_frame_equal(numbers(resumed), numbers(tiny["ref"]))


def test_resume_refuses_changed_learner_settings(tiny):
    changed = tiny["path"].with_name("changed.toml")
    changed.write_text(TINY + "\n[gvf]\nalpha = 0.002\n")
    with pytest.raises(ValueError, match="different gvf"):
        run_experiment(
            load_config(changed),
            tiny["root"] / "reference",
            jobs=1,
            progress=False,
            streams_dir=tiny["streams"],
        )


def test_dask_local_cluster_gives_the_same_numbers(tiny):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        results = run_experiment(
            tiny["config"],
            tiny["root"] / "dask",
            backend="dask",
            scheduler=cluster.scheduler_address,
            progress=False,
            streams_dir=tiny["streams"],
        )
    pd.testing.assert_frame_equal(numbers(results), numbers(tiny["ref"]))
    for run_id in results["run_id"]:
        a = pd.read_parquet(tiny["root"] / "dask" / "traces" / f"{run_id}.parquet")
        b = pd.read_parquet(tiny["root"] / "reference" / "traces" / f"{run_id}.parquet")
        pd.testing.assert_frame_equal(a, b)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"backend": "dask"}, "--scheduler: required with --backend dask"),
        ({"scheduler": "tcp://127.0.0.1:1"}, "--scheduler: required with --backend dask"),
        ({"backend": "slurm"}, "backend: expected one of local, dask"),
        ({"jobs": 0}, "jobs: expected an int >= 1"),
    ],
)
def test_bad_run_options_are_one_line_errors(tiny, kwargs, message):
    with pytest.raises(ValueError, match=message):
        run_experiment(tiny["config"], tiny["root"] / "bad", progress=False, **kwargs)
