"""Recording sorting sessions: an operator playing the env, into streams on disk.

:func:`record_stream` simulates one session of the scripted or the human operator into a
DataFrame in the schema of :mod:`bento_gym.streams`; :func:`simulate_streams` writes many, in
parallel processes, cached by seed, trial count, operator (and mode) and model version.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.arm import MODEL_VERSION
from bento_gym.envs.sorting import SortingEnv
from bento_gym.human import TRIAL_TIMEOUT
from bento_gym.human import VERSION as HUMAN_VERSION
from bento_gym.operator import make_operator
from bento_gym.signals import SIGNALS
from bento_gym.streams import OPERATOR_COLUMNS, read_stream_metadata, stream_path, write_stream

__all__ = ["record_stream", "rollout", "simulate_streams"]


def rollout(
    env: Any, seed: int, operator: str = "scripted", mode: str | None = None
) -> Iterator[dict[str, Any]]:
    """Play ``env``'s whole session with the named operator seeded by ``seed``.

    Yields the ``info`` of the reset state first, then that of every step until the session is
    truncated after its last trial. A step's ``info`` also holds the operator's
    :data:`bento_gym.streams.OPERATOR_COLUMNS` for the action of that step, when it has them.

    Raises:
        ValueError: An unknown operator or mode (see :func:`bento_gym.operator.make_operator`).
    """
    policy = make_operator(operator, seed, mode)
    obs, info = env.reset(seed=seed)
    yield info
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(policy(obs, info))
        if policy.columns:
            info.update(zip(policy.columns, policy.column_values(), strict=True))
        yield info


def record_stream(
    seed: int,
    n_trials: int = 90,
    operator: str = "scripted",
    mode: str | None = None,
    **env_kwargs: Any,
) -> pd.DataFrame:
    """Simulate one shuffled session of sorting trials with the scripted or the human operator.

    Args:
        seed: Seeds the env (trial order, sensor noise) and the operator (its variability).
        n_trials: Trials in the session; objects as balanced as possible, shuffled.
        operator: ``"scripted"`` or ``"human"`` (see :func:`bento_gym.operator.make_operator`).
        mode: The human operator's control mode, ``"sequential"`` (default) or ``"joystick"``.
        **env_kwargs: Further keyword arguments of ``BentoArm/Sorting-v0`` (e.g. ``noise``); the
            human operator's sessions default to ``trial_timeout`` =
            :data:`bento_gym.human.TRIAL_TIMEOUT`.

    Returns:
        The stream (schema in :mod:`bento_gym.streams`; the human operator adds the switch and
        active-joint columns); ``attrs["landed"]`` lists, per trial, the bin its object came to
        rest in (``"none"`` outside every bin or when the trial timed out before it rested).
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"seed must be an int, got {type(seed).__name__}")
    make_operator(operator, None, mode)  # a bad operator or mode fails before the simulation
    if operator == "human":
        env_kwargs.setdefault("trial_timeout", TRIAL_TIMEOUT)
    env = SortingEnv(n_trials=n_trials, **env_kwargs)
    rows: list[np.ndarray] = []
    times, trials, objects, phases = [], [], [], []
    extra: dict[str, list[int]] = {c: [] for c in OPERATOR_COLUMNS}
    landed: dict[int, str | None] = {}
    for info in itertools.islice(rollout(env, int(seed), operator, mode), 1, None):
        rows.append(env.readings)
        times.append(info["time"])
        trials.append(info["trial"])
        objects.append(info["object"])
        phases.append(info["phase"])
        for column, values in extra.items():
            if column in info:
                values.append(info[column])
        landed[info["trial"]] = info["landed"]
    env.close()
    df = pd.DataFrame(np.vstack(rows), columns=list(SIGNALS))
    df.insert(0, "phase", phases)
    df.insert(0, "object", objects)
    df.insert(0, "trial", np.asarray(trials, dtype=np.int64))
    df.insert(0, "time", np.asarray(times, dtype=np.float64))
    for column, values in extra.items():
        if values:
            df[column] = np.asarray(values, dtype=np.int64)
    landed_bins = [landed[t] or "none" for t in sorted(landed)]
    df.attrs.update(landed=landed_bins, model_version=MODEL_VERSION, seed=int(seed))
    df.attrs["operator"] = operator
    if operator == "human":
        df.attrs["mode"] = "sequential" if mode is None else mode
        df.attrs["operator_version"] = HUMAN_VERSION
    return df


def _cached(path: Path, seed: int, n_trials: int, operator: str, mode: str | None) -> bool:
    """Whether ``path`` holds this stream already; ``False`` when it is missing or stale.

    Raises:
        ValueError: ``path`` exists but the simulator did not write it (no recording metadata
            of ``seed`` and ``n_trials``): it is someone's data and is never overwritten.
    """
    if not path.exists():
        return False
    try:
        meta = read_stream_metadata(path) if path.is_file() else {}
    except (OSError, ValueError):
        meta = {}
    ours = meta.get("seed") == seed and len(meta.get("landed", ())) == n_trials
    if not ours or "model_version" not in meta:
        raise ValueError(
            f"{path}: not a stream simulated for seed {seed} with {n_trials} trials (no such "
            "recording metadata), so it is not overwritten; move it away or use another "
            "--streams-dir"
        )
    # A scripted stream written before operators were recorded has no "operator".
    same = meta.get("operator", "scripted") == operator and meta.get("mode") == mode
    version = HUMAN_VERSION if operator == "human" else None
    return same and (meta.get("model_version"), meta.get("operator_version")) == (
        MODEL_VERSION,
        version,
    )


def _simulate_one(
    seed: int, n_trials: int, path: Path, operator: str = "scripted", mode: str | None = None
) -> Path:
    return write_stream(record_stream(seed, n_trials, operator, mode), path)


def simulate_streams(
    seeds: Iterable[int],
    n_trials: int,
    out_dir: str | os.PathLike[str],
    jobs: int | None = None,
    operator: str = "scripted",
    mode: str | None = None,
) -> list[Path]:
    """Simulate one stream per seed in parallel processes and write each as Parquet.

    A file that already holds the same seed, ``n_trials``, operator and mode from the same model
    version is reused; a stale one the simulator wrote is replaced. A file the simulator did not
    write (its metadata is not this seed's recording) is never replaced: it is an error naming
    it. Each file is written atomically (temporary file, then ``os.replace``).

    Args:
        seeds: One seed per stream.
        n_trials: Trials per stream.
        out_dir: Directory of the files (created if missing).
        jobs: Worker processes (default: one per core, at most one per stream).
        operator: ``"scripted"`` or ``"human"``.
        mode: The human operator's control mode (default ``"sequential"``).

    Returns:
        The files' paths (see :func:`bento_gym.streams.stream_path`), in the order of ``seeds``.

    Raises:
        ValueError: A bad argument, or a foreign file under a stream's name (naming it).
    """
    seeds = [int(s) for s in seeds]
    if isinstance(n_trials, bool) or not isinstance(n_trials, int) or n_trials < 1:
        raise ValueError(f"n_trials must be an int >= 1, got {n_trials!r}")
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs must be an int >= 1, got {jobs!r}")
    make_operator(operator, None, mode)
    if operator == "human" and mode is None:
        mode = "sequential"
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [stream_path(out, s, n_trials, operator, mode) for s in seeds]
    todo = [
        (s, p)
        for s, p in dict(zip(seeds, paths, strict=True)).items()
        if not _cached(p, s, n_trials, operator, mode)
    ]
    workers = min(len(todo), jobs or os.cpu_count() or 1)
    if workers <= 1:
        for seed, path in todo:
            _simulate_one(seed, n_trials, path, operator, mode)
    else:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            futures = [pool.submit(_simulate_one, s, n_trials, p, operator, mode) for s, p in todo]
            for future in futures:
                future.result()
    return paths
