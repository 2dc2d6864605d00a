"""Degenerate runs: a coder that activates nothing is flagged, warned about, and given a fix."""

import re

import numpy as np
import pytest

from bento_gym.experiment import load_config, run_experiment
from bento_gym.experiment.coders import SUGGESTED_FRACTION
from bento_gym.signals import SENSOR_SUBSETS, signal_bounds
from bento_gym.streams import read_stream
from representations import KanervaCoder

CONFIG = """
[streams]
seeds = [0]
trials = 3

[sensors]
subsets = ["12d"]

[kanerva]
prototypes = [500]
radius = [0.2, 3.0]

[run]
timing_steps = 10
timing_warmup = 1
"""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("degenerate")
    (root / "k.toml").write_text(CONFIG)
    with pytest.warns(UserWarning, match=r"r0\.2__seed0__stream0: no feature is ever active"):
        table = run_experiment(load_config(root / "k.toml"), root / "out", jobs=1, progress=False)
    table.attrs["streams"] = root / "out" / "streams"
    return table


def test_a_run_that_activates_nothing_is_flagged(results):
    by_radius = results.set_index("radius")
    assert by_radius.loc[0.2, "active_features"] == 0
    assert by_radius.loc[0.2, "degenerate"].startswith("no feature is ever active")
    assert by_radius.loc[3.0, "active_features"] > 0
    assert by_radius.loc[3.0, "degenerate"] == ""


def test_the_suggested_radius_activates_the_fraction(results):
    reason = results.set_index("radius").loc[0.2, "degenerate"]
    radius = float(re.search(r"try radius ([0-9.e+-]+)", reason).group(1))
    stream = read_stream(next(results.attrs["streams"].glob("*.parquet")))
    x = stream[list(SENSOR_SUBSETS["12d"])].to_numpy()[:20]
    coder = KanervaCoder(*signal_bounds(SENSOR_SUBSETS["12d"]), 500, radius, 0)
    # Slow reference: count the prototypes within the radius, observation by observation.
    low, high = signal_bounds(SENSOR_SUBSETS["12d"])
    protos = coder.prototypes.astype(np.float64)
    fractions = []
    for obs in x:
        u = np.clip((obs - low) / (high - low), 0, 1)
        fractions.append(sum(np.sqrt(((p - u) ** 2).sum()) <= radius for p in protos) / 500)
    assert (
        abs(np.median(fractions) - SUGGESTED_FRACTION) <= 0.01
    )  # the radius is rounded to 3 digits
