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


def test_a_huge_grid_is_counted_without_building_it(monkeypatch, capsys, tmp_path):
    from bento_gym.experiment import grid as grid_module
    from bento_gym.experiment import run_experiment

    tables = {
        "streams": {"seeds": list(range(100)), "trials": 3},
        "selective_kanerva": {"prototypes": list(range(1000, 1100)), "seeds": list(range(34))},
    }
    config = parse_config(tables)
    small = parse_config(tables | {"streams": {"seeds": [0, 1], "trials": 3}})
    assert grid_module.grid_size(small) == len(expand(small))

    def never(*args, **kwargs):
        raise RuntimeError("expand must not run before the size is reported")

    monkeypatch.setattr("bento_gym.experiment.runner.expand", never)
    with pytest.raises(RuntimeError, match="must not run"):
        run_experiment(config, tmp_path / "out")
    assert capsys.readouterr().err.startswith(f"grid: {100 * 100 * 34 * 3} runs")
