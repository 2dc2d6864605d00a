"""Resume trusts nothing: rows are verified, failures recorded, sizes refused, one sweep per dir."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from references.processes import children, survivors

from bento_gym.experiment import TIMING_COLUMNS, identity, load_config, run_experiment, runner
from bento_gym.files import exclusive_dir

SMALL = """
[streams]
seeds = [0]
trials = 3

[sensors]
subsets = ["2d"]

[tile_coding]
tiles = [4]
tilings = [4]
memory = [256]

[selective_kanerva]
prototypes = [{prototypes}]

[run]
timing_steps = 20
timing_warmup = 2
"""


def small(root, prototypes="200, 400"):
    path = root / f"small{len(prototypes)}.toml"
    path.write_text(SMALL.format(prototypes=prototypes))
    return path, load_config(path)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    root = tmp_path_factory.mktemp("resume")
    path, config = small(root)
    streams = root / "streams"
    out = root / "ref"
    ref = run_experiment(config, out, jobs=1, progress=False, streams_dir=streams)
    return {"root": root, "path": path, "config": config, "streams": streams, "ref": ref}


def fresh(base, name):
    """A copy of the reference results directory to damage."""
    out = base["root"] / name
    subprocess.run(["cp", "-r", str(base["root"] / "ref"), str(out)], check=True)
    return out


def rerun(base, out, **kwargs):
    return run_experiment(
        base["config"], out, jobs=1, progress=False, streams_dir=base["streams"], **kwargs
    )


def inodes(out):
    return {p.name: p.stat().st_ino for p in (out / "runs").glob("*.parquet")}


def test_experiment_json_records_versions(base):
    record = json.loads((base["root"] / "ref" / "experiment.json").read_text())
    assert record["model_version"] == identity.MODEL_VERSION
    assert record["package_version"] == identity.package_version()
    assert base["ref"]["fingerprint"].str.fullmatch("[0-9a-f]{64}").all()
    assert not base["ref"]["failed"].any()


def test_truncated_and_empty_rows_are_recomputed(base):
    out = fresh(base, "damaged")
    rows = sorted((out / "runs").glob("*.parquet"))
    before = inodes(out)
    rows[0].write_bytes(rows[0].read_bytes()[:40])
    rows[1].write_bytes(b"")
    results = rerun(base, out)
    after = inodes(out)
    assert {n for n in before if before[n] != after[n]} == {rows[0].name, rows[1].name}
    assert results.drop(columns=list(TIMING_COLUMNS)).equals(
        base["ref"].drop(columns=list(TIMING_COLUMNS))
    )


def test_rows_of_another_model_version_are_recomputed(base, monkeypatch):
    out = fresh(base, "old_model")
    before = inodes(out)
    monkeypatch.setattr(identity, "MODEL_VERSION", "bento-arm-sim-next")
    rerun(base, out)
    after = inodes(out)
    assert all(before[n] != after[n] for n in before)
    assert json.loads((out / "experiment.json").read_text())["model_version"] == (
        "bento-arm-sim-next"
    )


def test_rows_without_experiment_json_are_refused(base):
    out = fresh(base, "no_json")
    (out / "experiment.json").unlink()
    with pytest.raises(ValueError, match=r"holds rows in runs/ but no experiment\.json"):
        rerun(base, out)


@pytest.mark.parametrize(
    ("text", "message"), [("", "not valid JSON"), ("[1, 2]", "expected a JSON object, got list")]
)
def test_bad_experiment_json_names_the_file(base, text, message):
    out = fresh(base, f"bad_json{len(text)}")
    (out / "experiment.json").write_text(text)
    with pytest.raises(ValueError, match=f"experiment.json: {message}"):
        rerun(base, out)


def test_a_second_sweep_on_one_dir_is_refused(base):
    out = fresh(base, "locked")
    with exclusive_dir(out), pytest.raises(ValueError, match=r"in use by another run \(pid"):
        rerun(base, out)


def failing_task(spec, stream):
    if spec.coder_params.get("prototypes") == 400:
        raise MemoryError("Unable to allocate 263. TiB")
    return REAL_RUN_TASK(spec, stream)


def dying_task(spec, stream):
    if spec.coder_params.get("prototypes") == 400:
        os._exit(9)
    return REAL_RUN_TASK(spec, stream)


REAL_RUN_TASK = runner.run_task


@pytest.mark.parametrize(
    ("task", "jobs", "error"),
    [(failing_task, 1, "MemoryError: Unable to allocate"), (dying_task, 2, "died 3 times")],
)
def test_a_failing_run_is_recorded_and_the_sweep_completes(base, monkeypatch, task, jobs, error):
    monkeypatch.setattr(runner, "run_task", task)
    out = base["root"] / f"failing{jobs}"
    results = run_experiment(
        base["config"], out, jobs=jobs, progress=False, streams_dir=base["streams"]
    )
    failed = results[results["failed"]]
    assert list(failed["prototypes"]) == [400]
    assert error in failed["error"].iloc[0]
    assert results.loc[~results["failed"], "mae"].notna().all()
    assert len(results) == len(base["ref"])
    # On resume the failed run is run again (here it now succeeds).
    monkeypatch.setattr(runner, "run_task", REAL_RUN_TASK)
    assert not rerun(base, out)["failed"].any()


@pytest.mark.parametrize(
    ("table", "message"),
    [
        (
            "[tile_coding]\ntiles = [4]\ntilings = [1073741824]\nmemory = [256]",
            "tilings=1073741824",
        ),
        ("[tile_coding]\ntiles = [4]\ntilings = [4]\nmemory = [1099511627776]", "memory=1099"),
        ("[kanerva]\nprototypes = [10000000000000]\nradius = [0.3]", "prototypes=10000000000000"),
    ],
)
def test_impossible_sizes_are_refused_before_anything_runs(tmp_path, table, message):
    path = tmp_path / "big.toml"
    path.write_text(f"[streams]\nseeds = [0]\ntrials = 3\n{table}\n")
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=rf"{message}.* GiB, above --memory-gib"):
        run_experiment(load_config(path), out, progress=False, memory_gib=64)
    assert not out.exists()


def test_tiles_beyond_c_integers_are_refused(tmp_path):
    path = tmp_path / "tiles.toml"
    path.write_text(
        "[streams]\n[tile_coding]\ntiles = [100000000000000000000]\ntilings = [4]\nmemory = [256]\n"
    )
    with pytest.raises(ValueError, match=r"\[tile_coding\]\.tiles: expected ints <= 2\*\*31"):
        load_config(path)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_a_sweep_leaves_no_worker(base):
    path, _ = small(base["root"], ", ".join(str(k) for k in range(200, 4200, 100)))
    out = base["root"] / "killed"
    cmd = [sys.executable, "-m", "bento_gym.cli", "run", str(path), "--out", str(out)]
    cmd += ["--jobs", "2", "--quiet", "--no-figures", "--streams-dir", str(base["streams"])]
    driver = subprocess.Popen(cmd, env=os.environ | {"NUMBA_NUM_THREADS": "1"})
    deadline = time.monotonic() + 60
    while len(workers := children(driver.pid)) < 2:
        assert driver.poll() is None, "the sweep ended before its workers were seen"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.kill(driver.pid, signal.SIGKILL)
    driver.wait()
    assert not survivors(workers)


def test_figures_skip_failed_rows_and_print_names_verbatim(base, monkeypatch):
    from bento_gym.experiment import draw_all

    monkeypatch.setattr(runner, "run_task", failing_task)
    out = base["root"] / "figures"
    results = run_experiment(
        base["config"], out, jobs=1, progress=False, streams_dir=base["streams"]
    )
    assert results["failed"].sum() == 1
    written = draw_all(out, title=r"$\undefinedcmd$")
    assert all(p.stat().st_size > 0 for p in written)
    best = pd.read_csv(out / "best.csv")
    assert 400 not in set(best["prototypes"])  # the failed run is in no table
    assert 200 in set(best["prototypes"])
