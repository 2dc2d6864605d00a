"""The experiment layer: TOML configs, sweeps over coders x sensors x streams, results, figures.

The only part of the toolkit that imports all three packages (``bento_gym``,
``representations``, ``agents``). ``bento-gym run`` and ``bento-gym plot`` are thin shells
over :func:`load_config`, :func:`run_experiment` and :func:`draw_all`.
"""

from __future__ import annotations

from bento_gym.experiment.config import ExperimentConfig, load_config, parse_config
from bento_gym.experiment.grid import RunSpec, expand
from bento_gym.experiment.runner import read_results, run_experiment
from bento_gym.experiment.tasks import TIMING_COLUMNS, run_task

__all__ = [
    "TIMING_COLUMNS",
    "ExperimentConfig",
    "RunSpec",
    "draw_all",
    "expand",
    "load_config",
    "parse_config",
    "read_results",
    "run_experiment",
    "run_task",
    "table1",
]


def __getattr__(name: str) -> object:
    """``draw_all`` and ``table1`` import seaborn (a second or more) only when first used.

    A sweep starts its work, compiling included, before it imports the plotting stack.
    """
    if name in ("draw_all", "table1"):
        from bento_gym.experiment import figures

        return getattr(figures, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
