"""Canonical simulated streams shipped with the package, checksummed, and their verification.

A dataset is a folder ``bento_gym/data/{name}/`` holding Parquet streams and ``manifest.json``:
the dataset's version, the model version that simulated it, how it was generated, and per
stream its seed, trial count, rows, the SHA-256 of the file and of its canonical content (see
:func:`content_sha256`, which does not depend on the Parquet encoding). The dataset's checksum
is the SHA-256 of its streams' content hashes, in seed order.

Use :func:`load_dataset` for the paths, version and checksum (the files are checked against
the manifest first); :func:`verify` re-simulates the streams and says, per stream, whether this
machine reproduces them bit for bit, and where the first difference is if not.
See ``docs/reproducibility.md`` for why a machine might not.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.checksums import file_sha256
from bento_gym.files import atomic_path
from bento_gym.streams import COLUMNS, read_stream, stream_path, write_stream

__all__ = [
    "CONTENT_HASH_RULE",
    "DATA_DIR",
    "Dataset",
    "DatasetStream",
    "Verification",
    "build_dataset",
    "content_sha256",
    "file_sha256",
    "first_difference",
    "load_dataset",
    "verify",
]

DATA_DIR: Path = Path(__file__).resolve().parent / "data"
MANIFEST = "manifest.json"
_ATTRS = ("landed", "model_version", "seed")  # the stream attrs that are part of its content
_ZSTD_LEVEL = 19
CONTENT_HASH_RULE = (
    "SHA-256 over, per stream column in schema order, the column name + NUL, then its values: "
    "'trial' as little-endian int64, 'object' and 'phase' as UTF-8 strings each prefixed by "
    "its byte length (uint32 LE), every other column as little-endian float64 bit patterns; "
    "then the attrs landed, model_version and seed as JSON (sorted keys, no spaces)."
)
"""How :func:`content_sha256` hashes a stream (recorded in every manifest)."""


@dataclass(frozen=True)
class DatasetStream:
    """One stream of a dataset, as its manifest lists it."""

    seed: int
    trials: int
    rows: int
    path: Path
    file_sha256: str
    content_sha256: str


@dataclass(frozen=True)
class Dataset:
    """A checked dataset: its identity and its streams, in seed order."""

    name: str
    version: str
    checksum: str
    model_version: str
    streams: tuple[DatasetStream, ...]
    manifest: dict[str, Any]

    @property
    def paths(self) -> list[Path]:
        """The streams' Parquet files, in seed order."""
        return [s.path for s in self.streams]


@dataclass(frozen=True)
class Verification:
    """Whether this machine reproduced one canonical stream, and the first difference if not."""

    seed: int
    trials: int
    reproduced: bool
    difference: str | None


def content_sha256(df: pd.DataFrame) -> str:
    """SHA-256 of a stream's content, independent of how it was stored (:data:`CONTENT_HASH_RULE`).

    Bit for bit: -0.0 and 0.0 hash differently.
    """
    digest = hashlib.sha256()
    for column in COLUMNS:
        digest.update(column.encode() + b"\0")
        values = df[column]
        if column in ("object", "phase"):
            for text in values.astype(str):
                data = text.encode()
                digest.update(len(data).to_bytes(4, "little") + data)
        else:
            dtype = "<i8" if column == "trial" else "<f8"
            digest.update(np.ascontiguousarray(values.to_numpy(dtype=dtype)).tobytes())
    attrs = {key: df.attrs.get(key) for key in _ATTRS}
    digest.update(json.dumps(attrs, sort_keys=True, separators=(",", ":")).encode())
    return digest.hexdigest()


def first_difference(expected: pd.DataFrame, actual: pd.DataFrame) -> str | None:
    """Where two streams first differ bit for bit (row, time, column, both values), or None."""
    rows = min(len(expected), len(actual))
    first: tuple[int, str] | None = None
    for column in COLUMNS:
        a, b = expected[column].to_numpy()[:rows], actual[column].to_numpy()[:rows]
        if column in ("object", "phase"):
            differs = a.astype(str) != b.astype(str)
        else:
            dtype = "<i8" if column == "trial" else "<f8"
            differs = a.astype(dtype).view("<i8") != b.astype(dtype).view("<i8")
        hits = np.flatnonzero(differs)
        if len(hits) and (first is None or hits[0] < first[0]):
            first = (int(hits[0]), column)
    if first is not None:
        row, column = first
        time = float(expected["time"].iloc[row])
        want, got = (_plain(df[column].iloc[row]) for df in (expected, actual))
        return f"row {row} (time {time!r} s), column {column!r}: {want!r} != {got!r}"
    if len(expected) != len(actual):
        return f"{len(expected)} rows != {len(actual)} rows (equal up to row {rows - 1})"
    for key in _ATTRS:
        if expected.attrs.get(key) != actual.attrs.get(key):
            return f"attrs[{key!r}]: {expected.attrs.get(key)!r} != {actual.attrs.get(key)!r}"
    return None


def _write_canonical(df: pd.DataFrame, path: Path) -> None:
    """Write a stream as compact, lossless Parquet: dictionary-encoded columns, zstd.

    The signals are quantised to a few hundred values each, so dictionary encoding beats
    byte-stream-split (measured on a 90-trial stream: 0.48 MB against 1.56 MB, both zstd 19).
    """
    write_stream(
        df[list(COLUMNS)].copy(),
        path,
        compression="zstd",
        compression_level=_ZSTD_LEVEL,
        use_dictionary=True,
        write_statistics=False,
    )


def _plain(value: Any) -> Any:
    """A numpy scalar as the Python number it holds (for messages)."""
    return value.item() if isinstance(value, np.generic) else value


def _dataset_checksum(content_hashes: Sequence[str]) -> str:
    return hashlib.sha256("\n".join(content_hashes).encode()).hexdigest()


def build_dataset(
    name: str,
    seeds: Sequence[int],
    trials: int,
    version: str,
    root: str | os.PathLike[str] | None = None,
    generated_by: str = "",
) -> Path:
    """Simulate the streams of ``seeds`` and write them with their manifest under ``root/name``.

    Returns:
        The manifest's path.
    """
    from bento_gym.arm import MODEL_VERSION
    from bento_gym.provenance import library_versions, machine
    from bento_gym.recording import record_stream

    folder = Path(root if root is not None else DATA_DIR) / name
    entries = []
    for seed in sorted(int(s) for s in seeds):
        df = record_stream(seed, trials)
        path = stream_path(folder, seed, trials)
        _write_canonical(df, path)
        entries.append(
            {
                "seed": seed,
                "trials": trials,
                "rows": len(df),
                "file": path.name,
                "file_sha256": file_sha256(path),
                "content_sha256": content_sha256(read_stream(path)),
            }
        )
    manifest = {
        "name": name,
        "dataset_version": version,
        "model_version": MODEL_VERSION,
        "checksum": _dataset_checksum([e["content_sha256"] for e in entries]),
        "content_hash": CONTENT_HASH_RULE,
        "generated_by": generated_by,
        "generated_with": library_versions(),
        "generated_on": machine()["cpu"],
        "streams": entries,
    }
    with atomic_path(folder / MANIFEST) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1) + "\n")
    return folder / MANIFEST


def _manifest(name: str, root: Path) -> dict[str, Any]:
    path = root / name / MANIFEST
    if not path.is_file():
        known = sorted(p.parent.name for p in root.glob(f"*/{MANIFEST}"))
        raise ValueError(f"dataset {name!r} not found in {root}; available: {known}")
    try:
        manifest = json.loads(path.read_text())
    except ValueError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    keys = ("dataset_version", "checksum", "streams")
    if not isinstance(manifest, dict) or any(k not in manifest for k in keys):
        raise ValueError(f"{path}: a dataset manifest needs the keys {', '.join(keys)}")
    return manifest


def load_dataset(
    name: str = "paper_icorr2017", root: str | os.PathLike[str] | None = None
) -> Dataset:
    """The dataset ``name``, its files checked against the manifest's SHA-256.

    Args:
        name: The dataset's folder under ``root``.
        root: Where the datasets are (default: the package's :data:`DATA_DIR`).

    Raises:
        ValueError: For an unknown dataset or a bad manifest, or a missing or changed file
            (naming it).
    """
    if not isinstance(name, str):
        raise TypeError(f"dataset name must be a str, got {type(name).__name__}")
    folder = Path(root if root is not None else DATA_DIR) / name
    manifest = _manifest(name, folder.parent)
    streams = []
    for entry in manifest["streams"]:
        path = folder / entry["file"]
        if not path.is_file():
            raise ValueError(f"dataset {name!r}: stream file {path} is missing")
        if file_sha256(path) != entry["file_sha256"]:
            raise ValueError(f"dataset {name!r}: {path} does not match its SHA-256 in the manifest")
        streams.append(
            DatasetStream(
                seed=int(entry["seed"]),
                trials=int(entry["trials"]),
                rows=int(entry["rows"]),
                path=path,
                file_sha256=entry["file_sha256"],
                content_sha256=entry["content_sha256"],
            )
        )
    checksum = _dataset_checksum([s.content_sha256 for s in streams])
    if checksum != manifest["checksum"]:
        raise ValueError(f"dataset {name!r}: the manifest's checksum does not match its streams")
    return Dataset(
        name=name,
        version=str(manifest["dataset_version"]),
        checksum=checksum,
        model_version=str(manifest.get("model_version")),
        streams=tuple(streams),
        manifest=manifest,
    )


def verify(
    name: str = "paper_icorr2017",
    root: str | os.PathLike[str] | None = None,
    seeds: Sequence[int] | None = None,
) -> list[Verification]:
    """Re-simulate a dataset's streams and compare each with its canonical file bit for bit.

    Args:
        name: The dataset (see :func:`load_dataset`).
        root: Where the datasets are.
        seeds: Only these streams (default: all).

    Returns:
        One :class:`Verification` per stream, in seed order.
    """
    from bento_gym.recording import record_stream

    dataset = load_dataset(name, root)
    results = []
    for stream in dataset.streams:
        if seeds is not None and stream.seed not in seeds:
            continue
        canonical = read_stream(stream.path)
        if content_sha256(canonical) != stream.content_sha256:
            raise ValueError(f"{stream.path}: its content does not match the manifest")
        simulated = record_stream(stream.seed, stream.trials)
        same = content_sha256(simulated) == stream.content_sha256
        difference = None if same else first_difference(canonical, simulated)
        results.append(Verification(stream.seed, stream.trials, same, difference))
    return results
