"""Sensor streams on disk: the schema, its validation, and Parquet read and write.

A stream is a DataFrame with one row per 30 Hz control step: ``time`` (s, strictly
increasing), ``trial`` (int), ``object`` (str), ``phase`` (str), then the 25 signals of
:data:`bento_gym.signals.SIGNALS` (float64, SI units). A stream of the human operator
(:class:`bento_gym.HumanOperator`) has two more columns, :data:`OPERATOR_COLUMNS`, after the
signals: ``switch`` (int, 1 on the step the operator switched the active joint, else 0) and
``active_joint`` (int, the selected joint's index in :data:`bento_gym.signals.JOINTS`; in
joystick mode the first joint of the selected pair), so a GVF can predict them. A recorded
stream's ``attrs`` hold ``landed`` (the bin each trial's object came to rest in),
``model_version``, ``seed``, ``operator`` and (human) ``mode`` and ``operator_version``; a
Parquet file written by :func:`write_stream` keeps its ``attrs`` in the file's metadata, with
the ``sha256`` of its content (:func:`bento_gym.checksums.content_hash`), which
:func:`read_stream` verifies: a corrupt file is an error naming it, never altered data.

Recording sessions into streams is :mod:`bento_gym.recording`'s job; this module knows nothing
of the simulator, so the replay env can use it without pulling the simulator in.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.checksums import content_hash
from bento_gym.files import atomic_path
from bento_gym.signals import JOINTS, SIGNALS

__all__ = [
    "COLUMNS",
    "OPERATOR_COLUMNS",
    "read_stream",
    "read_stream_metadata",
    "stream_path",
    "validate_stream",
    "write_stream",
]

COLUMNS: tuple[str, ...] = ("time", "trial", "object", "phase", *SIGNALS)
# Optional integer columns, kept (in this order, after COLUMNS) when present, with their bounds.
OPERATOR_COLUMNS: tuple[str, ...] = ("switch", "active_joint")
_OPERATOR_BOUNDS = {"switch": (0, 1), "active_joint": (0, len(JOINTS) - 1)}
_META_KEY = b"bento_gym"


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
        if df[column].dtype.kind in "bcmM":  # bool, complex, timedelta, datetime
            raise ValueError(
                f"stream column {column!r} has dtype {df[column].dtype}; expected real numbers"
            )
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
    if (np.abs(trial) >= 2.0**53).any():  # beyond exact float64 integers, near int64 overflow
        row = int(np.flatnonzero(np.abs(trial) >= 2.0**53)[0])
        raise ValueError(f"stream column 'trial' is out of range (|trial| < 2**53) at row {row}")
    out["trial"] = trial.astype(np.int64)
    extra = [c for c in OPERATOR_COLUMNS if c in df.columns]
    for column in extra:
        out[column] = _bounded_int(df[column].reset_index(drop=True), column)
    for column in ("object", "phase"):
        values = df[column].reset_index(drop=True)
        if values.isna().any():
            row = int(np.flatnonzero(values.isna().to_numpy())[0])
            raise ValueError(f"stream column {column!r} is missing a value at row {row}")
        out[column] = values.astype(str)
    out = out[[*COLUMNS, *extra]]
    out.attrs.update(df.attrs)
    return out


def _bounded_int(values: pd.Series, column: str) -> np.ndarray:
    """An optional operator column as int64, each value an integer within its bounds."""
    lo, hi = _OPERATOR_BOUNDS[column]
    array = pd.to_numeric(values, errors="coerce").to_numpy(dtype=np.float64)
    bad = ~(np.isfinite(array) & (array == np.round(array)) & (array >= lo) & (array <= hi))
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"stream column {column!r} must hold integers in {lo}..{hi}, "
            f"got {values.tolist()[row]!r} at row {row}"
        )
    return array.astype(np.int64)


def read_stream(path_or_df: str | os.PathLike[str] | pd.DataFrame) -> pd.DataFrame:
    """Read a stream from a Parquet file (or take a DataFrame) and validate it.

    Raises:
        FileNotFoundError: When the file does not exist.
        IsADirectoryError: When the path is a directory.
        ValueError: The file is not readable Parquet (truncated, empty, random bytes), its
            content does not match the hash it was written with, or see
            :func:`validate_stream`; one line naming the file.
    """
    if isinstance(path_or_df, pd.DataFrame):
        return validate_stream(path_or_df)
    path = Path(path_or_df)
    if path.is_dir():
        raise IsADirectoryError(f"stream file {path} is a directory")
    if not path.is_file():
        raise FileNotFoundError(f"stream file {path} does not exist")
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
        attrs = _attrs(table.schema)
        df = table.to_pandas()
    except (OSError, ValueError, KeyError, UnicodeDecodeError, pa.ArrowException) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"stream file {path}: not a readable Parquet stream ({reason})") from None
    if "sha256" in attrs and content_hash(df) != attrs["sha256"]:
        raise ValueError(f"stream file {path}: content does not match its SHA-256 (corrupt file)")
    df.attrs.update(attrs)
    try:
        return validate_stream(df)
    except ValueError as exc:
        raise ValueError(f"stream file {path}: {exc}") from None


def stream_path(
    out_dir: str | os.PathLike[str],
    seed: int,
    n_trials: int,
    operator: str = "scripted",
    mode: str | None = None,
) -> Path:
    """Where :func:`simulate_streams` writes the stream of ``seed``, ``n_trials`` and operator.

    A scripted stream keeps the plain name ``stream_seed{seed}_trials{n_trials}.parquet``; any
    other operator's name adds ``_{operator}`` and ``-{mode}``, so the caches do not mix.
    """
    tag = "" if operator == "scripted" else f"_{operator}" + (f"-{mode}" if mode else "")
    return Path(out_dir) / f"stream_seed{seed}_trials{n_trials}{tag}.parquet"


def write_stream(df: pd.DataFrame, path: str | os.PathLike[str], **options: Any) -> Path:
    """Write a stream to Parquet atomically, its ``attrs`` in the file's metadata.

    Args:
        df: The stream.
        path: The file to write.
        **options: Passed on to ``pyarrow.parquet.write_table`` (e.g. ``compression``).

    Returns:
        The written file's path.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    attrs = df.attrs | {"sha256": content_hash(table.to_pandas())}
    meta[_META_KEY] = json.dumps(attrs).encode()
    with atomic_path(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp, **options)
    return path


def read_stream_metadata(path: str | os.PathLike[str]) -> dict:
    """The ``attrs`` a stream file was written with (``{}`` for a file without them).

    Raises:
        OSError, ValueError: The file is not readable Parquet or its metadata is not JSON.
    """
    import pyarrow.parquet as pq

    return _attrs(pq.read_schema(path))


def _attrs(schema: Any) -> dict:
    return json.loads((schema.metadata or {}).get(_META_KEY, b"{}"))
