"""Where a result came from: package and library versions, git commit, CPU and machine.

Benchmarks and experiments record these beside their numbers, because absolute times and some
floating-point results depend on the machine they ran on. An experiment records
:func:`experiment_provenance` in its ``experiment.json`` and :func:`row_provenance` (a few
columns, :data:`ROW_COLUMNS`) in every results row.
"""

from __future__ import annotations

import datetime
import functools
import importlib.metadata
import os
import platform
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = [
    "ROW_COLUMNS",
    "cpu_model",
    "experiment_provenance",
    "git_commit",
    "library_versions",
    "machine",
    "row_provenance",
    "utc_now",
    "version_of",
]

_LIBRARIES = ("bento-gym", "numpy", "numba", "mujoco", "gymnasium", "pandas", "pyarrow")


def version_of(distribution: str) -> str | None:
    """The installed version of ``distribution``, or None if it is not installed."""
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def library_versions() -> dict[str, str | None]:
    """Versions of this package, Python and the libraries that shape its numbers."""
    return {"python": platform.python_version()} | {name: version_of(name) for name in _LIBRARIES}


def cpu_model() -> str:
    """The CPU's model name (from ``/proc/cpuinfo`` where there is one)."""
    try:
        with open("/proc/cpuinfo") as info:
            return next(line.split(":", 1)[1].strip() for line in info if "model name" in line)
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def machine() -> dict[str, object]:
    """The CPU model, core count, platform and (where readable) the load average."""
    return {
        "cpu": cpu_model(),
        "cpus_on_machine": os.cpu_count(),
        "platform": platform.platform(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def git_commit() -> str | None:
    """The commit of the source tree this package runs from, if it is a git checkout."""
    root = Path(__file__).resolve().parents[1]
    if not (root / ".git").exists():
        return None
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    dirty = subprocess.run(
        ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
        timeout=5,
    ).stdout.strip()
    return out.stdout.strip() + ("-dirty" if dirty else "")


ROW_COLUMNS: tuple[str, ...] = ("package_version", "git_commit", "model_version", "cpu")
"""The provenance columns of every results row (see :func:`row_provenance`)."""


@functools.cache
def row_provenance() -> dict[str, str | None]:
    """What produced a results row, in this process: :data:`ROW_COLUMNS`.

    The package version, the git commit (None outside a checkout), the simulator model's
    version and the CPU model; computed once per process (a worker's own CPU on a cluster).
    """
    from bento_gym.arm import MODEL_VERSION

    return {
        "package_version": version_of("bento-gym"),
        "git_commit": git_commit(),
        "model_version": MODEL_VERSION,
        "cpu": cpu_model(),
    }


def utc_now() -> str:
    """The current time, UTC, ISO 8601 to the second (``2026-12-16T18:20:05+00:00``)."""
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


def experiment_provenance(
    config: Mapping[str, Any],
    *,
    started: str,
    finished: str | None,
    runs_already_done: int,
    dataset_version: str | None = None,
) -> dict[str, Any]:
    """Everything an experiment's numbers depend on besides its config's grid, as JSON data.

    Args:
        config: The full resolved config (every key, defaults filled in), as plain data.
        started: When this invocation started (:func:`utc_now`).
        finished: When it finished, or None while it runs (or if it was interrupted).
        runs_already_done: Runs found finished in the results directory at the start (a
            resume).
        dataset_version: Version of the canonical dataset the streams came from, if any.

    Returns:
        ``package_version``, ``git_commit``, ``model_version``, ``dataset_version``,
        ``libraries`` (Python, numpy, numba, mujoco, gymnasium, pandas, pyarrow), ``machine``
        (CPU model, core count, usable cores, platform, load average), ``started``,
        ``finished``, ``runs_already_done`` and ``config``.
    """
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        **row_provenance(),
        "dataset_version": dataset_version,
        "libraries": library_versions(),
        "machine": machine() | {"cpus_usable": usable},
        "started": started,
        "finished": finished,
        "runs_already_done": runs_already_done,
        "config": dict(config),
    }
