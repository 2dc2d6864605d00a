"""Sensor streams of sorting sessions: record, validate, read, and simulate many to Parquet.

A stream is a DataFrame with one row per 30 Hz control step: ``time`` (s, strictly
increasing), ``trial`` (int), ``object`` (str), ``phase`` (str), then the 25 signals of
:data:`bento_gym.signals.SIGNALS` (float64, SI units). A recorded stream's ``attrs`` hold
``landed`` (the bin each trial's object came to rest in) and ``model_version``; a Parquet file
written by :func:`simulate_streams` keeps both in its metadata.
"""

from __future__ import annotations

import itertools
import json
import os
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.arm import MODEL_VERSION
from bento_gym.files import atomic_path
from bento_gym.signals import SIGNALS

__all__ = [
    "COLUMNS",
    "read_stream",
    "record_stream",
    "rollout",
    "simulate_streams",
    "stream_path",
    "validate_stream",
]

COLUMNS: tuple[str, ...] = ("time", "trial", "object", "phase", *SIGNALS)
_META_KEY = b"bento_gym"


def rollout(env: Any, seed: int) -> Iterator[dict[str, Any]]:
    """Play ``env``'s whole session with the scripted operator seeded by ``seed``.

    Yields the ``info`` of the reset state first, then that of every step until the session is
    truncated after its last trial.
    """
    from bento_gym.operator import SortingOperator

    operator = SortingOperator(seed=seed)
    obs, info = env.reset(seed=seed)
    yield info
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(operator(obs, info))
        yield info


def record_stream(seed: int, n_trials: int = 90, **env_kwargs: Any) -> pd.DataFrame:
    """Simulate one shuffled session of sorting trials with the scripted operator.

    Args:
        seed: Seeds the env (trial order, sensor noise) and the operator (its variability).
        n_trials: Trials in the session; objects as balanced as possible, shuffled.
        **env_kwargs: Further keyword arguments of ``BentoArm/Sorting-v0`` (e.g. ``noise``).

    Returns:
        The stream (schema in the module docstring); ``attrs["landed"]`` lists, per trial, the
        bin its object came to rest in (``"none"`` outside every bin).
    """
    from bento_gym.envs.sorting import SortingEnv

    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"seed must be an int, got {type(seed).__name__}")
    env = SortingEnv(n_trials=n_trials, **env_kwargs)
    rows: list[np.ndarray] = []
    times, trials, objects, phases = [], [], [], []
    landed: dict[int, str | None] = {}
    for info in itertools.islice(rollout(env, int(seed)), 1, None):
        rows.append(env.readings)
        times.append(info["time"])
        trials.append(info["trial"])
        objects.append(info["object"])
        phases.append(info["phase"])
        landed[info["trial"]] = info["landed"]
    env.close()
    df = pd.DataFrame(np.vstack(rows), columns=list(SIGNALS))
    df.insert(0, "phase", phases)
    df.insert(0, "object", objects)
    df.insert(0, "trial", np.asarray(trials, dtype=np.int64))
    df.insert(0, "time", np.asarray(times, dtype=np.float64))
    landed_bins = [landed[t] or "none" for t in sorted(landed)]
    df.attrs.update(landed=landed_bins, model_version=MODEL_VERSION, seed=int(seed))
    return df


def validate_stream(df: pd.DataFrame) -> pd.DataFrame:
    """Check a stream against the schema and return it with canonical column order and dtypes.

    Raises:
        TypeError: When ``df`` is not a DataFrame.
        ValueError: Naming the column (and row) of a missing or non-numeric column, a NaN or
            infinite value, or a time that does not strictly increase.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"stream must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"stream is missing column(s) {', '.join(missing)}")
    if len(df) == 0:
        raise ValueError("stream has no rows")
    out = pd.DataFrame(index=pd.RangeIndex(len(df)))
    for column in ("time", "trial", *SIGNALS):
        values = pd.to_numeric(df[column].reset_index(drop=True), errors="coerce")
        bad = values.isna() & df[column].reset_index(drop=True).notna()
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            raise ValueError(
                f"stream column {column!r} is not numeric at row {row}: {df[column].iloc[row]!r}"
            )
        array = values.to_numpy(dtype=np.float64)
        finite = np.isfinite(array)
        if not finite.all():
            row = int(np.flatnonzero(~finite)[0])
            raise ValueError(f"stream column {column!r} has a NaN or infinite value at row {row}")
        out[column] = array
    steps = np.diff(out["time"].to_numpy())
    if (steps <= 0).any():
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ValueError(f"stream column 'time' does not strictly increase at row {row}")
    trial = out["trial"].to_numpy()
    if (trial != np.round(trial)).any():
        row = int(np.flatnonzero(trial != np.round(trial))[0])
        raise ValueError(f"stream column 'trial' is not an integer at row {row}")
    out["trial"] = trial.astype(np.int64)
    for column in ("object", "phase"):
        values = df[column].reset_index(drop=True)
        if values.isna().any():
            row = int(np.flatnonzero(values.isna().to_numpy())[0])
            raise ValueError(f"stream column {column!r} is missing a value at row {row}")
        out[column] = values.astype(str)
    out = out[list(COLUMNS)]
    out.attrs.update(df.attrs)
    return out


def read_stream(path_or_df: str | os.PathLike[str] | pd.DataFrame) -> pd.DataFrame:
    """Read a stream from a Parquet file (or take a DataFrame) and validate it.

    Raises:
        FileNotFoundError: When the file does not exist.
        ValueError: See :func:`validate_stream`.
    """
    if isinstance(path_or_df, pd.DataFrame):
        return validate_stream(path_or_df)
    path = Path(path_or_df)
    if not path.is_file():
        raise FileNotFoundError(f"stream file {path} does not exist")
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    df = table.to_pandas()
    meta = (table.schema.metadata or {}).get(_META_KEY)
    if meta is not None:
        df.attrs.update(json.loads(meta))
    return validate_stream(df)


def stream_path(out_dir: str | os.PathLike[str], seed: int, n_trials: int) -> Path:
    """Where :func:`simulate_streams` writes the stream of ``seed`` and ``n_trials``."""
    return Path(out_dir) / f"stream_seed{seed}_trials{n_trials}.parquet"


def _cached(path: Path) -> bool:
    if not path.is_file():
        return False
    import pyarrow.parquet as pq

    try:
        meta = pq.read_schema(path).metadata or {}
        return json.loads(meta.get(_META_KEY, b"{}")).get("model_version") == MODEL_VERSION
    except (OSError, ValueError):  # unreadable or foreign file: simulate it again
        return False


def _simulate_one(seed: int, n_trials: int, path: Path) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    df = record_stream(seed, n_trials)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[_META_KEY] = json.dumps(df.attrs).encode()
    with atomic_path(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp)
    return path


def simulate_streams(
    seeds: Iterable[int], n_trials: int, out_dir: str | os.PathLike[str], jobs: int | None = None
) -> list[Path]:
    """Simulate one stream per seed in parallel processes and write each as Parquet.

    A file that already holds the same seed and ``n_trials`` from the same model version is
    reused. Each file is written atomically (temporary file, then ``os.replace``).

    Args:
        seeds: One seed per stream.
        n_trials: Trials per stream.
        out_dir: Directory of the files (created if missing).
        jobs: Worker processes (default: one per core, at most one per stream).

    Returns:
        The files' paths, in the order of ``seeds``.
    """
    seeds = [int(s) for s in seeds]
    if isinstance(n_trials, bool) or not isinstance(n_trials, int) or n_trials < 1:
        raise ValueError(f"n_trials must be an int >= 1, got {n_trials!r}")
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs must be an int >= 1, got {jobs!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [stream_path(out, s, n_trials) for s in seeds]
    todo = [(s, p) for s, p in dict(zip(seeds, paths, strict=True)).items() if not _cached(p)]
    workers = min(len(todo), jobs or os.cpu_count() or 1)
    if workers <= 1:
        for seed, path in todo:
            _simulate_one(seed, n_trials, path)
    else:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            futures = [pool.submit(_simulate_one, s, n_trials, p) for s, p in todo]
            for future in futures:
                future.result()
    return paths
