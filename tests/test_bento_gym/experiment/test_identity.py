"""Run identity: distinct configurations get distinct ids; two specs with one id are refused."""

import dataclasses

import pytest

from bento_gym.experiment import coders
from bento_gym.experiment.config import parse_config
from bento_gym.experiment.grid import expand


def grid(**tables):
    return expand(parse_config({"streams": {"seeds": [0], "trials": 3}, **tables}))


@pytest.mark.parametrize(
    "table",
    [
        {"selective_kanerva": {"prototypes": [1000], "eta": [0.025, 0.0250000001]}},
        {"kanerva": {"prototypes": [100], "radius": [0.3, 0.30000001]}},
    ],
    ids=["eta", "radius"],
)
def test_near_equal_floats_get_distinct_ids(table):
    specs = grid(sensors={"subsets": ["2d"]}, **table)
    assert len(specs) == 2
    assert specs[0].run_id != specs[1].run_id
    # The id holds the exact value: it reads back to the float of the config.
    for spec in specs:
        value = next(v for k, v in spec.params if k in ("eta", "radius"))
        assert repr(value) in spec.run_id


def test_two_specs_with_one_id_are_refused(monkeypatch):
    entry = coders.REPRESENTATIONS["tc"]
    monkeypatch.setitem(
        coders.REPRESENTATIONS, "tc", dataclasses.replace(entry, run_id=lambda p: "same")
    )
    with pytest.raises(ValueError, match=r"run id .*same.* shared by tc .*memory.* and tc"):
        grid(tile_coding={"tiles": [2], "tilings": [4], "memory": [256, 1024]})
