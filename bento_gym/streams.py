"""Sensor streams on disk: the schema, its validation, and Parquet read and write.

A stream is a DataFrame with one row per 30 Hz control step: ``time`` (s, strictly
increasing), ``trial`` (int), ``object`` (str), ``phase`` (str), then the 25 signals of
:data:`bento_gym.signals.SIGNALS` (float64, SI units). Only ``time`` and one signal are
required: a real arm's log may have some of the signals (those present keep the order of
``SIGNALS``), and without ``trial``, ``object`` or ``phase`` it is one trial (0) of object and
phase ``"unknown"``. A stream of the human operator
(:class:`bento_gym.HumanOperator`) has two more columns, :data:`OPERATOR_COLUMNS`, after the
signals: ``switch`` (int, 1 on the step the operator switched the active joint, else 0) and
``active_joint`` (int, the selected joint's index in :data:`bento_gym.signals.JOINTS`; in
joystick mode the first joint of the selected pair), so a GVF can predict them. A recorded
stream's ``attrs`` hold ``landed`` (the bin each trial's object came to rest in),
``model_version``, ``seed``, ``operator`` and (human) ``mode`` and ``operator_version``; a
Parquet file written by :func:`write_stream` keeps its ``attrs`` in the file's metadata, with
the ``sha256`` of its content (:func:`bento_gym.checksums.content_hash`) and one per column
(``column_sha256``), which :func:`read_stream` verifies for the columns it reads: a corrupt
file is an error naming it, never altered data.

Recording sessions into streams is :mod:`bento_gym.recording`'s job; this module knows nothing
of the simulator, so the replay env can use it without pulling the simulator in.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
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
    "UNKNOWN",
    "read_stream",
    "read_stream_metadata",
    "select_signals",
    "stream_path",
    "validate_stream",
    "write_stream",
]

COLUMNS: tuple[str, ...] = ("time", "trial", "object", "phase", *SIGNALS)
"""Every column of the full schema, in order."""
OPERATOR_COLUMNS: tuple[str, ...] = ("switch", "active_joint")
"""Optional integer columns of a human operator's stream, kept (in this order, last) if present."""
_OPERATOR_BOUNDS = {"switch": (0, 1), "active_joint": (0, len(JOINTS) - 1)}
UNKNOWN = "unknown"
"""The ``object`` and ``phase`` of a stream that has no such column."""
_META_KEY = b"bento_gym"


def select_signals(present: Sequence[str], signals: Sequence[str] | None) -> list[str]:
    """The signals to keep, in the order of ``SIGNALS``: ``signals``, else every one present.

    Raises:
        ValueError: Naming the signals of ``signals`` not in ``present`` (or, for ``None``,
            when no signal is present).
    """
    if signals is None:
        keep = [s for s in SIGNALS if s in present]
        if not keep:
            raise ValueError(f"stream has no signal column; expected some of {', '.join(SIGNALS)}")
        return keep
    missing = [s for s in signals if s not in present]
    if missing:
        raise ValueError(f"stream is missing signal(s) {', '.join(missing)}")
    return [s for s in SIGNALS if s in signals]


def validate_stream(df: pd.DataFrame, signals: Sequence[str] | None = None) -> pd.DataFrame:
    """Check a stream against the schema and return it with canonical column order and dtypes.

    Args:
        df: The stream.
        signals: The signals needed (all must be present; only they are kept); ``None`` keeps
            every signal present.

    Raises:
        TypeError: When ``df`` is not a DataFrame.
        ValueError: Naming the column (and row) of a missing or non-numeric column, a NaN or
            infinite value, or a time that does not strictly increase.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"stream must be a pandas DataFrame, got {type(df).__name__}")
    if "time" not in df.columns:
        raise ValueError("stream is missing column(s) time")
    keep = select_signals(list(df.columns), signals)
    if len(df) == 0:
        raise ValueError("stream has no rows")
    # One float64 array per column, without copies where the column is float64 already, and
    # one DataFrame built at the end: a long log costs about one copy of what is kept.
    columns = {"time": _numeric(df, "time")}
    steps = np.diff(columns["time"])
    if (steps <= 0).any():
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ValueError(f"stream column 'time' does not strictly increase at row {row}")
    trial = _numeric(df, "trial") if "trial" in df.columns else np.zeros(len(df))
    if (trial != np.round(trial)).any():
        row = int(np.flatnonzero(trial != np.round(trial))[0])
        raise ValueError(f"stream column 'trial' is not an integer at row {row}")
    if (np.abs(trial) >= 2.0**53).any():  # beyond exact float64 integers, near int64 overflow
        row = int(np.flatnonzero(np.abs(trial) >= 2.0**53)[0])
        raise ValueError(f"stream column 'trial' is out of range (|trial| < 2**53) at row {row}")
    columns["trial"] = trial.astype(np.int64)
    for column in ("object", "phase"):
        if column not in df.columns:
            columns[column] = np.empty(len(df), dtype=object)
            columns[column].fill(UNKNOWN)  # one shared str (np.full would make one per row)
            continue
        values = df[column]
        if values.isna().any():
            row = int(np.flatnonzero(values.isna().to_numpy())[0])
            raise ValueError(f"stream column {column!r} is missing a value at row {row}")
        columns[column] = values.astype(str).array
    for column in keep:
        columns[column] = _numeric(df, column)
    for column in OPERATOR_COLUMNS:
        if column in df.columns:
            columns[column] = _bounded_int(df[column].reset_index(drop=True), column)
    out = pd.DataFrame(columns)
    out.attrs.update(df.attrs)
    return out


def _numeric(df: pd.DataFrame, column: str) -> np.ndarray:
    """A column as finite float64 (no copy if it is one already); errors name column and row."""
    raw = df[column]
    if raw.dtype.kind in "bcmM":  # bool, complex, timedelta, datetime
        raise ValueError(f"stream column {column!r} has dtype {raw.dtype}; expected real numbers")
    if pd.api.types.is_numeric_dtype(raw) and not pd.api.types.is_bool_dtype(raw):
        array = raw.to_numpy(dtype=np.float64)
    else:
        values = pd.to_numeric(raw, errors="coerce")
        bad = (values.isna() & raw.notna()).to_numpy()
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"stream column {column!r} is not numeric at row {row}: {raw.iloc[row]!r}"
            )
        array = values.to_numpy(dtype=np.float64)
    finite = np.isfinite(array)
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"stream column {column!r} has a NaN or infinite value at row {row}")
    return array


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


def read_stream(
    path_or_df: str | os.PathLike[str] | pd.DataFrame, signals: Sequence[str] | None = None
) -> pd.DataFrame:
    """Read a stream from a Parquet file (or take a DataFrame) and validate it.

    Only the needed columns are read from a file (Parquet is stored column by column), so a
    long log costs the memory of the signals used, not of all it holds.

    Args:
        path_or_df: A Parquet file or a DataFrame.
        signals: The signals needed (see :func:`validate_stream`); ``None`` for all present.

    Raises:
        FileNotFoundError: When the file does not exist.
        IsADirectoryError: When the path is a directory.
        ValueError: The file is not readable Parquet (truncated, empty, random bytes; a CSV
            log), a column read does not match the hash it was written with, or see
            :func:`validate_stream`; one line naming the file.
    """
    if isinstance(path_or_df, pd.DataFrame):
        return validate_stream(path_or_df, signals)
    path = Path(path_or_df)
    if path.is_dir():
        raise IsADirectoryError(f"stream file {path} is a directory")
    if not path.is_file():
        raise FileNotFoundError(f"stream file {path} does not exist")
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        schema = pq.read_schema(path)
        attrs = _attrs(schema)
        keep = select_signals(schema.names, signals)
        extra = [c for c in OPERATOR_COLUMNS if c in schema.names]
        columns = [c for c in ("time", "trial", "object", "phase") if c in schema.names]
        df = pq.read_table(path, columns=[*columns, *keep, *extra]).to_pandas()
    except pa.ArrowInvalid:
        raise ValueError(
            f"stream file {path}: not a readable Parquet stream (truncated or corrupt; a CSV "
            "log goes through `bento-gym import` first)"
        ) from None
    except (OSError, KeyError, UnicodeDecodeError, pa.ArrowException) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"stream file {path}: not a readable Parquet stream ({reason})") from None
    except ValueError as exc:
        raise ValueError(f"stream file {path}: {exc}") from None
    _verify(path, df, attrs, schema.names)
    df.attrs.update(attrs)
    try:
        return validate_stream(df, keep)
    except ValueError as exc:
        raise ValueError(f"stream file {path}: {exc}") from None


def _verify(path: Path, df: pd.DataFrame, attrs: dict, names: Sequence[str]) -> None:
    """Refuse a file whose columns read do not hash to what was written.

    Files with per-column hashes are checked column by column, and must hold exactly the
    columns hashed (a renamed one is corruption too); older ones, with one hash of the whole
    content, only when every column was read.
    """
    hashes = attrs.get("column_sha256")
    if hashes is not None:
        bad = [c for c in df.columns if c not in hashes or content_hash(df[[c]]) != hashes[c]]
        bad += [c for c in hashes if c not in names]
    elif "sha256" in attrs and len(df.columns) == len(names):
        bad = [] if content_hash(df) == attrs["sha256"] else ["(content)"]
    else:
        bad = []
    if bad:
        raise ValueError(
            f"stream file {path}: column(s) {', '.join(bad)} do not match their SHA-256 "
            "(corrupt file)"
        )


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
    written = table.to_pandas()
    attrs = df.attrs | {
        "sha256": content_hash(written),
        "column_sha256": {c: content_hash(written[[c]]) for c in written.columns},
    }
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
