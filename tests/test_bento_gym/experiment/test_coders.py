"""The representation registry: every entry is complete, and a new one is one register call."""

import dataclasses

import numpy as np
import pytest

from bento_gym import SENSOR_SUBSETS
from bento_gym.experiment import coders, parse_config, run_task
from bento_gym.experiment.checks import ints, spec
from bento_gym.experiment.grid import expand
from bento_gym.recording import record_stream
from bento_gym.signals import signal_bounds
from representations import Coder, TileCoder


@pytest.mark.parametrize("name", list(coders.REPRESENTATIONS))
def test_every_entry_builds_a_coder_whose_output_has_the_declared_form(name, rng):
    entry = coders.REPRESENTATIONS[name]
    table = {"tile_coding": {"tiles": [3], "tilings": [4], "memory": [256]}}.get(
        entry.table, {"prototypes": [200], "radius": [0.5]} if name == "kanerva" else {}
    )
    if entry.table == "selective_kanerva":
        table = {"prototypes": [200], "real_valued": [False, True]}
    config = parse_config({"streams": {}, entry.table: table})
    params = next(s.coder_params for s in expand(config) if s.representation == name)
    assert set(params) == set(entry.params)
    coder = entry.build(np.zeros(3), np.ones(3), params)
    assert isinstance(coder, Coder)
    indices, values = coder.features_batch(rng.random((6, 3)))
    assert isinstance(indices, tuple) == (entry.output == "ragged")
    assert (values is not None) == (entry.output == "indices+values")
    assert entry.run_id(params) and "/" not in entry.run_id(params)


@dataclasses.dataclass(frozen=True)
class UniformTilesConfig:
    tiles: tuple[int, ...] = dataclasses.field(metadata=spec(ints(1)))
    tilings: tuple[int, ...] = dataclasses.field(metadata=spec(ints(1)))


UNIFORM = coders.Representation(
    name="tc_uniform",
    label="TC, uniform offsets",
    table="uniform_tiles",
    config=UniformTilesConfig,
    params={"tiles": int, "tilings": int},
    expand=lambda c: ({"tiles": t, "tilings": n} for t in c.tiles for n in c.tilings),
    build=lambda low, high, p: TileCoder(
        low, high, p["tiles"], p["tilings"], memory=None, offsets="uniform"
    ),
    run_id=lambda p: f"tiles{p['tiles']}__tilings{p['tilings']}",
    cost=lambda p, dims: float(p["tilings"]),
    output="indices",
    features=lambda p, dims: p["tilings"] * (p["tiles"] + 1) ** dims,
    active=lambda p, dims: p["tilings"],
)


def test_a_new_representation_is_one_registry_entry(monkeypatch):
    monkeypatch.setitem(coders.REPRESENTATIONS, UNIFORM.name, UNIFORM)
    config = parse_config(
        {
            "streams": {"trials": 2},
            "sensors": {"subsets": ["2d"]},
            "uniform_tiles": {"tiles": [3, 5], "tilings": [4]},
            "run": {"timing_steps": 5, "timing_warmup": 1},
        }
    )
    specs = expand(config)
    assert [s.run_id for s in specs] == [
        "tc_uniform__2d__tiles3__tilings4__stream0",
        "tc_uniform__2d__tiles5__tilings4__stream0",
    ]
    row = run_task(specs[1], record_stream(0, n_trials=2))["row"]
    assert (row["representation"], row["tiles"], row["tilings"]) == ("tc_uniform", 5, 4)
    dense = TileCoder(*signal_bounds(SENSOR_SUBSETS["2d"]), 5, 4, memory=None, offsets="uniform")
    assert row["n_features"] == dense.n_features and row["active_features"] == 4
    assert row["memory"] is None and row["prototypes"] is None


def test_register_refuses_conflicts(monkeypatch):
    monkeypatch.setattr(coders, "REPRESENTATIONS", dict(coders.REPRESENTATIONS))
    with pytest.raises(ValueError, match="'tc' is already registered"):
        coders.register(dataclasses.replace(UNIFORM, name="tc"))
    with pytest.raises(ValueError, match="output: expected one of"):
        coders.register(dataclasses.replace(UNIFORM, output="dense"))
    with pytest.raises(ValueError, match=r"\[tile_coding\]: already the table of 'tc'"):
        coders.register(dataclasses.replace(UNIFORM, table="tile_coding"))
    with pytest.raises(ValueError, match="parameter 'tiles' is a int in 'tc', not a float"):
        coders.register(dataclasses.replace(UNIFORM, params={"tiles": float}))
    coders.register(UNIFORM)
    assert coders.tables()["uniform_tiles"] is UniformTilesConfig


def test_a_dense_tile_coder_too_big_for_memory_is_refused_up_front(monkeypatch):
    from bento_gym.experiment.budget import check_memory

    monkeypatch.setitem(coders.REPRESENTATIONS, UNIFORM.name, UNIFORM)
    config = parse_config(
        {
            "streams": {"trials": 2},
            "sensors": {"subsets": ["12d"]},
            "uniform_tiles": {"tiles": [8], "tilings": [32]},
        }
    )
    with pytest.raises(ValueError, match=r"\[uniform_tiles\] tiles=8, tilings=32 at 12d: .* GiB"):
        check_memory(expand(config), memory_gib=1024)
