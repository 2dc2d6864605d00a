"""Many GVFs in a config: [[gvf]] and [horde] expansion, refusals, one Horde per run, figure."""

import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from bento_gym.experiment import (
    draw_all,
    expand,
    load_config,
    parse_config,
    run_experiment,
    run_task,
)
from bento_gym.experiment.config import GVFConfig, RunOptions
from bento_gym.experiment.grid import RunSpec
from bento_gym.experiment.gvfs import GVFEntry, gamma_of_seconds
from bento_gym.recording import simulate_streams
from bento_gym.signals import SIGNALS

BASE = """
[streams]
seeds = [0]
trials = 7
operator = "{operator}"
[sensors]
subsets = ["8d"]
[tile_coding]
tiles = [4]
tilings = [8]
memory = [1024]
[run]
timing_steps = 20
timing_warmup = 2
trace_seconds = 4.0
"""


def config(extra, operator="scripted"):
    return parse_config(tomllib.loads(BASE.format(operator=operator) + extra), source="c.toml")


def test_horde_expands_signals_by_time_scales_by_lambdas():
    c = config('[horde]\nsignals = ["elbow_load", "gripper_position"]\nseconds = [0.1, 1, 10]\n')
    assert [g.name for g in c.gvfs] == [
        f"{s}@{t}s" for s in ("elbow_load", "gripper_position") for t in ("0.1", "1", "10")
    ]
    assert [g.gamma for g in c.gvfs[:3]] == [1 - 1 / 3, 1 - 1 / 30, 1 - 1 / 300]
    c = config("[horde]\ngammas = [0.5, 0.9]\nlambdas = [0.9, 0.99]\nalpha = 0.01\n")
    assert len(c.gvfs) == len(SIGNALS) * 4
    assert c.gvfs[0] == GVFEntry(f"{SIGNALS[0]}@g0.5@l0.9", SIGNALS[0], 0.5, 0.9, 0.01)
    assert {g.cumulant for g in c.gvfs} == set(SIGNALS)
    human = config("[horde]\ngammas = [0.9]\n", operator="human")
    assert [g.cumulant for g in human.gvfs] == [*SIGNALS, "switch"]
    assert config("").gvfs == () and config("").gvf == GVFConfig()


def test_gvf_tables_come_before_the_horde_and_keep_their_fields():
    c = config(
        '[[gvf]]\nname = "switching"\ncumulant = "switch"\ngamma = 0.8\nlambda = 0.5\n'
        "alpha = 0.1\nlog = true\n"
        '[[gvf]]\nname = "elbow"\ncumulant = "elbow_position"\ngamma = 0.0\n'
        '[horde]\nsignals = ["wrist_flexion_load"]\ngammas = [0.9]\n',
        operator="human",
    )
    assert c.gvfs == (
        GVFEntry("switching", "switch", 0.8, 0.5, 0.1, log=True),
        GVFEntry("elbow", "elbow_position", 0.0),
        GVFEntry("wrist_flexion_load@g0.9", "wrist_flexion_load", 0.9),
    )
    (run,) = expand(c)
    assert run.gvfs == c.gvfs and "__horde3-" in run.run_id

    # another question set is another run: a results directory is never resumed across them
    def run_id(gamma):
        (spec,) = expand(config(f'[horde]\nsignals = ["wrist_flexion_load"]\ngammas = [{gamma}]\n'))
        return spec.run_id

    assert run_id(0.8) == run_id(0.8) != run_id(0.7)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            '[[gvf]]\nname = "a"\ncumulant = "elbow_load"\ngamma = 0.9\n'
            '[[gvf]]\nname = "a"\ncumulant = "wrist_flexion_load"\ngamma = 0.5\n',
            "[[gvf]] #2.name: duplicate GVF name 'a' (also [[gvf]] #1)",
        ),
        (
            '[[gvf]]\nname = "elbow_load@g0.9"\ncumulant = "elbow_load"\ngamma = 0.9\n'
            "[horde]\ngammas = [0.9]\n",
            "[horde]: generates GVF 'elbow_load@g0.9', already named by [[gvf]] #1",
        ),
        ('[horde]\nsignals = ["elbow_lod"]\ngammas = [0.9]\n', "unknown signal 'elbow_lod'"),
        ('[horde]\nsignals = ["switch"]\ngammas = [0.9]\n', "switch needs operator human"),
        ("[horde]\ngammas = [0.9, 1.0]\n", "[horde].gammas: expected a non-empty list of"),
        ("[horde]\ngammas = [0.9]\nseconds = [1]\n", "give exactly one of them"),
        ("[horde]\nsignals = []\ngammas = [0.9]\n", "[horde].signals"),
        ('[[gvf]]\nname = "a"\ncumulant = "elbow_load"\ngamma = 1.0\n', "#1.gamma: expected"),
        ('[[gvf]]\nname = "a"\ncumulant = "x"\ngamma = 0.9\n', "#1 ('a').cumulant: unknown"),
        ('[[gvf]]\ncumulant = "elbow_load"\ngamma = 0.9\n', "[[gvf]] #1.name: missing"),
        ("[gvf]\ngamma = 0.5\n[horde]\ngammas = [0.9]\n", "[gvf]: one question or a Horde"),
        ("[baselines]\n[horde]\ngammas = [0.9]\n", "[baselines]: not yet supported"),
        ('[[gvf]]\nname = "a"\ncumulant = "elbow_load"\ngamma = 0.9\nalpha = 2\n', "#1.alpha"),
    ],
)
def test_bad_gvfs_are_refused_naming_the_entry(extra, message):
    with pytest.raises(ValueError, match=r"^c\.toml: ") as info:
        config(extra)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_an_empty_gvf_array_is_refused():
    data = tomllib.loads(BASE.format(operator="scripted")) | {"gvf": []}
    with pytest.raises(ValueError, match=r"^c\.toml: \[\[gvf\]\]: expected at least one"):
        parse_config(data, source="c.toml")


@pytest.fixture(scope="module")
def stream_path(tmp_path_factory):
    (path,) = simulate_streams([0], 7, tmp_path_factory.mktemp("streams"))
    return path


QUESTIONS = (
    GVFEntry("shoulder", "shoulder_position", 0.9, log=True),
    GVFEntry("shoulder_fast", "shoulder_position", 0.5, lam=0.9, alpha=0.01),
    GVFEntry("elbow_pa", "elbow_load", 0.9, alpha=0.05, alpha_per_active=True),
)


def run_spec(gvf=None, gvfs=(), log=False):
    options = RunOptions(timing_steps=20, timing_warmup=2, trace_seconds=4.0, log_predictions=log)
    params = (("tiles", 4), ("tilings", 8), ("memory", 1024))
    return RunSpec("tc", params, "8d", 0, 7, gvf or GVFConfig(), options, gvfs=gvfs)


def test_each_gvf_of_a_horde_scores_as_its_own_one_gvf_run(stream_path):
    result = run_task(run_spec(gvfs=QUESTIONS), stream_path)
    rows = pd.DataFrame(result["rows"])
    assert list(rows["gvf"]) == [q.name for q in QUESTIONS]
    assert (rows["run_id"] == rows["run_id"].iloc[0]).all() and (rows["n_gvfs"] == 3).all()
    for q, row in zip(QUESTIONS, result["rows"], strict=True):
        gvf = GVFConfig(q.cumulant, q.gamma, q.lam, q.alpha, q.alpha_per_active)
        one = run_task(run_spec(gvf=gvf, log=True), stream_path)
        alone = one["row"]
        assert (row["cumulant"], row["gamma"], row["lambda"], row["alpha"]) == (
            alone["cumulant"],
            alone["gamma"],
            alone["lambda"],
            alone["alpha"],
        )
        # The Horde's predictions equal an independent learner's to 1e-12 (agents.Horde), so
        # a mean of absolute errors differs by at most that much.
        assert row["mae"] == pytest.approx(alone["mae"], rel=0, abs=1e-12)
        assert row["mae_normalised"] == pytest.approx(alone["mae_normalised"], rel=1e-9)
        for key in ("n_steps", "n_features", "active_features", "diverged", "diverged_at"):
            assert row[key] == alone[key], key
        trace = result["trace"][result["trace"]["gvf"] == q.name].set_index("time")
        assert (trace["gamma"] == q.gamma).all()
        log = one["log"].set_index("time").loc[trace.index]
        np.testing.assert_allclose(trace["prediction"], log["prediction"], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(trace["realised_return"], log["realised_return"])
    # the traces share one window: the last 4 s where every GVF's return is complete
    times = result["trace"].groupby("gvf")["time"]
    assert times.min().nunique() == 1 and times.max().nunique() == 1
    assert np.isfinite(result["trace"]["realised_return"]).all()
    assert times.max().iloc[0] - times.min().iloc[0] == pytest.approx(4.0, abs=0.04)
    # the per-step log is opt in, per GVF
    assert set(result["log"]["gvf"]) == {"shoulder"}
    assert len(result["log"]) == rows["n_steps"].iloc[0]


def test_a_horde_config_runs_end_to_end_with_its_figure(stream_path, tmp_path):
    c = config(
        '[[gvf]]\nname = "elbow"\ncumulant = "elbow_position"\ngamma = 0.9\nlog = true\n'
        '[horde]\nsignals = ["shoulder_position"]\nseconds = [0.1, 0.3, 1]\n'
    )
    results = run_experiment(c, tmp_path, jobs=1, progress=False, streams_dir=stream_path.parent)
    assert list(results["gvf"]) == ["elbow", *(f"shoulder_position@{s}s" for s in (0.1, 0.3, 1))]
    assert results["run_id"].nunique() == 1 and np.isfinite(results["mae"]).all()
    logs = pd.read_parquet(tmp_path / "logs" / f"{results['run_id'].iloc[0]}.parquet")
    assert set(logs["gvf"]) == {"elbow"}
    written = draw_all(tmp_path)
    assert tmp_path / "predictions.png" in written
    assert (tmp_path / "predictions.png").stat().st_size > 0


def test_shipped_horde_config_asks_every_signal_at_five_time_scales():
    c = load_config(Path(__file__).parents[3] / "configs" / "horde.toml")
    generated = [g for g in c.gvfs if "@g" not in g.name]
    assert {g.cumulant for g in generated} == {*SIGNALS, "switch"}
    scales = sorted({g.gamma for g in generated})
    assert scales == [gamma_of_seconds(s) for s in (0.1, 0.3, 1, 3, 10)]
    assert len(generated) == 26 * 5 and sum(g.log for g in c.gvfs) == 1
    runs = expand(c)
    assert {r.representation for r in runs} == {"tc", "skc"} and {r.dims for r in runs} == {12}
    assert all(r.gvfs == c.gvfs for r in runs)
