"""Sound comparisons: statistics over streams, leave-one-stream-out, baselines, stream
construction and calibration bounds, each against a hand-computed or reference answer."""

import math

import numpy as np
import pandas as pd
import pytest
from references.td import realised_return as reference_return
from references.td import true_online_td

from bento_gym.construction import reshuffle
from bento_gym.experiment import expand, parse_config, run_experiment
from bento_gym.experiment.baselines import BASELINES, BaselineInput, evaluation_start
from bento_gym.experiment.grid import grid_size
from bento_gym.experiment.stats import loso, select, stream_table, t_interval, verdict
from bento_gym.experiment.tasks import calibration_bounds
from bento_gym.experiment.verdicts import verdicts
from bento_gym.recording import record_stream

# t quantile 0.975 with 2 degrees of freedom, as printed in t tables (4 decimals).
T_975_2 = 4.3027


def test_t_interval_is_the_textbook_one():
    mean, low, high = t_interval([1.0, 2.0, 3.0])
    half = T_975_2 * 1.0 / math.sqrt(3)  # sd of 1, 2, 3 is 1
    assert mean == 2.0
    assert low == pytest.approx(2.0 - half, rel=1e-4)
    assert high == pytest.approx(2.0 + half, rel=1e-4)
    assert all(math.isnan(v) for v in t_interval([5.0])[1:])


@pytest.mark.parametrize(
    ("low", "high", "negative", "expected"),
    [
        (-2.0, -1.0, True, "holds"),
        (1.0, 2.0, True, "does not hold"),
        (-1.0, 1.0, True, "inconclusive"),
        (1.0, 2.0, False, "holds"),
        (math.nan, math.nan, True, "inconclusive"),
    ],
)
def test_verdict_reads_the_interval(low, high, negative, expected):
    assert verdict(low, high, negative) == expected


def _table():
    # configs x streams: A is erratic, B steady; worked out by hand in the tests below.
    return pd.DataFrame(
        {0: [1.0, 2.0], 1: [2.0, 2.0], 2: [3.0, 2.0], 3: [10.0, 2.0]}, index=["A", "B"]
    )


def test_leave_one_stream_out_selects_on_the_other_streams():
    scores, chosen = loso(_table())
    # held-out 0: A's other mean (2+3+10)/3 = 5 > 2 -> B; 1: 4.67 -> B; 2: 4.33 -> B;
    # held-out 3: A's other mean (1+2+3)/3 = 2 ties B's 2 -> the first name, A, scoring 10.
    assert list(chosen) == ["B", "B", "B", "A"]
    assert list(scores) == [2.0, 2.0, 2.0, 10.0]
    assert select(_table()) == "B"  # in sample: A's mean 4 > B's 2


def test_stream_table_averages_seeds_within_a_stream_first():
    runs = pd.DataFrame(
        {
            "representation": ["skc"] * 4,
            "prototypes": [10, 10, 10, 10],
            "seed": [0, 1, 0, 1],
            "stream": [0, 0, 1, 1],
            "mae": [1.0, 3.0, 5.0, 7.0],
        }
    )
    table = stream_table(runs, ["representation", "prototypes"])
    assert table.loc["representation=skc, prototypes=10"].tolist() == [2.0, 6.0]


def _fake_results():
    """Two coders at one dimension on four streams; SKC better by exactly 1 on every stream."""
    rows = []
    for stream in range(4):
        for rep, mae in (("skc", 1.0 + stream), ("tc", 2.0 + stream)):
            rows.append(
                {
                    "representation": rep,
                    "sensors": "2d",
                    "prototypes": 100 if rep == "skc" else None,
                    "tiles": 4 if rep == "tc" else None,
                    "stream": stream,
                    "seed": 0,
                    "mae": mae,
                    "step_median_us": 3.0 if rep == "tc" else 5.0,
                    "diverged": False,
                    "baseline": False,
                }
            )
    return pd.DataFrame(rows)


def test_verdicts_pair_the_streams():
    table = verdicts(_fake_results()).set_index("claim")
    row = table.loc["skc_beats_tc_2d"]
    # the difference is -1 on every stream: zero spread, so the interval is the point
    assert (row["diff"], row["ci_low"], row["ci_high"]) == (-1.0, -1.0, -1.0)
    assert row["verdict"] == "holds" and row["streams"] == 4
    assert table.loc["tc_faster_2d", "diff"] == -2.0


def test_persistence_and_trial_lookup_baselines():
    stream = record_stream(0, n_trials=3)
    c = stream["shoulder_position"].to_numpy()
    returns = reference_return(c, np.full(len(c), 0.9))
    start = evaluation_start(np.where(np.isfinite(returns), returns, np.nan), 0.1)
    data = BaselineInput(stream, c, 0.9, 0.01, 0.9, False, start, 0.5)
    np.testing.assert_array_equal(BASELINES["persistence"].predict(data), c / (1 - 0.9))
    lookup = BASELINES["trial_lookup"].predict(data)
    # it sees nothing of the stream from the evaluation window on
    changed = stream.copy()
    changed.loc[start:, "shoulder_position"] += 100.0
    c2 = changed["shoulder_position"].to_numpy()
    again = BASELINES["trial_lookup"].predict(
        BaselineInput(changed, c2, 0.9, 0.01, 0.9, False, start, 0.5)
    )
    np.testing.assert_array_equal(lookup, again)
    assert np.isfinite(lookup).all()


def test_bias_baseline_is_td_on_one_constant_feature():
    c = np.random.default_rng(3).normal(size=300)
    data = BaselineInput(pd.DataFrame(), c, 0.8, 0.05, 0.7, False, 250, 0.5)
    ours = BASELINES["bias"].predict(data)
    ref, _ = true_online_td(np.ones((300, 1)), c, np.full(300, 0.8), np.full(300, 0.05), 0.7)
    np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)


def test_reshuffle_reorders_whole_trials_deterministically():
    session = record_stream(1, n_trials=4)
    a, b, other = reshuffle(session, 5), reshuffle(session, 5), reshuffle(session, 6)
    pd.testing.assert_frame_equal(a, b)
    assert sorted(a.attrs["trial_order"]) == sorted(session["trial"].unique())
    assert a.attrs["trial_order"] != other.attrs["trial_order"] or len(session) < 2
    assert (np.diff(a["time"]) > 0).all() and len(a) == len(session)
    signals = [c for c in session.columns if c not in ("time",)]
    for trial in session["trial"].unique():
        ours = a.loc[a["trial"] == trial, signals].reset_index(drop=True)
        theirs = session.loc[session["trial"] == trial, signals].reset_index(drop=True)
        pd.testing.assert_frame_equal(ours, theirs)


def test_calibration_bounds_pad_the_window_range():
    t = np.arange(10) / 10.0
    x = np.column_stack([np.arange(10.0), np.full(10, 3.0)])
    low, high = calibration_bounds(x, t, 0.5, 0.1, (np.zeros(2), np.array([100.0, 50.0])))
    # window: the first five rows; column 0 spans 0..4 (width 4), column 1 is constant
    np.testing.assert_allclose(low, [0 - 0.4, 3 - 0.1 * 0.5])
    np.testing.assert_allclose(high, [4 + 0.4, 3 + 0.1 * 0.5])
    with pytest.raises(ValueError, match="calibration_seconds: 5 s is not shorter"):
        calibration_bounds(x, t, 5.0, 0.1, (np.zeros(2), np.ones(2)))


@pytest.mark.parametrize(
    ("table", "key", "value", "message"),
    [
        ("streams", "construction", "shuffled", "[streams].construction: expected one of"),
        ("sensors", "bounds", "data", "[sensors].bounds: expected one of physical, calibration"),
        ("baselines", "names", ["oracle"], "[baselines].names: expected a non-empty list"),
    ],
)
def test_bad_comparison_options_are_refused_in_one_line(table, key, value, message):
    data = {"streams": {}, "tile_coding": {"tiles": [2], "tilings": [2], "memory": [64]}}
    data.setdefault(table, {})[key] = value
    with pytest.raises(ValueError) as exc:
        parse_config(data, source="c.toml")
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_a_calibration_window_longer_than_the_stream_is_refused_before_running(tmp_path):
    config = parse_config(
        {
            "streams": {"trials": 2},
            "sensors": {"subsets": ["2d"], "bounds": "calibration", "calibration_seconds": 1e4},
            "tile_coding": {"tiles": [2], "tilings": [2], "memory": [64]},
        }
    )
    with pytest.raises(ValueError, match=r"\[sensors\].calibration_seconds: 10000 s"):
        run_experiment(config, tmp_path / "out", jobs=1, progress=False)
    assert not (tmp_path / "out" / "runs").exists()


def test_step_sizes_are_swept_as_given_and_named_in_the_run_ids():
    config = parse_config(
        {
            "streams": {"seeds": [0]},
            "sensors": {"subsets": ["2d"]},
            "gvf": {"step_sizes": [{"alpha": 0.001}, {"alpha": 0.1, "per_active": True}]},
            "tile_coding": {"tiles": [2], "tilings": [2], "memory": [64]},
        }
    )
    specs = expand(config)
    assert [(s.gvf.alpha, s.gvf.alpha_per_active) for s in specs] == [(0.001, False), (0.1, True)]
    assert [s.run_id.split("__")[-2] for s in specs] == ["alpha0.001", "alpha0.1pa"]
    with pytest.raises(ValueError, match=r"\[gvf\].step_sizes: each step size needs alpha"):
        parse_config({"streams": {}, "gvf": {"step_sizes": [{"per_active": True}]}})


def test_a_dataset_must_hold_the_configs_sessions():
    base = {"tile_coding": {"tiles": [2], "tilings": [2], "memory": [64]}}
    ok = parse_config({"streams": {"dataset": "paper_icorr2017", "seeds": [0, 4]}, **base})
    assert ok.streams.dataset == "paper_icorr2017"
    for streams in (
        {"dataset": "paper_icorr2017", "seeds": [7]},
        {"dataset": "paper_icorr2017", "trials": 10},
        {"dataset": "nope"},
    ):
        with pytest.raises(ValueError, match=r"\[streams\].dataset: "):
            parse_config({"streams": streams, **base})


def test_baselines_run_on_every_stream_of_a_files_config(tmp_path):
    for name in ("a.parquet", "b.parquet"):
        (tmp_path / name).write_bytes(b"")  # only their existence is checked when loading
    config = parse_config(
        {
            "streams": {"files": ["a.parquet", "b.parquet"]},
            "sensors": {"subsets": ["2d"]},
            "baselines": {"names": ["persistence"]},
            "tile_coding": {"tiles": [2], "tilings": [2], "memory": [64]},
        },
        base=tmp_path,
    )
    specs = expand(config)
    baselines = [s for s in specs if s.representation == "persistence"]
    assert [(s.stream, s.stream_file) for s in baselines] == [(0, "a.parquet"), (1, "b.parquet")]
    assert grid_size(config) == len(specs) == 4
