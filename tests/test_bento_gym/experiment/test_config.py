"""Config schema: shipped configs load, sweeps expand, bad configs fail in one line."""

import math
import tomllib
from pathlib import Path

import pytest

from bento_gym import SENSOR_SUBSETS, cli
from bento_gym.experiment.config import load_config, parse_config
from bento_gym.experiment.grid import expand

CONFIGS = sorted((Path(__file__).parents[3] / "configs").glob("*.toml"))

BASE = """
[streams]
seeds = [0, 1]
trials = 3

[tile_coding]
tiles = [2, 4]
tilings = [4]
memory = [256, 1024]

[selective_kanerva]
prototypes = [100, 200]
seeds = [0, 1, 2]
"""


def write(tmp_path, text):
    path = tmp_path / "x.toml"
    path.write_text(text)
    return path


def test_shipped_configs_exist():
    names = {p.name for p in CONFIGS}
    assert {"quickstart.toml", "paper_icorr2017.toml"} <= names


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_config_loads_and_expands(path):
    config = load_config(path)
    specs = expand(config)
    ids = [s.run_id for s in specs]
    assert len(ids) == len(set(ids))
    assert {s.representation for s in specs} >= {"tc", "skc"}


def test_paper_config_matches_section_iv():
    config = load_config(Path(__file__).parents[3] / "configs" / "paper_icorr2017.toml")
    assert config.sensors.subsets == ("2d", "8d", "12d")
    assert len(config.streams.seeds) == 5 and config.streams.trials == 90
    assert (config.gvf.gamma, config.gvf.lam, config.gvf.alpha) == (0.9, 0.99, 0.001)
    skc = config.tables["selective_kanerva"]
    assert min(skc.prototypes) == 1000 and max(skc.prototypes) == 20000
    assert skc.eta == (0.025,) and len(skc.seeds) == 5


def test_grid_is_the_product_of_the_lists(tmp_path):
    config = load_config(write(tmp_path, BASE))
    specs = expand(config)
    n_tc = 2 * 1 * 2 * 3 * 2  # tiles x tilings x memory x subsets x streams
    n_skc = 2 * 1 * 3 * 3 * 2  # prototypes x eta x seeds x subsets x streams
    assert len(specs) == n_tc + n_skc
    assert sum(s.representation == "tc" for s in specs) == n_tc
    spec = next(s for s in specs if s.representation == "skc" and s.sensors == "12d")
    assert spec.dims == len(SENSOR_SUBSETS["12d"])
    k, seed = spec.coder_params["prototypes"], spec.coder_params["seed"]
    assert spec.run_id == f"skc__12d__K{k}__eta0.025__seed{seed}__stream{spec.stream}"


def test_defaults_are_the_papers(tmp_path):
    config = load_config(write(tmp_path, BASE))
    assert config.gvf.cumulant == "shoulder_position"
    assert (config.gvf.gamma, config.gvf.lam, config.gvf.alpha) == (0.9, 0.99, 0.001)
    assert config.run.eval_fraction == 0.1


def with_line(section, line):
    """BASE with ``line`` added at the top of ``[section]`` (a new table if absent)."""
    header = f"[{section}]"
    if header in BASE:
        return BASE.replace(header, f"{header}\n{line}", 1)
    return BASE + f"\n{header}\n{line}\n"


BAD = [
    (with_line("streams", "trails = 4"), "[streams].trails: unknown key (did you mean 'trials'?)"),
    (with_line("tile_coding", "tilling = [2]"), "[tile_coding].tilling: unknown key"),
    (BASE + "\n[gvff]\ngamma = 0.5\n", "[gvff]: unknown table (did you mean 'gvf'?)"),
    (BASE.replace("tilings = [4]", "tilings = [0, 4]"), "[tile_coding].tilings: expected"),
    (BASE.replace("tilings = [4]", 'tilings = "4"'), "[tile_coding].tilings: expected"),
    (BASE.replace("tilings = [4]", "tilings = []"), "[tile_coding].tilings: expected"),
    (BASE.replace("tilings = [4]", "tilings = [4, 4]"), "without duplicates"),
    (BASE.replace("tilings = [4]", "tilings = [4.5]"), "[tile_coding].tilings: expected"),
    (BASE.replace("trials = 3", "trials = true"), "[streams].trials: expected an int >= 1"),
    (BASE.replace("trials = 3", "trials = 0"), "[streams].trials: expected an int >= 1"),
    (with_line("gvf", "gamma = 1.0"), "[gvf].gamma: expected a number in [0, 1)"),
    (with_line("gvf", "lambda = -0.1"), "[gvf].lambda: expected a number in [0, 1]"),
    (with_line("gvf", "alpha = 0"), "[gvf].alpha: expected a number in (0, 1]"),
    (with_line("gvf", "alpha = nan"), "[gvf].alpha: expected a number"),
    (with_line("gvf", 'cumulant = "shoulder_angle"'), "[gvf].cumulant: expected one of"),
    (
        with_line("sensors", 'subsets = ["3d"]'),
        "[sensors].subsets: unknown subset '3d'; allowed: 2d, 8d, 12d, all",
    ),
    (with_line("selective_kanerva", "eta = [1.5]"), "[selective_kanerva].eta: expected"),
    (
        with_line("selective_kanerva", "eta = [0.001]"),
        "[selective_kanerva].eta: floor(prototypes * eta) must be >= 1",
    ),
    (with_line("kanerva", "prototypes = [10]\nradius = [0]"), "[kanerva].radius: expected"),
    (with_line("kanerva", "prototypes = [10]"), "[kanerva].radius: missing (required)"),
    (with_line("run", "log_predictions = 1"), "[run].log_predictions: expected true or false"),
    (BASE.replace("[streams]\nseeds = [0, 1]\ntrials = 3\n", ""), "[streams]: missing"),
    (
        "[streams]\ntrials = 3\n",
        "no representation table; expected at least one of [tile_coding]",
    ),
    ("[streams\n", "not valid TOML"),
    ('__import__ = "os"\n', "[__import__]: unknown table"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_config_is_one_line_naming_file_and_key(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as exc:
        load_config(path)
    text = str(exc.value)
    assert text.startswith(f"{path}: ")
    assert message in text
    assert "\n" not in text


def test_cli_prints_bad_config_as_one_line(tmp_path, capsys):
    path = write(tmp_path, with_line("tile_coding", "tilling = [2]"))
    code = cli.main(["run", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "tilling" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # rejected before anything ran


def test_parse_config_checks_every_value_type():
    data = tomllib.loads(BASE)
    data["streams"]["seeds"] = [0, -1]
    with pytest.raises(
        ValueError, match=r"\[streams\]\.seeds: expected a non-empty list of ints >= 0"
    ):
        parse_config(data, source="here")
    data["streams"]["seeds"] = [0]
    data["selective_kanerva"]["eta"] = [math.inf]
    with pytest.raises(ValueError, match=r"\[selective_kanerva\]\.eta"):
        parse_config(data, source="here")
