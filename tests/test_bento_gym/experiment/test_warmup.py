"""First-run compilation: the runs that compile go first, the cold cache is announced."""

import os
import subprocess
import sys
from pathlib import Path

from bento_gym.cli import main as cli_main
from bento_gym.experiment import expand, load_config, run_experiment
from bento_gym.experiment import runner as runner_module
from bento_gym.experiment.warmup import COMPILING_MESSAGE, first_of_each_kind
from bento_gym.workers import Background

ROOT = Path(__file__).resolve().parents[3]
TINY = """
[experiment]
name = "tiny"
[streams]
seeds = [0]
trials = 2
[sensors]
subsets = ["2d", "8d"]
[tile_coding]
tiles = [4]
tilings = [4, 8]
memory = [256]
[selective_kanerva]
prototypes = [100, 200]
seeds = [0]
real_valued = [false, true]
[baselines]
[run]
timing_steps = 20
timing_warmup = 2
"""


def test_first_of_each_kind_is_the_cheapest_run_of_each_kind():
    specs = expand(load_config(ROOT / "configs" / "quickstart.toml"))
    first, rest = first_of_each_kind(specs)
    assert sorted(first + rest, key=specs.index) == specs and not set(map(id, first)) & set(
        map(id, rest)
    )
    by_kind: dict = {}
    for spec in specs:  # the reference: the cheapest run of each representation
        by_kind.setdefault(spec.representation, []).append(spec.cost)
    assert sorted(s.representation for s in first) == sorted(by_kind)
    for spec in first:
        assert spec.cost == min(by_kind[spec.representation])


def test_a_cold_cache_is_announced_and_its_runs_go_first(tmp_path, monkeypatch, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    config = load_config(tmp_path / "tiny.toml")
    reference = run_experiment(config, tmp_path / "warm", jobs=1, progress=False)
    capsys.readouterr()
    monkeypatch.setattr(runner_module, "kernels_cached", lambda: False)
    cold = run_experiment(config, tmp_path / "cold", jobs=1, progress=True)
    err = capsys.readouterr().err
    assert COMPILING_MESSAGE in err
    kinds = len(first_of_each_kind(expand(config))[0])
    assert kinds == 3  # tc, skc, real-valued skc; baselines compile nothing
    assert f"{kinds}/{len(reference)}" in err  # the bar starts after the compiling runs
    assert list(cold["run_id"]) == list(reference["run_id"])
    assert cold["mae"].tolist() == reference["mae"].tolist()


def test_a_cold_cache_compiles_in_the_background_with_the_same_results(tmp_path, monkeypatch):
    (tmp_path / "tiny.toml").write_text(TINY)
    config = load_config(tmp_path / "tiny.toml")
    reference = run_experiment(config, tmp_path / "warm", jobs=1, progress=False)
    started = []

    def background(fn, tasks):
        started.extend(tasks)
        return Background(fn, tasks)

    monkeypatch.setattr(runner_module, "kernels_cached", lambda: False)
    monkeypatch.setattr(runner_module, "Background", background)
    cold = run_experiment(config, tmp_path / "cold", jobs=2, progress=False)
    assert [s for (s,) in started] == first_of_each_kind(expand(config))[0]
    assert list(cold["run_id"]) == list(reference["run_id"])
    assert cold["mae"].tolist() == reference["mae"].tolist()


def test_a_fresh_cache_dir_is_cold(tmp_path):
    code = "from bento_gym.experiment.warmup import kernels_cached; print(kernels_cached())"
    env = os.environ | {"NUMBA_CACHE_DIR": str(tmp_path), "NUMBA_BOUNDSCHECK": "0"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.stdout.strip() == "False", done.stderr


def test_warmup_command_runs_each_kind(tmp_path, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    assert cli_main(["warmup", str(tmp_path / "tiny.toml")]) == 0
    assert "3 kinds of run warmed up for 1 configs" in capsys.readouterr().out


def test_warmup_without_configs_is_a_one_line_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli_main(["warmup"]) != 0
    assert "configs: none given" in capsys.readouterr().err
