"""Content hashes of streams: what a file holds, independent of how Parquet laid it out.

:func:`content_hash` is a SHA-256 over every column's name, dtype and values, so a stream read
back from its file hashes to what was written exactly when its data is unchanged (a single
flipped bit in any value changes it). :mod:`bento_gym.streams` stores it in the file's metadata
and verifies it on read; results rows use it to name the stream they were learned on.
"""

from __future__ import annotations

import hashlib
import os
import struct
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["content_hash", "file_sha256"]


def content_hash(df: pd.DataFrame) -> str:
    """SHA-256 (hex) of a DataFrame's column names, dtypes and values, in column order."""
    digest = hashlib.sha256()
    for name in df.columns:
        column = df[name]
        kind = column.dtype.kind
        digest.update(f"{name}\0{column.dtype}\0{len(column)}\0".encode())
        if kind in "biuf":
            digest.update(np.ascontiguousarray(column.to_numpy()).tobytes())
        else:
            for value in column.astype(str):
                data = value.encode("utf-8", "surrogatepass")
                digest.update(struct.pack("<Q", len(data)) + data)
    return digest.hexdigest()


def file_sha256(path: str | os.PathLike[str]) -> str:
    """SHA-256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
