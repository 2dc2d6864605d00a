"""Runs and figures: shipped configs run on a tiny budget, metrics are what they claim."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from agents import TrueOnlineTD
from bento_gym import SENSOR_SUBSETS, cli
from bento_gym.experiment import (
    TIMING_COLUMNS,
    expand,
    load_config,
    run_experiment,
    run_task,
    table1,
)
from bento_gym.experiment.config import GVFConfig, RunOptions
from bento_gym.experiment.figures import best_table
from bento_gym.experiment.grid import BaselineSpec, RunSpec
from bento_gym.paper import TABLE1
from bento_gym.recording import simulate_streams
from bento_gym.signals import signal_bounds
from bento_gym.streams import read_stream
from representations import KanervaCoder, SelectiveKanervaCoder, TileCoder

# horde.toml's 10 s time scales need longer streams than a tiny budget: see test_horde.py.
CONFIGS = sorted(
    p for p in (Path(__file__).parents[3] / "configs").glob("*.toml") if p.name != "horde.toml"
)


def ends(values):
    """The first and the last value of a sweep list: the extremes of the grid."""
    return tuple(dict.fromkeys((values[0], values[-1])))


def tiny(config):
    """The config on a tiny budget: one 7-trial stream, the ends of every sweep list.

    7 trials (about 2300 steps) leave ~200 complete returns in the scored last 10%.
    """
    tables = {}
    for name, block in config.tables.items():
        lists = {f.name: ends(getattr(block, f.name)) for f in dataclasses.fields(block)}
        if "seeds" in lists:
            lists["seeds"] = lists["seeds"][:1]
        tables[name] = dataclasses.replace(block, **lists)
    return dataclasses.replace(
        config,
        streams=dataclasses.replace(
            config.streams, seeds=config.streams.seeds[:1], trials=7, dataset=""
        ),
        run=dataclasses.replace(config.run, timing_steps=50, timing_warmup=5, trace_seconds=5.0),
        tables=tables,
    )


@pytest.fixture(scope="module")
def streams(tmp_path_factory):
    return tmp_path_factory.mktemp("streams")


@pytest.fixture(scope="module")
def stream(streams):
    (path,) = simulate_streams([0], 7, streams)
    return read_stream(path)


def spec(representation, **kwargs):
    options = RunOptions(timing_steps=20, timing_warmup=2, trace_seconds=4.0, log_predictions=True)
    gvf = kwargs.pop("gvf", GVFConfig())
    return RunSpec(representation, tuple(kwargs.items()), "8d", 0, 7, gvf, options)


def test_run_task_metrics_are_what_they_claim(stream):
    s = spec("tc", tiles=4, tilings=8, memory=1024)
    result = run_task(s, stream)
    row, log, trace = result["row"], result["log"], result["trace"]
    # the same run done by hand, step by step, from the documented definitions
    x = stream[list(SENSOR_SUBSETS["8d"])].to_numpy()
    c = stream["shoulder_position"].to_numpy()
    coder = TileCoder(*signal_bounds(SENSOR_SUBSETS["8d"]), tiles=4, tilings=8, memory=1024)
    learner = TrueOnlineTD(1024, alpha=0.001, lam=0.99)
    expected = [learner.start(coder.encode(x[0]))]
    expected += [learner.step(c[t], 0.9, coder.encode(x[t])) for t in range(1, len(x))]
    np.testing.assert_allclose(log["prediction"], expected, rtol=0, atol=1e-12)
    g = np.zeros(len(c))
    for t in range(len(c) - 2, -1, -1):
        g[t] = c[t + 1] + 0.9 * g[t + 1]
    complete = 0.9 ** (len(c) - 1 - np.arange(len(c))) <= 1e-9
    np.testing.assert_array_equal(np.isfinite(log["realised_return"]), complete)
    np.testing.assert_allclose(log["realised_return"][complete], g[complete], rtol=1e-12)
    known = log[complete]  # the paper's last 10%, of the states whose return is known
    tail = known.iloc[len(known) - math.ceil(0.1 * len(known)) :]
    mae = np.mean(np.abs(tail["prediction"] - tail["realised_return"]))
    assert row["mae"] == pytest.approx(mae, rel=1e-12)
    span = np.ptp(g[complete])
    assert row["mae_normalised"] == pytest.approx(mae / span, rel=1e-12)
    assert (row["n_features"], row["active_features"], row["n_steps"]) == (1024, 8, len(x))
    assert not row["diverged"] and row["diverged_at"] is None
    assert 0 < row["encode_median_us"] <= row["encode_p99_us"]
    assert row["step_median_us"] >= row["learn_median_us"]
    # the trace: the last 4 s of complete returns
    assert trace["time"].iloc[-1] == log["time"][complete].iloc[-1]
    assert trace["time"].iloc[-1] - trace["time"].iloc[0] == pytest.approx(4.0, abs=0.04)


def test_run_task_is_deterministic_for_every_coder(stream):
    specs = [
        spec("skc", prototypes=300, eta=0.025, seed=1),
        spec("skc_real", prototypes=300, eta=0.025, seed=1),
        spec("kanerva", prototypes=300, radius=0.4, seed=1),
    ]
    rows = [run_task(s, stream)["row"] for s in specs]
    again = [run_task(s, stream)["row"] for s in specs]
    for a, b in zip(rows, again, strict=True):
        assert {k: v for k, v in a.items() if k not in TIMING_COLUMNS} == {
            k: v for k, v in b.items() if k not in TIMING_COLUMNS
        }
        assert math.isfinite(a["mae"]) and not a["diverged"]
    assert rows[0]["active_features"] == rows[1]["active_features"] == 7
    assert rows[0]["mae"] != rows[1]["mae"]  # real-valued features learn differently
    x = stream[list(SENSOR_SUBSETS["8d"])].to_numpy()
    kanerva = KanervaCoder(*signal_bounds(SENSOR_SUBSETS["8d"]), 300, 0.4, 1)
    counts = [len(kanerva.encode(row)) for row in x]
    assert rows[2]["active_features"] == pytest.approx(np.mean(counts))
    skc = SelectiveKanervaCoder(*signal_bounds(SENSOR_SUBSETS["8d"]), 300, 0.025, 1)
    assert rows[0]["n_features"] == skc.n_features == 300


def test_a_diverging_learner_is_flagged_not_fatal(stream):
    s = spec("tc", tiles=4, tilings=16, memory=1024, gvf=GVFConfig(alpha=1.0))
    row = run_task(s, stream)["row"]
    assert row["diverged"] and row["diverged_at"] is not None
    assert row["mae"] == math.inf


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_config_runs_on_a_tiny_budget(path, streams, tmp_path):
    config = tiny(load_config(path))
    results = run_experiment(config, tmp_path, jobs=1, progress=False, streams_dir=streams)
    specs = expand(config)
    assert list(results["run_id"]) == [s.run_id for s in specs]
    # A diverged run is flagged with an infinite error (e.g. 512 tilings into 128 features at the
    # paper's raw alpha: 4 hits per feature); every other run has finite errors.
    diverged = results["diverged"]
    assert (results.loc[diverged, "mae"] == math.inf).all()
    assert np.isfinite(results.loc[~diverged, ["mae", "mae_normalised"]]).all().all()
    assert not diverged[results["baseline"]].any()
    baselines = results[results["baseline"]]
    assert set(baselines["representation"]) == set(
        config.baselines.names if config.baselines else []
    )
    results = results[~results["baseline"]]
    assert np.isfinite(results["step_median_us"]).all()
    for col in ("representation", "dims", "n_features", "seed", "stream", "active_features"):
        assert results[col].notna().all(), col
    tc = results[results["representation"] == "tc"]
    assert (tc["n_features"] == tc["memory"]).all()
    assert (tc["active_features"] == tc["tilings"]).all()
    skc = results[results["representation"] == "skc"]
    assert (skc["n_features"] == skc["prototypes"]).all()
    assert (skc["active_features"] == np.floor(skc["prototypes"] * skc["eta"])).all()
    signals = {s.run_id: len(s.signals) for s in specs if not isinstance(s, BaselineSpec)}
    assert (results["dims"] == results["run_id"].map(signals)).all()
    code = cli.main(["plot", str(tmp_path)])
    assert code == 0
    for name in ("fig4.png", "prediction_trace.png", "table1.md", "table1.csv", "best.md"):
        assert (tmp_path / name).stat().st_size > 0, name


def synthetic_results(step_us):
    """Results rows for SKC and TC at 2-D with step times given by ``step_us(rep, n, stream)``."""
    rows = []
    for rep, sizes in (("skc", [1000, 2000, 4000, 8000]), ("tc", [128, 1024, 8192])):
        for stream in range(3):
            for n in sizes:
                rows.append(
                    {
                        "representation": rep,
                        "dims": 2,
                        "seed": 0,
                        "stream": stream,
                        "n_features": n,
                        "step_median_us": step_us(rep, n, stream),
                        "mae": 1.0 / n,
                        "diverged": False,
                    }
                )
    return pd.DataFrame(rows)


def test_table1_solves_the_fitted_line_for_100_ms():
    slopes = {0: 0.001, 1: 0.002, 2: 0.004}  # us per feature, one per stream

    def step_us(rep, n, stream):
        return 5.0 + slopes[stream] * n if rep == "skc" else 2.0

    table = table1(synthetic_results(step_us)).set_index("representation")
    expected = [(100_000 - 5.0) / s for s in slopes.values()]
    skc = table.loc["skc"]
    assert skc["max_features_mean"] == pytest.approx(np.mean(expected), rel=1e-9)
    assert skc["max_features_std"] == pytest.approx(np.std(expected, ddof=1), rel=1e-9)
    assert skc["bound"] == "time" and skc["fits"] == 3 and skc["largest_run"] == 8000
    assert skc["paper_mean"] == TABLE1[("skc", 2)][0]
    assert skc["ratio_to_paper"] == pytest.approx(np.mean(expected) / 19333)
    # flat tile coding time: no time bound, limited by memory
    assert table.loc["tc", "bound"] == "memory"
    assert math.isfinite(table.loc["tc", "max_features_mean"])


def test_best_table_picks_the_lowest_mean_error():
    results = synthetic_results(lambda rep, n, stream: 1.0)
    results["tiles"] = results["tilings"] = results["memory"] = pd.NA
    results["prototypes"] = results["n_features"]
    results["eta"] = 0.025
    results["radius"] = np.nan
    results["mae_normalised"] = results["mae"]
    best = best_table(results).set_index("representation")
    assert best.loc["skc", "n_features"] == 8000 and best.loc["skc", "runs"] == 3
    assert best.loc["tc", "n_features"] == 8192
