"""First-run compilation: units of kernels, the cold cache announced and compiled apart."""

import os
import subprocess
import sys
from pathlib import Path

from bento_gym.cli import main as cli_main
from bento_gym.experiment import expand, load_config, run_experiment
from bento_gym.experiment import runner as runner_module
from bento_gym.experiment.warmup import COMPILING_MESSAGE, needed_units, units_of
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


def test_needed_units_are_the_cheapest_run_of_each_unit(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY)
    specs = expand(load_config(tmp_path / "tiny.toml"))
    units = needed_units(specs)
    runs = [s for s in specs if units_of(s)]  # the baselines compile nothing
    assert len(runs) < len(specs)
    # the reference: every single-GVF run shares the learner; coders by their kernels
    by_unit: dict = {}
    for spec in runs:
        for unit in (("learner", 0), ("coder", spec.entry.kernels)):
            by_unit.setdefault(unit, []).append(spec)
    assert len(by_unit) == len(units) == 4  # the learner, tile coding, binary and real SKC
    assert {u[1] for u in by_unit if u[0] == "coder"} == {u[1] for u in units if u[0] == "coder"}
    for (part, kernels), spec in units.items():
        group = by_unit[(part, 0 if part == "learner" else kernels)]
        assert spec in group and spec.cost == min(s.cost for s in group)


def test_a_cold_cache_is_announced_and_its_runs_go_first(tmp_path, monkeypatch, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    config = load_config(tmp_path / "tiny.toml")
    reference = run_experiment(config, tmp_path / "warm", jobs=1, progress=False)
    capsys.readouterr()
    monkeypatch.setattr(runner_module, "cold_units", needed_units)  # as if nothing were cached
    cold = run_experiment(config, tmp_path / "cold", jobs=1, progress=True)
    err = capsys.readouterr().err
    assert COMPILING_MESSAGE in err
    compilers = len({id(s) for s in needed_units(expand(config)).values()})
    assert 1 <= compilers <= 3
    assert f"{compilers}/{len(reference)}" in err  # the bar starts after the compiling runs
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

    monkeypatch.setattr(runner_module, "cold_units", needed_units)
    monkeypatch.setattr(runner_module, "Background", background)
    cold = run_experiment(config, tmp_path / "cold", jobs=2, progress=False)
    assert started == list(needed_units(expand(config)).items())
    assert list(cold["run_id"]) == list(reference["run_id"])
    assert cold["mae"].tolist() == reference["mae"].tolist()


WARM_UP = """
import sys
from bento_gym.experiment import expand, load_config
from bento_gym.experiment.warmup import cold_units, warmup
config = load_config(sys.argv[1])
print(len(cold_units(expand(config))))
warmup([config])
"""
RUN_ALL = """
import sys
from numba.core import event
from bento_gym.experiment import expand, load_config
from bento_gym.experiment.tasks import run_task
from bento_gym.experiment.warmup import cold_units
from bento_gym.recording import record_stream
config = load_config(sys.argv[1])
print(len(cold_units(expand(config))))
stream = record_stream(1, 2)
compiled = []
class Compiled(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Compiled())
for spec in expand(config):
    run_task(spec, stream)
print(sorted(set(compiled)))
"""


def test_after_a_warm_up_in_another_process_no_run_compiles_anything(tmp_path):
    """A fresh cache is cold; warmed up, every run of the config only loads its kernels."""
    (tmp_path / "tiny.toml").write_text(TINY)
    env = os.environ | {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_BOUNDSCHECK": "0"}

    def python(code: str) -> list[str]:
        args = [sys.executable, "-c", code, str(tmp_path / "tiny.toml")]
        done = subprocess.run(args, env=env, capture_output=True, text=True, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        return done.stdout.split("\n")

    assert python(WARM_UP)[0] == "4"  # cold: the learner, tile coding, binary and real SKC
    cold_after, compiled = python(RUN_ALL)[:2]
    assert cold_after == "0"
    assert compiled == "[]"


def test_warmup_command_runs_each_kind(tmp_path, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    assert cli_main(["warmup", str(tmp_path / "tiny.toml")]) == 0
    assert "4 units of kernels ready for 1 configs" in capsys.readouterr().out


def test_warmup_without_configs_is_a_one_line_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli_main(["warmup"]) != 0
    assert "configs: none given" in capsys.readouterr().err
