"""The scripts in ``examples/`` run on a tiny budget and compute what they say.

Each is loaded as a module and its ``main(argv)`` called with one sorting trial (about 330
steps), so the suite stays fast; one is also run as a user runs it, in a subprocess.
"""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TRIALS = ["--trials", "1"]


@pytest.fixture
def load(monkeypatch):
    """Import an example by name, with ``examples/`` on the path (as when run as a script)."""
    monkeypatch.syspath_prepend(str(EXAMPLES))

    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return load


SCRIPTS = {"online_loop", "swap_wrappers", "replay_stream", "horde", "custom_config", "render"}


def test_every_example_is_tested_here_and_listed_in_the_docs():
    assert {p.stem for p in EXAMPLES.glob("*.py")} == SCRIPTS  # a new one needs a test below
    page = (EXAMPLES.parent / "docs" / "examples.md").read_text()
    for name in SCRIPTS:
        assert f"examples/{name}.py" in page, f"docs/examples.md does not list {name}.py"


def test_online_loop_scores_and_plots(load, tmp_path, capsys):
    module = load("online_loop")
    mae = module.main([*TRIALS, "--out", str(tmp_path)])
    assert math.isfinite(mae) and mae > 0
    assert f"{mae:.3f} rad" in capsys.readouterr().out
    from PIL import Image

    with Image.open(tmp_path / "online_loop.png") as image:
        assert image.width > 400 and image.height > 200


def test_online_loop_runs_as_a_script(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "online_loop.py"), *TRIALS, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "MAE over the last 10%" in done.stdout
    assert (tmp_path / "online_loop.png").exists()


def test_swap_wrappers_scores_every_wrapper(load):
    module = load("swap_wrappers")
    maes = module.main(TRIALS)
    assert list(maes) == list(module.WRAPPERS)
    assert all(math.isfinite(m) and m > 0 for m in maes.values())
    assert len(set(maes.values())) == len(maes)  # four different representations


def test_replay_stream_matches_the_live_env(load, tmp_path):
    import gymnasium as gym

    from agents import TrueOnlineTD, mae_last_fraction, realised_return
    from representations import TileCoding

    replayed = load("replay_stream").main([*TRIALS, "--out", str(tmp_path)])
    assert (tmp_path / "stream.parquet").exists()
    online = load("online_loop")
    env = gym.make("BentoArm/Sorting-v0", sensors="12d", n_trials=1)
    env = TileCoding(env, tiles=4, tilings=16, memory=65536)
    learner = TrueOnlineTD(env.coder.n_features, alpha=0.001, lam=0.99)
    predictions, cumulants = online.learn_online(env, learner)
    live = mae_last_fraction(predictions, realised_return(cumulants, online.GAMMA), 0.1)
    assert replayed == pytest.approx(live, rel=1e-6)  # equal up to float rounding


def test_horde_matches_single_learners(load):
    maes = load("horde").main(TRIALS)
    assert len(maes) == 9 and all(math.isfinite(m) for m in maes.values())
    # The 12-D SKC shoulder GVF at gamma 0.9 is the online loop's question.
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        single = load("online_loop").main([*TRIALS, "--out", out])
    assert maes["shoulder_position@0.9"] == pytest.approx(single, rel=1e-9)


def test_custom_config_runs_its_grid(load, tmp_path):
    load("custom_config").main([*TRIALS, "--out", str(tmp_path)])
    import pandas as pd

    results = pd.read_parquet(tmp_path / "results.parquet")
    coders = results[results["representation"].isin(["tc", "skc"])]
    assert sorted(coders.groupby("representation").size().items()) == [("skc", 4), ("tc", 2)]
    assert np.isfinite(coders["mae"]).all()
    assert (tmp_path / "fig4.png").exists() and (tmp_path / "custom.toml").exists()


def test_render_writes_a_gif(load, tmp_path):
    path = tmp_path / "trial.gif"
    load("render").main([*TRIALS, "--out", str(path), "--fps", "5", "--size", "64", "48"])
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.size == (64, 48) and gif.n_frames > 10
