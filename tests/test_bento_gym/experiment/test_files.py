"""Bring your own log: a brachIOplexus-style CSV imported and run end to end over files."""

import hashlib
import json
import math

import numpy as np
import pandas as pd
import pytest

from bento_gym import record_stream
from bento_gym.cli import main
from bento_gym.experiment import expand, load_config, run_experiment
from bento_gym.experiment.sources import needed_signals
from bento_gym.streams import read_stream, write_stream

OBSERVED = ["elbow_position", "wrist_rotation_position", "wrist_flexion_position"]
LOGGED = ["shoulder_position", *OBSERVED]

CONFIG = """
[experiment]
name = "byol"

[streams]
files = ["logs/arm.csv"]

[streams.csv]
columns = ["shoulder_position", "elbow_position", "wrist_rotation_position",
           "wrist_flexion_position"]
units = "ticks"
rate_hz = 100
resample_hz = 30

[sensors]
signals = ["elbow_position", "wrist_rotation_position", "wrist_flexion_position"]

[gvf]
cumulant = "shoulder_position"

[tile_coding]
tiles = [4]
tilings = [8]
memory = [4096]

[run]
timing_steps = 50
timing_warmup = 5
trace_seconds = 5.0
"""


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    """A header-less tick log at 100 Hz of a simulated 3-trial session, as brachIOplexus logs."""
    root = tmp_path_factory.mktemp("byol")
    stream = record_stream(0, n_trials=3)
    time = stream["time"].to_numpy()
    at = np.arange(time[0], time[-1], 0.01)
    rows = np.searchsorted(time, at, side="right") - 1  # the servo's last reading, held
    ticks = np.rint(stream[LOGGED].to_numpy()[rows] * 4096 / (2 * math.pi) + 2048).astype(int)
    (root / "logs").mkdir()
    path = root / "logs" / "arm.csv"
    np.savetxt(path, ticks, fmt="%d", delimiter=",")
    (root / "byol.toml").write_text(CONFIG)
    return {"root": root, "csv": path, "ticks": ticks, "stream": stream}


def test_the_sample_imports_back_to_the_simulated_positions(sample, tmp_path, capsys):
    out = tmp_path / "arm.parquet"
    argv = ["import", str(sample["csv"]), "--out", str(out), "--columns", ",".join(LOGGED)]
    assert main([*argv, "--units", "ticks", "--rate-hz", "100", "--resample-hz", "30"]) == 0
    assert "log: 100 Hz, resampled (hold)" in capsys.readouterr().out
    imported = read_stream(out)
    ticks = sample["ticks"]
    assert len(imported) == math.floor((len(ticks) - 1) / 100 * 30 + 1e-9) + 1
    for k, t in enumerate(imported["time"]):
        j = max(i for i in range(max(0, 10 * k // 3 - 2), len(ticks)) if i / 100 <= t + 1e-9)
        expected = [(tick - 2048) * 2 * math.pi / 4096 for tick in ticks[j]]
        np.testing.assert_allclose(imported[LOGGED].iloc[k], expected, atol=1e-12)
    # And the log says what the simulation did: within a tick and a step's motion.
    simulated = sample["stream"][LOGGED].to_numpy()[: len(imported)]
    assert np.median(np.abs(imported[LOGGED].to_numpy() - simulated)) < 0.01


def test_a_config_over_the_file_runs_end_to_end(sample, capsys):
    root = sample["root"]
    out = root / "results"
    assert main(["run", str(root / "byol.toml"), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    capsys.readouterr()
    results = pd.read_parquet(out / "results.parquet")
    sha = hashlib.sha256(sample["csv"].read_bytes()).hexdigest()
    assert len(results) == 1
    row = results.iloc[0]
    assert (row["sensors"], row["dims"], row["cumulant"]) == ("custom", 3, "shoulder_position")
    assert (row["stream"], row["stream_file"], row["stream_sha256"]) == (0, "arm.csv", sha)
    assert not row["diverged"] and math.isfinite(row["mae"]) and row["n_steps"] > 900
    assert json.loads((out / "experiment.json").read_text())["files"] == [
        {"name": "arm.csv", "sha256": sha}
    ]
    assert not list((out / "streams").glob("stream_seed*"))  # nothing was simulated
    for figure in ("fig4.png", "prediction_trace.png", "best.md"):
        assert (out / figure).stat().st_size > 0
    # Resuming over a changed file is refused.
    sample["csv"].write_text(sample["csv"].read_text() + "2048,2048,2048,2048\n")
    try:
        with pytest.raises(ValueError, match="different files"):
            run_experiment(load_config(root / "byol.toml"), out, jobs=1, progress=False)
    finally:
        np.savetxt(sample["csv"], sample["ticks"], fmt="%d", delimiter=",")


def test_file_configs_resolve_paths_and_check_keys(sample, tmp_path):
    config = load_config(sample["root"] / "byol.toml")
    assert config.streams.files == (str(sample["csv"].resolve()),)
    assert config.streams.seeds == () and config.sensors.subsets == ()
    assert needed_signals(config) == (*OBSERVED, "shoulder_position")
    (spec,) = expand(config)
    assert (spec.signals, spec.stream, spec.stream_file, spec.trials) == (
        tuple(OBSERVED),
        0,
        "arm.csv",
        0,
    )
    bad = [
        ("[streams]", "[streams]\nseeds = [0]", r"\[streams\].seeds: give seeds .* or files"),
        ('"logs/arm.csv"', '"logs/nope.csv"', r"\[streams\].files: 'logs/nope.csv' does not"),
        ('"logs/arm.csv"', '"logs"', r"'logs' is a directory"),
        ("rate_hz = 100", "rate_hz = 0", r"\[streams\].csv: rate_hz: expected a rate > 0"),
        ('units = "ticks"', 'units = "furlong"', r"\[streams\].csv: units: unknown unit"),
        ("rate_hz = 100", "rate = 100", r"\[streams\].csv: unknown key 'rate'"),
        ('signals = ["elbow_position"', 'signals = ["elbow_pos"', r"\[sensors\].signals"),
    ]
    for old, new, message in bad:
        path = sample["root"] / "bad.toml"
        path.write_text(CONFIG.replace(old, new, 1))
        with pytest.raises(ValueError, match=message):
            load_config(path)


def test_a_file_without_a_needed_signal_is_named_before_any_run(sample, tmp_path):
    log = sample["stream"][["time", "elbow_position", "shoulder_position"]]
    write_stream(log, tmp_path / "short.parquet")
    config = tmp_path / "c.toml"
    config.write_text(
        CONFIG.replace("logs/arm.csv", "short.parquet").replace('units = "ticks"', "")
    )
    with pytest.raises(
        ValueError, match=r"short.parquet: stream is missing signal\(s\) wrist_rotation_p"
    ):
        run_experiment(load_config(config), tmp_path / "out", jobs=1, progress=False)
    assert not (tmp_path / "out" / "runs").exists()


def test_a_file_in_the_wrong_unit_warns_naming_signal_and_unit(sample, tmp_path):
    log = sample["stream"][["time", *LOGGED]].copy()
    log["shoulder_position"] = np.degrees(log["shoulder_position"])
    write_stream(log, tmp_path / "deg.parquet")
    config = tmp_path / "c.toml"
    config.write_text(CONFIG.replace("logs/arm.csv", "deg.parquet"))
    with pytest.warns(UserWarning, match=r"deg.parquet: \d+% of shoulder_position .* 'deg'"):
        results = run_experiment(load_config(config), tmp_path / "out", jobs=1, progress=False)
    assert results["stream_file"].tolist() == ["deg.parquet"]
