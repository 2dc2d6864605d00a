"""A real arm's log (CSV or Parquet) into a stream of :mod:`bento_gym.streams`.

:func:`import_log` reads a log, names its columns, converts its units to SI
(:mod:`bento_gym.units`), gives it a time axis and optionally resamples it to the control rate;
:func:`summary` describes the result. ``bento-gym import`` and configs over files
(``[streams] files``) both go through them.

Columns. A header-less CSV (brachIOplexus writes one) gets its names from ``columns``, one per
field, ``"_"`` to drop a field. A file with a header keeps every column named like a stream
column (``time``, ``trial``, ``object``, ``phase`` or a signal of
:data:`bento_gym.signals.SIGNALS`), plus those renamed by ``mapping`` (header -> name); other
columns are ignored and listed in the summary. Without ``trial``, ``object`` or ``phase`` the
log is one trial of object and phase ``"unknown"``.

Time. Either the log has a ``time`` column (seconds, strictly increasing) or ``rate_hz`` gives
its rate (row ``i`` is at ``i / rate_hz`` s).

Resampling (``resample_hz``, e.g. 30, the envs' control rate): the new rows are at
``t0, t0 + 1/resample_hz, ...`` up to the last time. ``"hold"`` (the default) takes at each new
time the last reading at or before it, as the arm's control loop would see it: every value is
one the servos reported, and none comes from the future (a linear interpolation at time ``t``
uses the reading after ``t``, a look-ahead a real-time learner does not have, and blends the
two sides of a step change). ``"linear"`` interpolates the signals between the readings around
each new time (``trial``, ``object`` and ``phase`` are held).

Rows in messages: for a CSV, the line of the file (from 1, the header included, as an editor
shows it); for Parquet, the row index (from 0).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.arm import CONTROL_HZ
from bento_gym.checksums import file_sha256
from bento_gym.signals import SIGNAL_BOUNDS, SIGNALS
from bento_gym.streams import UNKNOWN, validate_stream
from bento_gym.units import CLIP_WARNING_FRACTION, UNITS, clipped_fraction, suggest_unit, to_si

__all__ = [
    "RESAMPLE_METHODS",
    "ImportOptions",
    "import_log",
    "import_options",
    "summary",
]

RESAMPLE_METHODS: tuple[str, ...] = ("hold", "linear")
"""How :func:`import_log` resamples; the first is the default."""
_TARGETS: tuple[str, ...] = ("time", "trial", "object", "phase", *SIGNALS)
_LABELS = ("object", "phase")
_SKIP = "_"


@dataclass(frozen=True)
class ImportOptions:
    """How to read a log (see the module docstring); build it with :func:`import_options`."""

    columns: tuple[str, ...] | None = None
    """Names of a header-less CSV's fields (``"_"`` drops one); ``None``: the file has a header."""
    mapping: tuple[tuple[str, str], ...] = ()
    """(header, stream column) pairs renaming a file's own columns."""
    units: tuple[tuple[str, str], ...] = ()
    """(signal, unit) pairs; a signal not listed is in SI."""
    default_unit: str = "si"
    """The unit of every signal not in ``units``."""
    rate_hz: float | None = None
    """The log's rate, when it has no ``time`` column."""
    resample_hz: float | None = None
    """Rate to resample to (``None``: keep the log's rows)."""
    resample: str = field(default=RESAMPLE_METHODS[0])
    """``"hold"`` or ``"linear"``."""


def _pairs(value: str | Mapping[str, str] | None, key: str) -> tuple[tuple[str, str], ...]:
    """``"a=b,c=d"`` or a mapping -> pairs (a string's keys may hold spaces, not ``,``/``=``)."""
    if value is None:
        return ()
    if isinstance(value, Mapping):
        items = list(value.items())
    elif isinstance(value, str):
        items = []
        for part in value.split(","):
            name, sep, target = part.partition("=")
            if not sep or not name.strip() or not target.strip():
                raise ValueError(f"{key}: expected NAME=VALUE[,NAME=VALUE...], got {part!r}")
            items.append((name.strip(), target.strip()))
    else:
        raise TypeError(f"{key}: expected a string NAME=VALUE,... or a table, got {value!r}")
    for name, target in items:
        if not isinstance(name, str) or not isinstance(target, str):
            raise TypeError(f"{key}: names and values must be strings, got {name!r}={target!r}")
    return tuple(items)


def _rate(value: Any, key: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{key}: expected a number of Hz, got {value!r}")
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{key}: expected a rate > 0 Hz, got {value!r}")
    return float(value)


def _target(name: str, key: str) -> str:
    if name not in _TARGETS:
        raise ValueError(
            f"{key}: {name!r} names no signal; allowed: time, trial, object, phase, "
            f"{', '.join(SIGNALS)}"
        )
    return name


def import_options(
    *,
    columns: str | Iterable[str] | None = None,
    mapping: str | Mapping[str, str] | None = None,
    units: str | Mapping[str, str] | None = None,
    rate_hz: float | None = None,
    resample_hz: float | None = None,
    resample: str = RESAMPLE_METHODS[0],
    key: Callable[[str], str] = lambda name: name,
) -> ImportOptions:
    """Check options given on the command line or in a config and build :class:`ImportOptions`.

    Args:
        columns: A header-less CSV's field names, ``"a,b,c"`` or a list.
        mapping: ``"Header=signal,..."`` or a mapping, renaming a file's own columns.
        units: One unit for every signal (``"ticks"``), or ``"signal=unit,..."`` or a mapping.
        rate_hz: The log's rate, when it has no ``time`` column.
        resample_hz: Rate to resample to.
        resample: ``"hold"`` or ``"linear"``.
        key: Turns an argument's name into how the user spelled it (``"--rate-hz"``, ...).

    Raises:
        TypeError: An option of the wrong type (naming it).
        ValueError: A bad value (naming the option and what is allowed).
    """
    if isinstance(columns, str):
        columns = [c.strip() for c in columns.split(",")]
    if columns is not None:
        columns = tuple(columns)
        if not columns or not all(isinstance(c, str) for c in columns):
            raise TypeError(f"{key('columns')}: expected a list of names, got {columns!r}")
        named = [_target(c, key("columns")) for c in columns if c != _SKIP]
        if len(set(named)) != len(named):
            raise ValueError(f"{key('columns')}: names a column twice: {columns}")
    pairs = tuple((h, _target(t, key("map"))) for h, t in _pairs(mapping, key("map")))
    default_unit = "si"
    if isinstance(units, str) and "=" not in units:
        default_unit, unit_pairs = units.strip(), ()
    else:
        unit_pairs = _pairs(units, key("units"))
    for signal, unit in ((None, default_unit), *unit_pairs):
        if signal is not None and signal not in SIGNALS:
            raise ValueError(f"{key('units')}: {signal!r} names no signal; allowed: {SIGNALS}")
        if unit not in UNITS:
            raise ValueError(f"{key('units')}: unknown unit {unit!r}; allowed: {', '.join(UNITS)}")
    if resample not in RESAMPLE_METHODS:
        raise ValueError(
            f"{key('resample')}: expected one of {', '.join(RESAMPLE_METHODS)}, got {resample!r}"
        )
    return ImportOptions(
        columns=columns,
        mapping=pairs,
        units=unit_pairs,
        default_unit=default_unit,
        rate_hz=_rate(rate_hz, key("rate_hz")),
        resample_hz=_rate(resample_hz, key("resample_hz")),
        resample=resample,
    )


def _rows(first_line: int | None) -> Callable[[int], int]:
    """Turns a data-row index into the row a message names (see the module docstring)."""
    return lambda index: index if first_line is None else index + first_line


def _read_csv(path: Path, options: ImportOptions) -> tuple[pd.DataFrame, Callable[[int], int]]:
    header = options.columns is None
    try:
        df = pd.read_csv(
            path, header=0 if header else None, skip_blank_lines=False, low_memory=False
        )
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: empty file (no data rows)") from None
    except pd.errors.ParserError as exc:
        found = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        if not found:
            raise ValueError(f"{path}: not a readable CSV: {exc}") from None
        expected, line, saw = found.groups()
        raise ValueError(
            f"{path}: row {line}: {saw} fields where the first row has {expected} "
            "(ragged CSV: columns past the last named one)"
        ) from None
    filled = np.flatnonzero(df.notna().any(axis=1).to_numpy())
    df = df.iloc[: filled[-1] + 1 if len(filled) else 0]  # blank lines at the end
    if not header:
        if df.shape[1] != len(options.columns):
            raise ValueError(
                f"{path}: --columns names {len(options.columns)} fields, the file has "
                f"{df.shape[1]} (row 1)"
            )
        df.columns = list(options.columns)
    return df, _rows(2 if header else 1)


def _read_parquet(path: Path, options: ImportOptions) -> tuple[pd.DataFrame, Callable[[int], int]]:
    import pyarrow.parquet as pq

    if options.columns is not None:
        raise ValueError(f"{path}: columns names a header-less CSV's fields; for Parquet use map")
    wanted = set(_TARGETS) | {h for h, _ in options.mapping}
    names = [n for n in pq.read_schema(path).names if n in wanted]
    return pq.read_table(path, columns=names).to_pandas(), _rows(None)


def _name_columns(
    path: Path, df: pd.DataFrame, options: ImportOptions
) -> tuple[pd.DataFrame, list[str]]:
    """Keep and rename the columns that are stream columns; return them and the ignored ones."""
    rename = dict(options.mapping)
    absent = [h for h in rename if h not in df.columns]
    if absent:
        raise ValueError(
            f"{path}: map names column(s) {', '.join(map(repr, absent))} the file does not "
            f"have; its columns: {', '.join(map(str, df.columns))}"
        )
    keep = [c for c in df.columns if c in rename or (c in _TARGETS and c not in rename.values())]
    ignored = [str(c) for c in df.columns if c not in keep and c != _SKIP]
    df = df[keep].rename(columns=rename)
    if not any(c in SIGNALS for c in df.columns):
        raise ValueError(
            f"{path}: no column names a signal (columns: {', '.join(map(str, keep + ignored))}); "
            "name them with columns (header-less) or map (HEADER=signal)"
        )
    return df, ignored


def _numeric(path: Path, df: pd.DataFrame, column: str, rows: Callable[[int], int]) -> np.ndarray:
    raw = df[column]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(np.float64)
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        cell = raw.iloc[row]
        what = (
            "empty cell (a short, ragged row or a missing value)"
            if pd.isna(cell)
            else (f"not a finite number: {cell!r}")
        )
        raise ValueError(f"{path}: row {rows(row)}, column {column!r}: {what}")
    return values


def _time(
    path: Path, df: pd.DataFrame, options: ImportOptions, rows: Callable[[int], int]
) -> np.ndarray:
    if "time" in df.columns:
        if options.rate_hz is not None:
            raise ValueError(f"{path}: has a time column and a rate_hz was given; give only one")
        time = _numeric(path, df, "time", rows)
        steps = np.diff(time)
        if (steps <= 0).any():
            row = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ValueError(
                f"{path}: row {rows(row)}, column 'time': {time[row]:g} does not increase "
                f"(previous {time[row - 1]:g})"
            )
        return time
    if options.rate_hz is None:
        raise ValueError(f"{path}: no time column; give the log's rate (rate_hz) or name one")
    return np.arange(len(df), dtype=np.float64) / options.rate_hz


def _resample(df: pd.DataFrame, rate_hz: float, method: str) -> pd.DataFrame:
    time = df["time"].to_numpy()
    new = time[0] + np.arange(int(np.floor((time[-1] - time[0]) * rate_hz + 1e-9)) + 1) / rate_hz
    held = np.searchsorted(time, new, side="right") - 1
    out = df.iloc[held].reset_index(drop=True)
    out["time"] = new
    if method == "linear":
        for signal in (c for c in df.columns if c in SIGNALS):
            out[signal] = np.interp(new, time, df[signal].to_numpy())
    return out


def import_log(
    path: str | os.PathLike[str], options: ImportOptions = ImportOptions()
) -> pd.DataFrame:
    """Read a CSV or Parquet log into a validated stream (SI units, a time axis).

    Args:
        path: The log file (Parquet if it starts with Parquet's magic bytes, else CSV).
        options: How to read it.

    Returns:
        The stream; its ``attrs`` hold ``source`` (the file's name), ``source_sha256`` (of
        the file's bytes), ``units`` (by signal), ``source_rate_hz`` (median rate of the
        log), ``resample`` and ``ignored_columns``.

    Raises:
        FileNotFoundError: The file does not exist.
        ValueError: One line naming the file (and the column and row) of what is wrong.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, expected a log file (CSV or Parquet)")
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: empty file (no data rows)")
    with open(path, "rb") as file:
        parquet = file.read(4) == b"PAR1"
    df, rows = (_read_parquet if parquet else _read_csv)(path, options)
    df, ignored = _name_columns(path, df, options)
    if len(df) == 0:
        raise ValueError(f"{path}: empty file (no data rows)")
    units = dict(options.units)
    absent = [s for s in units if s not in df.columns]
    if absent:
        raise ValueError(f"{path}: units name(s) {', '.join(absent)}, which the log does not have")
    out = pd.DataFrame({"time": _time(path, df, options, rows)})
    out["trial"] = _numeric(path, df, "trial", rows) if "trial" in df.columns else 0
    for label in _LABELS:
        out[label] = df[label].astype(str).to_numpy() if label in df.columns else UNKNOWN
    signals = [s for s in SIGNALS if s in df.columns]
    for signal in signals:
        unit = units.setdefault(signal, options.default_unit)
        try:
            values, bad = to_si(_numeric(path, df, signal, rows), signal, unit)
        except ValueError as exc:
            raise ValueError(f"{path}: column {signal!r}: {exc}") from None
        if bad is not None:
            raise ValueError(
                f"{path}: row {rows(bad)}, column {signal!r}: {values[bad]:g} is not a raw "
                "load (an integer 0..2047)"
            )
        out[signal] = values
    source_rate = 1.0 / float(np.median(np.diff(out["time"]))) if len(out) > 1 else None
    if options.resample_hz is not None:
        out = _resample(out, options.resample_hz, options.resample)
    out.attrs.update(
        source=path.name,
        source_sha256=file_sha256(path),
        units={s: units[s] for s in signals},
        source_rate_hz=source_rate,
        resample=None if options.resample_hz is None else options.resample,
        ignored_columns=ignored,
    )
    return validate_stream(out)


def _rate_text(rate: float | None) -> str:
    return "one row" if rate is None else f"{rate:.4g} Hz"


def summary(stream: pd.DataFrame, control_hz: float = CONTROL_HZ) -> str:
    """A few lines about an imported stream, to print.

    Rows, duration, rates, each signal's SI range and the fraction the envs would clip (with
    the likely unit of a signal mostly clipped).

    Args:
        stream: What :func:`import_log` returned.
        control_hz: The envs' control rate, for a note when the stream's rate differs.
    """
    attrs = stream.attrs
    time = stream["time"].to_numpy()
    rate = 1.0 / float(np.median(np.diff(time))) if len(time) > 1 else None
    source_rate = attrs.get("source_rate_hz")
    how = f", resampled ({attrs['resample']})" if attrs.get("resample") else ""
    lines = [
        f"{attrs.get('source', 'log')}: {len(stream)} rows, {time[-1] - time[0]:.2f} s, "
        f"{_rate_text(rate)} (log: {_rate_text(source_rate)}{how}), "
        f"{stream['trial'].nunique()} trial(s)"
    ]
    if rate is not None and abs(rate - control_hz) > 0.01 * control_hz:
        lines.append(
            f"note: the envs and configs step at {control_hz:g} Hz (gamma counts steps); "
            f"resample with --resample-hz {control_hz:g}"
        )
    units = attrs.get("units", {})
    width = max(len(s) for s in SIGNALS)
    lines.append(f"{'signal':<{width}}  {'unit':<8}  {'SI min':>10}  {'SI max':>10}  clipped")
    for signal in (c for c in stream.columns if c in SIGNALS):
        values = stream[signal].to_numpy()
        fraction = clipped_fraction(values, signal)
        lines.append(
            f"{signal:<{width}}  {units.get(signal, 'si'):<8}  {values.min():>10.4g}  "
            f"{values.max():>10.4g}  {fraction:7.1%}"
        )
        if fraction > CLIP_WARNING_FRACTION:
            lo, hi = SIGNAL_BOUNDS[signal]
            lines.append(
                f"  warning: {fraction:.0%} of {signal} is outside [{lo:.3g}, {hi:.3g}]; "
                f"{suggest_unit(values, signal)}"
            )
    if attrs.get("ignored_columns"):
        lines.append(f"ignored columns: {', '.join(attrs['ignored_columns'])}")
    return "\n".join(lines)
